#include <catch2/catch.hpp>
#include <filesystem>

#include "test_util.h"
#include "tga/bvh.h"
#include "tga/glitches.h"
#include "tga/import.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"

using namespace tga;

namespace {
Recording charleston_100hz() {
  ReferenceDanceSpec spec;
  spec.style = DanceStyle::charleston, spec.seconds = 10, spec.seed = 3;
  const auto d = make_reference_dance(spec);
  return apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
}
}  // namespace

TEST_CASE("A tracking spike: too fast and a bone jumping, found and interpolated", "[glitches]") {
  const Recording clean = charleston_100hz();
  const GlitchReport none = find_glitches(clean);
  CHECK(none.frames.empty());
  CHECK(none.fastest_mps < kMaxHumanSpeedMps);
  Recording r = clean;
  r.at(300, kLeftAnkle) += Vec3(0.3, 0, 0);  // 30 cm away for one frame: 30 m/s in and out
  const GlitchReport g = find_glitches(r);
  CHECK(g.frames == std::vector<int>{299, 300, 301});
  CHECK(g.speed_frames == 3);
  CHECK(g.bone_frames == 2);  // the shin jumps at 300 and back at 301
  CHECK(g.fastest_frame >= 300);
  CHECK(g.fastest_joint == kLeftAnkle);
  CHECK(g.fastest_mps == Approx(30).margin(3));
  CHECK(repair_glitches(r, g.frames) == 3);
  for (int f = 298; f <= 302; ++f) CHECK((r.at(f, kLeftAnkle) - clean.at(f, kLeftAnkle)).norm() < 0.01);
  CHECK(find_glitches(r).frames.empty());
}

TEST_CASE("A marker swap moves a bone without speed, glitches at the ends are held", "[glitches]") {
  Recording r = charleston_100hz();
  for (int f = 500; f < 510; ++f) r.at(f, kRightKnee) += Vec3(0, 0, 0.06);  // 6 cm: 6 m/s, under the limit
  const GlitchReport g = find_glitches(r);
  CHECK(g.speed_frames == 0);
  CHECK(g.frames == std::vector<int>{500, 510});
  // Frames 0-1 glitched: held at frame 2.
  const Vec3 at2 = r.at(2, kHead);
  CHECK(repair_glitches(r, {0, 1}) == 2);
  CHECK(r.at(0, kHead).isApprox(at2));
  CHECK(r.at(1, kHead).isApprox(at2));
  std::vector<int> all(static_cast<size_t>(r.frames()));
  for (int f = 0; f < r.frames(); ++f) all[static_cast<size_t>(f)] = f;
  CHECK(repair_glitches(r, all) == 0);  // nothing good to interpolate from
}

TEST_CASE("CMU 05_20: the left-leg glitch the README names", "[glitches][data]") {
  const std::string path = test_util::shared_data("mocap/cmu/05_20-mb.bvh");
  if (!std::filesystem::exists(path)) {
    WARN("skipped: " << path << " is absent (the shared mocap data is not on this machine)");
    return;
  }
  // Frames 635-680 at 120 fps (5.29-5.67 s, frame 0 dropped): the fastest joint is there, on the left leg.
  const auto m = import_motion(path, ImportOptions{});
  const GlitchReport g = find_glitches(m.tga20);
  const double t = m.tga20.source.start_time_s + g.fastest_frame / m.tga20.frame_rate_hz;
  INFO("fastest " << g.fastest_mps << " m/s at " << t << " s, joint " << g.fastest_joint);
  CHECK(t > 5.2);
  CHECK(t < 5.7);
  CHECK((g.fastest_joint == kLeftAnkle || g.fastest_joint == kLeftToe || g.fastest_joint == kLeftKnee));
  CHECK(g.fastest_mps > kMaxHumanSpeedMps);
  Recording r = m.tga20;
  CHECK(repair_glitches(r, g.frames) == static_cast<int>(g.frames.size()));
  CHECK(find_glitches(r).fastest_mps < g.fastest_mps);
}
