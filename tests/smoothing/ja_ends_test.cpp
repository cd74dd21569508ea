// The corrected ends of the JA fit (JaBoundary::corrected; smoothing/ja_ends.hpp).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "../../libanalysis/src/smoothing/ja_system.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/smoothing/ja.hpp"

namespace motionkit {
namespace {

// Two coordinates of a quintic in t and its derivatives, at times t.
std::array<Eigen::MatrixXd, 6> quintic(const Eigen::VectorXd& t) {
  const double c[2][6] = {{0.1, -0.3, 0.2, 0.5, -0.4, 0.15}, {-0.2, 0.1, 0.4, -0.3, 0.2, -0.05}};
  std::array<Eigen::MatrixXd, 6> out;
  for (auto& m : out) m.resize(t.size(), 2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    for (int q = 0; q < 6; ++q) {
      for (int col = 0; col < 2; ++col) {
        double v = 0.0;
        for (int j = q; j < 6; ++j) {
          double f = c[col][j];
          for (int z = 0; z < q; ++z) f *= j - z;
          v += f * std::pow(t(i), j - q);
        }
        out[static_cast<size_t>(q)](i, col) = v;
      }
    }
  }
  return out;
}

double relative_max_error(const Eigen::MatrixXd& fit, const Eigen::MatrixXd& truth) {
  return (fit - truth).cwiseAbs().maxCoeff() / truth.cwiseAbs().maxCoeff();
}

JaOptions options(double lambda, JaBoundary boundary = JaBoundary::corrected) {
  JaOptions o;
  o.lambda = lambda;
  o.boundary = boundary;
  return o;
}

// A quintic is what the interior of a JA fit reproduces; with corrected ends it is reproduced up
// to the ends, at every order, to rounding where the layers reach the whole trial (measured
// ≤ 5e-9) and to their truncation at e⁻²⁰ otherwise (crackle 1.1e-5 at λT = 120), on even grids (banded form), uneven
// ones and with gaps near an end (state-space form), also where the two ends' layers overlap.
// Natural ends miss its crackle there by its own size.
TEST(JaEnds, AQuinticIsReproducedAtEveryOrderUpToTheEnds) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  const Eigen::VectorXd even = Eigen::VectorXd::LinSpaced(401, -1.0, 1.0);
  Eigen::VectorXd uneven = even;
  for (Eigen::Index i = 1; i + 1 < uneven.size(); ++i) uneven(i) += jitter(rng) * 0.005;
  for (const bool with_gaps : {false, true}) {
    for (const Eigen::VectorXd* t : std::array<const Eigen::VectorXd*, 2>{&even, &uneven}) {
      const auto truth = quintic(*t);
      Eigen::MatrixXd y = truth[0];
      if (with_gaps) y.middleRows(3, 4).setConstant(std::numeric_limits<double>::quiet_NaN());
      for (const double lambda : {1.0, 8.0, 20.0, 60.0}) {  // λT = 2 … 120: the ends' layers overlap below ≈ 60
        const JaResult r = ja_smooth(*t, y, options(lambda));
        const std::string where = std::string(t == &even ? "even" : "uneven") + (with_gaps ? " with gaps" : "") +
                                  ", λ = " + std::to_string(lambda);
        for (int q = 0; q < 6; ++q) {
          // The layers are kept to 40/λ s (e⁻²⁰): shorter than this 2-s trial from λ = 20 on.
          const double tolerance = 40.0 / lambda < 2.0 ? 3e-5 : 1e-7;
          EXPECT_LT(relative_max_error(r.kinematics.value[static_cast<size_t>(q)], truth[static_cast<size_t>(q)]), tolerance)
              << where << ", order " << q;
        }
        const JaResult natural = ja_smooth(*t, y, options(lambda, JaBoundary::free));
        EXPECT_GT(relative_max_error(natural.kinematics.value[5], truth[5]), 0.1) << where;
        // The spline returned holds the corrected states: between the knots it is the quintic
        // too (orders 3–5 from its pieces cancel digits at the knots, as for any fit).
        const Kinematics at_knots = evaluate(r.spline, *t);
        const Eigen::VectorXd between = (t->head(t->size() - 1) + t->tail(t->size() - 1)) / 2;
        const Kinematics at_middles = evaluate(r.spline, between);
        const auto truth_between = quintic(between);
        for (int q = 0; q < 3; ++q) {
          EXPECT_LT(relative_max_error(at_knots.value[static_cast<size_t>(q)], r.kinematics.value[static_cast<size_t>(q)]), 1e-12)
              << where << ", order " << q;
          EXPECT_LT(relative_max_error(at_middles.value[static_cast<size_t>(q)], truth_between[static_cast<size_t>(q)]), 1e-6)
              << where << ", order " << q << " between knots";
        }
      }
    }
  }
}

Eigen::MatrixXd noisy_sines(const Eigen::VectorXd& t, double sd, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, sd);
  Eigen::MatrixXd y(t.size(), 2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    y.row(i) << 0.05 * std::sin(3 * t(i) + 0.4) + noise(rng), 0.03 * std::cos(5 * t(i)) + noise(rng);
  }
  return y;
}

// The correction only reaches 40/λ s into the trial: beyond, the fit is the natural one, bit
// for bit; and it is affine invariant like the fit itself (its shrinkage too: it measures the
// removed residual in units of the noise covariance). Low noise: the ends' bias dominates, so
// the correction stands.
TEST(JaEnds, TheCorrectionIsLocalAndAffineInvariant) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(2001, 0.0, 10.0);
  const Eigen::MatrixXd y = noisy_sines(t, 1e-5, 3);
  const double lambda = 30;
  const JaResult corrected = ja_smooth(t, y, options(lambda));
  const JaResult natural = ja_smooth(t, y, options(lambda, JaBoundary::free));
  const auto reach = static_cast<Eigen::Index>(std::ceil(40.0 / lambda / 0.005)) + 1;
  for (int q = 0; q < 6; ++q) {
    const auto& c = corrected.kinematics.value[static_cast<size_t>(q)];
    const auto& f = natural.kinematics.value[static_cast<size_t>(q)];
    EXPECT_EQ(c.middleRows(reach, t.size() - 2 * reach), f.middleRows(reach, t.size() - 2 * reach)) << "order " << q;
    EXPECT_NE(c.topRows(5), f.topRows(5)) << "order " << q;
  }
  Eigen::Matrix2d m;
  m << 1.5, -0.4, 0.7, 2.0;
  const Eigen::RowVector2d shift(3.0, -1.0);
  const JaResult moved = ja_smooth((t.array() + 100.0).matrix(), (y * m.transpose()).rowwise() + shift, options(lambda));
  for (int q = 0; q < 6; ++q) {
    Eigen::MatrixXd mapped = corrected.kinematics.value[static_cast<size_t>(q)] * m.transpose();
    if (q == 0) mapped.rowwise() += shift;
    // The time shift changes the rounding of the times, ≈ 1e-14 s, differenced once per order.
    EXPECT_LT(relative_max_error(moved.kinematics.value[static_cast<size_t>(q)], mapped), 1e-9 * std::pow(10.0, q))
        << "order " << q;
  }
}

// dof is the trace of the correction's hat matrix (the least-squares correction, whose
// shrinkage factors the summary then applies): checked against the fits of each unit vector on
// a short trial (where the layers reach past the far end) and a long one. rss is the returned
// fit's residuals.
TEST(JaEnds, TheSummaryIsTheCorrectedFits) {
  for (const Eigen::Index n : {Eigen::Index{40}, Eigen::Index{300}}) {
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) / 100.0);
    const double lambda = 40;
    auto linear_fit = [&](const Eigen::MatrixXd& y, detail::EndCorrection& c) {
      detail::JaSystem system(t, y, JaBoundary::corrected, {}, {});
      system.solve(lambda);
      system.compute_marginals(false);
      c = detail::fit_end_correction(system, t, detail::EndPrecision::full, true, false);
      Kinematics k;
      k.value[0].resize(n, 1);
      for (Eigen::Index i = 0; i < n; ++i) k.value[0](i, 0) = system.position_at(i, 0);
      detail::apply_end_correction(c, k, 0, 0);
      return std::pair{k.value[0], system.trace_hat() + c.dof};
    };
    double trace = 0.0;
    Eigen::MatrixXd e = Eigen::MatrixXd::Zero(n, 1);
    detail::EndCorrection c;
    for (Eigen::Index i = 0; i < n; ++i) {
      e(i, 0) = 1.0;
      trace += linear_fit(e, c).first(i, 0);
      e(i, 0) = 0.0;
    }
    const Eigen::MatrixXd y = noisy_sines(t, 0.001, 4);
    EXPECT_NEAR(linear_fit(y.leftCols(1), c).second, trace, 1e-6 * trace) << n << " samples";
    const JaResult r = ja_smooth(t, y, options(lambda));
    const JaResult natural = ja_smooth(t, y, options(lambda, JaBoundary::free));
    EXPECT_GE(r.summary.dof, natural.summary.dof) << n << " samples";
    EXPECT_LE(r.summary.dof, natural.summary.dof + 6.0) << n << " samples";
    // rss: Σ w |r − y|² / mean(w), w the trapezoid weights.
    Eigen::VectorXd w = Eigen::VectorXd::Constant(n, 1.0);
    w(0) = w(n - 1) = 0.5;
    const double rss = (w.asDiagonal() * (r.kinematics.value[0] - y).rowwise().squaredNorm()).sum() / w.mean();
    EXPECT_NEAR(r.summary.rss, rss, 1e-9 * rss) << n << " samples";
    EXPECT_LE(r.summary.rss, natural.summary.rss * (1 + 1e-12)) << n << " samples";
  }
}

// Bands include the correction's own variance. The bands are posterior SDs: in the interior the
// error of a smooth truth over repeated noise is 0.9, 0.7, 0.4 of them at orders 0–2 (and far
// less at 3, whose prior is white noise). At corrected ends it stays below them (measured
// 0.47–0.74 at orders 0–2 with the shrinkage, 0.27–0.37 at 3); without the correction's
// variance it would exceed them by 1.1–2.5×.
TEST(JaEnds, BandsCoverTheEnds) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(201, 0.0, 2.0);
  const Eigen::MatrixXd truth = noisy_sines(t, 0.0, 0);
  const std::array<Eigen::MatrixXd, 6> exact = [&] {
    std::array<Eigen::MatrixXd, 6> k;
    for (int q = 0; q < 6; ++q) {
      k[static_cast<size_t>(q)].resize(t.size(), 2);
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        const double a = 3 * t(i) + 0.4 + q * M_PI / 2, b = 5 * t(i) + q * M_PI / 2;
        k[static_cast<size_t>(q)].row(i) << 0.05 * std::pow(3.0, q) * std::sin(a), 0.03 * std::pow(5.0, q) * std::cos(b);
      }
    }
    return k;
  }();
  JaOptions o = options(25);
  o.bands = true;
  o.noise_sd = 0.002;
  const int runs = 200;
  std::array<double, 4> squared{}, variance{};
  const Eigen::Index edge = 15;
  for (int run = 0; run < runs; ++run) {
    const Eigen::MatrixXd y = truth + noisy_sines(t, 0.002, 100 + static_cast<unsigned>(run)) - noisy_sines(t, 0.0, 0);
    const JaResult r = ja_smooth(t, y, o);
    for (int q = 0; q < 4; ++q) {
      for (const Eigen::Index start : {Eigen::Index{0}, t.size() - edge}) {
        squared[static_cast<size_t>(q)] +=
            (r.kinematics.value[static_cast<size_t>(q)] - exact[static_cast<size_t>(q)]).middleRows(start, edge).squaredNorm();
        variance[static_cast<size_t>(q)] += r.kinematics.sd[static_cast<size_t>(q)].middleRows(start, edge).squaredNorm();
      }
    }
  }
  for (int q = 0; q < 4; ++q) {
    const double ratio = std::sqrt(squared[static_cast<size_t>(q)] / variance[static_cast<size_t>(q)]);
    EXPECT_LT(ratio, 1.0) << "order " << q;
    if (q < 3) EXPECT_GT(ratio, 0.35) << "order " << q;
  }
}

// Tiny and sparse trials (a first step longer than the layers, 3–12 samples, a gap) still get a
// finite fit that is at least as close to the samples as the natural one.
TEST(JaEnds, TinyAndSparseTrialsAreHandled) {
  for (const Eigen::Index n : {Eigen::Index{3}, Eigen::Index{5}, Eigen::Index{8}, Eigen::Index{12}}) {
    Eigen::VectorXd t(n);
    for (Eigen::Index i = 0; i < n; ++i) t(i) = i == 0 ? 0.0 : 2.0 + 0.01 * static_cast<double>(i * i);
    Eigen::MatrixXd y = quintic(t)[0];
    if (n >= 8) y.row(3).setConstant(std::numeric_limits<double>::quiet_NaN());
    for (const double lambda : {5.0, 500.0}) {
      const JaResult r = ja_smooth(t, y, options(lambda));
      const JaResult natural = ja_smooth(t, y, options(lambda, JaBoundary::free));
      for (const auto& v : r.kinematics.value) EXPECT_TRUE(v.allFinite()) << n << " samples, λ = " << lambda;
      EXPECT_LE(r.summary.rss, natural.summary.rss * (1 + 1e-9) + 1e-30) << n << " samples, λ = " << lambda;
    }
  }
}

// Per order, the RMS error of corrected ends over the first and last `fraction` of noisy
// via-point drawings (2 s, 0.5 mm noise) relative to that of natural ends, at a fixed λ.
std::array<double, 6> end_error_ratio(double rate_hz, double lambda, int drawings, Eigen::Index fraction) {
  std::array<double, 6> corrected{}, natural{}, ratio{};
  for (int seed = 1; seed <= drawings; ++seed) {
    GenerateOptions g;
    g.kind = "via";
    g.seed = static_cast<uint64_t>(seed);
    g.rate_hz = rate_hz;
    g.noise_sd = 0.0005;
    g.rest = 0;
    g.duration = 2.0;
    const GeneratedTrial trial = generate(g).front();
    const Eigen::Index edge = trial.trial.t.size() / fraction;
    for (const JaBoundary b : {JaBoundary::corrected, JaBoundary::free}) {
      const Kinematics k = ja_smooth(trial.trial.t, trial.trial.positions, options(lambda, b)).kinematics;
      for (size_t q = 0; q < 6; ++q) {
        const Eigen::MatrixXd e = k.value[q] - trial.truth[q];
        (b == JaBoundary::corrected ? corrected : natural)[q] += e.topRows(edge).squaredNorm() + e.bottomRows(edge).squaredNorm();
      }
    }
  }
  for (size_t q = 0; q < 6; ++q) ratio[q] = std::sqrt(corrected[q] / natural[q]);
  return ratio;
}

// What the correction is for: on noisy via-point drawings (λ = 15, 200 Hz) the error of every
// order over the first and last 10% of the trial is lower than with natural ends (measured:
// 0.79–0.81 of it at orders 3–5; without the shrinkage 0.53–0.56, but see the next test).
TEST(JaEnds, NoisyDrawingsHaveAccurateHigherDerivativesAtTheEnds) {
  const std::array<double, 6> ratio = end_error_ratio(200, 15, 8, 10);
  for (size_t q = 0; q < 6; ++q) EXPECT_LT(ratio[q], q >= 3 ? 0.87 : 0.97) << "order " << q;
}

// The shrinkage: where λ is above the optimum the ends' bias is small against the noise, and
// fitting the layers to noise would make the ends worse (without the shrinkage, measured 2–7×
// at orders 2–4 for λ = 25–400 on these drawings); with it the corrected ends stay within a
// quarter of the natural error, while heavy smoothing keeps the gain. Error over the first and
// last 5%, 12 drawings at 100 Hz.
TEST(JaEnds, TheCorrectionStaysOutOfTheNoise) {
  for (const double lambda : {10.0, 50.0, 200.0}) {
    const std::array<double, 6> ratio = end_error_ratio(100, lambda, 12, 20);
    for (size_t q = 0; q < 6; ++q) {
      if (lambda > 20) {
        EXPECT_LT(ratio[q], 1.25) << "λ = " << lambda << ", order " << q;
      } else if (q >= 2) {
        EXPECT_LT(ratio[q], 0.6) << "λ = " << lambda << ", order " << q;
      }
    }
  }
}

}  // namespace
}  // namespace motionkit
