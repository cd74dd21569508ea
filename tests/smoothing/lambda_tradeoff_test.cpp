// lambda_tradeoff and lambda_grid: on a seeded noisy minimum-jerk reach, total jerk rises and
// the RMS error falls monotonically with λ, every point equals a direct ja_smooth at its λ,
// gaps count as no samples, and bad arguments are named.

#include "motionkit/smoothing/lambda_tradeoff.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

// A 2-D minimum-jerk reach of 0.3 m over 1 s at 100 Hz with N(0, 1 mm) noise (seed 20).
void noisy_reach(Eigen::VectorXd& t, Eigen::MatrixXd& y) {
  const Eigen::Index n = 101;
  t = Eigen::VectorXd::LinSpaced(n, 0.0, 1.0);
  y.resize(n, 2);
  std::mt19937 rng(20);
  std::normal_distribution<double> noise(0.0, 1e-3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = t[i], p = 10 * s * s * s - 15 * s * s * s * s + 6 * s * s * s * s * s;
    y(i, 0) = 0.3 * p + noise(rng);
    y(i, 1) = 0.1 * p + noise(rng);
  }
}

TEST(LambdaGrid, LogSpacedAroundTheCentre) {
  const std::vector<double> g = lambda_grid(20.0, 5, 16.0);
  ASSERT_EQ(g.size(), 5u);
  EXPECT_DOUBLE_EQ(g[0], 20.0 / 16);
  EXPECT_DOUBLE_EQ(g[2], 20.0);
  EXPECT_DOUBLE_EQ(g[4], 20.0 * 16);
  for (size_t i = 1; i < g.size(); ++i) EXPECT_NEAR(g[i] / g[i - 1], 4.0, 1e-12);
  EXPECT_THROW(lambda_grid(0.0, 5), OptionError);
  EXPECT_THROW(lambda_grid(std::nan(""), 5), OptionError);
  EXPECT_THROW(lambda_grid(20.0, 1), OptionError);
  try {
    lambda_grid(20.0, 5, 1.0);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "span = 1: must be finite and > 1");
  }
}

TEST(LambdaTradeoff, JerkRisesAndErrorFallsWithLambda) {
  Eigen::VectorXd t;
  Eigen::MatrixXd y;
  noisy_reach(t, y);
  const std::vector<double> lambdas = lambda_grid(30.0, 9);
  const LambdaTradeoff r = lambda_tradeoff(t, y, lambdas);
  ASSERT_EQ(r.lambda, lambdas);
  ASSERT_EQ(r.total_jerk.size(), lambdas.size());
  ASSERT_EQ(r.rms_error.size(), lambdas.size());
  for (size_t i = 1; i < lambdas.size(); ++i) {
    EXPECT_GT(r.total_jerk[i], r.total_jerk[i - 1]) << "λ = " << lambdas[i];
    EXPECT_LT(r.rms_error[i], r.rms_error[i - 1]) << "λ = " << lambdas[i];
  }
  // Over ×1/16 … ×16 the curve spans a wide range: from about the noise SD (1 mm per
  // coordinate) down to well below it, and jerk by orders of magnitude.
  EXPECT_GT(r.total_jerk.back(), 100 * r.total_jerk.front());
  EXPECT_LT(r.rms_error.back(), 0.5 * r.rms_error.front());
}

TEST(LambdaTradeoff, EqualsDirectFits) {
  Eigen::VectorXd t;
  Eigen::MatrixXd y;
  noisy_reach(t, y);
  y.row(40).setConstant(std::nan(""));  // a gap: not a sample
  JaOptions base;
  base.boundary = JaBoundary::corrected;
  base.bands = true;  // ignored: only the summary is used
  const std::vector<double> lambdas = {5.0, 25.0, 120.0};
  const LambdaTradeoff r = lambda_tradeoff(t, y, lambdas, base);
  for (size_t i = 0; i < lambdas.size(); ++i) {
    JaOptions o = base;
    o.lambda = lambdas[i];
    o.bands = false;
    const JaResult direct = ja_smooth(t, y, o);
    EXPECT_EQ(r.total_jerk[i], direct.summary.penalty) << lambdas[i];
    EXPECT_EQ(r.rms_error[i], std::sqrt(direct.summary.rss / 100.0)) << lambdas[i];  // 100 observed of 101
  }
}

TEST(LambdaTradeoff, NamesBadArguments) {
  Eigen::VectorXd t;
  Eigen::MatrixXd y;
  noisy_reach(t, y);
  EXPECT_THROW(lambda_tradeoff(t, y, {}), OptionError);
  try {
    lambda_tradeoff(t, y, {10.0, -1.0});
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "lambdas[1] = -1: must be finite and > 0 (s⁻¹)");
  }
  try {
    lambda_tradeoff(t.head(50), y, {10.0});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "lambda_tradeoff: t has 50 times but y has 101 rows");
  }
}

}  // namespace
}  // namespace motionkit
