#include <catch2/catch.hpp>
#include <cmath>

#include "tga/position_io.h"
#include "tga/reference_dancer.h"
#include "tga/skeleton_map.h"
#include "tga/synthesis.h"

using namespace tga;

namespace {
struct Analysed {
  ReferenceDance dance;
  Recording rec;
  TgaModel model;
  MetricGrid grid;
};

Analysed analysed(DanceStyle style, double bpm, int resolution, double seconds = 20) {
  Analysed a;
  ReferenceDanceSpec spec;
  spec.style = style;
  spec.bpm = bpm;
  spec.seconds = seconds;
  a.dance = make_reference_dance(spec);
  a.rec =
      apply_skeleton_map(bvh_to_recording(a.dance.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
  a.grid = make_metric_grid(a.dance.beats, a.dance.beats_per_bar, resolution);
  a.model = analyse_tga(a.rec, a.grid, "ref");
  return a;
}

// A model by hand: a straight body whose centroids sit exactly at bone
// length from their parents, spheres of radius rho.
TgaModel straight_model(double rho) {
  TgaModel m;
  m.style = "hand";
  m.beats_per_bar = 1;
  m.resolution = 1;
  m.source_bpm = 60;
  m.cycles = 1;
  std::array<Vec3, kTga20JointCount> p;
  for (int j = 0; j < kTga20JointCount; ++j) {
    const int par = tga20_parent(j);
    p[static_cast<size_t>(j)] =
        par < 0 ? Vec3(Vec3::Zero()) : Vec3(p[static_cast<size_t>(par)] + Vec3(0.01 * (j % 3), 0.1, 0.02 * j));
    m.segment_lengths[static_cast<size_t>(j)] =
        par < 0 ? 0 : (p[static_cast<size_t>(j)] - p[static_cast<size_t>(par)]).norm();
    ClassSphere s;
    s.centroid = p[static_cast<size_t>(j)];
    s.radius = rho;
    s.points = s.kept = 10;
    m.joints[static_cast<size_t>(j)].classes = {s};
  }
  ClassSphere c;
  c.points = c.kept = 10;
  m.centroid_track.classes = {c};
  return m;
}
}  // namespace

TEST_CASE("Fixed synthesis on the source grid passes through the centroids at the knots", "[synthesis]") {
  // 120 BPM at half-beat resolution: every knot falls on a 100 Hz frame.
  const Analysed a = analysed(DanceStyle::samba, 120, 2, 12);
  const KeyPoses k = synthesize_key_poses(a.model, a.grid, SynthesisOptions{.bones = BoneLengths::centroids});
  CHECK(k.forced == 0);
  const Recording s = interpolate_key_poses(k, a.model);
  CHECK(s.source.start_time_s == Approx(a.grid.times.front()));
  for (size_t i = 0; i < a.grid.times.size(); ++i) {
    const int f = static_cast<int>(std::lround((a.grid.times[i] - s.source.start_time_s) * 100));
    const int m = a.grid.metric_class[i];
    const Vec3 lift =
        a.model.centroid_track.classes[static_cast<size_t>(m)].centroid + Vec3(0, 0, a.model.centroid_height);
    for (int j = 0; j < kTga20JointCount; ++j)
      CHECK((s.at(f, j) - (a.model.joints[static_cast<size_t>(j)].classes[static_cast<size_t>(m)].centroid + lift))
                .norm() < 1e-9);
  }
}

TEST_CASE("Re-timing: the key-poses follow a new drifting beat list", "[synthesis]") {
  const Analysed a = analysed(DanceStyle::charleston, 111, 1, 15);
  BeatList drift;
  for (int i = 0; i <= 12; ++i) drift.times.push_back(1.0 + 0.5 * i + 0.01 * i * i);  // slowing down
  const MetricGrid g = make_metric_grid(drift, 4, 1);
  REQUIRE(g.cycles == 3);
  const KeyPoses k = synthesize_key_poses(a.model, g, SynthesisOptions{.bones = BoneLengths::centroids});
  const Recording s = interpolate_key_poses(k, a.model);
  CHECK(s.source.start_time_s == Approx(1.0));
  CHECK((s.frames() - 1) / 100.0 == Approx(drift.times.back() - 1.0).margin(0.01));
  const NaturalCubicSpline check(k.times, [&] {
    Eigen::MatrixXd v(static_cast<Eigen::Index>(k.times.size()), 3);
    for (size_t i = 0; i < k.times.size(); ++i)
      v.row(static_cast<Eigen::Index>(i)) = (k.poses[i][kRightWrist] + k.centroid[i]).transpose();
    return v;
  }());
  for (size_t i = 0; i < g.times.size(); ++i) {
    const Vec3 want = a.model.joints[kRightWrist].classes[static_cast<size_t>(g.metric_class[i])].centroid +
                      a.model.centroid_track.classes[static_cast<size_t>(g.metric_class[i])].centroid;
    CHECK((Vec3(check(g.times[i])) - want).norm() < 1e-9);
  }
}

TEST_CASE("Variability: bones exact and joints inside their spheres or counted as forced", "[synthesis]") {
  const Analysed a = analysed(DanceStyle::samba, 80, 4, 20);
  SynthesisOptions opt;
  opt.variability = true;
  opt.seed = 9;
  const KeyPoses k = synthesize_key_poses(a.model, a.grid, opt);
  const TgaModel m = bridge_missing_classes(a.model);
  int outside = 0;
  for (size_t i = 0; i < k.poses.size(); ++i) {
    const int cls = i < a.grid.times.size() ? a.grid.metric_class[i] : 0;
    for (int j = 1; j < kTga20JointCount; ++j)
      CHECK((k.poses[i][static_cast<size_t>(j)] - k.poses[i][static_cast<size_t>(tga20_parent(j))]).norm() ==
            Approx(m.segment_lengths[static_cast<size_t>(j)]).epsilon(1e-12));
    for (int j = 0; j < kTga20JointCount; ++j) {
      const ClassSphere& s = m.joints[static_cast<size_t>(j)].classes[static_cast<size_t>(cls)];
      outside += (k.poses[i][static_cast<size_t>(j)] - s.centroid).norm() > s.radius + 1e-9;
    }
  }
  CHECK(outside == k.forced);
  int per_cycle = 0;
  for (int n : k.forced_per_cycle) per_cycle += n;
  CHECK(per_cycle == k.forced);
}

TEST_CASE("Variability: a hand-built infeasible joint is forced at every key-pose", "[synthesis]") {
  TgaModel m = straight_model(0.01);
  BeatList b;
  for (int i = 0; i <= 5; ++i) b.times.push_back(i);
  const MetricGrid g = make_metric_grid(b, 1, 1);
  SynthesisOptions opt;
  opt.variability = true;
  CHECK(synthesize_key_poses(m, g, opt).forced == 0);  // every sphere reachable
  // Move the right fingertip's centroid 0.3 m away: no point at bone length
  // from the wrist lies in its 1 cm sphere, so it is forced in each of the
  // 6 key-poses (5 cycles + the closing downbeat) and nothing else is.
  m.joints[kRightFinger].classes[0].centroid += Vec3(0.3, 0, 0);
  const KeyPoses k = synthesize_key_poses(m, g, opt);
  CHECK(k.forced == 6);
  for (const auto& pose : k.poses) {
    const Vec3 dir = (m.joints[kRightFinger].classes[0].centroid - pose[kRightWrist]).normalized();
    CHECK((pose[kRightFinger] - (pose[kRightWrist] + m.segment_lengths[kRightFinger] * dir)).norm() < 1e-12);
  }
}

TEST_CASE("Variability is deterministic in its seed byte for byte", "[synthesis]") {
  const Analysed a = analysed(DanceStyle::charleston, 111, 2, 15);
  SynthesisOptions opt;
  opt.variability = true;
  opt.seed = 77;
  const std::string x = format_position_csv(interpolate_key_poses(synthesize_key_poses(a.model, a.grid, opt), a.model));
  const std::string y = format_position_csv(interpolate_key_poses(synthesize_key_poses(a.model, a.grid, opt), a.model));
  CHECK(x == y);
  opt.seed = 78;
  CHECK(format_position_csv(interpolate_key_poses(synthesize_key_poses(a.model, a.grid, opt), a.model)) != x);
}

TEST_CASE("Dropped classes are bridged from their neighbours", "[synthesis]") {
  TgaModel m = straight_model(0.01);
  m.beats_per_bar = 4;
  for (auto& j : m.joints) j.classes.resize(4, j.classes[0]);
  m.centroid_track.classes.resize(4, m.centroid_track.classes[0]);
  m.joints[kHead].classes[1].centroid += Vec3(0.04, 0, 0);
  m.joints[kHead].classes[2].kept = 0;  // dropped: between class 1 and class 3
  int bridged = 0;
  const TgaModel b = bridge_missing_classes(m, &bridged);
  CHECK(bridged == 1);
  CHECK((b.joints[kHead].classes[2].centroid -
         0.5 * (m.joints[kHead].classes[1].centroid + m.joints[kHead].classes[3].centroid))
            .norm() < 1e-12);
}
