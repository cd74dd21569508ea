#include "motionkit/regeneration/regenerate.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/regeneration/closed_form.hpp"

namespace motionkit {

void RegenerateOptions::validate(Eigen::Index dims) const {
  if (!(lambda > 0) || !std::isfinite(lambda)) throw OptionError("lambda = " + format_number(lambda) + ": must be > 0");
  auto check = [&](const Eigen::VectorXd& v, const std::string& name) {
    if (v.size() != 0 && v.size() != dims) {
      throw OptionError(name + " has " + std::to_string(v.size()) + " entries; the template has " +
                        std::to_string(dims) + " coordinates");
    }
    if (!v.allFinite()) throw OptionError(name + " is not finite");
  };
  check(start.position, "start");
  check(start.velocity, "start-velocity");
  check(start.acceleration, "start-acceleration");
  check(end.position, "end");
  check(end.velocity, "end-velocity");
  check(end.acceleration, "end-acceleration");
}

EndState template_end_state(const Eigen::VectorXd& t, const Eigen::MatrixXd& r0, bool at_end) {
  detail::check_rows("template_end_state", "t", t.size(), "r0", r0.rows());
  std::vector<Eigen::Index> rows;
  const Eigen::Index n = t.size();
  for (Eigen::Index k = 0; k < n && rows.size() < 11; ++k) {
    const Eigen::Index i = at_end ? n - 1 - k : k;
    if (r0.row(i).allFinite()) rows.push_back(i);
  }
  if (rows.size() < 3) throw InputError("the template has fewer than 3 samples without gaps at one end");
  const double t_end = t[rows.front()];
  double span = 0;
  for (auto i : rows) span = std::max(span, std::abs(t[i] - t_end));
  const int degree = std::min<int>(5, static_cast<int>(rows.size()) - 1);
  // Polynomial in s = (t − t_end) / span, for conditioning.
  Eigen::MatrixXd V(static_cast<Eigen::Index>(rows.size()), degree + 1);
  Eigen::MatrixXd Y(static_cast<Eigen::Index>(rows.size()), r0.cols());
  for (size_t r = 0; r < rows.size(); ++r) {
    const double s = (t[rows[r]] - t_end) / span;
    for (int k = 0; k <= degree; ++k) V(static_cast<Eigen::Index>(r), k) = std::pow(s, k);
    Y.row(static_cast<Eigen::Index>(r)) = r0.row(rows[r]);
  }
  const Eigen::MatrixXd c = V.colPivHouseholderQr().solve(Y);
  EndState e;
  e.position = c.row(0).transpose();
  e.velocity = c.row(1).transpose() / span;
  e.acceleration = degree >= 2 ? Eigen::VectorXd(2 * c.row(2).transpose() / (span * span))
                               : Eigen::VectorXd::Zero(r0.cols());
  return e;
}

Regeneration regenerate(const Eigen::VectorXd& t, const Eigen::MatrixXd& r0, const RegenerateOptions& options) {
  detail::check_rows("regenerate", "t", t.size(), "r0", r0.rows());
  detail::check_at_least("regenerate", "t", t.size(), 2);
  options.validate(r0.cols());
  Regeneration out;
  const EndState own_start = template_end_state(t, r0, false), own_end = template_end_state(t, r0, true);
  auto pick = [](const Eigen::VectorXd& given, const Eigen::VectorXd& own) { return given.size() ? given : own; };
  out.start = {pick(options.start.position, own_start.position), pick(options.start.velocity, own_start.velocity),
               pick(options.start.acceleration, own_start.acceleration)};
  out.end = {pick(options.end.position, own_end.position), pick(options.end.velocity, own_end.velocity),
             pick(options.end.acceleration, own_end.acceleration)};
  JaOptions o;
  o.lambda = options.lambda;
  o.boundary = JaBoundary::given;
  o.start = out.start;
  o.end = out.end;
  JaResult r = ja_smooth(t, r0, o);
  out.spline = std::move(r.spline);
  out.kinematics = std::move(r.kinematics);
  out.summary = r.summary;
  return out;
}

Tradeoff regeneration_tradeoff(const Eigen::VectorXd& t, const Eigen::MatrixXd& demonstration,
                               const std::vector<double>& lambdas) {
  Tradeoff out;
  detail::check_rows("regeneration_tradeoff", "t", t.size(), "demonstration", demonstration.rows());
  detail::check_at_least("regeneration_tradeoff", "t", t.size(), 2);
  const EndState a = template_end_state(t, demonstration, false), b = template_end_state(t, demonstration, true);
  const double T = t[t.size() - 1] - t[0];
  // λ → 0: the quintic between the end states; ∫ |p'''|² by 6-point Gauss–Legendre (exact for
  // the square of a quadratic).
  const PolynomialTemplate p = quintic_between(a, b, T);
  const double nodes[3] = {0.2386191860831969, 0.6612093864662645, 0.9324695142031521};
  const double weights[3] = {0.4679139345726910, 0.3607615730713745, 0.1713244923791704};
  for (int i = 0; i < 3; ++i) {
    for (double sign : {-1.0, 1.0}) {
      const double s = T / 2 * (1 + sign * nodes[i]);
      out.minimum_jerk += weights[i] * T / 2 * p.evaluate(Eigen::VectorXd::Constant(1, s), 3).squaredNorm();
    }
  }
  std::vector<double> steps;
  for (Eigen::Index i = 1; i < t.size(); ++i) steps.push_back(t[i] - t[i - 1]);
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  RegenerateOptions o;
  o.lambda = 20.0 / steps[steps.size() / 2];
  out.demonstration_jerk = regenerate(t, demonstration, o).summary.penalty;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(t.size());  // trapezoid weights
  for (Eigen::Index i = 1; i < t.size(); ++i) {
    w[i - 1] += (t[i] - t[i - 1]) / 2;
    w[i] += (t[i] - t[i - 1]) / 2;
  }
  for (double lambda : lambdas) {
    o.lambda = lambda;
    const Regeneration r = regenerate(t, demonstration, o);
    const Eigen::VectorXd d2 = (r.kinematics.value[0] - demonstration).rowwise().squaredNorm();
    out.points.push_back({lambda, r.summary.penalty, std::sqrt(w.dot(d2) / w.sum())});
  }
  return out;
}

}  // namespace motionkit
