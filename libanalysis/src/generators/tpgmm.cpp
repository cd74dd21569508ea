#include "motionkit/generators/tpgmm.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

void TpgmmOptions::validate() const {
  auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw OptionError(std::string("tpgmm.") + name + " = " + format_number(v) + ": must be > 0");
  };
  if (components < 1) throw OptionError("tpgmm.components = " + std::to_string(components) + ": must be at least 1");
  positive(stiffness, "stiffness");
  positive(damping, "damping");
  if (!(regularization >= 0) || !std::isfinite(regularization)) {
    throw OptionError("tpgmm.regularization = " + format_number(regularization) + ": must be ≥ 0");
  }
  if (stride < 1) throw OptionError("tpgmm.stride = " + std::to_string(stride) + ": must be at least 1");
}

TpgmmModel learn_tpgmm(const std::vector<DemoTrajectory>& demos, const TpgmmOptions& options) {
  options.validate();
  check_demonstrations(demos, "tpgmm");
  TpgmmModel m;
  m.options = options;
  m.dims = demos.front().dims();
  const Eigen::Index d = m.dims, D = 2 * (1 + d);
  Eigen::Index rows = 0;
  for (const auto& demo : demos) rows += (demo.t.size() + options.stride - 1) / options.stride;
  Eigen::MatrixXd data(rows, D);
  Eigen::VectorXd phase(rows);
  Eigen::Index r = 0;
  for (const auto& demo : demos) {
    const Eigen::RowVectorXd start = demo.position.row(0), target = demo.position.row(demo.t.size() - 1);
    for (Eigen::Index j = 0; j < demo.t.size(); j += options.stride, ++r) {
      const double z = demo.t[j] / demo.duration();
      // The spring–damper's attractor: ẍ = K_P (y − x) − K_V ẋ solved for y.
      const Eigen::RowVectorXd y =
          demo.position.row(j) + (options.damping * demo.velocity.row(j) + demo.acceleration.row(j)) / options.stiffness;
      data(r, 0) = z;
      data.block(r, 1, 1, d) = y - start;
      data(r, 1 + d) = z;
      data.block(r, 2 + d, 1, d) = y - target;
      phase[r] = z;
    }
  }
  GmmOptions g;
  g.components = options.components;
  g.regularization = options.regularization;
  g.blocks = {1 + d, 1 + d};
  m.mixture = fit_gmm(data, phase, g).mixture;
  return m;
}

GaussianMixture tpgmm_mixture(const TpgmmModel& model, const Eigen::VectorXd& start, const Eigen::VectorXd& target) {
  const Eigen::Index d = model.dims, n = 1 + d;
  GaussianMixture out;
  out.priors = model.mixture.priors;
  for (Eigen::Index k = 0; k < model.mixture.components(); ++k) {
    const auto kk = static_cast<size_t>(k);
    Eigen::MatrixXd precision = Eigen::MatrixXd::Zero(n, n);
    Eigen::VectorXd information = Eigen::VectorXd::Zero(n);
    for (int j = 0; j < 2; ++j) {
      Eigen::VectorXd b = Eigen::VectorXd::Zero(n);
      b.tail(d) = j == 0 ? start : target;
      const Eigen::MatrixXd frame_precision = model.mixture.covariances[kk].block(j * n, j * n, n, n).inverse();
      precision += frame_precision;
      information += frame_precision * (model.mixture.means[kk].segment(j * n, n) + b);
    }
    // The product of the frames' Gaussians (A_j = I): Σ̂ = (Σ_j Σ^(j)⁻¹)⁻¹, μ̂ = Σ̂ Σ_j Σ^(j)⁻¹ (μ^(j) + b_j).
    const Eigen::LLT<Eigen::MatrixXd> llt(precision);
    out.means.push_back(llt.solve(information));
    Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(n, n));
    out.covariances.push_back(0.5 * (cov + cov.transpose()));
  }
  return out;
}

TpgmmGenerator::TpgmmGenerator(TpgmmModel model) : model_(std::move(model)) {}

void TpgmmGenerator::reset(const Eigen::VectorXd& start, const Eigen::VectorXd& target, double duration, double step) {
  detail::check_generator_reset("TpgmmGenerator::reset", model_.dims, start, target, duration, step);
  duration_ = duration;
  step_ = step;
  start_ = start;
  target_ = target;
  std::vector<Eigen::Index> out(static_cast<size_t>(model_.dims));
  for (Eigen::Index c = 0; c < model_.dims; ++c) out[static_cast<size_t>(c)] = 1 + c;
  gmr_.emplace(tpgmm_mixture(model_, start_, target_), std::vector<Eigen::Index>{0}, out);
}

Eigen::VectorXd TpgmmGenerator::attractor(double t) const {
  return gmr_->mean(Eigen::VectorXd::Constant(1, std::clamp(t / duration_, 0.0, 1.0)));
}

Eigen::VectorXd TpgmmGenerator::command(double t, const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                                        const Eigen::VectorXd& target) {
  detail::check_generator_command("TpgmmGenerator::command", model_.dims, position, velocity, target);
  if (target != target_) reset(start_, target, duration_, step_);  // the target frame moved
  // The virtual spring–damper ẍ = K_P (ŷ − x) − K_V ẋ over one step (semi-implicit Euler: the
  // command is the velocity it reaches).
  const TpgmmOptions& o = model_.options;
  const Eigen::VectorXd a = o.stiffness * (attractor(t) - position) - o.damping * velocity;
  return velocity + step_ * a;
}

}  // namespace motionkit
