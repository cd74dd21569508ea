#include "motionkit/fitting/minimum_jerk_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/models/minimum_jerk.hpp"

namespace motionkit {
namespace {

struct Recording {
  Eigen::VectorXd t;
  Eigen::MatrixXd x;
  MinimumJerkReach truth;
  Movement movement;  // as segmentation at 5% would report it
};

Recording reach(std::mt19937& rng, double noise_sd, int dims = 2) {
  std::uniform_real_distribution<double> u(0, 1);
  Recording r;
  r.truth.start = Eigen::VectorXd::NullaryExpr(dims, [&] { return u(rng) * 0.1 - 0.05; });
  r.truth.end = r.truth.start + Eigen::VectorXd::NullaryExpr(dims, [&] { return u(rng) * 0.3 - 0.15; });
  r.truth.t0 = 0.3 + 0.1 * u(rng);
  r.truth.T = 0.4 + 0.5 * u(rng);
  r.t = Eigen::VectorXd::LinSpaced(static_cast<Eigen::Index>((r.truth.t0 + r.truth.T + 0.3) * 200) + 1, 0, 0);
  for (Eigen::Index i = 0; i < r.t.size(); ++i) r.t(i) = static_cast<double>(i) / 200;
  r.x = evaluate(r.truth, r.t, 0);
  std::normal_distribution<double> noise(0, noise_sd);
  if (noise_sd > 0) r.x = r.x.unaryExpr([&](double v) { return v + noise(rng); });
  const double phase = minimum_jerk_threshold_phase(0.05);
  r.movement.onset_t = r.truth.t0 + phase * r.truth.T + 0.004 * (u(rng) - 0.5);  // segmentation jitter
  r.movement.offset_t = r.truth.t0 + (1 - phase) * r.truth.T + 0.004 * (u(rng) - 0.5);
  Eigen::VectorXd ends(2);
  ends << r.movement.onset_t, r.movement.offset_t;
  const Eigen::MatrixXd at = evaluate(r.truth, ends, 0);
  r.movement.amplitude = (at.row(1) - at.row(0)).norm();
  return r;
}

FitWindow whole(const Recording& r) { return {r.t(0), r.t(r.t.size() - 1)}; }

TEST(MinimumJerkFit, RecoversExactParametersWithoutNoise) {
  std::mt19937 rng(1);
  for (int dims = 1; dims <= 3; ++dims) {
    const Recording r = reach(rng, 0.0, dims);
    const MinimumJerkFit f = fit_minimum_jerk(r.t, r.x, r.movement, whole(r), MinimumJerkFitOptions{});
    EXPECT_TRUE(f.summary.converged) << f.summary.message;
    EXPECT_NEAR(f.t0, r.truth.t0, 1e-7);
    EXPECT_NEAR(f.T, r.truth.T, 1e-7);
    EXPECT_LT((f.start - r.truth.start).norm(), 1e-8);
    EXPECT_LT((f.end - r.truth.end).norm(), 1e-8);
    EXPECT_NEAR(f.r2, 1.0, 1e-12);
    EXPECT_LT(f.rmse, 1e-8);
    EXPECT_TRUE(f.valid) << f.reason;
    EXPECT_EQ(f.reason, "");
  }
}

TEST(MinimumJerkFit, BoundsComeFromTheMovement) {
  Movement m;
  m.onset_t = 1.0;
  m.offset_t = 1.4;
  m.amplitude = 0.2;
  m.method = "speed";
  const FitBounds b = fit_bounds(m);
  EXPECT_DOUBLE_EQ(b.t0_min, 0.8);
  EXPECT_DOUBLE_EQ(b.t0_max, 1.2);
  EXPECT_DOUBLE_EQ(b.T_min, 0.2);
  EXPECT_DOUBLE_EQ(b.T_max, 0.8);
  EXPECT_DOUBLE_EQ(b.L_min, 0.1);
  EXPECT_DOUBLE_EQ(b.L_max, 0.4);
  m.method = "trial";  // a window the movement fills in part
  EXPECT_DOUBLE_EQ(fit_bounds(m).t0_max, 1.4);
  EXPECT_DOUBLE_EQ(fit_bounds(m).T_min, 0.0);
  m.amplitude = std::nan("");
  EXPECT_TRUE(std::isinf(fit_bounds(m).L_max));
  m.offset_t = 1.0;
  try {
    fit_bounds(m);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "movement 0: offset_t 1 s must be after onset_t 1 s");
  }
}

TEST(MinimumJerkFit, AFitTheBoundsHoldIsNotValid) {
  // The segmentation reports only the middle 30% of a reach: the profile that fits the data
  // (T = 3.3 × the segment) lies beyond the bounds, so the fit stops at one and says so.
  std::mt19937 rng(7);
  for (int run = 0; run < 5; ++run) {
    Recording r = reach(rng, 0.0002);
    r.movement.onset_t = r.truth.t0 + 0.35 * r.truth.T;
    r.movement.offset_t = r.truth.t0 + 0.65 * r.truth.T;
    const double d = r.movement.duration();
    const MinimumJerkFit f = fit_minimum_jerk(r.t, r.x, r.movement, whole(r), MinimumJerkFitOptions{});
    EXPECT_FALSE(f.valid);
    EXPECT_NE(f.reason.find("at or beyond its"), std::string::npos) << f.reason;
    EXPECT_LE(f.T, 2 * d + 1e-12);
    EXPECT_GE(f.t0, r.movement.onset_t - d / 2 - 1e-12);
  }
}

TEST(MinimumJerkFit, AThereAndBackMovementIsNotValid) {
  // Out 10 cm and back in 1 s: a straight rest-to-rest profile explains little of it.
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(301, 0.0, 1.5);
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(t.size(), 2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const double s = std::clamp((t(i) - 0.25) / 1.0, 0.0, 1.0);
    x(i, 0) = 0.1 * std::pow(std::sin(M_PI * s), 2);
  }
  Movement m;
  m.onset_t = 0.3;
  m.offset_t = 1.2;
  m.amplitude = 0.1 * std::pow(std::sin(M_PI * 0.95), 2);
  const MinimumJerkFit f = fit_minimum_jerk(t, x, m, {t(0), t(t.size() - 1)}, MinimumJerkFitOptions{});
  EXPECT_FALSE(f.valid);
  EXPECT_FALSE(f.reason.empty());
}

TEST(MinimumJerkFit, NoisyFitsAreAccurateAndTheirStandardErrorsHonest) {
  std::mt19937 rng(2);
  int within_2se = 0, runs = 40;
  for (int run = 0; run < runs; ++run) {
    const Recording r = reach(rng, 0.0005);
    const MinimumJerkFit f = fit_minimum_jerk(r.t, r.x, r.movement, whole(r), MinimumJerkFitOptions{});
    ASSERT_TRUE(f.summary.converged) << f.summary.message;
    EXPECT_LT(std::abs(f.t0 - r.truth.t0), 0.005);
    EXPECT_LT(std::abs(f.T / r.truth.T - 1), 0.02);
    ASSERT_GT(f.T_se, 0);
    EXPECT_NEAR(f.rmse, 0.0005 * std::sqrt(2.0), 0.0002);  // two coordinates of white noise
    within_2se += std::abs(f.T - r.truth.T) < 2 * f.T_se;
  }
  // White residuals: about 95% of the true values lie within 2 SE.
  EXPECT_GE(within_2se, 33) << within_2se << " of " << runs;
}

TEST(MinimumJerkFit, SimilarityMapOfTheDataMapsTheEndpoints) {
  // Rotation, uniform scale and translation keep the least-squares weighting, so the fit maps
  // exactly (a general affine map would reweight the coordinates' noise).
  std::mt19937 rng(3);
  const Recording r = reach(rng, 0.0003);
  Eigen::Matrix2d A;
  A << std::cos(0.7), -std::sin(0.7), std::sin(0.7), std::cos(0.7);
  A *= 2.5;
  const Eigen::Vector2d b(0.4, -1.0);
  const Eigen::MatrixXd y = (r.x * A.transpose()).rowwise() + b.transpose();
  const auto f = fit_minimum_jerk(r.t, r.x, r.movement, whole(r), MinimumJerkFitOptions{});
  const auto g = fit_minimum_jerk(r.t, y, r.movement, whole(r), MinimumJerkFitOptions{});
  EXPECT_NEAR(f.t0, g.t0, 1e-6);
  EXPECT_NEAR(f.T, g.T, 1e-6);
  EXPECT_LT((A * f.start + b - g.start).norm(), 1e-6);
  EXPECT_LT((A * f.end + b - g.end).norm(), 1e-6);
}

TEST(MinimumJerkFit, RobustLossResistsOutliers) {
  std::mt19937 rng(4);
  Recording r = reach(rng, 0.0003);
  // A marker swap: 5 samples of the final rest 3 cm off.
  const Eigen::Index end = static_cast<Eigen::Index>((r.truth.t0 + r.truth.T) * 200);
  r.x.block(end + 4, 0, 5, 1).array() += 0.03;
  MinimumJerkFitOptions plain, robust;
  robust.loss = "cauchy";
  const auto p = fit_minimum_jerk(r.t, r.x, r.movement, whole(r), plain);
  const auto q = fit_minimum_jerk(r.t, r.x, r.movement, whole(r), robust);
  EXPECT_GT((p.end - r.truth.end).norm(), 0.005);
  EXPECT_LT((q.end - r.truth.end).norm(), 0.0005);
  EXPECT_LT(std::abs(q.T - r.truth.T), 0.003);
}

TEST(MinimumJerkFit, TooFewSamplesIsReportedNotThrown) {
  std::mt19937 rng(5);
  const Recording r = reach(rng, 0.0);
  Movement tiny = r.movement;
  tiny.offset_t = tiny.onset_t + 0.01;
  MinimumJerkFitOptions o;
  o.margin = 0;
  const auto f = fit_minimum_jerk(r.t, r.x, tiny, whole(r), o);
  EXPECT_FALSE(f.summary.converged);
  EXPECT_NE(f.summary.message.find("too few samples"), std::string::npos);
  EXPECT_TRUE(std::isnan(f.T));
}

TEST(MinimumJerkFit, OptionErrorsNameTheField) {
  MinimumJerkFitOptions o;
  o.loss = "l2";
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "loss = 'l2': must be none, huber, cauchy or soft_l1");
  }
}

TEST(MinimumJerkFit, ThresholdPhase) {
  const double tau = minimum_jerk_threshold_phase(0.05);
  EXPECT_NEAR(30 * tau * tau * (1 - tau) * (1 - tau) / 1.875, 0.05, 1e-12);
  EXPECT_NEAR(tau, 0.05943, 1e-5);
}

TEST(MinimumJerkFit, TableHasOneRowPerFitAndNamedCoordinates) {
  MinimumJerkFit f;
  f.start = Eigen::Vector3d(1, 2, 3);
  f.end = Eigen::Vector3d(4, 5, 6);
  const Table t = minimum_jerk_table({f, f}, 3);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.numbers("end_z")[1], 6);
  EXPECT_TRUE(t.has("t0_se") && t.has("converged") && t.has("iterations") && t.has("r2"));
  EXPECT_TRUE(t.has("valid") && t.has("reason"));
}

}  // namespace
}  // namespace motionkit
