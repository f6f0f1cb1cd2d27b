// TGA analysis (paper 2.2; docs/method.md s.4): the metric grid projected on
// every joint, the per-class point clouds discriminated by Fisher LDA, each
// kept class summarised as a sphere. The result is the dance model.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "tga/meter.h"

namespace tga {

// One metric class of one joint.
struct ClassSphere {
  Vec3 centroid = Vec3::Zero();  // mean of the kept points (Eq. 1's mu)
  double radius = 0;             // mean distance of the kept points to it
  int points = 0;                // projected points, before discrimination
  int kept = 0;                  // after: LDA assigned them to this class
  bool present() const { return kept > 0; }
};

struct JointTopology {
  std::vector<ClassSphere> classes;  // W entries, class 0 on the downbeat
  int kept_classes() const;          // W' (absent classes are dropped)
};

struct TgaModel {
  static constexpr int kSchemaVersion = 1;
  std::string style;
  int beats_per_bar = 0;
  int resolution = 0;
  double source_bpm = 0;
  int cycles = 0;
  double centroid_height = 0;  // mean height of the body centroid (m), to stand synthesized dances on the floor
  std::string source;          // the recording analysed
  // Segment lengths: [j] is the bone from tga20_parent(j) to j (mean over
  // the recording), [0] unused.
  std::array<double, kTga20JointCount> segment_lengths{};
  // Centroid-relative joint positions per class.
  std::array<JointTopology, kTga20JointCount> joints;
  // The body centroid relative to its mean over each cycle: bounce and sway.
  JointTopology centroid_track;

  int classes() const { return beats_per_bar * resolution; }
};

// Dim(J, S, W) = J * S * W (Eq. 9): S = 3 with fixed key-poses (centroids),
// 4 with variability (centroid + radius).
int model_dimensionality(int joints, int values_per_class, int classes);

// Fisher LDA with a shared within-class covariance; every point classified
// to the nearest class mean in discriminant space (equal priors). Returns
// the predicted class of each point. Labels are 0..classes-1.
std::vector<int> lda_predict(const std::vector<Vec3>& points, const std::vector<int>& labels, int classes);

// Discards the points LDA assigns to another class, then summarises each
// class as centroid + radius; classes left empty are dropped.
JointTopology summarise_classes(const std::vector<Vec3>& points, const std::vector<int>& labels, int classes);

// Every TGA-20 joint relative to the body centroid at every grid point
// (positions interpolated at the exact times), and the centroid itself
// relative to its mean over each cycle.
struct GridProjection {
  std::array<std::vector<Vec3>, kTga20JointCount> joints;
  std::vector<Vec3> centroid;
  std::vector<Vec3> centroid_absolute;
};
GridProjection project_on_grid(const Recording& tga20, const MetricGrid& grid);

// Throws InputError unless rec is TGA-20 and the grid has a complete cycle
// with its points from the first to `last_s` inside the recording.
void check_grid_inside(const Recording& rec, const MetricGrid& grid, double last_s, const std::string& analysis);

// The whole analysis of a TGA-20 recording on a metric grid whose points
// must lie inside the recording.
TgaModel analyse_tga(const Recording& tga20, const MetricGrid& grid, const std::string& style);
// The same with the recording's bone lengths (tga20_segment_lengths)
// given: several grids of one recording pass over its frames once.
TgaModel analyse_tga(const Recording& tga20, const MetricGrid& grid, const std::string& style,
                     const std::vector<SegmentLength>& lengths);

// Model file: YAML, versioned, lossless (17 significant digits).
std::string format_tga_model(const TgaModel& model);
TgaModel parse_tga_model(const std::string& yaml_text, const std::string& source);
TgaModel load_tga_model(const std::string& path);

}  // namespace tga
