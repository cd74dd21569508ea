#include "motionkit/regeneration/rtjamg.hpp"

#include <algorithm>
#include <cmath>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

void RtjamgOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw OptionError(std::string(name) + " = " + format_number(v) + ": must be > 0");
  };
  positive(lambda, "lambda");
  positive(window, "window");
  positive(rate_hz, "rate");
  positive(template_lambda, "template_lambda");
  if (1.0 / rate_hz >= window) {
    throw OptionError("window = " + format_number(window) + " s: must be longer than one control step (" +
                      format_number(1.0 / rate_hz) + " s)");
  }
}

namespace {

JaSpline filtered(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const RtjamgOptions& options) {
  options.validate();
  detail::check_rows("Rtjamg", "t", t.size(), "demonstration", y.rows());
  detail::check_at_least("Rtjamg", "t", t.size(), 3);
  JaOptions o;
  o.lambda = options.template_lambda;
  return ja_smooth(t, y, o).spline;
}

}  // namespace

Rtjamg::Rtjamg(const Eigen::VectorXd& t, const Eigen::MatrixXd& demonstration, const RtjamgOptions& options)
    : options_(options),
      template_(filtered(t, demonstration, options)),
      t0_(t[0]),
      duration_(t[t.size() - 1] - t[0]),
      dims_(demonstration.cols()),
      solver_(options.lambda, options.window) {}

EndState Rtjamg::template_state(double s) const {
  const Eigen::VectorXd& knots = template_.knots;
  const double t = t0_ + s;
  const Eigen::Index last = knots.size() - 1;
  if (t < knots[0] || t > knots[last]) {  // held at rest at the nearer end
    const Eigen::Index at = t < knots[0] ? 0 : last;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dims_);
    return {template_.state[0].row(at).transpose(), zero, zero};
  }
  // The quintic Hermite piece between the two knots around t (the spline itself).
  const Eigen::Index i =
      std::clamp<Eigen::Index>(std::upper_bound(knots.data(), knots.data() + knots.size(), t) - knots.data() - 1, 0, last - 1);
  const double h = knots[i + 1] - knots[i];
  const EndState a{template_.state[0].row(i).transpose(), template_.state[1].row(i).transpose(),
                   template_.state[2].row(i).transpose()};
  const EndState b{template_.state[0].row(i + 1).transpose(), template_.state[1].row(i + 1).transpose(),
                   template_.state[2].row(i + 1).transpose()};
  return quintic_between(a, b, h).state(t - knots[i]);
}

Eigen::VectorXd Rtjamg::command(double t, const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                                const Eigen::VectorXd& shift) {
  detail::check_size("Rtjamg::command", "position", position.size(), dims_, "coordinates (as the demonstration)");
  detail::check_size("Rtjamg::command", "velocity", velocity.size(), dims_, "coordinates (as the demonstration)");
  if (shift.size()) detail::check_size("Rtjamg::command", "shift", shift.size(), dims_, "coordinates (as the demonstration, or none)");
  const double W = options_.window, dt = 1.0 / options_.rate_hz;
  EndState from = template_state(t), to = template_state(t + W);
  if (shift.size()) {
    from.position += shift;
    to.position += shift;
  }
  // The window of the template as a time polynomial (local time 0 … W).
  const PolynomialTemplate window = quintic_between(from, to, W);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dims_);
  plan_ = solver_.solve(window, {position, velocity, zero}, {to.position, to.velocity, zero});
  const Eigen::VectorXd next = plan_.evaluate(Eigen::VectorXd::Constant(1, dt), 0).row(0).transpose();
  return (next - position) / dt;
}

}  // namespace motionkit
