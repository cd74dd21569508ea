#include "motionkit/models/minimum_jerk.hpp"

#include <Eigen/Dense>
#include <algorithm>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "models/minimum_jerk_closed_form.hpp"

namespace motionkit {
namespace {

using detail::minimum_jerk_shape;
using detail::minimum_jerk_shape_rate;

// d^order/dτ^order of s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ for τ in [0, 1].
double shape(double tau, int order) {
  switch (order) {
    case 0: return minimum_jerk_shape(tau);
    case 1: return minimum_jerk_shape_rate(tau);
    case 2: return 60 * tau * (1 - 3 * tau + 2 * tau * tau);
    case 3: return 60 - 360 * tau + 360 * tau * tau;
    case 4: return -360 + 720 * tau;
    case 5: return 720;
    default: return 0;
  }
}

// k!/(k−order)! · h^(k−order): the order-th derivative of h^k.
double power_derivative(int k, int order, double h) {
  if (order > k) return 0.0;
  double factor = 1.0;
  for (int j = 0; j < order; ++j) factor *= k - j;
  double p = 1.0;
  for (int j = 0; j < k - order; ++j) p *= h;
  return factor * p;
}

}  // namespace

Eigen::MatrixXd evaluate(const MinimumJerkReach& reach, const Eigen::VectorXd& t, int order) {
  if (!(reach.T > 0)) throw OptionError("MinimumJerkReach.T = " + format_number(reach.T) + ": must be > 0");
  detail::check_at_least("evaluate", "reach.start", reach.start.size(), 1);
  detail::check_size("evaluate", "reach.end", reach.end.size(), reach.start.size(), "coordinates (as reach.start)");
  if (order < 0 || order > 5) throw OptionError("order = " + std::to_string(order) + ": must be 0–5");
  const Eigen::VectorXd delta = reach.end - reach.start;
  Eigen::MatrixXd out(t.size(), delta.size());
  const double scale = std::pow(reach.T, -order);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const double tau = (t(i) - reach.t0) / reach.T;
    if (tau <= 0 || tau >= 1) {
      if (order == 0) out.row(i) = (tau <= 0 ? reach.start : reach.end).transpose();
      else out.row(i).setZero();
      continue;
    }
    out.row(i) = (shape(tau, order) * scale) * delta.transpose();
    if (order == 0) out.row(i) += reach.start.transpose();
  }
  return out;
}

Eigen::MatrixXd evaluate(const PiecewiseQuintic& path, const Eigen::VectorXd& t, int order) {
  if (order < 0 || order > 5) throw OptionError("order = " + std::to_string(order) + ": must be 0–5");
  const auto& knots = path.knots;
  detail::check_at_least("evaluate", "path.coefficients", static_cast<Eigen::Index>(path.coefficients.size()), 1);
  detail::check_size("evaluate", "path.knots", static_cast<Eigen::Index>(knots.size()),
                     static_cast<Eigen::Index>(path.coefficients.size()) + 1, "entries (one more than segments)");
  const Eigen::Index d = path.coefficients.front().cols();
  for (size_t i = 0; i < path.coefficients.size(); ++i) {
    if (path.coefficients[i].cols() != d) {
      throw InputError("evaluate: path.coefficients[" + std::to_string(i) + "] has " +
                       std::to_string(path.coefficients[i].cols()) + " columns but path.coefficients[0] has " +
                       std::to_string(d) + "; every segment has the same coordinates");
    }
  }
  Eigen::MatrixXd out(t.size(), d);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    double ti = t(i);
    bool outside = ti < knots.front() || ti > knots.back();
    ti = std::clamp(ti, knots.front(), knots.back());
    size_t seg = static_cast<size_t>(std::upper_bound(knots.begin(), knots.end(), ti) - knots.begin());
    seg = std::clamp<size_t>(seg, 1, knots.size() - 1) - 1;
    if (outside && order > 0) {
      out.row(i).setZero();
      continue;
    }
    const double h = ti - knots[seg];
    Eigen::RowVectorXd value = Eigen::RowVectorXd::Zero(d);
    for (int k = order; k < 6; ++k) value += power_derivative(k, order, h) * path.coefficients[seg].row(k);
    out.row(i) = value;
  }
  return out;
}

PiecewiseQuintic minimum_jerk_through(const std::vector<double>& times, const Eigen::MatrixXd& points) {
  const size_t m = times.size() - 1;  // segments
  if (times.size() < 2 || static_cast<size_t>(points.rows()) != times.size()) {
    throw OptionError("minimum_jerk_through: needs ≥ 2 points and one time per point");
  }
  for (size_t i = 1; i < times.size(); ++i) {
    if (!(times[i] > times[i - 1])) throw OptionError("minimum_jerk_through: times must be strictly increasing");
  }
  // Unknowns: 6 coefficients per segment. Equations: rest at both ends (2 × 3), and at each
  // interior knot the via position on both sides (2) and continuity of derivatives 1–4 (4).
  const Eigen::Index n = static_cast<Eigen::Index>(6 * m);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(n, n);
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n, points.cols());
  Eigen::Index row = 0;
  auto put = [&](size_t seg, double h, int order, double sign) {
    for (int k = order; k < 6; ++k) A(row, static_cast<Eigen::Index>(6 * seg) + k) += sign * power_derivative(k, order, h);
  };
  for (int order = 0; order < 3; ++order, ++row) {
    put(0, 0.0, order, 1.0);
    if (order == 0) b.row(row) = points.row(0);
  }
  for (size_t s = 0; s + 1 < m; ++s) {
    const double h = times[s + 1] - times[s];
    put(s, h, 0, 1.0);
    b.row(row++) = points.row(static_cast<Eigen::Index>(s + 1));
    put(s + 1, 0.0, 0, 1.0);
    b.row(row++) = points.row(static_cast<Eigen::Index>(s + 1));
    for (int order = 1; order <= 4; ++order, ++row) {
      put(s, h, order, 1.0);
      put(s + 1, 0.0, order, -1.0);
    }
  }
  const double h_last = times[m] - times[m - 1];
  for (int order = 0; order < 3; ++order, ++row) {
    put(m - 1, h_last, order, 1.0);
    if (order == 0) b.row(row) = points.row(static_cast<Eigen::Index>(m));
  }
  const Eigen::MatrixXd x = A.partialPivLu().solve(b);
  PiecewiseQuintic path;
  path.knots = times;
  for (size_t s = 0; s < m; ++s) path.coefficients.emplace_back(x.middleRows(static_cast<Eigen::Index>(6 * s), 6));
  return path;
}

}  // namespace motionkit
