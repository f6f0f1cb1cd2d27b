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
constexpr int kComponents = 12, kGridDims = 4, kSample = 64;
// The most cells a grid may number (a cell's key is its mixed-radix number).
constexpr double kKeyCells = 0x1p62;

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
  if (std::isfinite(radius) && radius > 0) make_grid(radius * (1 + 1e-9));
}

void UnitIndex::make_grid(double cell_m) {
  cell_m_ = cell_m;
  const size_t n = projection_.size() / static_cast<size_t>(std::max(1, components_));
  // Every component gets a grid dimension while the cells' numbers fit a
  // key (all segments are known, so each dimension spans only their cells).
  double cells = 1;
  for (int k = 0; k < std::min(components_, kGridDims); ++k) {
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < n; ++i) {
      const double c = std::floor(coordinate(i, k) / cell_m_);
      lo = std::min(lo, c), hi = std::max(hi, c);
    }
    if (!(cells * (hi - lo + 1) < kKeyCells)) break;
    cells *= hi - lo + 1;
    lowest_cell_.push_back(lo);
    extent_.push_back(static_cast<int64_t>(hi - lo + 1));
    stride_.push_back(k == 0 ? 1 : stride_.back() * static_cast<uint64_t>(extent_[static_cast<size_t>(k) - 1]));
  }
  grid_dims_ = static_cast<int>(extent_.size());
  cell_.resize(n * static_cast<size_t>(grid_dims_));
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < grid_dims_; ++k)
      cell_[i * static_cast<size_t>(grid_dims_) + static_cast<size_t>(k)] =
          static_cast<int64_t>(std::floor(coordinate(i, k) / cell_m_) - lowest_cell_[static_cast<size_t>(k)]);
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

void UnitIndex::visit(const Cells& cells, size_t segment, int k, uint64_t key, double gap2, double limit2) {
  UnitSearchCounts& counts = unit_search_counts();
  if (k == grid_dims_) {
    ++counts.cells;
    const auto it = cells.find(key);
    if (it == cells.end()) return;
    counts.bounds += static_cast<long>(it->second.size());
    for (int unit : it->second) {
      const double b = bound(segment, first_[static_cast<size_t>(unit)], limit2);
      if (!rules_out(b, radius_)) found_.push_back({unit, b});
    }
    return;
  }
  const size_t kk = static_cast<size_t>(k);
  const int64_t c = cell_[segment * static_cast<size_t>(grid_dims_) + kk];
  // How far the segment lies inside its cell from either side; a
  // neighbouring cell is read only while the gaps so far stay within the
  // reach (the squared gaps to a cell's box never exceed the squared
  // distance to anything in it), shortened by a rounding margin.
  const double x = coordinate(segment, k) - (lowest_cell_[kk] + static_cast<double>(c)) * cell_m_;
  const double margin = 1e-9 * cell_m_;
  for (int step = -1; step <= 1; ++step) {
    const int64_t next = c + step;
    if (next < 0 || next >= extent_[kk]) continue;
    const double gap = step == 0 ? 0 : std::max(0.0, (step < 0 ? x : cell_m_ - x) - margin);
    if (gap2 + gap * gap > limit2) continue;
    visit(cells, segment, k + 1, key + static_cast<uint64_t>(next) * stride_[kk], gap2 + gap * gap, limit2);
  }
}

const std::vector<UnitIndex::Candidate>& UnitIndex::candidates(size_t segment, Tier tier) {
  found_.clear();
  ++(tier == Tier::active ? unit_search_counts().segments : unit_search_counts().closed_searches);
  const double limit = radius_ * (1 + 1e-6) + 1e-12;  // wider than rules_out's margin
  visit(cells(tier), segment, 0, 0, 0, limit * limit);
  std::sort(found_.begin(), found_.end(), [](const Candidate& a, const Candidate& b) { return a.unit < b.unit; });
  unit_search_counts().candidates += static_cast<long>(found_.size());
  return found_;
}

void UnitIndex::add(size_t segment, int unit) {
  if (first_.size() <= static_cast<size_t>(unit)) first_.resize(static_cast<size_t>(unit) + 1);
  first_[static_cast<size_t>(unit)] = segment;
  uint64_t key = 0;
  for (int k = 0; k < grid_dims_; ++k)
    key += static_cast<uint64_t>(cell_[segment * static_cast<size_t>(grid_dims_) + static_cast<size_t>(k)]) *
           stride_[static_cast<size_t>(k)];
  cells(Tier::active)[key].push_back(unit);
  key_.resize(first_.size());
  key_[static_cast<size_t>(unit)] = key;
}

void UnitIndex::unfile(Tier tier, int unit) {
  std::vector<int>& cell = cells(tier).at(key_.at(static_cast<size_t>(unit)));
  cell.erase(std::find(cell.begin(), cell.end(), unit));
}

void UnitIndex::close(int unit) {
  unfile(Tier::active, unit);
  cells(Tier::closed)[key_[static_cast<size_t>(unit)]].push_back(unit);
}

void UnitIndex::forget(int unit) { unfile(Tier::closed, unit); }

ActiveUnits::Change ActiveUnits::dance(int unit, size_t segment) {
  const size_t u = static_cast<size_t>(unit);
  if (last_.size() <= u) last_.resize(u + 1, SIZE_MAX);
  if (units_.count(unit) != 0) by_recency_.erase({last_[u], unit});
  last_[u] = segment;
  units_.insert(unit);
  by_recency_.insert({segment, unit});
  Change change;
  if (units_.size() <= capacity_) return change;
  change.closed = by_recency_.begin()->second;  // danced least recently
  by_recency_.erase(by_recency_.begin());
  units_.erase(change.closed);
  closed_.push_back(change.closed);
  if (closed_.size() > capacity_) change.forgotten = closed_.front(), closed_.pop_front();
  return change;
}

}  // namespace tga
