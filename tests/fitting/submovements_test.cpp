#include "motionkit/fitting/submovements.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/models/minimum_jerk.hpp"

namespace motionkit {
namespace {

const Eigen::VectorXd kTimes = Eigen::VectorXd::LinSpaced(301, 0, 1.5);

Eigen::MatrixXd velocity_of(const std::vector<MinimumJerkReach>& parts) {
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(kTimes.size(), parts.front().start.size());
  for (const auto& p : parts) v += evaluate(p, kTimes, 1);
  return v;
}

Movement spanning(double onset, double offset) {
  Movement m;
  m.onset_t = onset;
  m.offset_t = offset;
  m.duration = offset - onset;
  return m;
}

TEST(Submovements, OneReachIsOneSubmovement) {
  const MinimumJerkReach r{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.2, 0.1), 0.3, 0.6};
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.002);
  const Eigen::MatrixXd v = velocity_of({r}).unaryExpr([&](double x) { return x + noise(rng); });
  const auto f = fit_submovements(kTimes, v, spanning(0.335, 0.865), {0, 1.5}, SubmovementOptions{}, nullptr);
  ASSERT_EQ(f.parts.size(), 1u) << "BIC " << f.bic[0] << " " << f.bic[1];
  EXPECT_NEAR(f.parts[0].t0, 0.3, 0.003);
  EXPECT_NEAR(f.parts[0].T, 0.6, 0.005);
  EXPECT_LT((f.parts[0].displacement - (r.end - r.start)).norm(), 0.002);
  EXPECT_EQ(f.bic.size(), 4u);
}

TEST(Submovements, TwoOverlappingSubmovementsAreSeparated) {
  const MinimumJerkReach a{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.15, 0.0), 0.2, 0.5};
  const MinimumJerkReach b{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.0, 0.08), 0.5, 0.4};
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0, 0.002);
  const Eigen::MatrixXd v = velocity_of({a, b}).unaryExpr([&](double x) { return x + noise(rng); });
  const auto f = fit_submovements(kTimes, v, spanning(0.23, 0.88), {0, 1.5}, SubmovementOptions{}, nullptr);
  ASSERT_EQ(f.parts.size(), 2u);
  EXPECT_NEAR(f.parts[0].t0, 0.2, 0.01);
  EXPECT_NEAR(f.parts[0].T, 0.5, 0.01);
  EXPECT_NEAR(f.parts[1].t0, 0.5, 0.01);
  EXPECT_NEAR(f.parts[1].T, 0.4, 0.01);
  EXPECT_LT((f.parts[0].displacement - Eigen::Vector2d(0.15, 0)).norm(), 0.005);
  EXPECT_LT((f.parts[1].displacement - Eigen::Vector2d(0, 0.08)).norm(), 0.005);
  const Table t = submovements_table({f}, 2);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.numbers("K")[0], 2);
}

TEST(Submovements, OptionErrorsNameTheField) {
  SubmovementOptions o;
  o.max_submovements = 9;
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "max-submovements = 9: must be in [1, 8]");
  }
}

}  // namespace
}  // namespace motionkit
