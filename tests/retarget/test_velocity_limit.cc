#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "retarget/velocity_limit.h"
#include "tga/random.h"

using namespace retarget;

namespace {
constexpr double kRate = 500;

double peak(const Eigen::VectorXd& q) {
  double p = 0;
  for (Eigen::Index f = 1; f < q.size(); ++f) p = std::max(p, std::abs(q(f) - q(f - 1)) * kRate);
  return p;
}
double peak_acceleration(const Eigen::VectorXd& q) {
  double p = 0;
  for (Eigen::Index f = 1; f + 1 < q.size(); ++f)
    p = std::max(p, std::abs(q(f + 1) - 2 * q(f) + q(f - 1)) * kRate * kRate);
  return p;
}
// 10 s of a 1 Hz sway (peak pi rad/s) with a 10 Hz flick (0.3 rad: 19 rad/s) from 4 to 4.5 s.
Eigen::VectorXd sway_with_flick() {
  Eigen::VectorXd q(static_cast<Eigen::Index>(10 * kRate) + 1);
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double t = static_cast<double>(f) / kRate;
    q(f) = 0.5 * std::sin(2 * M_PI * t) + (t >= 4 && t < 4.5 ? 0.3 * std::sin(2 * M_PI * 10 * (t - 4)) : 0.0);
  }
  return q;
}
}  // namespace

TEST_CASE("a joint under its velocity limit is left exactly as it is", "[velocity_limit]") {
  Eigen::VectorXd q = sway_with_flick();
  const Eigen::VectorXd given = q;
  const auto r = limit_velocity(q, kRate, 25);
  CHECK(r.min_gain == 1);
  CHECK(q == given);
}

TEST_CASE("a fast flick is slowed where it happens, the rest of the dance untouched", "[velocity_limit]") {
  Eigen::VectorXd q = sway_with_flick();
  const Eigen::VectorXd given = q;
  const double mean = given.mean();
  const auto r = limit_velocity(q, kRate, 4.0);
  CHECK(r.peak_before == Approx(peak(given)));
  CHECK(peak(q) <= 4.0 * (1 + 1e-9));
  CHECK(r.peak_after == Approx(peak(q)));
  // The gain eases over about a beat around the flick: far from it, every sample is the given one.
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double t = static_cast<double>(f) / kRate;
    if (t < 3.0 || t > 5.5) REQUIRE(q(f) == Approx(given(f)).margin(1e-12));
    // Timing kept: scaled about the mean by a positive gain, never the other side of it.
    REQUIRE((q(f) - mean) * (given(f) - mean) >= 0);
  }
  CHECK(r.scaled_share < 0.35);
  CHECK(r.min_gain > 0.1);
  // A smooth gain: the slowed motion accelerates less than the flick did.
  CHECK(peak_acceleration(q) < peak_acceleration(given));
}

TEST_CASE("the limit holds whatever the motion (the uniform fallback)", "[velocity_limit]") {
  tga::Rng rng(7);
  Eigen::VectorXd q(2000);
  for (Eigen::Index f = 0; f < q.size(); ++f) q(f) = 2 * rng.uniform() - 1;  // noise: thousands of rad/s
  const auto r = limit_velocity(q, kRate, 3.0);
  CHECK(peak(q) <= 3.0 * (1 + 1e-9));
  CHECK(r.min_gain > 0);
  CHECK(r.peak_before > 100);
}

TEST_CASE("a joint passing its range end is scaled back there: the range held, timing kept, no turn at v^2/band",
          "[velocity_limit]") {
  // 4 s at 0.3 rad with one 1 rad bump at 2 s (0.25 s wide): it passes the
  // upper end 1 at 3.3 rad/s, 0.15 s either side of the peak.
  Eigen::VectorXd q(static_cast<Eigen::Index>(4 * kRate) + 1);
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double u = (static_cast<double>(f) / kRate - 2) / 0.25;
    q(f) = 0.3 + std::exp(-u * u);
  }
  const Eigen::VectorXd given = q;
  const double mean = given.mean();
  const auto r = limit_range(q, -1, 1, kRate);
  CHECK(r.overshoot_before == Approx(0.3).margin(1e-6));
  CHECK(q.maxCoeff() <= 1);
  CHECK(q.maxCoeff() > 1 - 1e-3);  // the peak put on the end, not pulled in
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double t = static_cast<double>(f) / kRate;
    // The gain eases over +-0.6 s about the samples beyond the end (1.85-2.15 s).
    if (std::abs(t - 2) > 0.8) REQUIRE(q(f) == Approx(given(f)).margin(1e-12));
    REQUIRE((q(f) - mean) * (given(f) - mean) >= 0);
  }
  CHECK(r.min_gain == Approx((1 - mean) / (1.3 - mean)).epsilon(1e-6));
  // The bump's own acceleration is at most 2 / 0.25^2 = 32 rad/s^2; a
  // pointwise easing into a 0.1 rad band would turn it at 3.3^2 / 0.1 = 110.
  CHECK(peak_acceleration(given) < 33);
  CHECK(peak_acceleration(q) < 33);
}

TEST_CASE("a joint within its range is left exactly as it is", "[velocity_limit]") {
  Eigen::VectorXd q = sway_with_flick();
  const Eigen::VectorXd given = q;
  const auto r = limit_range(q, -1, 1, kRate);
  CHECK(r.overshoot_before == 0);
  CHECK(q == given);
}

TEST_CASE("a joint accelerating too hard is scaled there, its timing kept", "[velocity_limit]") {
  Eigen::VectorXd q = sway_with_flick();  // the flick: 0.3 (20 pi)^2 = 1184 rad/s^2
  const Eigen::VectorXd given = q;
  const auto r = limit_acceleration(q, kRate, 100);
  CHECK(r.peak_before == Approx(peak_acceleration(given)));
  CHECK(r.peak_before > 1000);
  CHECK(peak_acceleration(q) <= 100 * (1 + 1e-9));
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double t = static_cast<double>(f) / kRate;
    // The sway's own 0.5 (2 pi)^2 = 20 rad/s^2 is kept away from the flick.
    if (t < 3.0 || t > 5.5) REQUIRE(q(f) == Approx(given(f)).margin(1e-12));
  }
  CHECK(r.min_gain < 0.2);
}

TEST_CASE("a turn under the acceleration bound keeps its heading: only the twist about it is scaled",
          "[velocity_limit]") {
  // 6 s: a half turn (quintic, 1.5 to 3 s: 10 / sqrt(3) pi / 1.5^2 = 8.1
  // rad/s^2 at the most) with a twist of up to 0.2 rad at 3 Hz from 1 to 4
  // s (eased in and out: 75 rad/s^2 at the most), against a 30 rad/s^2
  // bound (ginga_h's soles).
  const auto heading = [](double t) {
    const double s = std::clamp((t - 1.5) / 1.5, 0.0, 1.0);
    return M_PI * s * s * s * (10 - 15 * s + 6 * s * s);
  };
  Eigen::VectorXd q(static_cast<Eigen::Index>(6 * kRate) + 1);
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double t = static_cast<double>(f) / kRate;
    const double ease = std::pow(std::sin(M_PI * (t - 1) / 3), 2);
    q(f) = heading(t) + (t > 1 && t < 4 ? 0.2 * ease * std::sin(2 * M_PI * 3 * (t - 1)) : 0.0);
  }
  const Eigen::VectorXd given = q;
  const auto r = limit_acceleration(q, kRate, 30);
  REQUIRE(r.peak_before > 60);  // the case is real
  CHECK(peak_acceleration(q) <= 30 * (1 + 1e-9));
  CHECK(r.min_gain < 0.6);  // the twist is scaled
  double off = 0;           // from the heading, at any frame
  for (Eigen::Index f = 0; f < q.size(); ++f) off = std::max(off, std::abs(q(f) - heading(f / kRate)));
  // Never further from the heading than the twist itself (scaled about the
  // mean over the dance, pi / 2 away: 0.88 rad off at 1.8 s).
  CHECK(off <= 0.2);
  CHECK(q(0) == given(0));
  CHECK(q(q.size() - 1) == Approx(M_PI).margin(1e-12));
}

TEST_CASE("a twist about a still heading is still scaled, towards that heading", "[velocity_limit]") {
  // 5 s at 0.5 rad: a twist of up to 0.3 rad at 3 Hz from 2 to 3 s (eased
  // in and out: 0.3 (6 pi)^2 = 107 rad/s^2 at the most), a 30 rad/s^2 bound.
  Eigen::VectorXd q(static_cast<Eigen::Index>(5 * kRate) + 1);
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double t = static_cast<double>(f) / kRate;
    q(f) = 0.5 + (t > 2 && t < 3 ? 0.3 * std::pow(std::sin(M_PI * (t - 2)), 2) * std::sin(2 * M_PI * 3 * (t - 2)) : 0);
  }
  const Eigen::VectorXd given = q;
  const auto r = limit_acceleration(q, kRate, 30);
  REQUIRE(r.peak_before > 60);
  CHECK(peak_acceleration(q) <= 30 * (1 + 1e-9));
  CHECK(r.min_gain < 0.5);
  for (Eigen::Index f = 0; f < q.size(); ++f) {
    const double t = static_cast<double>(f) / kRate;
    if (t < 1 || t > 4) REQUIRE(q(f) == given(f));
    REQUIRE(std::abs(q(f) - 0.5) <= std::abs(given(f) - 0.5) + 0.01);
  }
}
