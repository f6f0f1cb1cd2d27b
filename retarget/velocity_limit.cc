#include "retarget/velocity_limit.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>

namespace retarget {

namespace {

// |dq/dt| at sample f (backward differences; order 1) or |d2q/dt2| (central; order 2).
double rate_at(const Eigen::VectorXd& q, Eigen::Index f, double rate_hz, int order) {
  return order == 1 ? std::abs(q(f) - q(f - 1)) * rate_hz
                    : std::abs(q(f + 1) - 2 * q(f) + q(f - 1)) * rate_hz * rate_hz;
}

double peak_rate(const Eigen::VectorXd& q, double rate_hz, int order) {
  double peak = 0;
  for (Eigen::Index f = 1; f + order - 1 < q.size(); ++f) peak = std::max(peak, rate_at(q, f, rate_hz, order));
  return peak;
}

double peak_speed(const Eigen::VectorXd& q, double rate_hz) { return peak_rate(q, rate_hz, 1); }

// Minimum over [f - h, f + h], in O(n) (a monotonic deque).
Eigen::VectorXd moving_min(const Eigen::VectorXd& x, int h) {
  const Eigen::Index n = x.size();
  Eigen::VectorXd out(n);
  std::deque<Eigen::Index> window;
  for (Eigen::Index i = 0; i < n + h; ++i) {
    if (i < n) {
      while (!window.empty() && x(window.back()) >= x(i)) window.pop_back();
      window.push_back(i);
    }
    const Eigen::Index f = i - h;
    if (f < 0) continue;
    while (window.front() < f - h) window.pop_front();
    out(f) = x(window.front());
  }
  return out;
}

// Mean over [f - h, f + h] (clipped at the ends), from prefix sums.
Eigen::VectorXd moving_mean(const Eigen::VectorXd& x, int h) {
  const Eigen::Index n = x.size();
  Eigen::VectorXd sum(n + 1);
  sum(0) = 0;
  for (Eigen::Index i = 0; i < n; ++i) sum(i + 1) = sum(i) + x(i);
  Eigen::VectorXd out(n);
  for (Eigen::Index f = 0; f < n; ++f) {
    const Eigen::Index a = std::max<Eigen::Index>(0, f - h), b = std::min<Eigen::Index>(n, f + h + 1);
    out(f) = (sum(b) - sum(a)) / static_cast<double>(b - a);
  }
  return out;
}

}  // namespace

Eigen::VectorXd smooth_gain(const Eigen::VectorXd& ask, int half_width) {
  return moving_mean(moving_mean(moving_min(ask, 2 * half_width), half_width), half_width);
}

namespace {

// limit_velocity's way for the first (order 1) or second (order 2)
// derivative, the motion's deviation from centre_of(motion) scaled.
// (q by reference: the callers' Ref is the one written through.)
VelocityLimitResult limit_rate(Eigen::Ref<Eigen::VectorXd>& q, double rate_hz, double limit, double half_width_s,
                               int order, const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& centre_of) {
  VelocityLimitResult r;
  const Eigen::VectorXd given = q;
  r.peak_before = r.peak_after = peak_rate(given, rate_hz, order);
  if (r.peak_before <= limit || given.size() < order + 1) return r;
  const Eigen::VectorXd centre = centre_of(given);
  const Eigen::VectorXd deviation = given - centre;
  const int h = std::max(1, static_cast<int>(std::lround(half_width_s * rate_hz)));
  Eigen::VectorXd gain = Eigen::VectorXd::Ones(given.size()), scaled = given;
  // Each pass asks, at every too-fast sample, for the gain that would bring
  // it to 98 % of the limit, spread so the ask holds over the whole window
  // (min over 2h, then two means over h: the C1 gain never exceeds the ask
  // at the sample itself). The gain's own rate adds speed; the next pass sees it.
  for (int pass = 0; pass < 8 && peak_rate(scaled, rate_hz, order) > limit; ++pass) {
    Eigen::VectorXd ask = gain;
    for (Eigen::Index f = 1; f + order - 1 < scaled.size(); ++f) {
      const double v = rate_at(scaled, f, rate_hz, order);
      if (v <= 0.98 * limit) continue;
      const double g = gain(f) * 0.98 * limit / v;
      for (Eigen::Index k = f - 1; k <= f + order - 1; ++k) ask(k) = std::min(ask(k), g);
    }
    gain = gain.cwiseMin(smooth_gain(ask, h));
    scaled = centre.array() + gain.array() * deviation.array();
  }
  // The guarantee: the scaled deviation's rate brought within what the
  // centre's own leaves of the limit (all of it about a constant mean,
  // where the motion's peak is the deviation's).
  if (const double p = peak_rate(scaled, rate_hz, order); p > limit) {
    const double centre_peak = peak_rate(centre, rate_hz, order);
    const double deviation_peak = centre_peak == 0 ? p : peak_rate(gain.cwiseProduct(deviation), rate_hz, order);
    gain *= (limit - centre_peak) / deviation_peak;
    scaled = centre.array() + gain.array() * deviation.array();
  }
  q = scaled;
  r.peak_after = peak_rate(scaled, rate_hz, order);
  r.min_gain = gain.minCoeff();
  r.scaled_share = static_cast<double>((gain.array() < 0.99).count()) / static_cast<double>(gain.size());
  return r;
}

// The heading an acceleration bound scales about (docs/method.md (21w)):
// the narrowest low-pass (two means over +-h, the gain's own time scale,
// doubled while it accelerates over half the limit; the mean over the
// whole motion as the last resort) that leaves half the limit to the twist
// about it. As much of the motion as fits is kept (a turn, a slow sway
// beside a flick); only the fast twist about it is scaled.
// The motion is held at its ends beyond them (a dance fades to rest there):
// a window clipped at an end would kink the heading's rate where it starts
// to clip.
Eigen::VectorXd heading_of(const Eigen::VectorXd& q, double rate_hz, double limit, int h) {
  const Eigen::Index n = q.size();
  for (Eigen::Index w = h; 2 * w < n; w *= 2) {
    Eigen::VectorXd held(n + 4 * w);
    held << Eigen::VectorXd::Constant(2 * w, q(0)), q, Eigen::VectorXd::Constant(2 * w, q(n - 1));
    const int width = static_cast<int>(w);
    const Eigen::VectorXd heading = moving_mean(moving_mean(held, width), width).segment(2 * w, n);
    if (peak_rate(heading, rate_hz, 2) <= 0.5 * limit) return heading;
  }
  return Eigen::VectorXd::Constant(n, q.mean());
}

}  // namespace

VelocityLimitResult limit_velocity(Eigen::Ref<Eigen::VectorXd> q, double rate_hz, double limit, double half_width_s) {
  return limit_rate(q, rate_hz, limit, half_width_s, 1,
                    [](const Eigen::VectorXd& given) { return Eigen::VectorXd::Constant(given.size(), given.mean()); });
}

VelocityLimitResult limit_acceleration(Eigen::Ref<Eigen::VectorXd> q, double rate_hz, double limit,
                                       double half_width_s) {
  const int h = std::max(1, static_cast<int>(std::lround(half_width_s * rate_hz)));
  return limit_rate(q, rate_hz, limit, half_width_s, 2,
                    [&](const Eigen::VectorXd& given) { return heading_of(given, rate_hz, limit, h); });
}

namespace {

// Slew-limited forwards and backwards, averaged: each is within the limit,
// so is their mean; samples whose neighbourhood is within it are kept.
Eigen::VectorXd slew_mean(const Eigen::VectorXd& given, double step) {
  const Eigen::Index n = given.size();
  Eigen::VectorXd forward = given, backward = given;
  for (Eigen::Index f = 1; f < n; ++f) forward(f) = std::clamp(given(f), forward(f - 1) - step, forward(f - 1) + step);
  for (Eigen::Index f = n - 2; f >= 0; --f)
    backward(f) = std::clamp(given(f), backward(f + 1) - step, backward(f + 1) + step);
  return 0.5 * (forward + backward);
}

}  // namespace

VelocityLimitResult limit_slew(Eigen::Ref<Eigen::VectorXd> q, double rate_hz, double limit, double half_width_s) {
  VelocityLimitResult r;
  const Eigen::VectorXd given = q;
  const Eigen::Index n = given.size();
  r.peak_before = r.peak_after = peak_speed(given, rate_hz);
  if (r.peak_before <= limit || n < 2) return r;
  const double step = limit / rate_hz;
  // The slewed turn smoothed (two means over h: its speed stays within the
  // limit, its acceleration bounded), blended in where it differs from the
  // dance and eased out over 2h around that; slewed once more, which keeps
  // every sample already within the limit.
  const int h = std::max(1, static_cast<int>(std::lround(half_width_s * rate_hz)));
  const Eigen::VectorXd slewed = slew_mean(given, step);
  const Eigen::VectorXd kept = ((slewed - given).array().abs() > 1e-12).select(0.0, Eigen::VectorXd::Ones(n));
  const Eigen::VectorXd weight = 1 - smooth_gain(kept, h).array();
  const Eigen::VectorXd smoothed = moving_mean(moving_mean(slewed, h), h);
  q = slew_mean(given + weight.cwiseProduct(smoothed - given), step);
  r.peak_after = peak_speed(q, rate_hz);
  r.scaled_share = static_cast<double>(((q - given).array().abs() > 1e-9).count()) / static_cast<double>(n);
  return r;
}

RangeLimitResult limit_range(Eigen::Ref<Eigen::VectorXd> q, double lower, double upper, double rate_hz,
                             double half_width_s) {
  RangeLimitResult r;
  const Eigen::Index n = q.size();
  if (n == 0 || !(upper > lower)) return r;
  r.overshoot_before = std::max({0.0, q.maxCoeff() - upper, lower - q.minCoeff()});
  if (r.overshoot_before == 0) return r;
  const Eigen::VectorXd given = q;
  // Any centre strictly inside keeps a sample scaled towards it inside.
  const double band = 0.05 * (upper - lower), mean = std::clamp(given.mean(), lower + band, upper - band);
  Eigen::VectorXd ask = Eigen::VectorXd::Ones(n);
  for (Eigen::Index f = 0; f < n; ++f) {
    if (given(f) > upper) ask(f) = (upper - mean) / (given(f) - mean);
    if (given(f) < lower) ask(f) = (lower - mean) / (given(f) - mean);
  }
  const int h = std::max(1, static_cast<int>(std::lround(half_width_s * rate_hz)));
  const Eigen::VectorXd gain = smooth_gain(ask, h);
  // smooth_gain is never above the ask where it asked: the clamp only rounds.
  q = (mean + gain.array() * (given.array() - mean)).cwiseMax(lower).cwiseMin(upper);
  r.min_gain = gain.minCoeff();
  r.scaled_share = static_cast<double>((gain.array() < 0.99).count()) / static_cast<double>(n);
  return r;
}

}  // namespace retarget
