#include "motionkit/fitting/submovements.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "ceres_support.hpp"
#include "levenberg_marquardt.hpp"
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

// The decomposition's residuals r_ic = Σ_k D_kc u_k(t_i) − v_ic over parameters θ, block k =
// [t0_k, T_k, D_k (d)], and its normal equations for the Levenberg–Marquardt solver. With
// τ = (t − t0)/T and f(τ) = 30 τ²(1−τ)² on (0, 1), 0 outside, u = f(τ)/T and
//   ∂u/∂t0 = −f'(τ)/T²,  ∂u/∂T = −(τ f'(τ) + f(τ))/T²,  f' = 60 τ(1−τ)(1−2τ);
// ∂r_ic/∂t0_k = D_kc ∂u_k/∂t0, ∂r_ic/∂T_k = D_kc ∂u_k/∂T, ∂r_ic/∂D_kc = u_k. So JᵀJ needs only,
// for each pair of overlapping supports, the 9 sums of products of (∂u/∂t0, ∂u/∂T, u).
class SubmovementModel {
 public:
  SubmovementModel(const Eigen::VectorXd& t, const Eigen::MatrixXd& v, int K) : t_(t), v_(v), K_(K), parts_(static_cast<size_t>(K)) {}

  // ½ |r|² and, with g and a, the normal equations (LmProblem::Evaluate).
  double cost(const Eigen::VectorXd& theta, Eigen::VectorXd* gradient, Eigen::MatrixXd* jtj) {
    evaluate(theta, gradient != nullptr);
    if (!gradient) return 0.5 * residual_.squaredNorm();
    Eigen::VectorXd& g = *gradient;
    Eigen::MatrixXd& a = *jtj;
    const int d = static_cast<int>(v_.cols()), width = 2 + d;
    g.setZero();
    a.setZero();
    for (int k = 0; k < K_; ++k) {
      const Part& pk = parts_[static_cast<size_t>(k)];
      const auto dk = theta.segment(k * width + 2, d);
      const auto r = residual_.middleRows(pk.first, pk.u.size());
      const Eigen::VectorXd along = r * dk;  // r_i · D_k per sample of the support
      g(k * width) = pk.dt0.dot(along);
      g(k * width + 1) = pk.dT.dot(along);
      g.segment(k * width + 2, d) = r.transpose() * pk.u;
      for (int l = k; l < K_; ++l) {
        const Part& pl = parts_[static_cast<size_t>(l)];
        const Eigen::Index lo = std::max(pk.first, pl.first), hi = std::min(pk.first + pk.u.size(), pl.first + pl.u.size());
        if (hi <= lo) continue;
        // s(x, y) = Σ x_k y_l over the overlap, x, y ∈ {∂u/∂t0, ∂u/∂T, u}.
        const Eigen::Index m = hi - lo, ok = lo - pk.first, ol = lo - pl.first;
        const Eigen::VectorXd* xk[3] = {&pk.dt0, &pk.dT, &pk.u};
        const Eigen::VectorXd* xl[3] = {&pl.dt0, &pl.dT, &pl.u};
        double sum[3][3];
        for (int x = 0; x < 3; ++x) {
          for (int y = 0; y < 3; ++y) sum[x][y] = xk[x]->segment(ok, m).dot(xl[y]->segment(ol, m));
        }
        const auto dl = theta.segment(l * width + 2, d);
        const double dd = dk.dot(dl);
        Eigen::MatrixXd block = Eigen::MatrixXd::Zero(width, width);
        for (int x = 0; x < 2; ++x) {
          for (int y = 0; y < 2; ++y) block(x, y) = dd * sum[x][y];
          for (int c = 0; c < d; ++c) {
            block(x, 2 + c) = dk(c) * sum[x][2];
            block(2 + c, x) = dl(c) * sum[2][x];
          }
        }
        for (int c = 0; c < d; ++c) block(2 + c, 2 + c) = sum[2][2];
        a.block(k * width, l * width, width, width) = block;
        if (l != k) a.block(l * width, k * width, width, width) = block.transpose();
      }
    }
    return 0.5 * residual_.squaredNorm();
  }

 private:
  struct Part {
    Eigen::Index first = 0;      // first sample of the support
    Eigen::VectorXd u, dt0, dT;  // over the support
  };

  void evaluate(const Eigen::VectorXd& theta, bool derivatives) {
    const Eigen::Index n = t_.size();
    const int d = static_cast<int>(v_.cols()), width = 2 + d;
    residual_ = -v_;
    for (int k = 0; k < K_; ++k) {
      const double t0 = theta(k * width), T = theta(k * width + 1);
      Part& part = parts_[static_cast<size_t>(k)];
      const auto first = std::upper_bound(t_.data(), t_.data() + n, t0) - t_.data();
      const auto last = std::lower_bound(t_.data(), t_.data() + n, t0 + T) - t_.data();
      part.first = first;
      const Eigen::Index m = std::max<Eigen::Index>(0, last - first);
      part.u.resize(m);
      if (derivatives) {
        part.dt0.resize(m);
        part.dT.resize(m);
      }
      const double inv_T = 1.0 / T, inv_T2 = inv_T * inv_T;
      for (Eigen::Index j = 0; j < m; ++j) {
        const double tau = (t_(first + j) - t0) * inv_T;
        const bool inside = tau > 0.0 && tau < 1.0;
        const double q = tau * (1.0 - tau);
        const double f = inside ? 30.0 * q * q : 0.0, df = inside ? 60.0 * q * (1.0 - 2.0 * tau) : 0.0;
        part.u(j) = f * inv_T;
        if (derivatives) {
          part.dt0(j) = -df * inv_T2;
          part.dT(j) = -(tau * df + f) * inv_T2;
        }
      }
      for (int c = 0; c < d; ++c) residual_.col(c).segment(first, m) += theta(k * width + 2 + c) * part.u;
    }
  }

  const Eigen::VectorXd& t_;
  const Eigen::MatrixXd& v_;
  int K_;
  std::vector<Part> parts_;
  Eigen::MatrixXd residual_;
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
  const Eigen::Index n = t.size();
  const int d = static_cast<int>(v.cols()), K = static_cast<int>(p.size()), width = 2 + d;
  const double span = t(n - 1) - t(0), reach = std::max(2 * span, 2 * o.min_duration);
  SubmovementModel model(t, v, K);
  detail::LmProblem problem(K * width, [&](const Eigen::VectorXd& x, Eigen::VectorXd* g, Eigen::MatrixXd* a) {
    return model.cost(x, g, a);
  });
  Eigen::VectorXd theta(K * width);
  for (int k = 0; k < K; ++k) {
    for (int j = 0; j < width; ++j) theta(k * width + j) = p[static_cast<size_t>(k)][static_cast<size_t>(j)];
    problem.lower(k * width) = t(0) - reach;  // t0
    problem.upper(k * width) = t(n - 1);
    problem.lower(k * width + 1) = o.min_duration;  // T
    problem.upper(k * width + 1) = reach;
  }
  detail::LmOptions lm;
  lm.max_iterations = o.max_iterations;
  Solved out;
  out.summary = detail::levenberg_marquardt(problem, theta, lm);
  for (int k = 0; k < K; ++k) {
    for (int j = 0; j < width; ++j) p[static_cast<size_t>(k)][static_cast<size_t>(j)] = theta(k * width + j);
  }
  out.params = std::move(p);
  out.rss = 2 * model.cost(theta, nullptr, nullptr);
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
