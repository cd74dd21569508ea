#include "motionkit/smoothing/filtering.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <string>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {

// b and a non-empty, a[0] finite and non-zero (it normalises the filter).
void check_filter(const std::string& where, const Eigen::VectorXd& b, const Eigen::VectorXd& a) {
  detail::check_at_least(where, "b", b.size(), 1);
  detail::check_at_least(where, "a", a.size(), 1);
  if (!(std::isfinite(a(0)) && a(0) != 0)) {
    throw InputError(where + ": a[0] = " + format_number(a(0)) + ": must be finite and non-zero");
  }
}

}  // namespace

Eigen::VectorXd lfilter(const Eigen::VectorXd& b_in, const Eigen::VectorXd& a_in, const Eigen::VectorXd& x,
                        const Eigen::VectorXd& zi) {
  check_filter("lfilter", b_in, a_in);
  if (zi.size() != 0) {
    detail::check_size("lfilter", "zi", zi.size(), std::max(a_in.size(), b_in.size()) - 1,
                       "entries (max(len(a), len(b)) − 1, or none)");
  }
  const Eigen::Index n = std::max(a_in.size(), b_in.size());
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n), b = Eigen::VectorXd::Zero(n);
  a.head(a_in.size()) = a_in / a_in(0);
  b.head(b_in.size()) = b_in / a_in(0);
  Eigen::VectorXd z = zi.size() ? zi : Eigen::VectorXd::Zero(n - 1);
  Eigen::VectorXd y(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double xi = x(i);
    const double yi = b(0) * xi + (n > 1 ? z(0) : 0.0);
    for (Eigen::Index k = 0; k + 1 < n - 1; ++k) z(k) = b(k + 1) * xi + z(k + 1) - a(k + 1) * yi;
    if (n > 1) z(n - 2) = b(n - 1) * xi - a(n - 1) * yi;
    y(i) = yi;
  }
  return y;
}

Eigen::VectorXd lfilter_zi(const Eigen::VectorXd& b_in, const Eigen::VectorXd& a_in) {
  check_filter("lfilter_zi", b_in, a_in);
  const Eigen::Index n = std::max(a_in.size(), b_in.size());
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n), b = Eigen::VectorXd::Zero(n);
  a.head(a_in.size()) = a_in / a_in(0);
  b.head(b_in.size()) = b_in / a_in(0);
  if (n == 1) return Eigen::VectorXd();
  // (I − Aᵀ) zi = b[1:] − a[1:] b[0], A the companion matrix of a.
  Eigen::MatrixXd companion = Eigen::MatrixXd::Zero(n - 1, n - 1);
  companion.row(0) = -a.tail(n - 1).transpose();
  for (Eigen::Index k = 1; k < n - 1; ++k) companion(k, k - 1) = 1.0;
  const Eigen::MatrixXd system = Eigen::MatrixXd::Identity(n - 1, n - 1) - companion.transpose();
  const Eigen::VectorXd rhs = b.tail(n - 1) - a.tail(n - 1) * b(0);
  return system.partialPivLu().solve(rhs);
}

Eigen::MatrixXd filtfilt(const Eigen::VectorXd& b, const Eigen::VectorXd& a, const Eigen::MatrixXd& x) {
  check_filter("filtfilt", b, a);
  const Eigen::Index edge = 3 * std::max(a.size(), b.size());
  const Eigen::Index n = x.rows();
  if (n <= edge) {
    throw InputError("the filter needs more than " + std::to_string(edge) + " samples (3 × its length); the trial has " +
                     std::to_string(n));
  }
  const Eigen::VectorXd zi = lfilter_zi(b, a);
  Eigen::MatrixXd out(n, x.cols());
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    const Eigen::VectorXd col = x.col(c);
    Eigen::VectorXd ext(n + 2 * edge);
    for (Eigen::Index k = 0; k < edge; ++k) {
      ext(k) = 2 * col(0) - col(edge - k);
      ext(n + edge + k) = 2 * col(n - 1) - col(n - 2 - k);
    }
    ext.segment(edge, n) = col;
    Eigen::VectorXd y = lfilter(b, a, ext, zi * ext(0));
    y.reverseInPlace();
    y = lfilter(b, a, y, zi * y(0));
    y.reverseInPlace();
    out.col(c) = y.segment(edge, n);
  }
  return out;
}

Eigen::MatrixXd gradient(const Eigen::MatrixXd& x, const Eigen::VectorXd& t) {
  detail::check_rows("gradient", "t", t.size(), "x", x.rows());
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd g(n, x.cols());
  if (n < 2) return Eigen::MatrixXd::Zero(n, x.cols());
  g.row(0) = (x.row(1) - x.row(0)) / (t(1) - t(0));
  g.row(n - 1) = (x.row(n - 1) - x.row(n - 2)) / (t(n - 1) - t(n - 2));
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    const double h1 = t(i) - t(i - 1), h2 = t(i + 1) - t(i);
    // numpy.gradient for unequal steps: weights −h2/(h1(h1+h2)), (h2−h1)/(h1 h2), h1/(h2(h1+h2)).
    g.row(i) = -h2 / (h1 * (h1 + h2)) * x.row(i - 1) + (h2 - h1) / (h1 * h2) * x.row(i) + h1 / (h2 * (h1 + h2)) * x.row(i + 1);
  }
  return g;
}

}  // namespace motionkit
