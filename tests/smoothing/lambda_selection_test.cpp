#include "motionkit/smoothing/lambda_selection.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../../libanalysis/src/smoothing/ja_system.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"

namespace motionkit {
namespace {

// The paper's Fig. 5 setting: via-point minimum jerk, 2 s, 100 Hz (N ≈ 200), noise 0.5 mm.
GeneratedTrial fig5_trial(uint64_t seed, double noise_sd = 0.0005) {
  GenerateOptions o;
  o.kind = "via";
  o.seed = seed;
  o.rate_hz = 100;
  o.noise_sd = noise_sd;
  o.rest = 0;
  o.duration = 2.0;
  return generate(o).front();
}

// Relative RMSE of order k over the middle 90%.
double relative_error(const GeneratedTrial& g, const Kinematics& k, int order) {
  const Eigen::Index n = g.trial.t.size(), a = n / 20, b = n - n / 20;
  const Eigen::MatrixXd e = (k.value[static_cast<size_t>(order)] - g.truth[static_cast<size_t>(order)]).middleRows(a, b - a);
  return std::sqrt(e.squaredNorm() / g.truth[static_cast<size_t>(order)].middleRows(a, b - a).squaredNorm());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(LambdaSelection, GcvIsNearTheBestPositionLambda) {
  for (uint64_t seed : {1, 2}) {
    const GeneratedTrial g = fig5_trial(seed);
    const LambdaChoice c = select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::gcv, {});
    double best = 1e300, best_lambda = 0;
    for (double lambda = 4; lambda < 120; lambda *= 1.1) {
      JaOptions o;
      o.lambda = lambda;
      const double e = relative_error(g, ja_smooth(g.trial.t, g.trial.positions, o).kinematics, 0);
      if (e < best) best = e, best_lambda = lambda;
    }
    EXPECT_GT(c.lambda[0], best_lambda / 1.6) << "seed " << seed;
    EXPECT_LT(c.lambda[0], best_lambda * 1.6) << "seed " << seed;
    EXPECT_FALSE(c.at_bound);
    EXPECT_NEAR(c.noise_sd, 0.0005, 0.0001);
  }
}

// Evenly sampled trials start the GCV search from its spectral estimate; a jitter of 1e-7 of a
// step makes the sampling uneven for the search (the grid over the whole range) and changes the
// criterion by far less than the search's 0.3% tolerance. Both must find the same minimum.
TEST(LambdaSelection, SpectralStartFindsTheGridsGcvMinimum) {
  const char* kinds[] = {"via", "sines", "reach"};
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    GenerateOptions o;
    o.kind = kinds[seed % 3];
    o.seed = seed;
    o.rate_hz = seed % 2 ? 100 : 500;
    o.noise_sd = seed % 4 < 2 ? 0.0005 : 0.002;
    o.dims = seed % 5 == 0 ? 3 : 2;
    const GeneratedTrial g = generate(o).front();
    Eigen::VectorXd jittered = g.trial.t;
    const double step = g.trial.t(1) - g.trial.t(0);
    for (Eigen::Index i = 1; i + 1 < jittered.size(); i += 2) jittered(i) += 1e-7 * step;
    const LambdaChoice even = select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::gcv, {});
    const LambdaChoice grid = select_lambda(jittered, g.trial.positions, {}, LambdaMode::gcv, {});
    EXPECT_NEAR(std::log(even.lambda[0]), std::log(grid.lambda[0]), 0.01) << o.kind << " seed " << seed;
    EXPECT_LE(even.criterion, grid.criterion * (1 + 1e-4)) << o.kind << " seed " << seed;
    EXPECT_LT(even.evaluations, grid.evaluations) << o.kind << " seed " << seed;
  }
}

TEST(LambdaSelection, PerOrderLambdaFallsWithOrderAndBeatsOneLambdaAtHighOrders) {
  std::array<std::vector<double>, 6> automatic, single;
  for (uint64_t seed = 1; seed <= 7; ++seed) {
    const GeneratedTrial g = fig5_trial(seed);
    const LambdaChoice c = select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::per_order, {});
    for (int k = 1; k < 6; ++k) EXPECT_LE(c.lambda[static_cast<size_t>(k)], c.lambda[static_cast<size_t>(k - 1)]);
    const LambdaChoice gcv = select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::gcv, {});
    JaOptions one;
    one.lambda = gcv.lambda[0];
    const Kinematics single_fit = ja_smooth(g.trial.t, g.trial.positions, one).kinematics;
    for (int k = 0; k < 6; ++k) {
      JaOptions o;
      o.lambda = c.lambda[static_cast<size_t>(k)];
      automatic[static_cast<size_t>(k)].push_back(relative_error(g, ja_smooth(g.trial.t, g.trial.positions, o).kinematics, k));
      single[static_cast<size_t>(k)].push_back(relative_error(g, single_fit, k));
    }
  }
  EXPECT_LT(median(automatic[4]), 0.9 * median(single[4]));
  EXPECT_LT(median(automatic[5]), 0.7 * median(single[5]));
  EXPECT_LT(median(automatic[1]), 1.05 * median(single[1]));
}

// With corrected ends, GCV judges the corrected fit — its least-squares form, whose residuals
// and degrees of freedom are those of a linear smoother (the returned fit then shrinks it):
// the criterion is that fit's (to the search's truncation of the layers, e⁻¹², ≈ 1e-5
// relative), not the natural fit's.
TEST(LambdaSelection, WithCorrectedEndsGcvJudgesTheCorrectedFit) {
  const GeneratedTrial g = fig5_trial(3);
  JaOptions base;
  base.boundary = JaBoundary::corrected;
  const LambdaChoice c = select_lambda(g.trial.t, g.trial.positions, base, LambdaMode::gcv, {});
  detail::JaSystem system(g.trial.t, g.trial.positions, JaBoundary::corrected, {}, {});
  system.solve(c.lambda[0]);
  system.compute_marginals(false);
  const detail::EndCorrection correction =
      detail::fit_end_correction(system, g.trial.t, detail::EndPrecision::full, true, false);
  const double n = static_cast<double>(system.observed()), d = 2;
  auto gcv_of = [&](double rss, double dof) { return (rss / (n * d)) / std::pow(1.0 - dof / n, 2); };
  const double gcv = gcv_of((system.weighted_rss() - correction.rss_drop) / system.mean_weight(),
                            system.trace_hat() + correction.dof);
  EXPECT_NEAR(c.criterion, gcv, 1e-4 * gcv);
  const double natural = gcv_of(system.weighted_rss() / system.mean_weight(), system.trace_hat());
  EXPECT_GT(std::abs(natural - gcv), 3e-3 * gcv);  // measured 9e-3
}

// The default, per-order λ with corrected ends: each order's λ is near the one that minimises
// that order's error with the truth (measured on the accuracy suite: median ratio 0.96–1.03),
// and orders 3–5 are far better than with natural ends, whose end bias dominates there.
TEST(LambdaSelection, PerOrderLambdaWithCorrectedEndsIsNearEachOrdersBest) {
  std::array<std::vector<double>, 6> ratio, corrected, natural;
  JaOptions base;
  base.boundary = JaBoundary::corrected;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const GeneratedTrial g = fig5_trial(seed);
    const LambdaChoice c = select_lambda(g.trial.t, g.trial.positions, base, LambdaMode::per_order, {});
    const LambdaChoice n = select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::per_order, {});
    std::array<double, 6> best, best_lambda{};
    best.fill(INFINITY);
    for (double lambda = 4; lambda < 60; lambda *= 1.04) {
      JaOptions o = base;
      o.lambda = lambda;
      const Kinematics k = ja_smooth(g.trial.t, g.trial.positions, o).kinematics;
      for (int q = 0; q < 6; ++q) {
        const double e = relative_error(g, k, q);
        if (e < best[static_cast<size_t>(q)]) best[static_cast<size_t>(q)] = e, best_lambda[static_cast<size_t>(q)] = lambda;
      }
    }
    for (int q = 0; q < 6; ++q) {
      const auto k = static_cast<size_t>(q);
      ratio[k].push_back(c.lambda[k] / best_lambda[k]);
      JaOptions o = base;
      o.lambda = c.lambda[k];
      corrected[k].push_back(relative_error(g, ja_smooth(g.trial.t, g.trial.positions, o).kinematics, q));
      JaOptions f;
      f.lambda = n.lambda[k];
      natural[k].push_back(relative_error(g, ja_smooth(g.trial.t, g.trial.positions, f).kinematics, q));
    }
  }
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_GT(median(ratio[k]), 0.8) << "order " << k;
    EXPECT_LT(median(ratio[k]), 1.25) << "order " << k;
  }
  for (size_t k = 3; k < 6; ++k) EXPECT_LT(median(corrected[k]), 0.7 * median(natural[k])) << "order " << k;
  EXPECT_LE(median(corrected[1]), 1.05 * median(natural[1]));
}

TEST(LambdaSelection, DiscrepancyMatchesTheKnownNoise) {
  const GeneratedTrial g = fig5_trial(4, 0.001);
  LambdaSearch search;
  search.noise_sd = 0.001;
  const LambdaChoice c = select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::discrepancy, search);
  JaOptions o;
  o.lambda = c.lambda[0];
  const JaResult r = ja_smooth(g.trial.t, g.trial.positions, o);
  const double mean_square = r.summary.rss / (static_cast<double>(r.summary.samples) * 2);
  EXPECT_NEAR(mean_square, 1e-6, 1e-8);
}

TEST(LambdaSelection, MarginalLikelihoodIsInRange) {
  const GeneratedTrial g = fig5_trial(5);
  const LambdaChoice c = select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::ml, {});
  EXPECT_FALSE(c.at_bound);
  EXPECT_GT(c.lambda[0], 5.0);
  EXPECT_LT(c.lambda[0], 80.0);
  EXPECT_TRUE(std::isfinite(c.criterion));
}

TEST(LambdaSelection, OptionErrorsNameTheField) {
  const GeneratedTrial g = fig5_trial(1);
  try {
    select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::discrepancy, {});
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("needs the noise SD"), std::string::npos);
  }
  LambdaSearch bad;
  bad.grid_points = 2;
  EXPECT_THROW(select_lambda(g.trial.t, g.trial.positions, {}, LambdaMode::gcv, bad), OptionError);
  EXPECT_THROW(parse_lambda_mode("magic"), OptionError);
  EXPECT_EQ(parse_lambda_mode("auto"), LambdaMode::per_order);
}

}  // namespace
}  // namespace motionkit
