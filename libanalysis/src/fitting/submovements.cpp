#include "motionkit/fitting/submovements.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "ceres_support.hpp"
#include "levenberg_marquardt.hpp"
#include "core/shapes.hpp"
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
  if (!(min_fraction >= 0 && min_fraction < 1)) {
    throw OptionError("min-submovement-fraction = " + format_number(min_fraction) + ": must be in [0, 1)");
  }
  if (!(noise_sd >= 0) || !std::isfinite(noise_sd)) {
    throw OptionError("submovement noise-sd = " + format_number(noise_sd) + ": must be ≥ 0 (0 = estimate)");
  }
  if (!(noise_floor > 0 && noise_floor <= 0.01)) {
    throw OptionError("submovement noise-floor = " + format_number(noise_floor) + ": must be in (0, 0.01]");
  }
  if (max_iterations < 1) throw OptionError("max-iterations = " + std::to_string(max_iterations) + ": must be ≥ 1");
}

namespace {

// s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on (0, 1), 0 before, 1 after; ds/dτ = 30 τ²(1 − τ)² (formulas.md §2).
inline void shape(double tau, double& s, double& ds) {
  if (tau <= 0.0) {
    s = ds = 0.0;
  } else if (tau >= 1.0) {
    s = 1.0;
    ds = 0.0;
  } else {
    const double q = tau * (1.0 - tau);
    s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
    ds = 30.0 * q * q;
  }
}

struct Timing {
  double t0 = 0.0, T = 0.0;  // s
};

// Parameters θ = [x0 (d) | t0_k, T_k, D_k (d) for each k]: width 2 + d per submovement.
struct Layout {
  int d = 1, K = 1;
  int width() const { return 2 + d; }
  int size() const { return d + K * width(); }
  int base(int k) const { return d + k * width(); }
};

// The residuals r_ic = x0_c + Σ_k D_kc s_k(t_i) − x_ic and the normal equations for the
// Levenberg–Marquardt solver. With τ = (t − t0)/T and the features per sample
//   a_k = s(τ_k),  b_k = ∂s_k/∂t0 = −s'(τ_k)/T_k,  c_k = ∂s_k/∂T = −τ_k s'(τ_k)/T_k,
// the Jacobian is ∂r_ic/∂x0_c = 1, ∂r_ic/∂t0_k = D_kc b_k, ∂r_ic/∂T_k = D_kc c_k,
// ∂r_ic/∂D_kc = a_k, so JᵀJ and Jᵀr follow from G = FᵀF and H = FᵀR with F = [1, a, b, c]
// (n × (1 + 3K)) and R the residuals (n × d). a_k is zero before submovement k's support
// [first_k, last_k) and one after it, b_k and c_k are zero outside it: each entry of G and H
// is a dot product over the samples where both of its features can be non-zero.
class PositionModel {
 public:
  PositionModel(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, int K)
      : t_(t), x_(x), layout_{static_cast<int>(x.cols()), K}, first_(static_cast<size_t>(K)), last_(static_cast<size_t>(K)) {}

  double operator()(const Eigen::VectorXd& theta, Eigen::VectorXd* gradient, Eigen::MatrixXd* jtj) {
    const Eigen::Index n = t_.size();
    const int d = layout_.d, K = layout_.K, m = 1 + 3 * K;
    features_.resize(n, m);
    features_.col(0).setOnes();
    residual_ = -x_;
    residual_.rowwise() += theta.head(d).transpose();
    for (int k = 0; k < K; ++k) {
      const int b = layout_.base(k);
      const double t0 = theta(b), T = theta(b + 1), inv_T = 1.0 / T;
      const Eigen::Index first = std::upper_bound(t_.data(), t_.data() + n, t0) - t_.data();
      const Eigen::Index last = std::max(first, static_cast<Eigen::Index>(std::lower_bound(t_.data(), t_.data() + n, t0 + T) - t_.data()));
      first_[static_cast<size_t>(k)] = first;
      last_[static_cast<size_t>(k)] = last;
      auto a = features_.col(1 + 3 * k);
      a.head(first).setZero();
      a.tail(n - last).setOnes();
      for (Eigen::Index i = first; i < last; ++i) {
        const double tau = (t_(i) - t0) * inv_T;
        double s, ds;
        shape(tau, s, ds);
        a(i) = s;
        features_(i, 2 + 3 * k) = -ds * inv_T;
        features_(i, 3 + 3 * k) = -tau * ds * inv_T;
      }
      for (int c = 0; c < d; ++c) residual_.col(c).tail(n - first) += theta(b + 2 + c) * a.tail(n - first);
    }
    const double cost = 0.5 * residual_.squaredNorm();
    if (!gradient) return cost;
    // Each feature's sample range [lo, hi): the constant [0, n), a_k [first_k, n), b_k and c_k
    // [first_k, last_k).
    lo_.resize(m);
    hi_.resize(m);
    lo_[0] = 0;
    hi_[0] = n;
    for (int k = 0; k < K; ++k) {
      lo_[1 + 3 * k] = lo_[2 + 3 * k] = lo_[3 + 3 * k] = first_[static_cast<size_t>(k)];
      hi_[1 + 3 * k] = n;
      hi_[2 + 3 * k] = hi_[3 + 3 * k] = last_[static_cast<size_t>(k)];
    }
    G_.resize(m, m);
    H_.resize(m, d);
    for (int p = 0; p < m; ++p) {
      for (int q = p; q < m; ++q) {
        const Eigen::Index from = std::max(lo_[p], lo_[q]), to = std::min(hi_[p], hi_[q]);
        G_(p, q) = G_(q, p) = to > from ? features_.col(p).segment(from, to - from).dot(features_.col(q).segment(from, to - from)) : 0.0;
      }
      for (int c = 0; c < d; ++c) {
        H_(p, c) = hi_[p] > lo_[p] ? features_.col(p).segment(lo_[p], hi_[p] - lo_[p]).dot(residual_.col(c).segment(lo_[p], hi_[p] - lo_[p])) : 0.0;
      }
    }
    const Eigen::MatrixXd& G = G_;
    const Eigen::MatrixXd& H = H_;
    Eigen::VectorXd& g = *gradient;
    Eigen::MatrixXd& a = *jtj;
    g.setZero();
    a.setZero();
    for (int c = 0; c < d; ++c) {
      g(c) = H(0, c);
      a(c, c) = G(0, 0);
    }
    for (int k = 0; k < K; ++k) {
      const int bk = layout_.base(k), fa = 1 + 3 * k, fb = fa + 1, fc = fa + 2;
      const Eigen::VectorXd Dk = theta.segment(bk + 2, d);
      g(bk) = H.row(fb).dot(Dk);
      g(bk + 1) = H.row(fc).dot(Dk);
      for (int c = 0; c < d; ++c) {
        g(bk + 2 + c) = H(fa, c);
        a(c, bk) = Dk(c) * G(0, fb);
        a(c, bk + 1) = Dk(c) * G(0, fc);
        a(c, bk + 2 + c) = G(0, fa);
      }
      for (int l = k; l < K; ++l) {
        const int bl = layout_.base(l), ga = 1 + 3 * l, gb = ga + 1, gc = ga + 2;
        const Eigen::VectorXd Dl = theta.segment(bl + 2, d);
        const double dd = Dk.dot(Dl);
        a(bk, bl) = dd * G(fb, gb);
        a(bk, bl + 1) = dd * G(fb, gc);
        a(bk + 1, bl) = dd * G(fc, gb);
        a(bk + 1, bl + 1) = dd * G(fc, gc);
        for (int c = 0; c < d; ++c) {
          a(bk, bl + 2 + c) = Dk(c) * G(fb, ga);
          a(bk + 1, bl + 2 + c) = Dk(c) * G(fc, ga);
          a(bk + 2 + c, bl + 2 + c) = G(fa, ga);
          if (l != k) {
            a(bk + 2 + c, bl) = Dl(c) * G(fa, gb);
            a(bk + 2 + c, bl + 1) = Dl(c) * G(fa, gc);
          }
        }
      }
    }
    a.triangularView<Eigen::StrictlyLower>() = a.transpose();
    return cost;
  }

 private:
  const Eigen::VectorXd& t_;
  const Eigen::MatrixXd& x_;
  Layout layout_;
  std::vector<Eigen::Index> first_, last_, lo_, hi_;
  Eigen::MatrixXd features_, residual_, G_, H_;
};

// The shapes s_k(t_i) of the given timings with a leading column of ones: n × (1 + K).
Eigen::MatrixXd shapes(const Eigen::VectorXd& t, const std::vector<Timing>& timings) {
  Eigen::MatrixXd B(t.size(), 1 + static_cast<Eigen::Index>(timings.size()));
  B.col(0).setOnes();
  for (size_t k = 0; k < timings.size(); ++k) {
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      double s, ds;
      shape((t(i) - timings[k].t0) / timings[k].T, s, ds);
      B(i, 1 + static_cast<Eigen::Index>(k)) = s;
    }
  }
  return B;
}

struct Candidate {
  Eigen::VectorXd theta;
  double rss = std::numeric_limits<double>::infinity();
  FitSummary summary;
};

// θ for the given timings with x0 and the displacements by linear least squares (the model is
// linear in them): every start of the nonlinear fit is the best one for its timings.
Eigen::VectorXd linear_start(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, const std::vector<Timing>& timings) {
  const Layout layout{static_cast<int>(x.cols()), static_cast<int>(timings.size())};
  const Eigen::MatrixXd C = shapes(t, timings).colPivHouseholderQr().solve(x);  // (1 + K) × d
  Eigen::VectorXd theta(layout.size());
  theta.head(layout.d) = C.row(0).transpose();
  for (int k = 0; k < layout.K; ++k) {
    theta(layout.base(k)) = timings[static_cast<size_t>(k)].t0;
    theta(layout.base(k) + 1) = timings[static_cast<size_t>(k)].T;
    theta.segment(layout.base(k) + 2, layout.d) = C.row(1 + k).transpose();
  }
  return theta;
}

std::vector<Timing> timings_of(const Eigen::VectorXd& theta, const Layout& layout) {
  std::vector<Timing> out;
  for (int k = 0; k < layout.K; ++k) out.push_back({theta(layout.base(k)), theta(layout.base(k) + 1)});
  return out;
}

// Bounds of every submovement: T_k in [min_duration, 2 × span], t0_k from one span before the
// data to their end (a submovement must reach into the data).
struct Bounds {
  double t0_lo, t0_hi, T_lo, T_hi;
};

Candidate solve(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, Eigen::VectorXd theta, const Bounds& bounds,
                int max_iterations) {
  const Layout layout{static_cast<int>(x.cols()), static_cast<int>((theta.size() - x.cols()) / (2 + x.cols()))};
  PositionModel model(t, x, layout.K);
  detail::LmProblem problem(layout.size(), [&](const Eigen::VectorXd& p, Eigen::VectorXd* g, Eigen::MatrixXd* a) {
    return model(p, g, a);
  });
  for (int k = 0; k < layout.K; ++k) {
    problem.lower(layout.base(k)) = bounds.t0_lo;
    problem.upper(layout.base(k)) = bounds.t0_hi;
    problem.lower(layout.base(k) + 1) = bounds.T_lo;
    problem.upper(layout.base(k) + 1) = bounds.T_hi;
  }
  detail::LmOptions lm;
  lm.max_iterations = max_iterations;
  // The criterion needs RSS to a small fraction of σ², i.e. ≈ 1/n of RSS: 1e-7 is ample.
  lm.function_tolerance = 1e-7;
  lm.parameter_tolerance = 1e-8;
  Candidate out;
  out.summary = detail::levenberg_marquardt(problem, theta, lm);
  out.rss = 2 * model(theta, nullptr, nullptr);
  out.theta = std::move(theta);
  return out;
}

// Where a further submovement would explain most of the residual of the current fit: a grid
// of timings (durations 0.2–0.9 × the movement's duration, onsets every eighth of the duration
// across the data), each scored by the drop in RSS when its shape joins the linear part of the
// model (x0 and every D re-solved with the current timings held). With B the current shapes,
// s the candidate's and r the residual: drop = |s̃ᵀ r|² / s̃ᵀs̃, s̃ = s − B (BᵀB)⁻¹ Bᵀ s.
// Returns the `count` best timings that differ from each other (onsets ≥ 0.05 s or durations
// ≥ 30% apart), best first.
std::vector<Timing> best_new_timings(const Eigen::VectorXd& t, const Eigen::MatrixXd& residual,
                                     const std::vector<Timing>& timings, double duration, const Bounds& bounds,
                                     size_t count) {
  const Eigen::MatrixXd B = shapes(t, timings);
  const Eigen::LDLT<Eigen::MatrixXd> btb(B.transpose() * B);
  const Eigen::MatrixXd btr = B.transpose() * residual;
  std::vector<std::pair<double, Timing>> scored;
  Eigen::VectorXd s(t.size());
  for (const double fraction : {0.2, 0.3, 0.45, 0.65, 0.9}) {
    const double T = std::clamp(fraction * duration, 2 * bounds.T_lo, bounds.T_hi);
    for (double t0 = t(0) - 0.5 * T; t0 < t(t.size() - 1) - 0.25 * T; t0 += T / 8) {
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        double ds;
        shape((t(i) - t0) / T, s(i), ds);
      }
      const Eigen::VectorXd bts = B.transpose() * s;
      const Eigen::VectorXd solved = btb.solve(bts);
      const double norm = s.squaredNorm() - bts.dot(solved);
      if (!(norm > 1e-9 * s.squaredNorm())) continue;
      const Eigen::RowVectorXd projection = s.transpose() * residual - solved.transpose() * btr;
      scored.push_back({projection.squaredNorm() / norm, Timing{t0, T}});
    }
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Timing> out;
  for (const auto& [drop, timing] : scored) {
    if (out.size() == count) break;
    // `timing` captured by name: clang 14 cannot capture a structured binding implicitly.
    const bool distinct = std::all_of(out.begin(), out.end(), [&, &timing = timing](const Timing& o) {
      return std::abs(o.t0 - timing.t0) >= 0.05 || std::abs(o.T - timing.T) >= 0.3 * std::max(o.T, timing.T);
    });
    if (distinct) out.push_back(timing);
  }
  if (out.empty()) out.push_back({t(0), std::clamp(duration, 2 * bounds.T_lo, bounds.T_hi)});
  return out;
}

// Third differences of white noise of SD σ have variance 20 σ²; the median absolute deviation
// keeps the movement itself (and outliers) out. RMS over coordinates; 0 with fewer than 8 samples.
double difference_noise_sd(const Eigen::MatrixXd& x) {
  const Eigen::Index n = x.rows();
  if (n < 8) return 0.0;
  double sum = 0.0;
  std::vector<double> e(static_cast<size_t>(n - 3));
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    for (Eigen::Index i = 0; i + 3 < n; ++i) {
      e[static_cast<size_t>(i)] = x(i + 3, c) - 3 * x(i + 2, c) + 3 * x(i + 1, c) - x(i, c);
    }
    auto middle = e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2);
    std::nth_element(e.begin(), middle, e.end());
    const double med = *middle;
    for (double& v : e) v = std::abs(v - med);
    std::nth_element(e.begin(), middle, e.end());
    const double sd = 1.4826 * *middle / std::sqrt(20.0);
    sum += sd * sd;
  }
  return std::sqrt(sum / static_cast<double>(x.cols()));
}

// Largest Σ_k |D_k| of an admissible decomposition, in units of the movement's path length.
constexpr double kMaxTravel = 1.5;

// θ with K − 1 submovements when two of the K have the same timing (onsets and durations within
// 1e-3 × the data's span): their displacements summed into one. nullopt when none do.
std::optional<Eigen::VectorXd> merge_duplicates(const Eigen::VectorXd& theta, const Layout& layout, double span) {
  for (int k = 0; k < layout.K; ++k) {
    for (int l = k + 1; l < layout.K; ++l) {
      const int bk = layout.base(k), bl = layout.base(l);
      if (std::abs(theta(bk) - theta(bl)) > 1e-3 * span || std::abs(theta(bk + 1) - theta(bl + 1)) > 1e-3 * span) continue;
      const Layout fewer{layout.d, layout.K - 1};
      Eigen::VectorXd out(fewer.size());
      out.head(layout.d) = theta.head(layout.d);
      int j = 0;
      for (int m = 0; m < layout.K; ++m) {
        if (m == l) continue;
        out.segment(fewer.base(j), layout.width()) = theta.segment(layout.base(m), layout.width());
        if (m == k) out.segment(fewer.base(j) + 2, layout.d) += theta.segment(bl + 2, layout.d);
        ++j;
      }
      return out;
    }
  }
  return std::nullopt;
}

}  // namespace

SubmovementFit fit_submovements(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, const Movement& m,
                                const FitWindow& window, const SubmovementOptions& o, const MinimumJerkFit* seed) {
  o.validate();
  detail::check_rows("fit_submovements", "t", t.size(), "x", x.rows());
  detail::check_coordinates("fit_submovements", "x", x.cols(), 1, 3);
  SubmovementFit fit;
  fit.index = m.index;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  fit.rmse = fit.noise_sd = fit.reduced_chi2 = nan;
  const int d = static_cast<int>(x.cols());
  const auto [first, last] = detail::sample_range(t, std::max(window.start, m.onset_t - o.margin),
                                                  std::min(window.stop, m.offset_t + o.margin));
  const int n = static_cast<int>(last - first);
  fit.samples = n;
  if (n < 2 * (2 * d + 2)) {
    fit.summary.message = "too few samples (" + std::to_string(n) + ") around the movement to fit";
    fit.reason = "not fitted: " + fit.summary.message;
    fit.stopped_by = "samples";
    return fit;
  }
  const Eigen::VectorXd ts = t.segment(first, n);
  // The fit works on (x − x_first) / A, A the movement's path length (else the window's largest
  // excursion from its first sample), so that no tolerance or bound of the solver depends on the
  // position unit or origin: the chosen K is the same in mm and in m.
  const Eigen::RowVectorXd origin = x.row(first);
  double A = std::isfinite(m.path_length) && m.path_length > 0 ? m.path_length : 0.0;
  if (!(A > 0)) A = (x.middleRows(first, n).rowwise() - origin).rowwise().norm().maxCoeff();
  if (!(A > 0)) A = 1.0;  // constant data: one submovement of zero size
  const Eigen::MatrixXd xs = (x.middleRows(first, n).rowwise() - origin) / A;
  fit.noise_sd = std::max(o.noise_sd > 0 ? o.noise_sd : A * difference_noise_sd(xs), o.noise_floor * A);
  const double sigma = fit.noise_sd / A;

  const double span = ts(n - 1) - ts(0);
  const Bounds bounds{ts(0) - span, ts(n - 1), o.min_duration, std::max(2 * span, 2 * o.min_duration)};
  const double duration = std::max(m.duration(), 4 * o.min_duration);
  // K = 1 starts from the minimum-jerk fit, or from the segmentation's threshold crossings.
  Timing one;
  if (seed && seed->summary.converged && std::isfinite(seed->T) && std::isfinite(seed->t0)) {
    one = {seed->t0, seed->T};
  } else {
    const double phase = minimum_jerk_threshold_phase(0.05);
    one.T = std::max(m.duration() / (1 - 2 * phase), o.min_duration);
    one.t0 = m.onset_t - phase * one.T;
  }
  one.T = std::clamp(one.T, bounds.T_lo, bounds.T_hi);
  one.t0 = std::clamp(one.t0, bounds.t0_lo, bounds.t0_hi);

  const double observations = static_cast<double>(n) * d;
  auto bic = [&](const Candidate& c, int K) {
    return c.rss / (sigma * sigma) + (d + K * (2.0 + d)) * std::log(observations);
  };
  auto at_bound = [&](const Eigen::VectorXd& theta, const Layout& layout) {
    const double tolerance = 1e-7 * std::max(span, 1e-3);
    for (int k = 0; k < layout.K; ++k) {
      const double t0 = theta(layout.base(k)), T = theta(layout.base(k) + 1);
      if (t0 - bounds.t0_lo <= tolerance || bounds.t0_hi - t0 <= tolerance) return true;
      if (T - bounds.T_lo <= tolerance || bounds.T_hi - T <= tolerance) return true;
    }
    return false;
  };
  // Why a decomposition with more than one submovement is not admissible ("" when it is): a
  // submovement smaller than min_fraction of the path length (unit A), submovements that
  // travel more than kMaxTravel × the path length in all (opposed ones cancelling each other:
  // the data's path is at most Σ |D_k|, with equality for aligned successive submovements), or
  // a parameter at its bound.
  auto rejection = [&](const Eigen::VectorXd& theta, const Layout& layout) -> std::string {
    if (layout.K == 1) return "";
    double smallest = std::numeric_limits<double>::infinity(), travel = 0.0;
    for (int k = 0; k < layout.K; ++k) {
      const double size = theta.segment(layout.base(k) + 2, d).norm();
      smallest = std::min(smallest, size);
      travel += size;
    }
    if (smallest < o.min_fraction) return "size";
    if (travel > kMaxTravel) return "cancelling";
    if (at_bound(theta, layout)) return "bound";
    return "";
  };

  Candidate chosen = solve(ts, xs, linear_start(ts, xs, {one}), bounds, o.max_iterations);
  int K = 1, merges = 0;
  fit.bic.push_back(bic(chosen, 1));
  fit.stopped_by = "max";
  while (K < o.max_submovements) {
    const Layout next{d, K + 1};
    if (observations <= next.size()) {
      fit.stopped_by = "samples";
      break;
    }
    // Starts for K + 1: the K fit with a submovement where the residual is worst explained
    // (two timings), and the K fit with each of its submovements split in two (an early and
    // a late part, overlapping).
    const std::vector<Timing> current = timings_of(chosen.theta, Layout{d, K});
    Eigen::MatrixXd C(1 + K, d);  // x0 and the displacements, as rows
    C.row(0) = chosen.theta.head(d).transpose();
    for (int k = 0; k < K; ++k) C.row(1 + k) = chosen.theta.segment(Layout{d, K}.base(k) + 2, d).transpose();
    const Eigen::MatrixXd residual = xs - shapes(ts, current) * C;
    std::vector<std::vector<Timing>> starts;
    for (const Timing& timing : best_new_timings(ts, residual, current, duration, bounds, 2)) {
      starts.push_back(current);
      starts.back().push_back(timing);
    }
    for (int j = 0; j < K; ++j) {
      std::vector<Timing> split = current;
      const Timing p = current[static_cast<size_t>(j)];
      split[static_cast<size_t>(j)] = {p.t0, std::max(0.6 * p.T, 2 * bounds.T_lo)};
      split.push_back({p.t0 + 0.4 * p.T, std::max(0.6 * p.T, 2 * bounds.T_lo)});
      starts.push_back(split);
    }
    // Every start runs to convergence; the K + 1 fit is the lowest RSS among those whose
    // submovements are all large enough and inside the bounds (else the lowest, which then
    // ends the search).
    Candidate best, best_feasible;
    for (const auto& start : starts) {
      Candidate c = solve(ts, xs, linear_start(ts, xs, start), bounds, o.max_iterations);
      const bool feasible = rejection(c.theta, next).empty();
      if (feasible && c.rss < best_feasible.rss) best_feasible = c;
      if (c.rss < best.rss) best = std::move(c);
    }
    if (std::isfinite(best_feasible.rss)) best = std::move(best_feasible);
    // Two submovements with the same timing are one: the K + 1 fit then holds a better K fit
    // (merged), which replaces the current one before K + 1 is tried again.
    if (merges < 2) {
      if (auto merged = merge_duplicates(best.theta, next, span)) {
        Candidate c = solve(ts, xs, *merged, bounds, o.max_iterations);
        if (c.rss < chosen.rss && rejection(c.theta, Layout{d, K}).empty()) {
          ++merges;
          chosen = std::move(c);
          fit.bic.back() = bic(chosen, K);
          continue;
        }
      }
    }
    const double score = bic(best, K + 1);
    fit.bic.push_back(score);
    if (!(score < fit.bic[static_cast<size_t>(K - 1)])) {
      fit.stopped_by = "criterion";
      break;
    }
    if (const std::string why = rejection(best.theta, next); !why.empty()) {
      fit.stopped_by = why;
      break;
    }
    // Before K + 1 is taken: a better K fit hidden in it (one submovement left out, the rest
    // refitted) means the K fit was a local minimum; it replaces the current one and K + 1
    // is tried again from it.
    if (merges < 3) {
      Candidate reduced;
      for (int j = 0; j < K + 1; ++j) {
        Eigen::VectorXd theta(Layout{d, K}.size());
        theta.head(d) = best.theta.head(d);
        for (int k = 0, m = 0; k < K + 1; ++k) {
          if (k != j) theta.segment(Layout{d, K}.base(m++), 2 + d) = best.theta.segment(next.base(k), 2 + d);
        }
        Candidate c = solve(ts, xs, theta, bounds, o.max_iterations);
        if (c.rss < reduced.rss && rejection(c.theta, Layout{d, K}).empty()) reduced = std::move(c);
      }
      if (reduced.rss < chosen.rss * (1 - 1e-6)) {
        ++merges;
        chosen = std::move(reduced);
        fit.bic.pop_back();
        fit.bic.back() = bic(chosen, K);
        continue;
      }
    }
    chosen = std::move(best);
    ++K;
  }
  const Layout layout{d, K};
  for (int k = 0; k < K; ++k) {
    Submovement part;
    part.t0 = chosen.theta(layout.base(k));
    part.T = chosen.theta(layout.base(k) + 1);
    part.displacement = A * chosen.theta.segment(layout.base(k) + 2, d);
    fit.parts.push_back(part);
  }
  std::sort(fit.parts.begin(), fit.parts.end(), [](const Submovement& a, const Submovement& b) { return a.t0 < b.t0; });
  fit.rmse = A * std::sqrt(chosen.rss / observations);
  fit.reduced_chi2 = chosen.rss / (sigma * sigma) / std::max(1.0, observations - layout.size());
  fit.summary = chosen.summary;
  fit.summary.cost *= A * A;
  // Valid: converged with no onset or duration at its bound (the K search admits K > 1 only
  // so; this holds K = 1 to it too).
  if (!fit.summary.converged) {
    fit.reason = "not converged: " + fit.summary.message;
  } else if (at_bound(chosen.theta, layout)) {
    fit.reason = "a submovement's t0 or T at its bound";
  }
  fit.valid = fit.reason.empty() && !fit.parts.empty();
  return fit;
}

Table submovements_table(const std::vector<SubmovementFit>& fits, int dims) {
  std::vector<int64_t> movement, part, count;
  std::vector<double> t0, T, bic, reduced_chi2, noise_sd;
  std::vector<std::string> stopped_by, reason;
  std::vector<int64_t> valid;
  std::vector<std::vector<double>> displacement(static_cast<size_t>(dims));
  for (const auto& f : fits) {
    for (size_t k = 0; k < f.parts.size(); ++k) {
      movement.push_back(f.index);
      part.push_back(static_cast<int64_t>(k));
      count.push_back(static_cast<int64_t>(f.parts.size()));
      t0.push_back(f.parts[k].t0);
      T.push_back(f.parts[k].T);
      for (int c = 0; c < dims; ++c) displacement[static_cast<size_t>(c)].push_back(f.parts[k].displacement(c));
      bic.push_back(f.bic.size() >= f.parts.size() ? f.bic[f.parts.size() - 1] : std::nan(""));
      reduced_chi2.push_back(f.reduced_chi2);
      noise_sd.push_back(f.noise_sd);
      stopped_by.push_back(f.stopped_by);
      valid.push_back(f.valid);
      reason.push_back(f.reason);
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
  table.add("reduced_chi2", reduced_chi2);
  table.add("noise_sd", noise_sd);
  table.add("stopped_by", stopped_by);
  table.add("valid", valid);
  table.add("reason", reason);
  return table;
}

}  // namespace motionkit
