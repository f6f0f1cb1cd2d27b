#include "tga/analysis.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "tga/error.h"

namespace tga {

int JointTopology::kept_classes() const {
  return static_cast<int>(std::count_if(classes.begin(), classes.end(), [](const ClassSphere& c) { return c.present(); }));
}

int model_dimensionality(int joints, int values_per_class, int classes) { return joints * values_per_class * classes; }

std::vector<int> lda_predict(const std::vector<Vec3>& x, const std::vector<int>& label, int classes) {
  const size_t n = x.size();
  std::vector<Vec3> mean(static_cast<size_t>(classes), Vec3::Zero());
  std::vector<int> count(static_cast<size_t>(classes), 0);
  for (size_t i = 0; i < n; ++i) mean[static_cast<size_t>(label[i])] += x[i], ++count[static_cast<size_t>(label[i])];
  std::vector<int> present;
  Vec3 overall = Vec3::Zero();
  for (int m = 0; m < classes; ++m)
    if (count[static_cast<size_t>(m)] > 0) {
      overall += mean[static_cast<size_t>(m)];
      mean[static_cast<size_t>(m)] /= count[static_cast<size_t>(m)];
      present.push_back(m);
    }
  if (present.size() < 2) return label;
  overall /= static_cast<double>(n);
  Eigen::Matrix3d sw = Eigen::Matrix3d::Zero(), sb = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Vec3 d = x[i] - mean[static_cast<size_t>(label[i])];
    sw += d * d.transpose();
  }
  for (int m : present) {
    const Vec3 d = mean[static_cast<size_t>(m)] - overall;
    sb += count[static_cast<size_t>(m)] * d * d.transpose();
  }
  sw /= std::max<double>(1.0, static_cast<double>(n - present.size()));
  sb /= static_cast<double>(n);
  // A cloud flat in some axis (or points repeated) leaves Sw singular.
  sw += (1e-9 * sw.trace() / 3 + 1e-18) * Eigen::Matrix3d::Identity();
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::Matrix3d> ges(sb, sw);
  // At most K - 1 discriminant directions; eigenvalues ascend.
  const int dims = std::min(3, static_cast<int>(present.size()) - 1);
  const Eigen::Matrix3d v = ges.eigenvectors();  // Sw-normalised: projected space is whitened
  const Eigen::MatrixXd w = v.rightCols(dims);
  std::vector<Eigen::VectorXd> pm(static_cast<size_t>(classes));
  for (int m : present) pm[static_cast<size_t>(m)] = w.transpose() * mean[static_cast<size_t>(m)];
  std::vector<int> out(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::VectorXd y = w.transpose() * x[i];
    double best = INFINITY;
    for (int m : present) {
      const double d = (y - pm[static_cast<size_t>(m)]).squaredNorm();
      if (d < best) best = d, out[i] = m;
    }
  }
  return out;
}

JointTopology summarise_classes(const std::vector<Vec3>& x, const std::vector<int>& label, int classes) {
  JointTopology t;
  t.classes.resize(static_cast<size_t>(classes));
  const std::vector<int> pred = lda_predict(x, label, classes);
  for (size_t i = 0; i < x.size(); ++i) {
    ClassSphere& c = t.classes[static_cast<size_t>(label[i])];
    ++c.points;
    if (pred[i] == label[i]) c.centroid += x[i], ++c.kept;
  }
  for (auto& c : t.classes)
    if (c.kept > 0) c.centroid /= c.kept;
  for (size_t i = 0; i < x.size(); ++i)
    if (pred[i] == label[i]) {
      ClassSphere& c = t.classes[static_cast<size_t>(label[i])];
      c.radius += (x[i] - c.centroid).norm() / c.kept;
    }
  return t;
}

GridProjection project_on_grid(const Recording& rec, const MetricGrid& grid) {
  const size_t q = grid.times.size();
  const int W = grid.classes();
  GridProjection out;
  for (auto& c : out.joints) c.resize(q);
  out.centroid.resize(q);
  out.centroid_absolute.resize(q);
  std::vector<Vec3> pose;
  for (size_t i = 0; i < q; ++i) {
    positions_at(rec, grid.times[i], pose);
    Vec3 c = Vec3::Zero();
    for (const Vec3& p : pose) c += p;
    c /= kTga20JointCount;
    out.centroid_absolute[i] = c;
    for (int j = 0; j < kTga20JointCount; ++j) out.joints[static_cast<size_t>(j)][i] = pose[static_cast<size_t>(j)] - c;
  }
  // The centroid track relative to each cycle's own mean, so travel across
  // the floor does not smear the classes.
  for (int c = 0; c < grid.cycles; ++c) {
    Vec3 m = Vec3::Zero();
    for (int k = 0; k < W; ++k) m += out.centroid_absolute[static_cast<size_t>(c * W + k)];
    m /= W;
    for (int k = 0; k < W; ++k) out.centroid[static_cast<size_t>(c * W + k)] = out.centroid_absolute[static_cast<size_t>(c * W + k)] - m;
  }
  return out;
}

void check_grid_inside(const Recording& rec, const MetricGrid& grid, double last_s, const std::string& analysis) {
  if (rec.joints() != kTga20JointCount) throw InputError(rec.source.path, 0, analysis + " needs a TGA-20 recording");
  if (grid.cycles == 0) throw InputError(rec.source.path, 0, "the beats give no complete cycle");
  const double t0 = frame_time(rec, 0), t1 = frame_time(rec, rec.frames() - 1);
  if (grid.times.front() < t0 - 1e-9 || last_s > t1 + 1e-9) throw InputError(rec.source.path, 0, "the metric grid reaches outside the recording");
}

TgaModel analyse_tga(const Recording& rec, const MetricGrid& grid, const std::string& style) {
  check_grid_inside(rec, grid, grid.times.empty() ? 0 : grid.times.back(), "analysis");
  TgaModel model;
  model.style = style;
  model.beats_per_bar = grid.beats_per_bar;
  model.resolution = grid.resolution;
  model.source_bpm = grid.mean_bpm();
  model.cycles = grid.cycles;
  model.source = rec.source.path;
  const auto lengths = tga20_segment_lengths(rec);
  for (int j = 1; j < kTga20JointCount; ++j) model.segment_lengths[static_cast<size_t>(j)] = lengths[static_cast<size_t>(j)].mean;

  const GridProjection p = project_on_grid(rec, grid);
  for (const Vec3& c : p.centroid_absolute) model.centroid_height += c.z() / static_cast<double>(p.centroid_absolute.size());
  const int W = grid.classes();
  for (int j = 0; j < kTga20JointCount; ++j)
    model.joints[static_cast<size_t>(j)] = summarise_classes(p.joints[static_cast<size_t>(j)], grid.metric_class, W);
  model.centroid_track = summarise_classes(p.centroid, grid.metric_class, W);
  return model;
}

}  // namespace tga
