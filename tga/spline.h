// Natural cubic spline through knots (paper Eqs. 5-6 with natural end
// conditions): C2-continuous, second derivative zero at both ends. One
// spline interpolates several channels (x, y, z; or joint angles) at once.
#pragma once
#include <Eigen/Core>
#include <vector>

namespace tga {

class NaturalCubicSpline {
 public:
  // knots strictly increasing (at least 2); values: one row per knot, one
  // column per channel. Throws std::invalid_argument otherwise.
  NaturalCubicSpline(std::vector<double> knots, Eigen::MatrixXd values);

  int channels() const { return static_cast<int>(values_.cols()); }
  const std::vector<double>& knots() const { return knots_; }
  // Value at t (the end polynomials extend beyond the knots).
  Eigen::VectorXd operator()(double t) const;
  // Derivative of order 1 or 2 at t.
  Eigen::VectorXd derivative(double t, int order) const;
  // Values at increasing times, one row each: linear in their number.
  Eigen::MatrixXd sample(const std::vector<double>& increasing_times) const;

 private:
  int interval(double t) const;
  Eigen::VectorXd eval(int i, double t, int order) const;

  std::vector<double> knots_;
  Eigen::MatrixXd values_;  // y_i
  Eigen::MatrixXd second_;  // second derivatives at the knots
};

}  // namespace tga
