#include "tga/evaluation.h"

#include <algorithm>
#include <cmath>

#include "tga/error.h"
#include "tga/meter.h"

namespace tga {

Recording excerpt(const Recording& rec, double t0, int frames, bool relative) {
  Recording out;
  out.joint_names = rec.joint_names;
  out.frame_rate_hz = 100;
  out.source = rec.source;
  out.source.start_time_s = t0;
  out.positions.reserve(static_cast<size_t>(frames) * static_cast<size_t>(rec.joints()));
  std::vector<Vec3> pose;
  for (int f = 0; f < frames; ++f) {
    positions_at(rec, t0 + f / 100.0, pose);
    out.positions.insert(out.positions.end(), pose.begin(), pose.end());
  }
  return relative ? normalize_to_centroid(out).relative : out;
}

double similarity_r(const Recording& a, const Recording& b, int frames) {
  if (a.joints() != b.joints() || a.frames() < frames || b.frames() < frames || frames < 2)
    throw InputError(b.source.path, 0,
                     "similarity needs " + std::to_string(frames) + " frames of the same joints in both sequences");
  const int J = a.joints();
  double sab = 0, saa = 0, sbb = 0;
  for (int j = 0; j < J; ++j) {
    Vec3 ma = Vec3::Zero(), mb = Vec3::Zero();
    for (int f = 0; f < frames; ++f) ma += a.at(f, j), mb += b.at(f, j);
    ma /= frames, mb /= frames;
    for (int f = 0; f < frames; ++f) {
      const Vec3 da = a.at(f, j) - ma, db = b.at(f, j) - mb;
      sab += da.dot(db), saa += da.squaredNorm(), sbb += db.squaredNorm();
    }
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

double cycle_variance_mm2(const Recording& rec, const std::vector<double>& bounds, int samples) {
  const int C = static_cast<int>(bounds.size()) - 1;
  if (C < 2) throw InputError(rec.source.path, 0, "the variance across cycles needs at least two cycles");
  const int J = rec.joints();
  std::vector<std::vector<Vec3>> cycles(static_cast<size_t>(C));
  std::vector<Vec3> pose;
  for (int c = 0; c < C; ++c) {
    auto& cy = cycles[static_cast<size_t>(c)];
    for (int s = 0; s < samples; ++s) {
      const double t = bounds[static_cast<size_t>(c)] +
                       (bounds[static_cast<size_t>(c + 1)] - bounds[static_cast<size_t>(c)]) * s / samples;
      positions_at(rec, t, pose);
      cy.insert(cy.end(), pose.begin(), pose.end());
    }
  }
  double total = 0;
  for (size_t i = 0; i < static_cast<size_t>(samples * J); ++i) {
    Vec3 mean = Vec3::Zero();
    for (const auto& cy : cycles) mean += cy[i];
    mean /= C;
    Vec3 var = Vec3::Zero();
    for (const auto& cy : cycles) var += (cy[i] - mean).cwiseAbs2();
    total += var.sum() / (C - 1);
  }
  return 1e6 * total / (3.0 * samples * J);
}

double interpolation_error_percent(const Recording& r, const std::array<double, kTga20JointCount>& captured) {
  double cap = 0;
  for (int j = 1; j < kTga20JointCount; ++j) cap += captured[static_cast<size_t>(j)];
  double sum = 0;
  for (int f = 0; f < r.frames(); ++f)
    for (int j = 1; j < kTga20JointCount; ++j) sum += (r.at(f, j) - r.at(f, tga20_parent(j))).norm();
  return (1 - sum / r.frames() / cap) * 100;
}

double reduction_factor(int values_per_class, int classes) { return 3.0 / (values_per_class * classes); }

std::vector<double> motion_beats(const Recording& r) {
  const int n = r.frames(), J = r.joints();
  if (n < 3) return {};
  std::vector<double> v(static_cast<size_t>(n - 1));
  for (int f = 0; f + 1 < n; ++f) {
    double s = 0;
    for (int j = 0; j < J; ++j) s += (r.at(f + 1, j) - r.at(f, j)).norm();
    v[static_cast<size_t>(f)] = s / J * r.frame_rate_hz;
  }
  const double sigma = 5.0 / 60.0 * r.frame_rate_hz;
  const int half = static_cast<int>(std::ceil(4 * sigma));
  std::vector<double> w(static_cast<size_t>(2 * half + 1));
  for (int k = -half; k <= half; ++k) w[static_cast<size_t>(k + half)] = std::exp(-0.5 * k * k / (sigma * sigma));
  std::vector<double> sm(v.size());
  const int m = static_cast<int>(v.size());
  for (int i = 0; i < m; ++i) {
    double acc = 0, ws = 0;
    for (int k = -half; k <= half; ++k) {
      // Mirror at the ends, as scipy's gaussian_filter ("reflect").
      int g = i + k;
      if (g < 0) g = -g - 1;
      if (g >= m) g = 2 * m - g - 1;
      g = std::clamp(g, 0, m - 1);
      acc += w[static_cast<size_t>(k + half)] * v[static_cast<size_t>(g)];
      ws += w[static_cast<size_t>(k + half)];
    }
    sm[static_cast<size_t>(i)] = acc / ws;
  }
  std::vector<double> beats;
  for (int i = 1; i + 1 < m; ++i)
    if (sm[static_cast<size_t>(i)] < sm[static_cast<size_t>(i - 1)] &&
        sm[static_cast<size_t>(i)] < sm[static_cast<size_t>(i + 1)])
      beats.push_back(frame_time(r, 0) + (i + 0.5) / r.frame_rate_hz);  // velocity i lies between frames i and i + 1
  return beats;
}

namespace {
double mean_alignment(const std::vector<double>& from, const std::vector<double>& to, double sigma) {
  if (from.empty() || to.empty()) return 0;
  double acc = 0;
  for (double t : from) {
    auto it = std::lower_bound(to.begin(), to.end(), t);
    double d = INFINITY;
    if (it != to.end()) d = *it - t;
    if (it != to.begin()) d = std::min(d, t - *(it - 1));
    acc += std::exp(-d * d / (2 * sigma * sigma));
  }
  return acc / static_cast<double>(from.size());
}
}  // namespace

BeatAlignment beat_alignment(const std::vector<double>& motion, const std::vector<double>& music, double sigma) {
  BeatAlignment b;
  b.fact = mean_alignment(motion, music, sigma);
  b.bailando = mean_alignment(music, motion, sigma);
  b.motion_beats = static_cast<int>(motion.size());
  b.music_beats = static_cast<int>(music.size());
  return b;
}

double physical_foot_contact(const Recording& rec) {
  const Recording r = std::abs(rec.frame_rate_hz - 30.0) < 1e-9 ? rec : resample(rec, 30.0);
  const int n = r.frames();
  if (n < 4) return 0;
  const double dt = 1.0 / 30.0;
  std::vector<double> acc(static_cast<size_t>(n - 2));
  double top = 0;
  for (int f = 0; f + 2 < n; ++f) {
    Vec3 a = (r.at(f + 2, kRoot) - 2 * r.at(f + 1, kRoot) + r.at(f, kRoot)) / (dt * dt);
    a.z() = std::max(a.z(), 0.0);
    acc[static_cast<size_t>(f)] = a.norm();
    top = std::max(top, a.norm());
  }
  if (top <= 0) return 0;
  auto hspeed = [&](int f, int j) {
    const Vec3 d = r.at(f + 1, j) - r.at(f, j);
    return std::hypot(d.x(), d.y());
  };
  double sum = 0;
  for (int f = 1; f + 1 < n; ++f) {
    const double left = std::min(hspeed(f, kLeftAnkle), hspeed(f, kLeftToe));
    const double right = std::min(hspeed(f, kRightAnkle), hspeed(f, kRightToe));
    sum += left * right * acc[static_cast<size_t>(f - 1)] / top;
  }
  return 1e4 * sum / (n - 2);  // EDGE reports the mean times 10^4
}

}  // namespace tga
