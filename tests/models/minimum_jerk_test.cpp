#include "motionkit/models/minimum_jerk.hpp"

#include <gtest/gtest.h>

#include <random>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

// ∫ |row|² dt over a fine uniform grid (composite Simpson).
double integral_of_squares(const Eigen::MatrixXd& m, double h) {
  const Eigen::VectorXd f = m.rowwise().squaredNorm();
  double s = f(0) + f(f.size() - 1);
  for (Eigen::Index i = 1; i + 1 < f.size(); ++i) s += (i % 2 ? 4.0 : 2.0) * f(i);
  return s * h / 3.0;
}

TEST(MinimumJerk, PaperFactsOfTheRestToRestReach) {
  // formulas.md §2: peak speed 1.875 L/T, initial jerk 60 L/T³, 5th derivative 720 L/T⁵,
  // A_2 = (120/7) L²/T³, A_3 = 720 L²/T⁵.
  Eigen::Vector2d start(0.1, -0.2), end(0.4, 0.2);
  const double L = (end - start).norm(), T = 0.7, t0 = 0.3;
  MinimumJerkReach reach{start, end, t0, T};
  Eigen::VectorXd mid(1);
  mid << t0 + T / 2;
  EXPECT_NEAR(evaluate(reach, mid, 1).norm(), 1.875 * L / T, 1e-12);
  Eigen::VectorXd just_after(1);
  just_after << t0 + 1e-9;
  EXPECT_NEAR(evaluate(reach, just_after, 3).norm(), 60 * L / std::pow(T, 3), 1e-3);
  EXPECT_NEAR(evaluate(reach, mid, 5).norm(), 720 * L / std::pow(T, 5), 1e-9);
  const int n = 20001;
  // Jerk jumps from 0 to 60 L/T³ at onset: integrate on the open interval.
  const double eps = 1e-12;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, t0 + eps, t0 + T - eps);
  const double h = (T - 2 * eps) / (n - 1);
  EXPECT_NEAR(integral_of_squares(evaluate(reach, t, 2), h), 120.0 / 7.0 * L * L / std::pow(T, 3), 1e-6);
  EXPECT_NEAR(integral_of_squares(evaluate(reach, t, 3), h), 720.0 * L * L / std::pow(T, 5), 1e-8 * 720.0 * L * L / std::pow(T, 5));
}

TEST(MinimumJerk, D3IsConservedAt3600LSquaredOverT6) {
  // formulas.md §3: D3 = 2 r1·r5 − 2 r2·r4 + r3·r3 = 3600 L²/T⁶ for rest-to-rest minimum jerk.
  Eigen::Vector3d start(0, 0, 0), end(0.1, 0.05, -0.02);
  const double L = end.norm(), T = 0.5;
  MinimumJerkReach reach{start, end, 0.0, T};
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(101, 0.001, T - 0.001);
  Eigen::MatrixXd r[6];
  for (int k = 1; k <= 5; ++k) r[k] = evaluate(reach, t, k);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const double d3 = 2 * r[1].row(i).dot(r[5].row(i)) - 2 * r[2].row(i).dot(r[4].row(i)) + r[3].row(i).squaredNorm();
    EXPECT_NEAR(d3, 3600 * L * L / std::pow(T, 6), 1e-6 * 3600 * L * L / std::pow(T, 6));
  }
}

TEST(MinimumJerk, RestsOutsideTheMovement) {
  MinimumJerkReach reach{Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4), 1.0, 0.5};
  Eigen::VectorXd t(2);
  t << 0.5, 2.0;
  const Eigen::MatrixXd x = evaluate(reach, t, 0);
  EXPECT_EQ(x.row(0), Eigen::RowVector2d(1, 2));
  EXPECT_EQ(x.row(1), Eigen::RowVector2d(3, 4));
  EXPECT_EQ(evaluate(reach, t, 2).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_THROW(evaluate(reach, t, 6), OptionError);
}

TEST(MinimumJerk, ViaPathInterpolatesIsC4AndConservesD3WithinEachSegment) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  for (int trial = 0; trial < 10; ++trial) {
    const std::vector<double> times = {0.0, 0.45, 0.9 + u(rng), 1.6};
    Eigen::MatrixXd points = Eigen::MatrixXd::NullaryExpr(4, 2, [&] { return u(rng); });
    const PiecewiseQuintic path = minimum_jerk_through(times, points);
    Eigen::VectorXd knots = Eigen::Map<const Eigen::VectorXd>(times.data(), 4);
    EXPECT_LT((evaluate(path, knots, 0) - points).cwiseAbs().maxCoeff(), 1e-12);
    Eigen::VectorXd ends(2);
    ends << times.front(), times.back();
    EXPECT_LT(evaluate(path, ends, 1).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT(evaluate(path, ends, 2).cwiseAbs().maxCoeff(), 1e-9);
    for (size_t k = 1; k + 1 < times.size(); ++k) {
      Eigen::VectorXd around(2);
      around << times[k] - 1e-9, times[k] + 1e-9;
      for (int order = 1; order <= 4; ++order) {
        const Eigen::MatrixXd v = evaluate(path, around, order);
        EXPECT_NEAR((v.row(0) - v.row(1)).norm(), 0.0, 1e-5 * (1 + v.row(0).norm())) << "order " << order;
      }
    }
    // r6 ≡ 0 on each segment, so D3 is constant there (dD3/dt = 2 r1·r6). With via times fixed
    // rather than optimal, r5 jumps at the via points and D3 may take another value on the next
    // segment (formulas.md §3 states equal values for the time-optimal via-point path).
    for (size_t seg = 0; seg + 1 < times.size(); ++seg) {
      const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(50, times[seg] + 1e-6, times[seg + 1] - 1e-6);
      Eigen::MatrixXd r[6];
      for (int k = 1; k <= 5; ++k) r[k] = evaluate(path, t, k);
      Eigen::VectorXd d3(t.size());
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        d3(i) = 2 * r[1].row(i).dot(r[5].row(i)) - 2 * r[2].row(i).dot(r[4].row(i)) + r[3].row(i).squaredNorm();
      }
      EXPECT_LT((d3.array() - d3(0)).abs().maxCoeff(), 1e-7 * d3.cwiseAbs().maxCoeff() + 1e-9) << "segment " << seg;
    }
  }
}

TEST(MinimumJerk, DerivativesAgreeWithFiniteDifferences) {
  const PiecewiseQuintic path =
      minimum_jerk_through({0.0, 0.5, 1.2}, (Eigen::MatrixXd(3, 2) << 0, 0, 0.1, 0.05, 0.2, -0.1).finished());
  const double h = 1e-5;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(37, 0.02, 1.18);
  for (int order = 0; order < 5; ++order) {
    const Eigen::MatrixXd fd =
        (evaluate(path, (t.array() + h).matrix(), order) - evaluate(path, (t.array() - h).matrix(), order)) / (2 * h);
    const Eigen::MatrixXd exact = evaluate(path, t, order + 1);
    EXPECT_LT((fd - exact).cwiseAbs().maxCoeff(), 1e-4 * (1 + exact.cwiseAbs().maxCoeff())) << "order " << order + 1;
  }
}

}  // namespace
}  // namespace motionkit
