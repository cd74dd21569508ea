#include "motionkit/fitting/submovements.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "ceres_support.hpp"
#include "models/minimum_jerk_closed_form.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

void SubmovementOptions::validate() const {
  if (max_submovements < 1 || max_submovements > 8) {
    throw OptionError("max-submovements = " + std::to_string(max_submovements) + ": must be in [1, 8]");
  }
  if (!(margin >= 0) || !std::isfinite(margin)) throw OptionError("margin = " + format_number(margin) + ": must be ≥ 0 s");
  if (!(min_duration > 0) || !std::isfinite(min_duration)) {
    throw OptionError("min-submovement-duration = " + format_number(min_duration) + ": must be > 0 s");
  }
  if (max_iterations < 1) throw OptionError("max-iterations = " + std::to_string(max_iterations) + ": must be ≥ 1");
}

namespace {

// Velocity of one minimum-jerk submovement per unit displacement: 30 τ²(1−τ)² / T.
double unit_speed(double t0, double T, double t) { return detail::minimum_jerk_shape_rate((t - t0) / T) / T; }

// Residuals Σ_k D_k u_k(t_i) − v_i (row-major n × d) with their analytic Jacobian; parameter
// block k = [t0_k, T_k, D_k (d)]. With τ = (t − t0)/T, f(τ) = 30 τ²(1−τ)² on (0, 1) and 0
// outside, u = f(τ)/T: ∂u/∂t0 = −f'(τ)/T², ∂u/∂T = −(τ f'(τ) + f(τ))/T², f' = 60 τ(1−τ)(1−2τ).
// Only the samples inside a submovement's support are visited.
class VelocityCost final : public ceres::CostFunction {
 public:
  VelocityCost(const double* t, const double* v, int n, int d, int K) : t_(t), v_(v), n_(n), d_(d), K_(K) {
    set_num_residuals(n * d);
    for (int k = 0; k < K; ++k) mutable_parameter_block_sizes()->push_back(2 + d);
  }

  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const int width = 2 + d_;
    for (int i = 0; i < n_ * d_; ++i) r[i] = -v_[i];
    for (int k = 0; k < K_; ++k) {
      double* jac = jacobians ? jacobians[k] : nullptr;
      if (jac) std::fill(jac, jac + static_cast<size_t>(n_) * d_ * width, 0.0);
      const double t0 = p[k][0], T = p[k][1];
      const double* D = p[k] + 2;
      const auto first = static_cast<int>(std::upper_bound(t_, t_ + n_, t0) - t_);
      const auto last = static_cast<int>(std::lower_bound(t_, t_ + n_, t0 + T) - t_);
      for (int i = first; i < last; ++i) {
        const double tau = (t_[i] - t0) / T;
        if (!(tau > 0.0) || !(tau < 1.0)) continue;
        const double q = tau * (1.0 - tau);
        const double f = 30.0 * q * q, df = 60.0 * q * (1.0 - 2.0 * tau);
        const double u = f / T, du_dt0 = -df / (T * T), du_dT = -(tau * df + f) / (T * T);
        for (int c = 0; c < d_; ++c) {
          r[i * d_ + c] += D[c] * u;
          if (jac) {
            double* row = jac + static_cast<size_t>(i * d_ + c) * width;
            row[0] = D[c] * du_dt0;
            row[1] = D[c] * du_dT;
            row[2 + c] = u;
          }
        }
      }
    }
    return true;
  }

 private:
  const double* t_;
  const double* v_;
  int n_, d_, K_;
};

using Params = std::vector<std::vector<double>>;  // K blocks of 2 + d

Eigen::MatrixXd model_velocity(const Eigen::VectorXd& t, const Params& p, int d) {
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(t.size(), d);
  for (const auto& b : p) {
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      const double w = unit_speed(b[0], b[1], t(i));
      for (int c = 0; c < d; ++c) out(i, c) += b[2 + static_cast<size_t>(c)] * w;
    }
  }
  return out;
}

struct Solved {
  Params params;
  double rss = 0.0;
  FitSummary summary;
};

Solved solve(const Eigen::VectorXd& t, const Eigen::MatrixXd& v, Params p, const SubmovementOptions& o) {
  const int n = static_cast<int>(t.size()), d = static_cast<int>(v.cols()), K = static_cast<int>(p.size());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> rows = v;
  const double span = t(n - 1) - t(0);
  ceres::Problem problem;
  auto* cost = new VelocityCost(t.data(), rows.data(), n, d, K);
  std::vector<double*> blocks;
  for (auto& b : p) blocks.push_back(b.data());
  problem.AddResidualBlock(cost, nullptr, blocks);
  for (double* b : blocks) {
    problem.SetParameterLowerBound(b, 1, o.min_duration);
    problem.SetParameterUpperBound(b, 1, std::max(2 * span, 2 * o.min_duration));
    problem.SetParameterLowerBound(b, 0, t(0) - std::max(2 * span, 2 * o.min_duration));
    problem.SetParameterUpperBound(b, 0, t(n - 1));
  }
  ceres::Solver::Summary summary;
  ceres::Solver::Options options = detail::solver_options(o.max_iterations);
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  ceres::Solve(options, &problem, &summary);
  Solved out;
  out.params = std::move(p);
  out.summary = detail::summarize(summary);
  out.rss = (model_velocity(t, out.params, d) - v).squaredNorm();
  return out;
}

// A new submovement where the residual speed peaks: T from the residual's width at half its
// height (a minimum-jerk speed profile is above half its peak for 0.538 T), displacement from
// the residual velocity at the peak (peak speed = 1.875 |D| / T).
std::vector<double> next_submovement(const Eigen::VectorXd& t, const Eigen::MatrixXd& residual,
                                     const SubmovementOptions& o) {
  const Eigen::VectorXd r = residual.rowwise().norm();
  Eigen::Index peak = 0;
  r.maxCoeff(&peak);
  Eigen::Index lo = peak, hi = peak;
  while (lo > 0 && r(lo - 1) >= 0.5 * r(peak)) --lo;
  while (hi < r.size() - 1 && r(hi + 1) >= 0.5 * r(peak)) ++hi;
  const double span = t(t.size() - 1) - t(0);
  const double T = std::clamp((t(hi) - t(lo)) / 0.538, o.min_duration, std::max(span, o.min_duration));
  std::vector<double> b = {t(peak) - T / 2, T};
  for (Eigen::Index c = 0; c < residual.cols(); ++c) b.push_back(residual(peak, c) * T / 1.875);
  return b;
}

}  // namespace

SubmovementFit fit_submovements(const Eigen::VectorXd& t, const Eigen::MatrixXd& v, const Movement& m,
                                const FitWindow& window, const SubmovementOptions& o, const MinimumJerkFit* seed) {
  o.validate();
  SubmovementFit fit;
  fit.index = m.index;
  const int d = static_cast<int>(v.cols());
  const auto [first, last] = detail::sample_range(t, std::max(window.start, m.onset_t - o.margin),
                                                  std::min(window.stop, m.offset_t + o.margin));
  const int n = static_cast<int>(last - first);
  if (n < 2 * (2 + d)) {
    fit.summary.message = "too few samples (" + std::to_string(n) + ") around the movement to fit";
    fit.rmse = std::numeric_limits<double>::quiet_NaN();
    return fit;
  }
  const Eigen::VectorXd ts = t.segment(first, n);
  const Eigen::MatrixXd vs = v.middleRows(first, n);
  // K = 1 starts from the minimum-jerk fit, or from the segmentation with the displacement
  // as the integral of the velocity.
  std::vector<double> one;
  if (seed && seed->summary.converged && std::isfinite(seed->T)) {
    one = {seed->t0, seed->T};
    for (int c = 0; c < d; ++c) one.push_back(seed->end(c) - seed->start(c));
  } else {
    const double phase = minimum_jerk_threshold_phase(0.05);
    const double T = std::max(m.duration / (1 - 2 * phase), o.min_duration);
    one = {m.onset_t - phase * T, T};
    Eigen::VectorXd displacement = Eigen::VectorXd::Zero(d);
    for (int i = 1; i < n; ++i) displacement += 0.5 * (ts(i) - ts(i - 1)) * (vs.row(i) + vs.row(i - 1)).transpose();
    for (int c = 0; c < d; ++c) one.push_back(displacement(c));
  }
  const double samples = static_cast<double>(n) * d;
  Params params = {one};
  std::vector<Solved> solved;
  size_t best = 0;
  for (int K = 1; K <= o.max_submovements; ++K) {
    if (K > 1) params.push_back(next_submovement(ts, vs - model_velocity(ts, solved.back().params, d), o));
    if (n * d <= K * (2 + d)) break;  // more parameters than data
    solved.push_back(solve(ts, vs, params, o));
    const Solved& s = solved.back();
    // BIC = n ln(RSS / n) + p ln n, p = K (2 + d) parameters.
    const double bic = samples * std::log(std::max(s.rss, 1e-300) / samples) + K * (2 + d) * std::log(samples);
    fit.bic.push_back(bic);
    if (bic < fit.bic[best]) best = solved.size() - 1;
    params = s.params;
  }
  const Solved& chosen = solved[best];
  for (const auto& b : chosen.params) {
    Submovement part;
    part.t0 = b[0];
    part.T = b[1];
    part.displacement = Eigen::Map<const Eigen::VectorXd>(b.data() + 2, d);
    fit.parts.push_back(part);
  }
  std::sort(fit.parts.begin(), fit.parts.end(), [](const Submovement& a, const Submovement& b) { return a.t0 < b.t0; });
  fit.rmse = std::sqrt(chosen.rss / n);
  fit.samples = n;
  fit.summary = chosen.summary;
  return fit;
}

Table submovements_table(const std::vector<SubmovementFit>& fits, int dims) {
  std::vector<int64_t> movement, part, count;
  std::vector<double> t0, T, bic;
  std::vector<std::vector<double>> displacement(static_cast<size_t>(dims));
  for (const auto& f : fits) {
    for (size_t k = 0; k < f.parts.size(); ++k) {
      movement.push_back(f.index);
      part.push_back(static_cast<int64_t>(k));
      count.push_back(static_cast<int64_t>(f.parts.size()));
      t0.push_back(f.parts[k].t0);
      T.push_back(f.parts[k].T);
      for (int c = 0; c < dims; ++c) displacement[static_cast<size_t>(c)].push_back(f.parts[k].displacement(c));
      bic.push_back(f.bic.empty() ? std::nan("") : f.bic[f.parts.size() - 1]);
    }
  }
  Table table;
  table.add("movement", movement);
  table.add("submovement", part);
  table.add("t0", t0);
  table.add("T", T);
  for (int c = 0; c < dims; ++c) table.add("displacement_" + detail::coordinate_name(c), displacement[static_cast<size_t>(c)]);
  table.add("K", count);
  table.add("bic", bic);
  return table;
}

}  // namespace motionkit
