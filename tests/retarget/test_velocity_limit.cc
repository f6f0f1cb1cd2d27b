#include <catch2/catch.hpp>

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
