#include "tga/recording.h"

#include <algorithm>
#include <cmath>

#include "tga/error.h"
#include "tga/limits.h"

namespace tga {

namespace {
struct UnitRow {
  LengthUnit unit;
  std::string_view name;
  double metres;
};
constexpr UnitRow kUnits[] = {
    {LengthUnit::m, "m", 1.0},      {LengthUnit::cm, "cm", 0.01},       {LengthUnit::mm, "mm", 0.001},
    {LengthUnit::in, "in", 0.0254}, {LengthUnit::cmu, "cmu", 0.056444},
};
}  // namespace

std::optional<LengthUnit> parse_length_unit(std::string_view name) {
  for (const auto& u : kUnits)
    if (u.name == name) return u.unit;
  return std::nullopt;
}

std::string_view length_unit_name(LengthUnit unit) {
  for (const auto& u : kUnits)
    if (u.unit == unit) return u.name;
  return "?";
}

double metres_per_unit(LengthUnit unit) {
  for (const auto& u : kUnits)
    if (u.unit == unit) return u.metres;
  return 1.0;
}

LengthUnit guess_length_unit(double height) {
  LengthUnit best = LengthUnit::m;
  double best_err = INFINITY;
  for (const auto& u : kUnits) {
    double err = std::abs(std::log(std::max(height * u.metres, 1e-12) / 1.7));
    if (err < best_err) best_err = err, best = u.unit;
  }
  return best;
}

int Recording::joint_index(std::string_view name) const {
  for (int j = 0; j < joints(); ++j)
    if (joint_names[static_cast<size_t>(j)] == name) return j;
  return -1;
}

Recording resample(const Recording& rec, double rate_hz) {
  Recording out;
  out.joint_names = rec.joint_names;
  out.source = rec.source;
  out.frame_rate_hz = rate_hz;
  const int n_in = rec.frames();
  const int J = rec.joints();
  if (n_in == 0) return out;
  const std::string src = rec.source.path.empty() ? std::string("recording") : rec.source.path;
  limits::require_rate_hz(rec.frame_rate_hz, src, 0, "frame rate");
  limits::require_rate_hz(rate_hz, src, 0, "resampling rate");
  const double span = (n_in - 1) / rec.frame_rate_hz;
  limits::require_motion_work(span, rate_hz, J, src, "resampling rate");
  const int n_out = static_cast<int>(std::floor(span * rate_hz + 1e-9)) + 1;
  out.positions.resize(static_cast<size_t>(n_out) * static_cast<size_t>(J));
  for (int k = 0; k < n_out; ++k) {
    const double x = k / rate_hz * rec.frame_rate_hz;
    const int i = std::min(static_cast<int>(std::floor(x)), n_in - 1);
    const int i1 = std::min(i + 1, n_in - 1);
    const double a = x - i;
    for (int j = 0; j < J; ++j) out.at(k, j) = (1.0 - a) * rec.at(i, j) + a * rec.at(i1, j);
  }
  return out;
}

CentroidNormalized normalize_to_centroid(const Recording& rec) {
  CentroidNormalized out{rec, {}};
  const int J = rec.joints();
  out.centroid_path.resize(static_cast<size_t>(rec.frames()));
  for (int f = 0; f < rec.frames(); ++f) {
    Vec3 c = Vec3::Zero();
    for (int j = 0; j < J; ++j) c += rec.at(f, j);
    c /= J;
    out.centroid_path[static_cast<size_t>(f)] = c;
    for (int j = 0; j < J; ++j) out.relative.at(f, j) -= c;
  }
  return out;
}

double standing_height(const Recording& rec, const std::vector<bool>& exclude) {
  std::vector<double> extent;
  extent.reserve(static_cast<size_t>(rec.frames()));
  for (int f = 0; f < rec.frames(); ++f) {
    double lo = INFINITY, hi = -INFINITY;
    for (int j = 0; j < rec.joints(); ++j) {
      if (!exclude.empty() && exclude[static_cast<size_t>(j)]) continue;
      lo = std::min(lo, rec.at(f, j).z());
      hi = std::max(hi, rec.at(f, j).z());
    }
    extent.push_back(hi - lo);
  }
  if (extent.empty()) return 0.0;
  auto k = extent.begin() + static_cast<long>(0.9 * static_cast<double>(extent.size() - 1));
  std::nth_element(extent.begin(), k, extent.end());
  return *k;
}

std::vector<SegmentLength> tga20_segment_lengths(const Recording& tga20) {
  std::vector<SegmentLength> out(kTga20JointCount);
  const int n = tga20.frames();
  std::array<double, kTga20JointCount> sum{}, lo, hi;
  lo.fill(INFINITY), hi.fill(-INFINITY);
  // Frame by frame, one pass over memory (an hour at 100 Hz is 170 MB).
  for (int f = 0; f < n; ++f)
    for (int j = 1; j < kTga20JointCount; ++j) {
      const double l = (tga20.at(f, j) - tga20.at(f, tga20_parent(j))).norm();
      sum[static_cast<size_t>(j)] += l;
      lo[static_cast<size_t>(j)] = std::min(lo[static_cast<size_t>(j)], l);
      hi[static_cast<size_t>(j)] = std::max(hi[static_cast<size_t>(j)], l);
    }
  if (n > 0)
    for (size_t j = 1; j < kTga20JointCount; ++j) out[j] = {sum[j] / n, lo[j], hi[j]};
  return out;
}

void check_finite(const Recording& rec, const std::string& file) {
  for (int f = 0; f < rec.frames(); ++f)
    for (int j = 0; j < rec.joints(); ++j)
      if (!rec.at(f, j).allFinite())
        throw InputError(file, 0,
                         "frame " + std::to_string(f) + ", joint '" + rec.joint_names[static_cast<size_t>(j)] +
                             "': position is not finite");
}

}  // namespace tga
