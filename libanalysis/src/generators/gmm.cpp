#include "motionkit/generators/gmm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {

constexpr double kLog2Pi = 1.8378770664093454836;  // log 2π

// log N(x | μ, Σ) for every row of `points`, Σ = L Lᵀ.
Eigen::VectorXd log_normal(const Eigen::MatrixXd& points, const Eigen::VectorXd& mean, const Eigen::LLT<Eigen::MatrixXd>& llt) {
  const Eigen::MatrixXd centred = (points.rowwise() - mean.transpose()).transpose();  // D × n
  const Eigen::MatrixXd white = llt.matrixL().solve(centred);
  const double log_det = 2 * llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
  const double constant = -0.5 * (static_cast<double>(mean.size()) * kLog2Pi + log_det);
  return (constant - 0.5 * white.colwise().squaredNorm().array()).transpose();
}

Eigen::LLT<Eigen::MatrixXd> factorised(const Eigen::MatrixXd& covariance) {
  Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  if (llt.info() != Eigen::Success) throw InputError("gmm: a covariance is not positive definite (degenerate data)");
  return llt;
}

// log Σ exp over each row.
Eigen::VectorXd log_sum_exp(const Eigen::MatrixXd& a) {
  const Eigen::VectorXd top = a.rowwise().maxCoeff();
  return top.array() + (a.colwise() - top).array().exp().rowwise().sum().log();
}

}  // namespace

void GmmOptions::validate() const {
  if (components < 1) throw OptionError("components = " + std::to_string(components) + ": must be at least 1");
  if (max_iterations < 1) throw OptionError("max_iterations = " + std::to_string(max_iterations) + ": must be at least 1");
  if (!(tolerance > 0) || !std::isfinite(tolerance)) throw OptionError("tolerance = " + format_number(tolerance) + ": must be > 0");
  if (!(regularization >= 0) || !std::isfinite(regularization)) {
    throw OptionError("regularization = " + format_number(regularization) + ": must be ≥ 0");
  }
  for (Eigen::Index b : blocks) {
    if (b < 1) throw OptionError("blocks: a block of size " + std::to_string(b) + ": sizes must be at least 1");
  }
}

Eigen::VectorXd gmm_log_density(const GaussianMixture& mixture, const Eigen::MatrixXd& points) {
  detail::check_at_least("gmm_log_density", "mixture.priors", mixture.components(), 1);
  detail::check_size("gmm_log_density", "mixture.means", static_cast<Eigen::Index>(mixture.means.size()),
                     mixture.components(), "entries (one per prior)");
  detail::check_size("gmm_log_density", "mixture.covariances", static_cast<Eigen::Index>(mixture.covariances.size()),
                     mixture.components(), "entries (one per prior)");
  detail::check_size("gmm_log_density", "points", points.cols(), mixture.dims(), "columns (the mixture's dimensions)");
  Eigen::MatrixXd log_joint(points.rows(), mixture.components());
  for (Eigen::Index k = 0; k < mixture.components(); ++k) {
    log_joint.col(k) = log_normal(points, mixture.means[static_cast<size_t>(k)],
                                  factorised(mixture.covariances[static_cast<size_t>(k)])).array() +
                       std::log(mixture.priors[k]);
  }
  return log_sum_exp(log_joint);
}

GmmFit fit_gmm(const Eigen::MatrixXd& data, const Eigen::VectorXd& order, const GmmOptions& options) {
  detail::check_size("fit_gmm", "order", order.size(), data.rows(), "entries (one per row of data)");
  options.validate();
  const Eigen::Index n = data.rows(), D = data.cols(), K = options.components;
  if (n < K) {
    throw InputError("gmm: " + std::to_string(n) + " data points for " + std::to_string(K) + " components");
  }
  if (order.size() != n) throw InputError("gmm: `order` has " + std::to_string(order.size()) + " values for " + std::to_string(n) + " points");
  if (!data.allFinite() || !order.allFinite()) throw InputError("gmm: the data are not finite");
  std::vector<Eigen::Index> blocks = options.blocks.empty() ? std::vector<Eigen::Index>{D} : options.blocks;
  if (std::accumulate(blocks.begin(), blocks.end(), Eigen::Index{0}) != D) {
    throw OptionError("blocks: the sizes sum to " + std::to_string(std::accumulate(blocks.begin(), blocks.end(), Eigen::Index{0})) +
                      ", the data have " + std::to_string(D) + " columns");
  }
  // The diagonal added to every covariance: a fraction of each column's variance (a floor for
  // constant columns, e.g. the start in the start frame).
  const Eigen::RowVectorXd column_mean = data.colwise().mean();
  Eigen::VectorXd floor = ((data.rowwise() - column_mean).array().square().colwise().sum() / static_cast<double>(n)).transpose();
  const double largest = std::max(floor.maxCoeff(), std::numeric_limits<double>::min());
  floor = (options.regularization * floor.array().max(1e-12 * largest)).matrix();
  auto m_step = [&](const Eigen::MatrixXd& resp, GaussianMixture& g) {
    for (Eigen::Index k = 0; k < K; ++k) {
      const double weight = resp.col(k).sum();
      const auto kk = static_cast<size_t>(k);
      if (weight < 1e-10 * static_cast<double>(n)) {  // an emptied component keeps its Gaussian
        g.priors[k] = 1e-10;
        continue;
      }
      g.priors[k] = weight / static_cast<double>(n);
      g.means[kk] = (data.transpose() * resp.col(k)) / weight;
      const Eigen::MatrixXd centred = data.rowwise() - g.means[kk].transpose();
      Eigen::MatrixXd cov = (centred.transpose() * resp.col(k).asDiagonal() * centred) / weight;
      // Zero outside the diagonal blocks (TP-GMM: frames are independent given the component).
      Eigen::MatrixXd blocked = Eigen::MatrixXd::Zero(D, D);
      Eigen::Index at = 0;
      for (Eigen::Index b : blocks) {
        blocked.block(at, at, b, b) = cov.block(at, at, b, b);
        at += b;
      }
      blocked.diagonal() += floor;
      g.covariances[kk] = 0.5 * (blocked + blocked.transpose());
    }
    g.priors /= g.priors.sum();
  };
  // Initialisation: K groups of equal count in the order of `order`, responsibilities 0/1.
  std::vector<Eigen::Index> sorted(static_cast<size_t>(n));
  std::iota(sorted.begin(), sorted.end(), 0);
  std::stable_sort(sorted.begin(), sorted.end(), [&](Eigen::Index a, Eigen::Index b) { return order[a] < order[b]; });
  Eigen::MatrixXd resp = Eigen::MatrixXd::Zero(n, K);
  for (Eigen::Index i = 0; i < n; ++i) resp(sorted[static_cast<size_t>(i)], i * K / n) = 1.0;
  GmmFit fit;
  fit.mixture.priors = Eigen::VectorXd::Constant(K, 1.0 / static_cast<double>(K));
  fit.mixture.means.assign(static_cast<size_t>(K), Eigen::VectorXd::Zero(D));
  fit.mixture.covariances.assign(static_cast<size_t>(K), Eigen::MatrixXd::Identity(D, D));
  m_step(resp, fit.mixture);
  Eigen::MatrixXd log_joint(n, K);
  for (int it = 0; it < options.max_iterations; ++it) {
    // E-step: responsibilities γ_{n,k} ∝ π_k N(ξ_n | μ_k, Σ_k).
    for (Eigen::Index k = 0; k < K; ++k) {
      const auto kk = static_cast<size_t>(k);
      log_joint.col(k) = log_normal(data, fit.mixture.means[kk], factorised(fit.mixture.covariances[kk])).array() +
                         std::log(fit.mixture.priors[k]);
    }
    const Eigen::VectorXd log_density = log_sum_exp(log_joint);
    const double mean_ll = log_density.mean();
    fit.log_likelihood.push_back(mean_ll);
    fit.iterations = it + 1;
    if (it > 0 && mean_ll - fit.log_likelihood[fit.log_likelihood.size() - 2] < options.tolerance) {
      fit.converged = true;
      break;
    }
    resp = (log_joint.colwise() - log_density).array().exp();
    m_step(resp, fit.mixture);
  }
  return fit;
}

Gmr::Gmr(const GaussianMixture& mixture, std::vector<Eigen::Index> inputs, std::vector<Eigen::Index> outputs) {
  const Eigen::Index D = mixture.dims();
  std::vector<bool> used(static_cast<size_t>(D), false);
  for (const auto* list : {&inputs, &outputs}) {
    for (Eigen::Index i : *list) {
      if (i < 0 || i >= D || used[static_cast<size_t>(i)]) {
        throw OptionError("gmr: coordinate " + std::to_string(i) + " is out of range or repeated (the mixture has " +
                          std::to_string(D) + ")");
      }
      used[static_cast<size_t>(i)] = true;
    }
  }
  if (inputs.empty() || outputs.empty()) throw OptionError("gmr: give at least one input and one output coordinate");
  const auto ni = static_cast<Eigen::Index>(inputs.size()), no = static_cast<Eigen::Index>(outputs.size());
  for (Eigen::Index k = 0; k < mixture.components(); ++k) {
    const auto kk = static_cast<size_t>(k);
    const Eigen::VectorXd& mu = mixture.means[kk];
    const Eigen::MatrixXd& S = mixture.covariances[kk];
    Component c;
    c.mean_in.resize(ni);
    c.mean_out.resize(no);
    Eigen::MatrixXd Sii(ni, ni), Soi(no, ni), Soo(no, no);
    for (Eigen::Index a = 0; a < ni; ++a) {
      c.mean_in[a] = mu[inputs[static_cast<size_t>(a)]];
      for (Eigen::Index b = 0; b < ni; ++b) Sii(a, b) = S(inputs[static_cast<size_t>(a)], inputs[static_cast<size_t>(b)]);
    }
    for (Eigen::Index a = 0; a < no; ++a) {
      c.mean_out[a] = mu[outputs[static_cast<size_t>(a)]];
      for (Eigen::Index b = 0; b < ni; ++b) Soi(a, b) = S(outputs[static_cast<size_t>(a)], inputs[static_cast<size_t>(b)]);
      for (Eigen::Index b = 0; b < no; ++b) Soo(a, b) = S(outputs[static_cast<size_t>(a)], outputs[static_cast<size_t>(b)]);
    }
    c.in_llt = factorised(Sii);
    c.gain = c.in_llt.solve(Soi.transpose()).transpose();
    c.conditional = Soo - c.gain * Soi.transpose();
    const double log_det = 2 * c.in_llt.matrixL().toDenseMatrix().diagonal().array().log().sum();
    c.log_prior_norm = std::log(mixture.priors[k]) - 0.5 * (static_cast<double>(ni) * kLog2Pi + log_det);
    components_.push_back(std::move(c));
  }
}

Eigen::VectorXd Gmr::log_weights(const Eigen::VectorXd& input) const {
  detail::check_size("Gmr", "input", input.size(), components_.front().mean_in.size(), "coordinates (the inputs)");
  Eigen::VectorXd lw(static_cast<Eigen::Index>(components_.size()));
  for (size_t k = 0; k < components_.size(); ++k) {
    const Component& c = components_[k];
    lw[static_cast<Eigen::Index>(k)] =
        c.log_prior_norm - 0.5 * c.in_llt.matrixL().solve(input - c.mean_in).squaredNorm();
  }
  return lw;
}

Eigen::VectorXd Gmr::weights(const Eigen::VectorXd& input) const {
  const Eigen::VectorXd lw = log_weights(input);
  Eigen::VectorXd h = (lw.array() - lw.maxCoeff()).exp();
  return h / h.sum();
}

Eigen::VectorXd Gmr::mean(const Eigen::VectorXd& input) const { return mean(input, nullptr); }

Eigen::VectorXd Gmr::mean(const Eigen::VectorXd& input, Eigen::MatrixXd* covariance) const {
  const Eigen::VectorXd h = weights(input);
  const Eigen::Index no = components_.front().mean_out.size();
  Eigen::VectorXd out = Eigen::VectorXd::Zero(no);
  Eigen::MatrixXd second = Eigen::MatrixXd::Zero(no, no);
  for (size_t k = 0; k < components_.size(); ++k) {
    const Component& c = components_[k];
    const double hk = h[static_cast<Eigen::Index>(k)];
    const Eigen::VectorXd mk = c.mean_out + c.gain * (input - c.mean_in);
    out += hk * mk;
    if (covariance) second += hk * (c.conditional + mk * mk.transpose());
  }
  if (covariance) *covariance = second - out * out.transpose();
  return out;
}

}  // namespace motionkit
