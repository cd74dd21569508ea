#include "motionkit/generators/dmp.hpp"

#include <cmath>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

void DmpOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw OptionError(std::string("dmp.") + name + " = " + format_number(v) + ": must be > 0");
  };
  if (basis < 1) throw OptionError("dmp.basis = " + std::to_string(basis) + ": must be at least 1");
  positive(alpha_z, "alpha_z");
  positive(beta_z, "beta_z");
  positive(alpha_x, "alpha_x");
  if (!(regularization >= 0) || !std::isfinite(regularization)) {
    throw OptionError("dmp.regularization = " + format_number(regularization) + ": must be ≥ 0");
  }
}

Eigen::VectorXd dmp_forcing(const DmpModel& model, double x) {
  const Eigen::ArrayXd psi = (-model.widths.array() * (x - model.centres.array()).square()).exp();
  const double sum = psi.sum();
  if (!(sum > 0)) return Eigen::VectorXd::Zero(model.dims);
  return (model.weights.transpose() * psi.matrix()) * (x / sum);
}

DmpModel learn_dmp(const std::vector<DemoTrajectory>& demos, const DmpOptions& options) {
  options.validate();
  check_demonstrations(demos, "dmp");
  DmpModel m;
  m.options = options;
  m.dims = demos.front().dims();
  const int N = options.basis;
  m.centres.resize(N);
  m.widths.resize(N);
  for (int i = 0; i < N; ++i) m.centres[i] = std::exp(-options.alpha_x * (N > 1 ? static_cast<double>(i) / (N - 1) : 0.0));
  for (int i = 0; i < N; ++i) {
    const double gap = N > 1 ? std::abs((i + 1 < N ? m.centres[i + 1] : m.centres[i - 1]) - m.centres[i]) : 0.5;
    m.widths[i] = 1.0 / ((0.55 * gap) * (0.55 * gap));
  }
  // Locally weighted regression per basis function and coordinate, pooled over the
  // demonstrations: w_i = Σ s ψ_i f_target / Σ s² ψ_i, s = x (g − y0).
  Eigen::MatrixXd numerator = Eigen::MatrixXd::Zero(N, m.dims), denominator = Eigen::MatrixXd::Zero(N, m.dims);
  const DmpOptions& o = options;
  for (const auto& demo : demos) {
    const double tau = demo.duration();
    const Eigen::RowVectorXd g = demo.position.row(demo.t.size() - 1), y0 = demo.position.row(0);
    for (Eigen::Index j = 0; j < demo.t.size(); ++j) {
      const double x = std::exp(-o.alpha_x * demo.t[j] / tau);
      const Eigen::ArrayXd psi = (-m.widths.array() * (x - m.centres.array()).square()).exp();
      for (Eigen::Index c = 0; c < m.dims; ++c) {
        const double f = tau * tau * demo.acceleration(j, c) -
                         o.alpha_z * (o.beta_z * (g[c] - demo.position(j, c)) - tau * demo.velocity(j, c));
        const double s = x * (g[c] - y0[c]);
        numerator.col(c) += (psi * (s * f)).matrix();
        denominator.col(c) += (psi * (s * s)).matrix();
      }
    }
  }
  for (Eigen::Index c = 0; c < m.dims; ++c) {
    denominator.col(c).array() += o.regularization * std::max(denominator.col(c).maxCoeff(), 1e-300);
  }
  m.weights = numerator.cwiseQuotient(denominator);
  return m;
}

DmpGenerator::DmpGenerator(DmpModel model) : model_(std::move(model)) {}

void DmpGenerator::reset(const Eigen::VectorXd& start, const Eigen::VectorXd& target, double duration, double step) {
  detail::check_generator_reset("DmpGenerator::reset", model_.dims, start, target, duration, step);
  tau_ = duration;
  step_ = step;
  phase_ = 1.0;
  start_ = start;
  z_ = Eigen::VectorXd::Zero(model_.dims);  // starts at rest
}

Eigen::VectorXd DmpGenerator::command(double, const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                                      const Eigen::VectorXd& target) {
  detail::check_generator_command("DmpGenerator::command", model_.dims, position, velocity, target);
  const DmpOptions& o = model_.options;
  // τ ż = α_z (β_z (g − y) − z) + f(x), f = forcing · (g − y0); semi-implicit Euler over the step.
  const Eigen::VectorXd f = dmp_forcing(model_, phase_).cwiseProduct(target - start_);
  z_ += step_ / tau_ * (o.alpha_z * (o.beta_z * (target - position) - z_) + f);
  phase_ *= std::exp(-o.alpha_x * step_ / tau_);  // τ ẋ = −α_x x, exactly
  return z_ / tau_;                                // τ ẏ = z
}

}  // namespace motionkit
