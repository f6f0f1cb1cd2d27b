#include <catch2/catch.hpp>
#include <cmath>

#include "tga/spline.h"

using namespace tga;

namespace {
NaturalCubicSpline of_function(const std::vector<double>& knots, double (*f)(double)) {
  Eigen::MatrixXd v(static_cast<Eigen::Index>(knots.size()), 1);
  for (size_t i = 0; i < knots.size(); ++i) v(static_cast<Eigen::Index>(i), 0) = f(knots[i]);
  return NaturalCubicSpline(knots, v);
}
}  // namespace

TEST_CASE("Natural spline: knots and end conditions and C2 continuity on drifting knots", "[spline]") {
  // Knots of a beat grid whose tempo drifts (intervals shrink then grow).
  const std::vector<double> t = {0.0, 0.6, 1.1, 1.5, 1.85, 2.3, 2.9, 3.6};
  Eigen::MatrixXd v(static_cast<Eigen::Index>(t.size()), 2);
  for (size_t i = 0; i < t.size(); ++i)
    v(static_cast<Eigen::Index>(i), 0) = std::sin(3 * t[i]), v(static_cast<Eigen::Index>(i), 1) = t[i] * t[i];
  const NaturalCubicSpline s(t, v);
  for (size_t i = 0; i < t.size(); ++i)
    CHECK((s(t[i]) - v.row(static_cast<Eigen::Index>(i)).transpose()).norm() < 1e-12);
  CHECK(s.derivative(t.front(), 2).norm() < 1e-12);
  CHECK(s.derivative(t.back(), 2).norm() < 1e-12);
  for (size_t i = 1; i + 1 < t.size(); ++i) {
    const double e = 1e-7;
    CHECK((s(t[i] + e) - s(t[i] - e) - 2 * e * s.derivative(t[i], 1)).norm() < 1e-9);
    CHECK((s.derivative(t[i] - e, 1) - s.derivative(t[i] + e, 1)).norm() < 1e-5);
    CHECK((s.derivative(t[i] - e, 2) - s.derivative(t[i] + e, 2)).norm() < 1e-4);
  }
  // sample() agrees with pointwise evaluation.
  const std::vector<double> ts = {-0.1, 0.0, 0.3, 1.5, 2.0, 3.6};
  const Eigen::MatrixXd m = s.sample(ts);
  for (size_t k = 0; k < ts.size(); ++k)
    CHECK((m.row(static_cast<Eigen::Index>(k)).transpose() - s(ts[k])).norm() < 1e-12);
}

TEST_CASE("Natural spline reproduces lines exactly and cubics away from the ends", "[spline]") {
  std::vector<double> t;
  for (int i = 0; i <= 40; ++i) t.push_back(0.1 * i + 0.01 * (i % 3));  // uneven knots
  const auto line = of_function(t, [](double x) { return 2.5 * x - 1; });
  for (double x = 0; x <= 4.0; x += 0.037) CHECK(line(x)(0) == Approx(2.5 * x - 1).margin(1e-12));
  // A cubic's own end curvature is not zero, so the natural spline departs
  // from it only near the ends; in the middle it matches to ~1e-6.
  const auto cubic = of_function(t, [](double x) { return x * x * x - 2 * x * x + x; });
  for (double x = 1.5; x <= 2.5; x += 0.013) CHECK(cubic(x)(0) == Approx(x * x * x - 2 * x * x + x).margin(1e-5));
  // Knots that do not increase, or too few, are rejected.
  CHECK_THROWS_AS(NaturalCubicSpline({0.0, 0.0}, Eigen::MatrixXd::Zero(2, 1)), std::invalid_argument);
  CHECK_THROWS_AS(NaturalCubicSpline({0.0}, Eigen::MatrixXd::Zero(1, 1)), std::invalid_argument);
}
