#include "tga/unit_index.h"

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

namespace tga {

namespace {

static_assert(sizeof(Pose) == 3 * kTga20JointCount * sizeof(double), "a pose is 60 contiguous numbers");

// Components of the bound and of the grid; the segments sampled for them
// (the components only set how much is pruned, so a sample serves).
constexpr int kComponents = 12, kGridDims = 3, kSample = 64;
// Cell coordinates are clamped to +-kCellLimit (21 bits each in a key);
// clamping keeps neighbours neighbours.
constexpr int64_t kCellLimit = (int64_t{1} << 20) - 2;

Eigen::Map<const Eigen::VectorXd> flat(const std::vector<Pose>& poses) {
  return {poses.data()->data()->data(), static_cast<Eigen::Index>(poses.size() * 3 * kTga20JointCount)};
}

// An orthonormal basis (D x k) of the leading principal components of a
// sample of the segments, from the sample's Gram matrix; k = 0 when the
// segments do not vary.
Eigen::MatrixXd principal_basis(const std::vector<const std::vector<Pose>*>& segments, const Eigen::VectorXd& mean) {
  const size_t n = segments.size(), s = std::min<size_t>(n, kSample);
  Eigen::MatrixXd x(static_cast<Eigen::Index>(s), mean.size());
  for (size_t i = 0; i < s; ++i) x.row(static_cast<Eigen::Index>(i)) = (flat(*segments[i * n / s]) - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(x * x.transpose());
  const Eigen::VectorXd& values = eig.eigenvalues();  // ascending
  int k = 0;
  while (k < std::min<int>(kComponents, static_cast<int>(s) - 1) &&
         values(values.size() - 1 - k) > 1e-12 * values(values.size() - 1))
    ++k;
  if (k == 0) return Eigen::MatrixXd(mean.size(), 0);
  // The leading component first: the grid and the early exit use the widest spreads.
  const Eigen::MatrixXd basis = x.transpose() * eig.eigenvectors().rightCols(k).rowwise().reverse();
  // Orthonormal to rounding, so the projection never lengthens a difference.
  return Eigen::HouseholderQR<Eigen::MatrixXd>(basis).householderQ() * Eigen::MatrixXd::Identity(mean.size(), k);
}

}  // namespace

UnitSearchCounts& unit_search_counts() {
  thread_local UnitSearchCounts counts;
  return counts;
}

UnitIndex::UnitIndex(const std::vector<const std::vector<Pose>*>& segments, double radius) : radius_(radius) {
  if (segments.empty()) return;
  const size_t n = segments.size(), poses = segments[0]->size();
  const Eigen::Index d = static_cast<Eigen::Index>(poses * 3 * kTga20JointCount);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const auto* s : segments) mean += flat(*s) / static_cast<double>(n);
  const Eigen::MatrixXd basis = principal_basis(segments, mean);
  components_ = static_cast<int>(basis.cols());
  // The RMS distance is the Euclidean one over sqrt(poses x joints).
  const double scale = 1 / std::sqrt(static_cast<double>(poses * kTga20JointCount));
  projection_.resize(n * static_cast<size_t>(components_));
  for (size_t i = 0; i < n; ++i)
    Eigen::Map<Eigen::VectorXd>(projection_.data() + i * static_cast<size_t>(components_), components_) =
        scale * basis.transpose() * (flat(*segments[i]) - mean);
  // Cells a little wider than the radius, so rounding cannot put two
  // segments within it two cells apart; no grid without a finite radius.
  grid_dims_ = std::isfinite(radius) && radius > 0 ? std::min(kGridDims, components_) : 0;
  cell_m_ = radius * (1 + 1e-9);
}

uint64_t UnitIndex::cell_key(size_t segment, const int* offset) const {
  uint64_t key = 0;
  for (int k = 0; k < grid_dims_; ++k) {
    const double c =
        std::floor(projection_[segment * static_cast<size_t>(components_) + static_cast<size_t>(k)] / cell_m_);
    const int64_t cell =
        static_cast<int64_t>(std::clamp(c, -static_cast<double>(kCellLimit), static_cast<double>(kCellLimit)));
    key = key << 21 | static_cast<uint64_t>(cell + offset[k] + (kCellLimit + 2));
  }
  return key;
}

double UnitIndex::bound(size_t a, size_t b, double limit2) const {
  const double* pa = projection_.data() + a * static_cast<size_t>(components_);
  const double* pb = projection_.data() + b * static_cast<size_t>(components_);
  double s = 0;
  for (int k = 0; k < components_; ++k) {
    s += (pa[k] - pb[k]) * (pa[k] - pb[k]);
    if (s > limit2) return INFINITY;
  }
  return std::sqrt(s);
}

const std::vector<UnitIndex::Candidate>& UnitIndex::candidates(size_t segment) {
  found_.clear();
  UnitSearchCounts& counts = unit_search_counts();
  ++counts.segments;
  const double limit = radius_ * (1 + 1e-6) + 1e-12, limit2 = limit * limit;  // wider than rules_out's margin
  int offset[kGridDims] = {};
  int cells = 1;
  for (int k = 0; k < grid_dims_; ++k) cells *= 3;
  for (int c = 0; c < cells; ++c) {
    for (int k = 0, rest = c; k < grid_dims_; ++k, rest /= 3) offset[k] = rest % 3 - 1;
    const auto it = cells_.find(cell_key(segment, offset));
    if (it == cells_.end()) continue;
    counts.bounds += static_cast<long>(it->second.size());
    for (int unit : it->second) {
      const double b = bound(segment, first_[static_cast<size_t>(unit)], limit2);
      if (!rules_out(b, radius_)) found_.push_back({unit, b});
    }
  }
  std::sort(found_.begin(), found_.end(), [](const Candidate& a, const Candidate& b) { return a.unit < b.unit; });
  counts.candidates += static_cast<long>(found_.size());
  return found_;
}

void UnitIndex::add(size_t segment, int unit) {
  if (first_.size() <= static_cast<size_t>(unit)) first_.resize(static_cast<size_t>(unit) + 1);
  first_[static_cast<size_t>(unit)] = segment;
  const int none[kGridDims] = {};
  cells_[cell_key(segment, none)].push_back(unit);
}

}  // namespace tga
