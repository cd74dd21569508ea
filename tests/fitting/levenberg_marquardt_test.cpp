#include "../../libanalysis/src/fitting/levenberg_marquardt.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace motionkit {
namespace {

// Rosenbrock as least squares: r = (10 (y − x²), 1 − x), minimum 0 at (1, 1).
detail::LmProblem rosenbrock() {
  return detail::LmProblem(2, [](const Eigen::VectorXd& q, Eigen::VectorXd* g, Eigen::MatrixXd* a) {
    const Eigen::Vector2d r(10 * (q(1) - q(0) * q(0)), 1 - q(0));
    if (g) {
      Eigen::Matrix2d j;
      j << -20 * q(0), 10, -1, 0;
      *g = j.transpose() * r;
      *a = j.transpose() * j;
    }
    return 0.5 * r.squaredNorm();
  });
}

TEST(LevenbergMarquardt, FindsTheRosenbrockMinimumFromSeededStarts) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> start(-2, 2);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd q(2);
    q << start(rng), start(rng);
    const FitSummary s = detail::levenberg_marquardt(rosenbrock(), q, {});
    EXPECT_TRUE(s.converged) << s.message;
    EXPECT_NEAR(q(0), 1.0, 1e-6) << "start " << trial;
    EXPECT_NEAR(q(1), 1.0, 1e-6) << "start " << trial;
    EXPECT_LT(s.cost, 1e-12);
  }
}

// With x ≤ 0.5 the constrained minimum of 100 (y − x²)² + (1 − x)² is at x = 0.5, y = 0.25.
TEST(LevenbergMarquardt, BoundsAreRespectedAndActive) {
  detail::LmProblem p = rosenbrock();
  p.upper(0) = 0.5;
  Eigen::VectorXd q = Eigen::Vector2d(-1.5, 2.0);
  const FitSummary s = detail::levenberg_marquardt(p, q, {});
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_DOUBLE_EQ(q(0), 0.5);
  EXPECT_NEAR(q(1), 0.25, 1e-6);
}

TEST(LevenbergMarquardt, EqualBoundsHoldAParameter) {
  detail::LmProblem p = rosenbrock();
  p.lower(0) = p.upper(0) = 0.3;
  Eigen::VectorXd q = Eigen::Vector2d(0.3, -1.0);
  const FitSummary s = detail::levenberg_marquardt(p, q, {});
  EXPECT_TRUE(s.converged) << s.message;
  EXPECT_EQ(q(0), 0.3);
  EXPECT_NEAR(q(1), 0.09, 1e-8);
}

TEST(LevenbergMarquardt, IterationLimitIsReportedAsNotConverged) {
  Eigen::VectorXd q = Eigen::Vector2d(-1.9, 1.9);
  detail::LmOptions o;
  o.max_iterations = 2;
  const FitSummary s = detail::levenberg_marquardt(rosenbrock(), q, o);
  EXPECT_FALSE(s.converged);
  EXPECT_EQ(s.iterations, 2);
  EXPECT_NE(s.message.find("Maximum number of iterations"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace motionkit
