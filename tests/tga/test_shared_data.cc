// The real recordings in ../shared/data/mocap (skipped when absent).
#include <catch2/catch.hpp>
#include <filesystem>

#include "test_util.h"
#include "tga/import.h"

using namespace tga;

namespace {
bool have(const std::string& path) {
  if (std::filesystem::exists(path)) return true;
  WARN("skipped: " << path << " is absent (the shared mocap data is not on this machine)");
  return false;
}

// A joint whose position channels change carries a translation (Bandai's
// Hips under a fixed joint_Root), not a bone.
std::vector<bool> translating_joints(const BvhClip& clip) {
  std::vector<bool> out;
  for (const auto& j : clip.skeleton.joints) {
    bool moves = false;
    for (size_t k = 0; k < j.channels.size(); ++k)
      if (j.channels[k] <= BvhChannel::Zposition)
        for (int f = 1; f < clip.frames && !moves; ++f)
          moves = std::abs(clip.frame(f)[j.first_channel + static_cast<int>(k)] -
                           clip.frame(0)[j.first_channel + static_cast<int>(k)]) > 1e-6;
    out.push_back(moves);
  }
  return out;
}

// Largest relative change of any skeleton bone over all frames.
double bone_length_drift(const BvhClip& clip) {
  const std::vector<bool> translating = translating_joints(clip);
  BvhPose pose;
  std::vector<Vec3> p;
  std::vector<double> first;
  double worst = 0;
  for (int f = 0; f < clip.frames; ++f) {
    bvh_local_pose(clip.skeleton, clip.frame(f), pose);
    bvh_world_positions(clip.skeleton, pose, p);
    for (size_t j = 0; j < p.size(); ++j) {
      const int par = clip.skeleton.joints[j].parent;
      const double l = par < 0 || translating[j] ? 0 : (p[j] - p[static_cast<size_t>(par)]).norm();
      if (f == 0)
        first.push_back(l);
      else if (first[j] > 1e-9)
        worst = std::max(worst, std::abs(l - first[j]) / first[j]);
    }
  }
  return worst;
}

struct BvhCase {
  const char* file;
  int frames;
  double rate;
  const char* map;
};
}  // namespace

TEST_CASE("Every shared BVH reads with constant bones and the right frames and map", "[data]") {
  for (const BvhCase& c :
       {BvhCase{"mocap/cmu/94_01.bvh", 3602, 120, "cmu"},
        BvhCase{"mocap/cmu/05_20-mb.bvh", 1096, 120, "cmu-motionbuilder"},
        BvhCase{"mocap/bandai_namco/dataset-1_dance-short_normal_001.bvh", 1901, 30, "bandai-namco"}}) {
    const std::string path = test_util::shared_data(c.file);
    if (!have(path)) continue;
    INFO(path);
    const BvhClip clip = read_bvh(path);
    CHECK(clip.frames == c.frames);
    CHECK(1.0 / clip.frame_time == Approx(c.rate).epsilon(1e-4));
    CHECK(bone_length_drift(clip) < 1e-6);
    const auto moving = translating_joints(clip);
    CHECK(std::count(moving.begin(), moving.end(), true) <= 2);  // the root, and Bandai's Hips
    const auto m = import_motion(path, ImportOptions{});
    CHECK(m.map.name == c.map);
    CHECK(m.standing_height_m > 1.2);
    CHECK(m.standing_height_m < 1.9);
    CHECK(m.tga20.frame_rate_hz == 100);
    CHECK(m.source.source.frame_rate_hz == Approx(c.rate).epsilon(1e-4));
    // Rigid limb bones stay rigid through quaternion resampling to 100 Hz.
    const auto len = tga20_segment_lengths(m.tga20);
    for (int j : {kLeftKnee, kLeftAnkle, kRightKnee, kRightAnkle, kLeftElbow, kLeftWrist})
      CHECK(len[static_cast<size_t>(j)].max - len[static_cast<size_t>(j)].min <
            1e-6 * len[static_cast<size_t>(j)].mean);
    CHECK(m.tga20.duration() == Approx(c.frames / c.rate).margin(0.05));
  }
}

TEST_CASE("CMU 94_01: mixed line endings and per-joint rotation orders in CMU units", "[data]") {
  const std::string path = test_util::shared_data("mocap/cmu/94_01.bvh");
  if (!have(path)) return;
  const BvhClip clip = read_bvh(path);
  const auto& j = clip.skeleton.joints;
  CHECK(j[static_cast<size_t>(clip.skeleton.index("LeftHip"))].channels[0] == BvhChannel::Zrotation);
  CHECK(j[static_cast<size_t>(clip.skeleton.index("LeftShoulder"))].channels[1] == BvhChannel::Xrotation);
  const auto m = import_motion(path, ImportOptions{});
  CHECK(m.source.source.units == "cmu");
  CHECK(m.standing_height_m == Approx(1.28).margin(0.05));
}

TEST_CASE("CMU 05_20: the added T-pose frame is dropped", "[data]") {
  const std::string path = test_util::shared_data("mocap/cmu/05_20-mb.bvh");
  if (!have(path)) return;
  const auto m = import_motion(path, ImportOptions{});
  bool noted = false;
  for (const auto& n : m.source.source.notes) noted |= n.find("dropped frame 0") != std::string::npos;
  CHECK(noted);
  ImportOptions keep;
  keep.keep_first_frame = true;
  keep.rate_hz = 0;
  CHECK(import_motion(path, keep).source.frames() == 1096);
}

TEST_CASE("Bandai: 6-channel joints do not double the bones", "[data]") {
  const std::string path = test_util::shared_data("mocap/bandai_namco/dataset-1_dance-short_normal_001.bvh");
  if (!have(path)) return;
  const auto m = import_motion(path, ImportOptions{});
  const auto len = tga20_segment_lengths(m.tga20);
  CHECK(len[kLeftKnee].mean == Approx(0.3908).margin(0.001));  // the OFFSET, 39.08 cm, not twice it
  CHECK(len[kLeftAnkle].mean == Approx(0.4099).margin(0.001));
  CHECK(m.source.source.units == "cm");
}

TEST_CASE("music-to-dance JSON recordings map onto TGA-20", "[data]") {
  for (auto [dir, frames] :
       {std::pair{"mocap/music_to_dance/DANCE_C_2", 1890}, std::pair{"mocap/music_to_dance/DANCE_R_2", 2312}}) {
    const std::string path = test_util::shared_data(dir);
    if (!have(path)) continue;
    INFO(path);
    const auto m = import_motion(path + "/skeletons.json", ImportOptions{});
    CHECK(m.source.source.frames == frames);
    CHECK(m.source.source.frame_rate_hz == 25);
    CHECK(m.map.name == "music-to-dance");
    CHECK(m.source.source.start_time_s > 0);  // from config.json
    CHECK(m.standing_height_m > 1.4);
    CHECK(m.standing_height_m < 1.9);
    CHECK(m.tga20.duration() == Approx(frames / 25.0).margin(0.05));
    // Left really is left: with the body facing f, left = up x f.
    const Recording& r = m.tga20;
    double side = 0;
    for (int f = 0; f < r.frames(); f += 10) {
      Vec3 fwd = r.at(f, kLeftToe) - r.at(f, kLeftAnkle) + r.at(f, kRightToe) - r.at(f, kRightAnkle);
      fwd.z() = 0;
      side += (r.at(f, kLeftHip) - r.at(f, kRightHip)).dot(Vec3::UnitZ().cross(fwd));
    }
    CHECK(side > 0);
  }
}
