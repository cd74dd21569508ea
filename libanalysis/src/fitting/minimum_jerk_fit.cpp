#include "motionkit/fitting/minimum_jerk_fit.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <algorithm>
#include <limits>
#include <memory>

#include "ceres_support.hpp"
#include "levenberg_marquardt.hpp"
#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "models/minimum_jerk_closed_form.hpp"
#include "motionkit/models/minimum_jerk.hpp"

namespace motionkit {

void MinimumJerkFitOptions::validate() const {
  if (!(margin >= 0) || !std::isfinite(margin)) throw OptionError("margin = " + format_number(margin) + ": must be ≥ 0 s");
  if (loss != "none" && loss != "huber" && loss != "cauchy" && loss != "soft_l1") {
    throw OptionError("loss = '" + loss + "': must be none, huber, cauchy or soft_l1");
  }
  if (!(loss_scale >= 0) || !std::isfinite(loss_scale)) {
    throw OptionError("loss-scale = " + format_number(loss_scale) + ": must be ≥ 0 (0 = automatic)");
  }
  if (max_iterations < 1) throw OptionError("max-iterations = " + std::to_string(max_iterations) + ": must be ≥ 1");
  if (!(min_r2 >= 0 && min_r2 < 1)) throw OptionError("min-r2 = " + format_number(min_r2) + ": must be in [0, 1)");
}

double minimum_jerk_threshold_phase(double fraction) {
  // Speed 30 τ²(1−τ)²/T over peak 1.875/T = fraction  ⇒  τ(1−τ) = sqrt(fraction · 1.875 / 30).
  const double q = std::sqrt(fraction * 1.875 / 30.0);
  return 0.5 * (1 - std::sqrt(std::max(0.0, 1 - 4 * q)));
}

namespace {

// Residuals x̂(t_i) − x_i for every sample and coordinate; x̂ = s + (e − s)(10τ³ − 15τ⁴ + 6τ⁵),
// τ = (t − t0)/T clamped to [0, 1] (the profile is C² there, so derivatives stay exact).
template <int D>
struct PositionResidual {
  const double* t;
  const double* x;  // row-major n × D
  int n;
  template <typename S>
  bool operator()(const S* t0, const S* T, const S* start, const S* end, S* r) const {
    for (int i = 0; i < n; ++i) {
      const S sigma = detail::minimum_jerk_shape(S((t[i] - t0[0]) / T[0]));
      for (int c = 0; c < D; ++c) r[i * D + c] = start[c] + (end[c] - start[c]) * sigma - x[i * D + c];
    }
    return true;
  }
};

// One sample's residual, for robust losses (Ceres applies a loss to a whole residual block).
template <int D>
struct SampleResidual {
  double t;
  const double* x;  // D
  template <typename S>
  bool operator()(const S* t0, const S* T, const S* start, const S* end, S* r) const {
    return PositionResidual<D>{&t, x, 1}(t0, T, start, end, r);
  }
};

// Residual statistics and standard errors of a fit from its plain residuals r (n × d) and, for
// the standard errors, JᵀJ at the solution: (JᵀJ)⁻¹ σ², σ² = SS_res / (n·d − p); NaN when JᵀJ
// is rank deficient (reciprocal condition < 1e-14, Ceres's DENSE_SVD rule).
void residual_statistics(MinimumJerkFit& fit, const Eigen::MatrixXd& data, const Eigen::MatrixXd& residuals,
                         const Eigen::MatrixXd* jtj) {
  const double n = static_cast<double>(data.rows());
  const double ss_res = residuals.squaredNorm();
  const Eigen::RowVectorXd mean = data.colwise().mean();
  const double ss_tot = (data.rowwise() - mean).squaredNorm();
  fit.rmse = std::sqrt(ss_res / n);
  fit.r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : std::numeric_limits<double>::quiet_NaN();
  fit.t0_se = fit.T_se = std::numeric_limits<double>::quiet_NaN();
  if (!jtj) return;
  const Eigen::Index p = jtj->rows();
  const double dof = static_cast<double>(data.size() - p);
  if (!(dof > 0)) return;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(*jtj);
  const Eigen::VectorXd values = eig.eigenvalues();
  if (!(values(0) > 1e-14 * values(p - 1))) return;
  const Eigen::MatrixXd covariance = eig.eigenvectors() * values.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  const double sigma2 = ss_res / dof;
  fit.t0_se = std::sqrt(covariance(0, 0) * sigma2);
  fit.T_se = std::sqrt(covariance(1, 1) * sigma2);
}

// The least-squares fit (no robust loss) on the internal Levenberg–Marquardt with the analytic
// Jacobian: θ = [t0, T, start (d), end (d)], r_ic = s_c + (e_c − s_c) σ(τ_i) − x_ic with
// σ = 10τ³ − 15τ⁴ + 6τ⁵ of τ = (t − t0)/T clamped to [0, 1]; ∂r/∂t0 = −(e_c − s_c) σ'/T,
// ∂r/∂T = −(e_c − s_c) σ' τ/T, ∂r/∂s_c = 1 − σ, ∂r/∂e_c = σ, σ' = 30τ²(1−τ)² (0 when clamped).
MinimumJerkFit solve_plain(const Eigen::VectorXd& t, const Eigen::MatrixXd& data, const MinimumJerkFit& guess,
                           const MinimumJerkFitOptions& o, const FitBounds& b) {
  const Eigen::Index n = t.size();
  const int d = static_cast<int>(data.cols()), p = 2 + 2 * d;
  Eigen::MatrixXd residuals(n, d);
  auto evaluate = [&](const Eigen::VectorXd& theta, Eigen::VectorXd* g, Eigen::MatrixXd* a) {
    const double t0 = theta(0), T = theta(1);
    const auto start = theta.segment(2, d), end = theta.segment(2 + d, d);
    if (g) g->setZero(), a->setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double tau = (t(i) - t0) / T;
      const double sigma = detail::minimum_jerk_shape(tau);
      const double rate = detail::minimum_jerk_shape_rate(tau);
      for (int c = 0; c < d; ++c) {
        const double span = end(c) - start(c);
        const double r = start(c) + span * sigma - data(i, c);
        residuals(i, c) = r;
        if (!g) continue;
        // The Jacobian row has four nonzeros, at θ indices 0 < 1 < 2 + c < 2 + d + c: its
        // outer product into the lower triangle of JᵀJ, entry by entry.
        const int index[4] = {0, 1, 2 + c, 2 + d + c};
        const double row[4] = {-span * rate / T, -span * rate * tau / T, 1 - sigma, sigma};
        for (int u = 0; u < 4; ++u) {
          (*g)(index[u]) += r * row[u];
          for (int v = 0; v <= u; ++v) (*a)(index[u], index[v]) += row[u] * row[v];
        }
      }
    }
    if (a) *a = a->selfadjointView<Eigen::Lower>();
    return 0.5 * residuals.squaredNorm();
  };
  detail::LmProblem problem(p, evaluate);
  problem.lower(0) = b.t0_min;
  problem.upper(0) = b.t0_max;
  problem.lower(1) = b.T_min;
  problem.upper(1) = b.T_max;
  Eigen::VectorXd theta(p);
  theta << guess.t0, guess.T, guess.start, guess.end;
  detail::LmOptions lm;
  lm.max_iterations = o.max_iterations;
  MinimumJerkFit fit;
  fit.index = guess.index;
  fit.summary = detail::levenberg_marquardt(problem, theta, lm);
  fit.t0 = theta(0);
  fit.T = theta(1);
  fit.start = theta.segment(2, d);
  fit.end = theta.segment(2 + d, d);
  fit.samples = static_cast<int>(n);
  // The residuals at the solution, and JᵀJ for the standard errors.
  Eigen::VectorXd g(p);
  Eigen::MatrixXd a(p, p);
  if (o.standard_errors) evaluate(theta, &g, &a);
  else evaluate(theta, nullptr, nullptr);
  residual_statistics(fit, data, residuals, o.standard_errors ? &a : nullptr);
  return fit;
}

template <int D>
MinimumJerkFit solve(const Eigen::VectorXd& t, const Eigen::MatrixXd& data, const MinimumJerkFit& guess,
                     const MinimumJerkFitOptions& o, double loss_scale, const FitBounds& b) {
  const int n = static_cast<int>(t.size());
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> x = data;
  double t0 = guess.t0, T = guess.T;
  Eigen::Matrix<double, D, 1> start = guess.start, end = guess.end;
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  std::vector<std::unique_ptr<ceres::CostFunction>> owned;
  // All samples in one block without a loss (fast); one block per sample with one.
  ceres::AutoDiffCostFunction<PositionResidual<D>, ceres::DYNAMIC, 1, 1, D, D> all(
      new PositionResidual<D>{t.data(), x.data(), n}, n * D);
  if (o.loss == "none") {
    problem.AddResidualBlock(&all, nullptr, &t0, &T, start.data(), end.data());
  } else {
    for (int i = 0; i < n; ++i) {
      owned.emplace_back(new ceres::AutoDiffCostFunction<SampleResidual<D>, D, 1, 1, D, D>(
          new SampleResidual<D>{t(i), x.data() + i * D}));
      problem.AddResidualBlock(owned.back().get(), detail::make_loss(o.loss, loss_scale), &t0, &T, start.data(), end.data());
    }
  }
  problem.SetParameterLowerBound(&T, 0, b.T_min);
  problem.SetParameterUpperBound(&T, 0, b.T_max);
  problem.SetParameterLowerBound(&t0, 0, b.t0_min);
  problem.SetParameterUpperBound(&t0, 0, b.t0_max);
  ceres::Solver::Summary summary;
  ceres::Solve(detail::solver_options(o.max_iterations), &problem, &summary);

  MinimumJerkFit fit;
  fit.index = guess.index;
  fit.t0 = t0;
  fit.T = T;
  fit.start = start;
  fit.end = end;
  fit.samples = n;
  fit.summary = detail::summarize(summary);
  // Residual statistics from the plain residuals.
  Eigen::Matrix<double, Eigen::Dynamic, D, D == 1 ? Eigen::ColMajor : Eigen::RowMajor> r(n, D);
  const double* blocks[] = {&t0, &T, start.data(), end.data()};
  all.Evaluate(blocks, r.data(), nullptr);
  residual_statistics(fit, data, r, nullptr);
  const double ss_res = r.squaredNorm();
  // Standard errors: (JᵀJ)⁻¹ scaled by the residual variance σ² = SS_res / (n·d − p), with
  // the robust loss's own weighting.
  const int dof = n * D - (2 + 2 * D);
  if (dof > 0 && o.standard_errors) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> wanted = {{&t0, &t0}, {&T, &T}};
    if (covariance.Compute(wanted, &problem)) {
      double c_t0 = 0, c_T = 0;
      covariance.GetCovarianceBlock(&t0, &t0, &c_t0);
      covariance.GetCovarianceBlock(&T, &T, &c_T);
      const double sigma2 = ss_res / dof;
      if (c_t0 > 0) fit.t0_se = std::sqrt(c_t0 * sigma2);
      if (c_T > 0) fit.T_se = std::sqrt(c_T * sigma2);
    }
  }
  return fit;
}

}  // namespace

MinimumJerkFit fit_minimum_jerk(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, const Movement& m,
                                const FitWindow& window, const MinimumJerkFitOptions& o) {
  o.validate();
  detail::check_rows("fit_minimum_jerk", "t", t.size(), "x", x.rows());
  const int d = static_cast<int>(x.cols());
  if (d < 1 || d > 3) throw InputError("minimum-jerk fit: " + std::to_string(d) + " coordinates; 1 to 3 supported");
  MinimumJerkFit guess;
  guess.index = m.index;
  const auto [first, last] = detail::sample_range(t, std::max(window.start, m.onset_t - o.margin),
                                                  std::min(window.stop, m.offset_t + o.margin));
  const Eigen::Index n = last - first;
  if (n < 2 * (2 + 2 * d) || !(m.offset_t > m.onset_t)) {
    guess.summary.message = m.offset_t > m.onset_t
                                ? "too few samples (" + std::to_string(n) + ") around the movement to fit"
                                : std::string("the movement has no duration (offset ≤ onset)");
    guess.start = guess.end = Eigen::VectorXd::Constant(d, std::numeric_limits<double>::quiet_NaN());
    guess.t0 = guess.T = guess.t0_se = guess.T_se = guess.rmse = guess.r2 = std::numeric_limits<double>::quiet_NaN();
    guess.reason = "not fitted: " + guess.summary.message;
    return guess;
  }
  FitBounds b = fit_bounds(m);
  const Eigen::VectorXd ts = t.segment(first, n);
  const Eigen::MatrixXd xs = x.middleRows(first, n);
  // Initial guess: the segmentation's threshold crossings sit at τ = phase and 1 − phase of a
  // minimum-jerk profile (5% of peak speed → τ ≈ 0.059).
  const double phase = minimum_jerk_threshold_phase(0.05);
  // No duration shorter than two sample steps.
  b.T_min = std::max(b.T_min, 2 * (ts(n - 1) - ts(0)) / static_cast<double>(n - 1));
  b.T_max = std::max(b.T_max, 2 * b.T_min);
  guess.T = std::clamp((m.offset_t - m.onset_t) / (1 - 2 * phase), b.T_min, b.T_max);
  guess.t0 = std::clamp(m.onset_t - phase * guess.T, b.t0_min, b.t0_max);
  guess.start = xs.row(0).transpose();
  guess.end = xs.row(n - 1).transpose();
  auto run = [&](const MinimumJerkFit& start, const MinimumJerkFitOptions& options, double scale) {
    if (options.loss == "none") return solve_plain(ts, xs, start, options, b);
    switch (d) {
      case 1: return solve<1>(ts, xs, start, options, scale, b);
      case 2: return solve<2>(ts, xs, start, options, scale, b);
      default: return solve<3>(ts, xs, start, options, scale, b);
    }
  };
  // Valid: converged, t0 and T inside their bounds and at neither end, the amplitude within
  // fit_bounds, r² at least min_r2.
  auto judged = [&](MinimumJerkFit fit) {
    const double L = (fit.end - fit.start).norm();
    fit.reason = fit_invalid_reason(fit.summary,
                                    {{"t0", fit.t0, b.t0_min, b.t0_max}, {"T", fit.T, b.T_min, b.T_max},
                                     {"L", L, b.L_min, b.L_max}},
                                    fit.r2, o.min_r2);
    fit.valid = fit.reason.empty();
    return fit;
  };
  if (o.loss == "none" || o.loss_scale > 0) return judged(run(guess, o, o.loss_scale));
  // Automatic loss scale: twice the robust SD (1.4826 × median) of the per-sample residual
  // norms of a plain least-squares fit, which also starts the robust one.
  MinimumJerkFitOptions plain = o;
  plain.loss = "none";
  const MinimumJerkFit first_pass = run(guess, plain, 0);
  const MinimumJerkReach fitted{first_pass.start, first_pass.end, first_pass.t0, first_pass.T};
  Eigen::VectorXd norms = (evaluate(fitted, ts, 0) - xs).rowwise().norm();
  std::nth_element(norms.data(), norms.data() + n / 2, norms.data() + n);
  return judged(run(first_pass, o, std::max(2 * 1.4826 * norms(n / 2), 1e-12)));
}

Table minimum_jerk_table(const std::vector<MinimumJerkFit>& fits, int dims) {
  using F = MinimumJerkFit;
  Table t;
  t.add_column("index", fits, [](const F& f) { return f.index; });
  t.add_column("t0", fits, [](const F& f) { return f.t0; });
  t.add_column("T", fits, [](const F& f) { return f.T; });
  t.add_column("t0_se", fits, [](const F& f) { return f.t0_se; });
  t.add_column("T_se", fits, [](const F& f) { return f.T_se; });
  for (const char* which : {"start", "end"}) {
    for (int c = 0; c < dims; ++c) {
      t.add_column(std::string(which) + "_" + detail::coordinate_name(c), fits, [&](const F& f) {
        const Eigen::VectorXd& v = which[0] == 's' ? f.start : f.end;
        return c < v.size() ? v(c) : std::numeric_limits<double>::quiet_NaN();
      });
    }
  }
  t.add_column("rmse", fits, [](const F& f) { return f.rmse; });
  t.add_column("r2", fits, [](const F& f) { return f.r2; });
  add_fit_columns(t, fits);
  return t;
}

}  // namespace motionkit
