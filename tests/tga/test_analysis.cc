#include <catch2/catch.hpp>
#include <cmath>

#include "test_util.h"
#include "tga/analysis.h"
#include "tga/error.h"
#include "tga/import.h"
#include "tga/random.h"
#include "tga/reference_dancer.h"

using namespace tga;

namespace {
void add_cloud(std::vector<Vec3>& pts, std::vector<int>& labels, Rng& rng, const Vec3& centre, double sigma, int n,
               int label) {
  for (int i = 0; i < n; ++i) {
    pts.push_back(centre + sigma * Vec3(rng.normal(), rng.normal(), rng.normal()));
    labels.push_back(label);
  }
}

Recording reference_tga20(DanceStyle style, double variation, double seconds, ReferenceDance* out = nullptr) {
  ReferenceDanceSpec spec;
  spec.style = style;
  spec.variation = variation;
  spec.seconds = seconds;
  const auto d = make_reference_dance(spec);
  if (out) *out = d;
  return apply_skeleton_map(bvh_to_recording(d.clip, 0.01, UpAxis::y, 100), builtin_skeleton_map("tga20"), "ref");
}

std::string model_error(const std::string& text) {
  return test_util::error_of([&] { parse_tga_model(text, "model.yaml"); });
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}
}  // namespace

TEST_CASE("Separated Gaussian classes: centroids and the analytic mean radius", "[analysis]") {
  Rng rng(7);
  std::vector<Vec3> pts;
  std::vector<int> labels;
  const double sigma = 0.02;
  const std::vector<Vec3> centres = {Vec3(0, 0, 0), Vec3(0.5, 0, 0), Vec3(0, 0.5, 0), Vec3(0, 0, 0.5)};
  for (int m = 0; m < 4; ++m) add_cloud(pts, labels, rng, centres[static_cast<size_t>(m)], sigma, 4000, m);
  const JointTopology t = summarise_classes(pts, labels, 4);
  REQUIRE(t.kept_classes() == 4);
  for (int m = 0; m < 4; ++m) {
    const ClassSphere& c = t.classes[static_cast<size_t>(m)];
    CHECK(c.points == 4000);
    CHECK(c.kept == 4000);  // 12 sigma apart: nothing is confused
    CHECK((c.centroid - centres[static_cast<size_t>(m)]).norm() < 4 * sigma / std::sqrt(4000.0) * std::sqrt(3.0));
    // Mean of a 3-D isotropic Gaussian's distance: 2 sqrt(2/pi) sigma.
    CHECK(c.radius == Approx(2 * std::sqrt(2 / M_PI) * sigma).epsilon(0.02));
  }
}

TEST_CASE("Overlapping classes: LDA discards the misclassification share", "[analysis]") {
  // Two unit Gaussians 2 sigma apart along a slanted axis: with equal
  // priors the boundary is the bisecting plane, and Phi(-1) = 15.87% of
  // each class falls on the wrong side.
  Rng rng(3);
  std::vector<Vec3> pts;
  std::vector<int> labels;
  const Vec3 axis = Vec3(1, 2, -1).normalized();
  add_cloud(pts, labels, rng, -axis, 1.0, 20000, 0);
  add_cloud(pts, labels, rng, axis, 1.0, 20000, 1);
  const JointTopology t = summarise_classes(pts, labels, 2);
  const double expected = 0.5 * std::erfc(1.0 / std::sqrt(2.0));
  for (const auto& c : t.classes) CHECK(1.0 - static_cast<double>(c.kept) / c.points == Approx(expected).margin(0.01));
}

TEST_CASE("A class whose points all go elsewhere is dropped", "[analysis]") {
  // Class 2 is half made of points near class 0 and half near class 1: its
  // mean lies between them, nearer to none of its own points.
  Rng rng(5);
  std::vector<Vec3> pts;
  std::vector<int> labels;
  add_cloud(pts, labels, rng, Vec3(0, 0, 0), 0.3, 500, 0);
  add_cloud(pts, labels, rng, Vec3(10, 0, 0), 0.3, 500, 1);
  add_cloud(pts, labels, rng, Vec3(0, 0, 0), 0.3, 50, 2);
  add_cloud(pts, labels, rng, Vec3(10, 0, 0), 0.3, 50, 2);
  const JointTopology t = summarise_classes(pts, labels, 3);
  CHECK(t.kept_classes() == 2);
  CHECK(t.classes[2].points == 100);
  CHECK(t.classes[2].kept == 0);
  CHECK_FALSE(t.classes[2].present());
  CHECK(t.classes[0].kept == 500);
}

TEST_CASE("An exactly periodic dance keeps every point and has zero radii", "[analysis]") {
  ReferenceDance d;
  const Recording rec = reference_tga20(DanceStyle::samba, 0.0, 12, &d);
  const MetricGrid grid = make_metric_grid(d.beats, d.beats_per_bar, 4);
  const TgaModel m = analyse_tga(rec, grid, "samba");
  CHECK(m.cycles == grid.cycles);
  CHECK(m.source_bpm == Approx(80));
  CHECK(m.classes() == 8);
  for (const auto& j : m.joints) {
    CHECK(j.kept_classes() == 8);
    for (const auto& c : j.classes) {
      CHECK(c.kept == c.points);
      CHECK(c.radius < 1e-6);
    }
  }
  // Class 3 of the left wrist is the centroid-relative position at the
  // third quarter-beat sub-division after the downbeat (any cycle).
  std::vector<Vec3> pose;
  positions_at(rec, grid.times[3], pose);
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& p : pose) centroid += p / kTga20JointCount;
  CHECK((m.joints[kLeftWrist].classes[3].centroid - (pose[kLeftWrist] - centroid)).norm() < 1e-6);
  CHECK(m.segment_lengths[kLeftKnee] == Approx(0.43));
}

TEST_CASE("The varied reference dance gives millimetre-to-decimetre spheres", "[analysis]") {
  ReferenceDance d;
  const Recording rec = reference_tga20(DanceStyle::charleston, 1.0, 30, &d);
  const TgaModel m = analyse_tga(rec, make_metric_grid(d.beats, d.beats_per_bar, 2), "charleston");
  for (const auto& j : m.joints)
    for (const auto& c : j.classes)
      if (c.present()) {
        CHECK(c.radius > 0.001);
        CHECK(c.radius < 0.3);
      }
}

TEST_CASE("Dimensionality as in the paper's Table 2", "[analysis]") {
  CHECK(model_dimensionality(20, 3, 2 * 4) == 480);   // samba Fixed-4
  CHECK(model_dimensionality(20, 4, 4 * 8) == 2560);  // Charleston Variability-8
  CHECK(model_dimensionality(20, 3, 2 * 1) == 120);   // samba Fixed-1
}

TEST_CASE("The model file round-trips exactly", "[analysis]") {
  ReferenceDance d;
  const Recording rec = reference_tga20(DanceStyle::samba, 1.0, 15, &d);
  const TgaModel a = analyse_tga(rec, make_metric_grid(d.beats, d.beats_per_bar, 8), "samba \"no pe\"");
  const std::string text = format_tga_model(a);
  const TgaModel b = parse_tga_model(text, "rt.yaml");
  CHECK(b.style == a.style);
  CHECK(b.beats_per_bar == a.beats_per_bar);
  CHECK(b.resolution == a.resolution);
  CHECK(b.source_bpm == a.source_bpm);
  CHECK(b.cycles == a.cycles);
  CHECK(b.centroid_height == a.centroid_height);
  CHECK(b.segment_lengths == a.segment_lengths);
  for (int j = 0; j <= kTga20JointCount; ++j) {
    const JointTopology& ta = j < kTga20JointCount ? a.joints[static_cast<size_t>(j)] : a.centroid_track;
    const JointTopology& tb = j < kTga20JointCount ? b.joints[static_cast<size_t>(j)] : b.centroid_track;
    REQUIRE(ta.classes.size() == tb.classes.size());
    for (size_t m = 0; m < ta.classes.size(); ++m) {
      CHECK(ta.classes[m].points == tb.classes[m].points);
      CHECK(ta.classes[m].kept == tb.classes[m].kept);
      CHECK(ta.classes[m].radius == tb.classes[m].radius);  // bit for bit
      CHECK(ta.classes[m].centroid == tb.classes[m].centroid);
    }
  }
  CHECK(format_tga_model(b) == text);
}

TEST_CASE("Malformed or wrong-version model files are clear errors", "[analysis]") {
  ReferenceDance d;
  const Recording rec = reference_tga20(DanceStyle::samba, 1.0, 6, &d);
  const std::string good = format_tga_model(analyse_tga(rec, make_metric_grid(d.beats, 2, 1), "samba"));
  CHECK(model_error(good) == "no error");
  CHECK_THAT(model_error(replace(good, "version: 1", "version: 2")),
             Catch::Contains("model.yaml:4:") && Catch::Contains("version 2 is not supported"));
  CHECK_THAT(model_error(replace(good, "format: ginga-tga-model", "format: other")), Catch::Contains("field 'format'"));
  CHECK_THAT(model_error(replace(good, "classes: 2", "classes: 3")), Catch::Contains("field 'classes'"));
  CHECK_THAT(model_error(replace(good, "resolution: 1", "resolution: 3")), Catch::Contains("field 'resolution'"));
  CHECK_THAT(model_error(replace(good, "  left_knee:\n", "  knee_left:\n")),
             Catch::Contains("missing field 'joints.left_knee'"));
  CHECK_THAT(model_error(replace(good, "centroid: [", "centroid: [nan, ")), Catch::Contains("joints.root[0].centroid"));
  CHECK_THAT(model_error(replace(good, "kept: ", "kept: 99")), Catch::Contains("kept <= points"));
  CHECK_THAT(model_error(good.substr(0, good.size() / 2)), Catch::Contains("model.yaml"));
  CHECK_THAT(model_error("joints: [\n"), Catch::Contains("invalid YAML"));
}

TEST_CASE("ginga analyze on every shared recording with estimated beats makes sense", "[analysis][data]") {
  for (const char* rel :
       {"mocap/cmu/94_01.bvh", "mocap/cmu/05_20-mb.bvh", "mocap/bandai_namco/dataset-1_dance-short_normal_001.bvh",
        "mocap/music_to_dance/DANCE_C_2", "mocap/music_to_dance/DANCE_R_2"}) {
    const std::string path = test_util::shared_data(rel);
    if (!std::filesystem::exists(path)) {
      WARN("skipped: " << path << " is absent");
      continue;
    }
    INFO(path);
    const auto m = import_motion(path, ImportOptions{});
    const BeatEstimate est = estimate_beats_from_motion(m.tga20, 4);
    validate_beats(est.beats, 4, frame_time(m.tga20, 0), frame_time(m.tga20, m.tga20.frames() - 1));
    const TgaModel model = analyse_tga(m.tga20, make_metric_grid(est.beats, 4, 2), "real");
    CHECK(model.cycles >= 2);
    for (const auto& j : model.joints) {
      CHECK(j.kept_classes() >= 1);  // no empty joint
      for (const auto& c : j.classes)
        if (c.present()) {
          CHECK(c.radius >= 0);
          CHECK(c.radius < 1.0);  // within the body's reach
        }
    }
    double mean_radius = 0;
    int n = 0;
    for (const auto& j : model.joints)
      for (const auto& c : j.classes)
        if (c.present()) mean_radius += c.radius, ++n;
    mean_radius /= n;
    CHECK(mean_radius > 0.001);  // millimetres ...
    CHECK(mean_radius < 0.3);    // ... to decimetres
  }
}
