// Regeneration of sampled templates: the template's own end states, new boundary conditions
// met, affine invariance (eq. 40–41), the Fig. 7 trade-off, and bad options.

#include <gtest/gtest.h>

#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/regeneration/closed_form.hpp"
#include "motionkit/regeneration/regenerate.hpp"

namespace motionkit {
namespace {

// A handwriting-like template: minimum jerk through random via points, d coordinates.
Eigen::MatrixXd via_point_template(std::mt19937& rng, int d, const Eigen::VectorXd& t) {
  std::normal_distribution<double> g(0.0, 0.05);
  const int m = 5;
  std::vector<double> times;
  Eigen::MatrixXd points(m, d);
  for (int i = 0; i < m; ++i) {
    times.push_back(t[0] + (t[t.size() - 1] - t[0]) * i / (m - 1));
    for (int c = 0; c < d; ++c) points(i, c) = g(rng) + 0.1 * i;
  }
  return evaluate(minimum_jerk_through(times, points), t, 0);
}

TEST(TemplateEndState, ExactForPolynomialsOfDegreeFive) {
  std::mt19937 rng(2);
  std::normal_distribution<double> g;
  PolynomialTemplate p;
  p.coefficients = Eigen::MatrixXd::NullaryExpr(6, 2, [&] { return g(rng); });
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(300, 0.0, 1.3);
  const Eigen::MatrixXd y = p.evaluate(t, 0);
  for (bool at_end : {false, true}) {
    const EndState s = template_end_state(t, y, at_end), want = p.state(at_end ? 1.3 : 0.0);
    EXPECT_LT((s.position - want.position).norm(), 1e-9);
    EXPECT_LT((s.velocity - want.velocity).norm(), 1e-7);
    EXPECT_LT((s.acceleration - want.acceleration).norm(), 1e-4);
  }
}

TEST(Regenerate, MeetsTheNewBoundaryConditionsAndKeepsTheOthers) {
  std::mt19937 rng(4);
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(500, 0.0, 2.0);
  const Eigen::MatrixXd r0 = via_point_template(rng, 2, t);
  RegenerateOptions o;
  o.start.position = Eigen::Vector2d(-0.05, 0.02);
  o.end.velocity = Eigen::Vector2d(0.1, 0.0);
  const Regeneration r = regenerate(t, r0, o);
  const Kinematics& k = r.kinematics;
  const Eigen::Index n = t.size() - 1;
  EXPECT_LT((k.value[0].row(0).transpose() - o.start.position).norm(), 1e-10);
  EXPECT_LT((k.value[1].row(n).transpose() - o.end.velocity).norm(), 1e-9);
  const EndState own_end = template_end_state(t, r0, true);
  EXPECT_LT((k.value[0].row(n).transpose() - own_end.position).norm(), 1e-10);
  EXPECT_LT((r.end.position - own_end.position).norm(), 1e-15);
  // λ = 8 keeps the shape: within the extent's 10% of the template in the middle.
  EXPECT_LT((k.value[0].row(250) - r0.row(250)).norm(), 0.1 * (r0.colwise().maxCoeff() - r0.colwise().minCoeff()).norm());
}

TEST(Regenerate, IsAffineInvariant) {
  std::mt19937 rng(6);
  std::normal_distribution<double> g;
  for (int d : {2, 3}) {
    for (int trial = 0; trial < 10; ++trial) {
      const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(400, 0.0, 1.5);
      const Eigen::MatrixXd r0 = via_point_template(rng, d, t);
      const Eigen::MatrixXd A = Eigen::MatrixXd::NullaryExpr(d, d, [&] { return g(rng); });
      const Eigen::VectorXd b = Eigen::VectorXd::NullaryExpr(d, [&] { return g(rng); });
      RegenerateOptions o;
      o.lambda = 3.0 + 4.0 * trial;
      o.start = {Eigen::VectorXd::NullaryExpr(d, [&] { return 0.05 * g(rng); }),
                 Eigen::VectorXd::NullaryExpr(d, [&] { return 0.1 * g(rng); }),
                 Eigen::VectorXd::NullaryExpr(d, [&] { return g(rng); })};
      o.end = {Eigen::VectorXd::NullaryExpr(d, [&] { return 0.05 * g(rng); }),
               Eigen::VectorXd::NullaryExpr(d, [&] { return 0.1 * g(rng); }),
               Eigen::VectorXd::NullaryExpr(d, [&] { return g(rng); })};
      const Regeneration r = regenerate(t, r0, o);
      RegenerateOptions m = o;
      m.start = {A * o.start.position + b, A * o.start.velocity, A * o.start.acceleration};
      m.end = {A * o.end.position + b, A * o.end.velocity, A * o.end.acceleration};
      const Eigen::MatrixXd mapped_template = (r0 * A.transpose()).rowwise() + b.transpose();
      const Regeneration rm = regenerate(t, mapped_template, m);
      const Eigen::MatrixXd want = (r.kinematics.value[0] * A.transpose()).rowwise() + b.transpose();
      const double scale = want.cwiseAbs().maxCoeff();
      EXPECT_LT((rm.kinematics.value[0] - want).cwiseAbs().maxCoeff(), 1e-9 * scale) << d << " " << trial;
      const Eigen::MatrixXd want_v = r.kinematics.value[1] * A.transpose();
      EXPECT_LT((rm.kinematics.value[1] - want_v).cwiseAbs().maxCoeff(), 1e-9 * want_v.cwiseAbs().maxCoeff());
    }
  }
}

TEST(RegenerationTradeoff, JerkRisesAndErrorFallsWithLambda) {
  std::mt19937 rng(8);
  for (int demo = 0; demo < 5; ++demo) {
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(600, 0.0, 2.5);
    const Eigen::MatrixXd r0 = via_point_template(rng, 2, t);
    std::vector<double> lambdas;
    for (int i = 0; i <= 16; ++i) lambdas.push_back(0.5 * std::pow(2.0, i * 0.75));  // 0.5 … 2048 s⁻¹
    const Tradeoff f = regeneration_tradeoff(t, r0, lambdas);
    for (size_t i = 1; i < f.points.size(); ++i) {
      EXPECT_GE(f.points[i].total_jerk, f.points[i - 1].total_jerk * (1 - 1e-9)) << demo << " " << i;
      EXPECT_LE(f.points[i].error, f.points[i - 1].error * (1 + 1e-9)) << demo << " " << i;
    }
    // From the point-to-point minimum-jerk value towards the demonstration's own.
    EXPECT_NEAR(f.points.front().total_jerk / f.minimum_jerk, 1.0, 0.02) << demo;
    EXPECT_LE(f.points.back().total_jerk, f.demonstration_jerk * (1 + 1e-6));
    EXPECT_GT(f.points.back().total_jerk, 0.99 * f.demonstration_jerk) << demo;
    EXPECT_LT(f.points.back().error, 1e-3 * f.points.front().error) << demo;
  }
}

TEST(RegenerateOptions, ValidateNamesTheField) {
  RegenerateOptions o;
  o.start.velocity = Eigen::Vector3d::Zero();
  try {
    o.validate(2);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "start-velocity has 3 entries; the template has 2 coordinates");
  }
  o = {};
  o.lambda = 0;
  EXPECT_THROW(o.validate(2), OptionError);
}

}  // namespace
}  // namespace motionkit
