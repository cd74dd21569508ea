#include "motionkit/generators/promp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

void PrompOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw OptionError(std::string("promp.") + name + " = " + format_number(v) + ": must be > 0");
  };
  if (basis < 2) throw OptionError("promp.basis = " + std::to_string(basis) + ": must be at least 2");
  positive(width, "width");
  if (!(ridge >= 0) || !std::isfinite(ridge)) throw OptionError("promp.ridge = " + format_number(ridge) + ": must be ≥ 0");
  positive(prior_sd, "prior_sd");
  positive(observation_sd, "observation_sd");
  positive(gain, "gain");
  positive(replan, "replan");
  if (!(replan_until > 0 && replan_until < 1)) {
    throw OptionError("promp.replan_until = " + format_number(replan_until) + ": must be in (0, 1)");
  }
}

Eigen::RowVectorXd promp_basis(int basis, double width, double z, int derivative) {
  const double spacing = 1.0 / (basis - 1), h = (width * spacing) * (width * spacing);
  Eigen::RowVectorXd b(basis), db(basis);
  for (int i = 0; i < basis; ++i) {
    const double c = i * spacing;
    b[i] = std::exp(-(z - c) * (z - c) / (2 * h));
    db[i] = -(z - c) / h * b[i];
  }
  const double s = b.sum();
  if (derivative == 0) return b / s;
  return (db * s - b * db.sum()) / (s * s);  // d/dz (b_i / Σ b)
}

Eigen::MatrixXd promp_observation(const PrompModel& model, double z) {
  const int n = model.options.basis;
  const Eigen::RowVectorXd phi = promp_basis(n, model.options.width, z, 0);
  Eigen::MatrixXd psi = Eigen::MatrixXd::Zero(n * model.dims, model.dims);
  for (Eigen::Index c = 0; c < model.dims; ++c) psi.block(c * n, c, n, 1) = phi.transpose();
  return psi;
}

PrompModel learn_promp(const std::vector<DemoTrajectory>& demos, const PrompOptions& options) {
  options.validate();
  check_demonstrations(demos, "promp");
  PrompModel m;
  m.options = options;
  m.dims = demos.front().dims();
  m.extent = demonstrations_extent(demos);
  const int n = options.basis;
  const Eigen::Index W = n * m.dims;
  Eigen::MatrixXd weights(W, static_cast<Eigen::Index>(demos.size()));
  for (size_t k = 0; k < demos.size(); ++k) {
    const DemoTrajectory& d = demos[k];
    Eigen::MatrixXd phi(d.t.size(), n);
    for (Eigen::Index j = 0; j < d.t.size(); ++j) phi.row(j) = promp_basis(n, options.width, d.t[j] / d.duration(), 0);
    Eigen::MatrixXd A = phi.transpose() * phi;
    A.diagonal().array() += options.ridge * A.diagonal().mean();
    const Eigen::MatrixXd w = A.ldlt().solve(phi.transpose() * d.position);  // n × dims
    for (Eigen::Index c = 0; c < m.dims; ++c) weights.block(c * n, static_cast<Eigen::Index>(k), n, 1) = w.col(c);
  }
  m.mean = weights.rowwise().mean();
  const Eigen::MatrixXd centred = weights.colwise() - m.mean;
  m.covariance = demos.size() > 1 ? Eigen::MatrixXd(centred * centred.transpose() / static_cast<double>(demos.size() - 1))
                                  : Eigen::MatrixXd::Zero(W, W);
  m.covariance.diagonal().array() += (options.prior_sd * m.extent) * (options.prior_sd * m.extent);
  return m;
}

WeightGaussian condition_promp(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance, const Eigen::MatrixXd& psi,
                               const Eigen::VectorXd& observed, const Eigen::MatrixXd& noise) {
  // L = Σ_w Ψ (Σ_y* + Ψᵀ Σ_w Ψ)⁻¹, Paraschos 2013 §2.2; Lᵀ solved from the symmetric system.
  const Eigen::MatrixXd psi_sigma = psi.transpose() * covariance;  // m × W
  const Eigen::MatrixXd S = noise + psi_sigma * psi;
  const Eigen::MatrixXd gain = S.ldlt().solve(psi_sigma).transpose();  // W × m
  WeightGaussian g;
  g.mean = mean + gain * (observed - psi.transpose() * mean);
  g.covariance = covariance - gain * psi_sigma;
  return g;
}

PrompGenerator::PrompGenerator(PrompModel model) : model_(std::move(model)) {}

void PrompGenerator::condition() {
  const Eigen::Index d = model_.dims;
  Eigen::MatrixXd psi(model_.mean.size(), 2 * d);
  psi << promp_observation(model_, anchor_z_), promp_observation(model_, 1.0);
  Eigen::VectorXd observed(2 * d);
  observed << anchor_, target_;
  const double sd = model_.options.observation_sd * model_.extent;
  const Eigen::MatrixXd noise = Eigen::MatrixXd::Identity(2 * d, 2 * d) * sd * sd;
  mean_w_ = condition_promp(model_.mean, model_.covariance, psi, observed, noise).mean;
}

void PrompGenerator::reset(const Eigen::VectorXd& start, const Eigen::VectorXd& target, double duration, double step) {
  detail::check_generator_reset("PrompGenerator::reset", model_.dims, start, target, duration, step);
  duration_ = duration;
  step_ = step;
  target_ = target;
  anchor_ = start;
  anchor_z_ = 0.0;
  predicted_ = start;
  unexplained_ = Eigen::VectorXd::Zero(model_.dims);
  condition();
}

Eigen::VectorXd PrompGenerator::mean_state(double t, int order) const {
  const double z = std::clamp(t / duration_, 0.0, 1.0);
  const int n = model_.options.basis;
  if (order == 1 && t >= duration_) return Eigen::VectorXd::Zero(model_.dims);
  const Eigen::RowVectorXd phi = promp_basis(n, model_.options.width, z, order);
  Eigen::VectorXd out(model_.dims);
  for (Eigen::Index c = 0; c < model_.dims; ++c) out[c] = phi.dot(mean_w_.segment(c * n, n));
  return order == 1 ? Eigen::VectorXd(out / duration_) : out;  // dz/dt = 1/T
}

Eigen::VectorXd PrompGenerator::command(double t, const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                                        const Eigen::VectorXd& target) {
  detail::check_generator_command("PrompGenerator::command", model_.dims, position, velocity, target);
  const double z = std::clamp(t / duration_, 0.0, 1.0);
  unexplained_ += position - predicted_;  // what the plant did beyond the last command: a perturbation
  bool again = false;
  if ((target - target_).norm() > 1e-12 * model_.extent) {
    target_ = target;
    again = true;
  }
  if (unexplained_.norm() > model_.options.replan * model_.extent && z < model_.options.replan_until) {
    anchor_ = position;
    anchor_z_ = z;
    unexplained_.setZero();
    again = true;
  }
  if (again) condition();
  // u = ṁ(t) + K (m(t) − x): the feedback controller tracking the conditioned mean.
  const Eigen::VectorXd u = mean_state(t, 1) + model_.options.gain * (mean_state(t, 0) - position);
  predicted_ = position + step_ * u;
  return u;
}

}  // namespace motionkit
