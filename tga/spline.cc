#include "tga/spline.h"

#include <algorithm>
#include <stdexcept>

namespace tga {

NaturalCubicSpline::NaturalCubicSpline(std::vector<double> knots, Eigen::MatrixXd values)
    : knots_(std::move(knots)), values_(std::move(values)) {
  const int n = static_cast<int>(knots_.size());
  if (n < 2 || values_.rows() != n) throw std::invalid_argument("spline: need at least two knots, one value row each");
  for (int i = 1; i < n; ++i)
    if (!(knots_[static_cast<size_t>(i)] > knots_[static_cast<size_t>(i - 1)]))
      throw std::invalid_argument("spline: knots must increase");
  // Tridiagonal system for the second derivatives M_i (M_0 = M_{n-1} = 0),
  // solved once for all channels (Thomas algorithm).
  second_ = Eigen::MatrixXd::Zero(n, values_.cols());
  if (n == 2) return;
  std::vector<double> c(static_cast<size_t>(n), 0.0);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, values_.cols());
  auto h = [&](int i) { return knots_[static_cast<size_t>(i + 1)] - knots_[static_cast<size_t>(i)]; };
  double prev_c = 0;
  for (int i = 1; i < n - 1; ++i) {
    const double a = h(i - 1), b = 2 * (h(i - 1) + h(i)), cc = h(i);
    const Eigen::RowVectorXd rhs =
        6 * ((values_.row(i + 1) - values_.row(i)) / h(i) - (values_.row(i) - values_.row(i - 1)) / h(i - 1));
    const double m = b - a * prev_c;
    c[static_cast<size_t>(i)] = cc / m;
    d.row(i) = (rhs - a * d.row(i - 1)) / m;
    prev_c = c[static_cast<size_t>(i)];
  }
  for (int i = n - 2; i >= 1; --i) second_.row(i) = d.row(i) - c[static_cast<size_t>(i)] * second_.row(i + 1);
}

int NaturalCubicSpline::interval(double t) const {
  const auto it = std::upper_bound(knots_.begin(), knots_.end(), t);
  const int i = static_cast<int>(it - knots_.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(knots_.size()) - 2);
}

Eigen::VectorXd NaturalCubicSpline::eval(int i, double t, int order) const {
  const double t0 = knots_[static_cast<size_t>(i)], t1 = knots_[static_cast<size_t>(i + 1)], h = t1 - t0;
  const double a = (t1 - t) / h, b = (t - t0) / h;
  const Eigen::VectorXd y0 = values_.row(i).transpose(), y1 = values_.row(i + 1).transpose();
  const Eigen::VectorXd m0 = second_.row(i).transpose(), m1 = second_.row(i + 1).transpose();
  switch (order) {
    case 0: return a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * (h * h / 6);
    case 1: return (y1 - y0) / h + ((1 - 3 * a * a) * m0 + (3 * b * b - 1) * m1) * (h / 6);
    default: return a * m0 + b * m1;
  }
}

Eigen::VectorXd NaturalCubicSpline::operator()(double t) const { return eval(interval(t), t, 0); }

Eigen::VectorXd NaturalCubicSpline::derivative(double t, int order) const { return eval(interval(t), t, order); }

Eigen::MatrixXd NaturalCubicSpline::sample(const std::vector<double>& times) const {
  Eigen::MatrixXd out(static_cast<Eigen::Index>(times.size()), values_.cols());
  int i = 0;
  const int last = static_cast<int>(knots_.size()) - 2;
  for (size_t k = 0; k < times.size(); ++k) {
    while (i < last && times[k] >= knots_[static_cast<size_t>(i + 1)]) ++i;
    out.row(static_cast<Eigen::Index>(k)) = eval(i, times[k], 0).transpose();
  }
  return out;
}

}  // namespace tga
