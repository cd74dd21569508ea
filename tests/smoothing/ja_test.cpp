#include "motionkit/smoothing/ja.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include "../../libanalysis/src/smoothing/ja_system.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/models/minimum_jerk.hpp"

namespace motionkit {
namespace {

Eigen::VectorXd grid(double t0, double t1, Eigen::Index n) { return Eigen::VectorXd::LinSpaced(n, t0, t1); }

TEST(JaSystem, IntervalPrecisionInvertsTheIntegratedNoiseCovariance) {
  for (double h : {0.3, 1.0, 2.5}) {
    Eigen::Matrix3d q;
    q << std::pow(h, 5) / 20, std::pow(h, 4) / 8, std::pow(h, 3) / 6, std::pow(h, 4) / 8, std::pow(h, 3) / 3, h * h / 2,
        std::pow(h, 3) / 6, h * h / 2, h;
    EXPECT_LT((q * detail::interval_precision(h) - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  }
}

// A second solve at the same λ reuses the factors: refining an unrefined solution gives the same
// states as a refined solve from scratch, and the marginals do not change; another λ refactors.
TEST(JaSystem, SolvingAgainAtTheSameLambdaReusesTheFactors) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 1e-3);
  const Eigen::Index n = 400;
  const Eigen::VectorXd t = grid(0, 0.8, n);
  Eigen::MatrixXd y(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) y.row(i) << std::sin(3 * t(i)) + noise(rng), std::cos(2 * t(i)) + noise(rng);
  const EndState none;
  detail::JaSystem fresh(t, y, JaBoundary::free, none, none), reused(t, y, JaBoundary::free, none, none);
  fresh.use_state_space();  // the factors and states of the square-root information smoother
  reused.use_state_space();
  fresh.solve(30.0, true);
  fresh.compute_marginals(false);
  reused.solve(30.0, false);
  reused.compute_marginals(false);
  const double trace = reused.trace_hat();
  reused.solve(30.0, true);
  reused.compute_marginals(false);
  EXPECT_EQ(reused.trace_hat(), trace);
  EXPECT_NEAR(reused.trace_hat(), fresh.trace_hat(), 1e-12 * fresh.trace_hat());
  double largest = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    largest = std::max(largest, (reused.states()[static_cast<size_t>(i)] - fresh.states()[static_cast<size_t>(i)]).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(largest, 1e-15);
  reused.solve(60.0, true);
  reused.compute_marginals(false);
  EXPECT_GT(reused.trace_hat(), 1.2 * trace);  // a larger λ follows the data more closely
}

// Orders 3–5 at the knots from the quintic Hermite pieces of the states (the route for fixed
// ends), averaged over the two pieces at a knot as kinematics_at_knots reports them.
std::array<Eigen::MatrixXd, 3> hermite_orders(const detail::JaSystem& system) {
  const Eigen::Index n = system.knots(), d = system.dims();
  std::array<Eigen::MatrixXd, 3> out;
  for (auto& m : out) m.resize(n, d);
  detail::Block left, right, previous_right;
  for (Eigen::Index i = 0; i < n; ++i) {
    detail::Block high;
    if (i + 1 < n) {
      detail::hermite_high_orders(system.states()[static_cast<size_t>(i)], system.states()[static_cast<size_t>(i + 1)],
                                  system.tau()(i + 1) - system.tau()(i), left, right);
      high = i > 0 ? detail::Block(0.5 * (left + previous_right)) : left;
      previous_right = right;
    } else {
      high = previous_right;
    }
    for (int k = 0; k < 3; ++k) out[static_cast<size_t>(k)].row(i) = high.row(k).head(d) / std::pow(system.scale(), k + 3);
  }
  return out;
}

Eigen::MatrixXd noisy_sines(const Eigen::VectorXd& t, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 5e-4);
  Eigen::MatrixXd y(t.size(), 2);
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    y.row(i) << 0.1 * std::sin(2.1 * t(i)) + noise(rng), 0.05 * std::cos(3.3 * t(i)) + 0.02 * t(i) + noise(rng);
  }
  return y;
}

// With free ends, jerk, snap and crackle come from the jumps of the fifth derivative
// (λ̃⁶ w̃ (r − y) at each knot), summed from the first knot where jerk and snap are 0: where
// differencing the states is still accurate (50 Hz, λΔt = 0.3; at 100 Hz the differences are
// already off by 2e-6 of the crackle's range, at 200 Hz by 1e-4) both routes agree, and the
// sums close: jerk and snap return to 0 at the last knot, the other natural end.
TEST(JaSystem, HigherOrdersFromTheJumpsAgreeWithTheHermitePieces) {
  const Eigen::VectorXd t = grid(0, 3, 151);
  const EndState none;
  // Fixed ends (rest; given positions, velocities and accelerations): the sums start from the
  // first piece's quintic over a long baseline, and agree with the Hermite pieces too.
  Eigen::MatrixXd y = noisy_sines(t, 3);
  EndState start{y.row(0).transpose(), Eigen::Vector2d(0.2, -0.1), Eigen::Vector2d::Zero()};
  EndState end{y.row(150).transpose(), Eigen::Vector2d::Zero(), Eigen::Vector2d(0.5, 0.0)};
  for (JaBoundary boundary : {JaBoundary::rest, JaBoundary::given}) {
    detail::JaSystem fixed(t, y, boundary, start, end);
    fixed.solve(15.0);
    const Kinematics k = detail::kinematics_at_knots(fixed, t);
    const auto hermite = hermite_orders(fixed);
    for (int order = 3; order <= 5; ++order) {
      const Eigen::MatrixXd& reference = hermite[static_cast<size_t>(order - 3)];
      EXPECT_LT((k.value[static_cast<size_t>(order)] - reference).cwiseAbs().maxCoeff(), 1e-6 * reference.cwiseAbs().maxCoeff())
          << "order " << order << (boundary == JaBoundary::rest ? ", rest" : ", given");
    }
  }
  detail::JaSystem system(t, y, JaBoundary::free, none, none);
  system.use_state_space();
  system.solve(15.0);
  const Kinematics k = detail::kinematics_at_knots(system, t);
  const auto hermite = hermite_orders(system);
  for (int order = 3; order <= 5; ++order) {
    const Eigen::MatrixXd& reference = hermite[static_cast<size_t>(order - 3)];
    const double scale = reference.cwiseAbs().maxCoeff();
    EXPECT_LT((k.value[static_cast<size_t>(order)] - reference).cwiseAbs().maxCoeff(), 1e-6 * scale) << "order " << order;
  }
  for (int order = 3; order <= 4; ++order) {
    const Eigen::MatrixXd& v = k.value[static_cast<size_t>(order)];
    EXPECT_LT(v.row(0).cwiseAbs().maxCoeff(), 1e-12 * v.cwiseAbs().maxCoeff()) << "order " << order;
    EXPECT_LT(v.row(v.rows() - 1).cwiseAbs().maxCoeff(), 1e-9 * v.cwiseAbs().maxCoeff()) << "order " << order;
  }
}

// At 500 Hz and λΔt ≈ 0.05, differencing refined states moved crackle by 1e-4 of its range
// when λ changed in its last bit; from the jumps (state-space form, free or rest ends) or from γ
// (banded form) it moves by what the fit itself moves.
TEST(JaSystem, CrackleIsStableToTheLastBitOfLambda) {
  const Eigen::VectorXd t = grid(0, 2, 1001);
  const Eigen::MatrixXd y = noisy_sines(t, 4);
  const EndState none;
  for (int form = 0; form < 3; ++form) {  // state space, banded, state space with rest ends
    const bool state_space = form != 1;
    const JaBoundary boundary = form == 2 ? JaBoundary::rest : JaBoundary::free;
    detail::JaSystem a(t, y, boundary, none, none), b(t, y, boundary, none, none);
    if (state_space) {
      a.use_state_space();
      b.use_state_space();
    }
    a.solve(25.0);
    b.solve(std::nextafter(25.0, 30.0));
    const Kinematics ka = detail::kinematics_at_knots(a, t), kb = detail::kinematics_at_knots(b, t);
    for (int order = 3; order <= 5; ++order) {
      const double scale = ka.value[static_cast<size_t>(order)].cwiseAbs().maxCoeff();
      EXPECT_LT((ka.value[static_cast<size_t>(order)] - kb.value[static_cast<size_t>(order)]).cwiseAbs().maxCoeff(), 1e-9 * scale)
          << "order " << order << (form == 0 ? ", state-space form" : form == 1 ? ", banded form" : ", rest ends");
    }
  }
}

// The banded form (even, gap-free, free ends) and the square-root information smoother solve the
// same problem by unrelated routes: they agree at every order and in every summary quantity,
// from short trials (the Woodbury columns span the whole trial) to long ones (they are cut where
// they have decayed, and from 4 decay lengths the cascades run in two halves), from heavy smoothing (λΔt = 0.015, near the banded form's limit) to none
// (λΔt = 50). The tolerances are the state-space form's own precision: below λΔt = 1 its jerk,
// summed from the jumps, drifts by up to ≈ 1e-7 of its range (from λΔt = 1 it takes the Hermite
// pieces, and the forms agree to 2e-9); its dof, from the marginal covariances, and the banded
// one, whose first-end term is a Woodbury correction in long double, agree to ≈ 1e-7.
TEST(JaSystem, TheBandedFormAgreesWithTheStateSpaceForm) {
  struct Case {
    Eigen::Index n;
    double rate, lambda;
    int dims;
  };
  const EndState none;
  for (const Case& c : {Case{16, 100, 30, 1}, Case{20, 100, 30, 2}, Case{151, 50, 15, 2}, Case{1001, 500, 25, 2},
                        Case{3000, 1000, 25, 3}, Case{5000, 1000, 15, 2}, Case{400, 100, 200, 2}, Case{12000, 1000, 40, 1},
                        Case{20000, 1000, 60, 2}, Case{200, 1, 8, 1}, Case{200, 1, 50, 2}}) {
    const Eigen::VectorXd t = grid(0, static_cast<double>(c.n - 1) / c.rate, c.n);
    const Eigen::MatrixXd y = noisy_sines(t, 7).leftCols(std::min(c.dims, 2));
    Eigen::MatrixXd data = y;
    if (c.dims == 3) {
      data.conservativeResize(c.n, 3);
      data.col(2) = y.col(0) - 0.5 * y.col(1);
    }
    detail::JaSystem banded(t, data, JaBoundary::free, none, none), state_space(t, data, JaBoundary::free, none, none);
    state_space.use_state_space();
    const std::string where = "n = " + std::to_string(c.n) + ", λΔt = " + std::to_string(c.lambda / c.rate);
    for (double lambda : {c.lambda, 1.3 * c.lambda}) {
      banded.solve(lambda);
      state_space.solve(lambda);
      ASSERT_TRUE(banded.banded()) << where;
      banded.compute_marginals(false);
      state_space.compute_marginals(false);
      const Kinematics kb = detail::kinematics_at_knots(banded, t), ks = detail::kinematics_at_knots(state_space, t);
      for (int order = 0; order <= 5; ++order) {
        const Eigen::MatrixXd& reference = ks.value[static_cast<size_t>(order)];
        const double scale = reference.cwiseAbs().maxCoeff();
        // (From λΔt = 1 on, the state-space form takes orders 3–5 from the Hermite pieces.)
        // Positions to a few units in the last place (a double-precision residual near the ends
        // once left them off by 4e-14, invisible at 1e-12).
        const double tolerance = order == 0 ? 2e-15 : order == 1 ? 1e-12 : order == 3 && c.lambda < c.rate ? 2e-7 : 2e-9;
        EXPECT_LT((kb.value[static_cast<size_t>(order)] - reference).cwiseAbs().maxCoeff(), tolerance * scale)
            << where << ", order " << order;
      }
      EXPECT_NEAR(banded.trace_hat(), state_space.trace_hat(), 1e-6 * state_space.trace_hat()) << where;
      // RSS to 1e-10, or to what residuals at the positions' last bit allow (λΔt = 50 interpolates).
      const double rss = state_space.weighted_rss();
      const double floor = 4e-16 * data.cwiseAbs().maxCoeff() * std::sqrt(static_cast<double>(data.size()) * rss);
      EXPECT_NEAR(banded.weighted_rss(), rss, 1e-10 * rss + floor) << where;
      EXPECT_NEAR(banded.penalty_scaled(), state_space.penalty_scaled(), 1e-9 * state_space.penalty_scaled()) << where;
      EXPECT_NEAR(banded.log_det(), state_space.log_det(), 1e-10 * std::abs(state_space.log_det())) << where;
    }
  }
}

// The banded form is taken exactly where it applies; bands move a system to the state-space form.
TEST(JaSystem, TheBandedFormIsUsedForEvenGapFreeTrialsWithFreeEnds) {
  const Eigen::VectorXd t = grid(0, 1, 101);
  const Eigen::MatrixXd y = noisy_sines(t, 8);
  const EndState none;
  EXPECT_TRUE(detail::JaSystem(t, y, JaBoundary::free, none, none).banded_applies());
  EXPECT_FALSE(detail::JaSystem(t, y, JaBoundary::rest, none, none).banded_applies());
  Eigen::MatrixXd gap = y;
  gap(50, 1) = std::nan("");
  EXPECT_FALSE(detail::JaSystem(t, gap, JaBoundary::free, none, none).banded_applies());
  Eigen::VectorXd uneven = t;
  uneven(40) += 0.003;
  EXPECT_FALSE(detail::JaSystem(uneven, y, JaBoundary::free, none, none).banded_applies());
  EXPECT_FALSE(detail::JaSystem(t.head(15), y.topRows(15), JaBoundary::free, none, none).banded_applies());
  detail::JaSystem system(t, y, JaBoundary::free, none, none);
  system.solve(0.5);  // λΔt = 0.005: below the banded form's range, the state-space form solves
  EXPECT_FALSE(system.banded());
  system.solve(20.0);
  EXPECT_TRUE(system.banded());
  system.compute_marginals(true);
  EXPECT_FALSE(system.banded());
  EXPECT_EQ(system.marginals().size(), 101u);
}

// Fixed-target reaching (formulas.md §1): template ≡ 1, rest-to-rest from 0 to 1 in T = 1.
JaResult reach_to_target(double lambda) {
  const Eigen::Index n = 4001;
  const Eigen::VectorXd t = grid(0, 1, n);
  JaOptions o;
  o.lambda = lambda;
  o.boundary = JaBoundary::given;
  o.start = {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)};
  o.end = {Eigen::VectorXd::Ones(1), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)};
  return ja_smooth(t, Eigen::MatrixXd::Ones(n, 1), o);
}

TEST(Ja, PaperReachingVectorReversalThreshold) {
  // Speed first turns negative at λ·T = 5.5496; at λ = 6.5 from t ≈ 0.737, max position ≈ 1.0198.
  EXPECT_GE(reach_to_target(5.50).kinematics.value[1].minCoeff(), -1e-9);
  EXPECT_LT(reach_to_target(5.60).kinematics.value[1].minCoeff(), 0.0);
  const JaResult r = reach_to_target(6.5);
  const Eigen::VectorXd& v = r.kinematics.value[1].col(0);
  Eigen::Index first_negative = -1;
  for (Eigen::Index i = 1; i < v.size() - 1; ++i) {
    if (v(i) < 0) {
      first_negative = i;
      break;
    }
  }
  ASSERT_GE(first_negative, 0);
  EXPECT_NEAR(r.kinematics.t(first_negative), 0.737, 0.002);
  EXPECT_NEAR(r.kinematics.value[0].maxCoeff(), 1.0198, 5e-4);
}

TEST(Ja, SmallLambdaReachIsCloseToMinimumJerk) {
  const JaResult r = reach_to_target(1.0);
  MinimumJerkReach mj{Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1), 0.0, 1.0};
  EXPECT_LT((r.kinematics.value[0] - evaluate(mj, r.kinematics.t, 0)).cwiseAbs().maxCoeff(), 2e-3);
  Eigen::Index peak;
  r.kinematics.value[1].col(0).maxCoeff(&peak);
  EXPECT_NEAR(r.kinematics.t(peak), 0.5, 1e-3);
}

TEST(Ja, InteriorFrequencyResponse) {
  // Gain λ⁶/(λ⁶ + ω⁶) on a long sinusoid, measured away from the ends.
  const double lambda = 20.0;  // sampled at 1 kHz
  const Eigen::VectorXd t = grid(0, 20, 20001);
  for (double ratio : {0.5, 1.0, 1.3}) {
    const double omega = ratio * lambda;
    const Eigen::MatrixXd y = (omega * t.array()).sin().matrix();
    JaOptions o;
    o.lambda = lambda;
    const JaResult r = ja_smooth(t, y, o);
    const Eigen::Index a = 5000, b = 15000;
    const Eigen::VectorXd s = (omega * t.segment(a, b - a).array()).sin().matrix();
    const double gain = r.kinematics.value[0].col(0).segment(a, b - a).dot(s) / s.squaredNorm();
    EXPECT_NEAR(gain, std::pow(lambda, 6) / (std::pow(lambda, 6) + std::pow(omega, 6)), 2e-3) << "ω/λ = " << ratio;
  }
}

TEST(Ja, AffineInvariance) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0, 0.01);
  const Eigen::VectorXd t = grid(0, 2, 400);
  Eigen::MatrixXd y(400, 2);
  for (Eigen::Index i = 0; i < 400; ++i) y.row(i) << std::sin(3 * t(i)) + noise(rng), std::cos(2 * t(i)) + noise(rng);
  Eigen::Matrix2d m;
  m << 1.5, -0.4, 0.7, 2.0;
  const Eigen::RowVector2d shift(3.0, -1.0);
  JaOptions o;
  o.lambda = 30;
  const JaResult a = ja_smooth(t, y, o);
  const JaResult b = ja_smooth(t, (y * m.transpose()).rowwise() + shift, o);
  for (int k = 0; k < 6; ++k) {
    Eigen::MatrixXd mapped = a.kinematics.value[static_cast<size_t>(k)] * m.transpose();
    if (k == 0) mapped.rowwise() += shift;
    // Exact up to rounding; order k is a k-th difference of positions at the sampling scale,
    // so it keeps about one digit less per order.
    const double scale = mapped.cwiseAbs().maxCoeff();
    EXPECT_LT((mapped - b.kinematics.value[static_cast<size_t>(k)]).cwiseAbs().maxCoeff(), 1e-11 * std::pow(10.0, k) * scale)
        << "order " << k;
  }
}

TEST(Ja, DerivativesAgreeWithFiniteDifferencesOfTheSpline) {
  std::mt19937 rng(8);
  std::normal_distribution<double> noise(0, 0.002);
  const Eigen::VectorXd t = grid(0, 1.5, 301);
  Eigen::MatrixXd y(301, 1);
  for (Eigen::Index i = 0; i < 301; ++i) y(i, 0) = std::sin(4 * t(i)) + noise(rng);
  JaOptions o;
  o.lambda = 40;
  const JaResult r = ja_smooth(t, y, o);
  const double h = 1e-6;
  // Mid-points of pieces: the 5th derivative jumps at the knots.
  const Eigen::VectorXd probe = grid(0.0025, 1.4975, 300).segment(10, 280);
  const Kinematics at = evaluate(r.spline, probe);
  const Kinematics plus = evaluate(r.spline, (probe.array() + h).matrix());
  const Kinematics minus = evaluate(r.spline, (probe.array() - h).matrix());
  for (int k = 0; k < 5; ++k) {
    const Eigen::MatrixXd fd = (plus.value[static_cast<size_t>(k)] - minus.value[static_cast<size_t>(k)]) / (2 * h);
    const Eigen::MatrixXd& exact = at.value[static_cast<size_t>(k + 1)];
    EXPECT_LT((fd - exact).cwiseAbs().maxCoeff(), 1e-4 * (1 + exact.cwiseAbs().maxCoeff())) << "order " << k + 1;
  }
  // Evaluating at the knots reproduces the sample-time kinematics (orders 0–2 exactly).
  const Kinematics knots = evaluate(r.spline, t);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT((knots.value[static_cast<size_t>(k)] - r.kinematics.value[static_cast<size_t>(k)]).cwiseAbs().maxCoeff(),
              1e-9 * (1 + r.kinematics.value[static_cast<size_t>(k)].cwiseAbs().maxCoeff()));
  }
}

// Without the spline the result carries the same kinematics and summary, and no copy of the states.
TEST(Ja, TheSplineCanBeLeftOut) {
  const Eigen::VectorXd t = grid(0, 2, 401);
  const Eigen::MatrixXd y = noisy_sines(t, 9);
  JaOptions o;
  o.lambda = 20;
  const JaResult with = ja_smooth(t, y, o);
  o.spline = false;
  const JaResult without = ja_smooth(t, y, o);
  EXPECT_EQ(with.spline.knots.size(), 401);
  EXPECT_EQ(without.spline.knots.size(), 0);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(without.spline.state[static_cast<size_t>(k)].size(), 0);
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(without.kinematics.value[static_cast<size_t>(k)], with.kinematics.value[static_cast<size_t>(k)]) << "order " << k;
  }
  EXPECT_EQ(without.summary.dof, with.summary.dof);
}

// A JaSmoother reused over trials of different lengths, grids, gaps, boundaries and outputs gives
// ja_smooth's results bit for bit; a refused trial leaves it usable.
TEST(Ja, AReusedSmootherGivesTheResultsOfFreshCalls) {
  struct Case {
    Eigen::Index n;
    JaBoundary boundary;
    bool bands, spline, uneven, gap;
  };
  JaSmoother smoother;
  int index = 0;
  for (const Case& c : {Case{801, JaBoundary::free, false, false, false, false}, Case{801, JaBoundary::free, false, true, false, false},
                        Case{801, JaBoundary::corrected, true, true, false, false}, Case{801, JaBoundary::free, false, false, false, false},
                        Case{300, JaBoundary::rest, false, true, true, false}, Case{1200, JaBoundary::free, true, false, false, true},
                        Case{1200, JaBoundary::free, false, false, false, false}, Case{40, JaBoundary::corrected, false, true, false, false}}) {
    Eigen::VectorXd t = grid(0, static_cast<double>(c.n - 1) / 200, c.n);
    if (c.uneven) t += 0.001 * (3.0 * t.array()).sin().matrix();
    Eigen::MatrixXd y = noisy_sines(t, static_cast<unsigned>(20 + index));
    if (c.gap) y.middleRows(c.n / 2, 20).setConstant(std::numeric_limits<double>::quiet_NaN());
    JaOptions o;
    o.lambda = 15 + index;
    o.boundary = c.boundary;
    o.bands = c.bands;
    o.spline = c.spline;
    const std::string where = "case " + std::to_string(index++);
    const JaResult fresh = ja_smooth(t, y, o);
    const JaResult& reused = smoother.smooth(t, y, o);
    EXPECT_EQ(reused.kinematics.t, fresh.kinematics.t) << where;
    for (size_t k = 0; k < 6; ++k) {
      EXPECT_EQ(reused.kinematics.value[k], fresh.kinematics.value[k]) << where << ", order " << k;
      EXPECT_EQ(reused.kinematics.sd[k], fresh.kinematics.sd[k]) << where << ", order " << k;
    }
    EXPECT_EQ(reused.spline.knots, fresh.spline.knots) << where;
    for (size_t k = 0; k < 3; ++k) EXPECT_EQ(reused.spline.state[k], fresh.spline.state[k]) << where;
    EXPECT_EQ(reused.summary.dof, fresh.summary.dof) << where;
    EXPECT_EQ(reused.summary.rss, fresh.summary.rss) << where;
    EXPECT_EQ(reused.summary.noise_sd, fresh.summary.noise_sd) << where;
    EXPECT_EQ(reused.summary.log_det, fresh.summary.log_det) << where;
    EXPECT_EQ(reused.summary.gaps, fresh.summary.gaps) << where;
    if (index == 4) {
      const Eigen::MatrixXd all_nan = Eigen::MatrixXd::Constant(c.n, 2, std::numeric_limits<double>::quiet_NaN());
      EXPECT_THROW(smoother.smooth(t, all_nan, o), InputError);
    }
  }
}

TEST(Ja, TheFitIsC4AtTheKnots) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0, 0.01);
  const Eigen::VectorXd t = grid(0, 1, 101);
  Eigen::MatrixXd y = Eigen::MatrixXd::NullaryExpr(101, 2, [&] { return noise(rng); });
  JaOptions o;
  o.lambda = 50;
  const JaResult r = ja_smooth(t, y, o);
  for (Eigen::Index i = 10; i < 90; i += 7) {
    Eigen::VectorXd around(2);
    around << t(i) - 1e-9, t(i) + 1e-9;
    const Kinematics k = evaluate(r.spline, around);
    for (int order = 3; order <= 4; ++order) {
      const auto& v = k.value[static_cast<size_t>(order)];
      EXPECT_LT((v.row(0) - v.row(1)).cwiseAbs().maxCoeff(), 1e-5 * (1 + v.cwiseAbs().maxCoeff()))
          << "order " << order << " at knot " << i;
    }
  }
}

TEST(Ja, BoundaryModesImposeTheirEndStates) {
  const Eigen::VectorXd t = grid(0, 1, 201);
  Eigen::MatrixXd y(201, 2);
  for (Eigen::Index i = 0; i < 201; ++i) y.row(i) << t(i) * t(i), std::sin(5 * t(i));
  JaOptions o;
  o.lambda = 20;
  o.boundary = JaBoundary::rest;
  JaResult r = ja_smooth(t, y, o);
  for (Eigen::Index e : {Eigen::Index{0}, Eigen::Index{200}}) {
    EXPECT_LT(r.kinematics.value[1].row(e).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT(r.kinematics.value[2].row(e).cwiseAbs().maxCoeff(), 1e-7);
  }
  EXPECT_EQ(r.summary.nullity, 1);
  o.boundary = JaBoundary::given;
  o.start.position = Eigen::Vector2d(0.5, -0.5);
  o.end.velocity = Eigen::Vector2d(2.0, 1.0);
  r = ja_smooth(t, y, o);
  EXPECT_LT((r.kinematics.value[0].row(0) - Eigen::RowVector2d(0.5, -0.5)).norm(), 1e-12);
  EXPECT_LT((r.kinematics.value[1].row(200) - Eigen::RowVector2d(2.0, 1.0)).norm(), 1e-9);
  EXPECT_EQ(r.summary.nullity, 1);
}

TEST(Ja, GapInsideAReachIsBridged) {
  // 100 ms of NaN in the middle of a 0.1 m, 0.8 s minimum-jerk reach sampled at 200 Hz with
  // 0.5 mm noise: the bridged positions stay within 1 mm of the truth.
  std::mt19937 rng(21);
  std::normal_distribution<double> noise(0, 0.0005);
  const Eigen::VectorXd t = grid(0, 1.4, 281);
  MinimumJerkReach reach{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.08, 0.06), 0.3, 0.8};
  const Eigen::MatrixXd truth = evaluate(reach, t, 0);
  Eigen::MatrixXd y = truth + Eigen::MatrixXd::NullaryExpr(281, 2, [&] { return noise(rng); });
  for (Eigen::Index i = 130; i < 150; ++i) y.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
  JaOptions o;
  o.lambda = 30;
  const JaResult r = ja_smooth(t, y, o);
  EXPECT_EQ(r.summary.gaps, 20);
  const double worst = (r.kinematics.value[0].middleRows(130, 20) - truth.middleRows(130, 20)).rowwise().norm().maxCoeff();
  EXPECT_LT(worst, 0.001) << "largest error inside the gap: " << worst << " m";
  EXPECT_TRUE(r.kinematics.value[5].allFinite());
}

TEST(Ja, UnevenSamplingAgreesWithEvenSampling) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> jitter(-0.4, 0.4);
  const Eigen::Index n = 401;
  const Eigen::VectorXd even = grid(0, 2, n);
  Eigen::VectorXd uneven = even;
  for (Eigen::Index i = 1; i < n - 1; ++i) uneven(i) += jitter(rng) * 0.005;
  auto curve = [](const Eigen::VectorXd& t) {
    Eigen::MatrixXd y(t.size(), 2);
    for (Eigen::Index i = 0; i < t.size(); ++i) y.row(i) << std::sin(2 * t(i)) + 0.3 * std::sin(5 * t(i)), std::cos(3 * t(i));
    return y;
  };
  JaOptions o;
  o.lambda = 25;
  const JaResult a = ja_smooth(even, curve(even), o);
  const JaResult b = ja_smooth(uneven, curve(uneven), o);
  const Eigen::VectorXd probe = grid(0.2, 1.8, 161);
  const Kinematics ka = evaluate(a.spline, probe), kb = evaluate(b.spline, probe);
  for (int k = 0; k < 4; ++k) {
    const double scale = ka.value[static_cast<size_t>(k)].cwiseAbs().maxCoeff();
    EXPECT_LT((ka.value[static_cast<size_t>(k)] - kb.value[static_cast<size_t>(k)]).cwiseAbs().maxCoeff(), 1e-3 * scale)
        << "order " << k;
  }
}

TEST(Ja, NoiseEstimateAndBandCoverage) {
  std::mt19937 rng(13);
  const double sd = 0.003;
  std::normal_distribution<double> noise(0, sd);
  const Eigen::VectorXd t = grid(0, 4, 801);
  Eigen::MatrixXd truth(801, 2);
  for (Eigen::Index i = 0; i < 801; ++i) truth.row(i) << 0.1 * std::sin(2 * t(i)), 0.05 * std::cos(3.5 * t(i));
  const Eigen::MatrixXd y = truth + Eigen::MatrixXd::NullaryExpr(801, 2, [&] { return noise(rng); });
  JaOptions o;
  o.lambda = 25;
  o.bands = true;
  const JaResult r = ja_smooth(t, y, o);
  EXPECT_NEAR(r.summary.noise_sd, sd, 0.15 * sd);
  EXPECT_GT(r.summary.dof, 3.0);
  EXPECT_LT(r.summary.dof, 801.0);
  ASSERT_TRUE(r.kinematics.has_bands());
  int inside = 0, total = 0;
  for (Eigen::Index i = 0; i < 801; ++i) {
    for (int c = 0; c < 2; ++c, ++total) {
      inside += std::abs(r.kinematics.value[0](i, c) - truth(i, c)) < 2 * r.kinematics.sd[0](i, c);
    }
  }
  const double coverage = static_cast<double>(inside) / total;
  EXPECT_GT(coverage, 0.85) << coverage;
  for (const auto& m : r.kinematics.sd) EXPECT_TRUE((m.array() > 0).all());
}

TEST(Ja, BadInputIsRefusedClearly) {
  const Eigen::VectorXd t = grid(0, 1, 10);
  const Eigen::MatrixXd y = Eigen::MatrixXd::Zero(10, 2);
  JaOptions o;
  o.lambda = 0;
  try {
    ja_smooth(t, y, o);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("lambda = 0: must be a finite number > 0"), std::string::npos);
  }
  o.lambda = 25;
  EXPECT_THROW(ja_smooth(grid(0, 1, 2), Eigen::MatrixXd::Zero(2, 1), o), InputError);
  const Eigen::MatrixXd all_nan = Eigen::MatrixXd::Constant(10, 2, std::numeric_limits<double>::quiet_NaN());
  try {
    ja_smooth(t, all_nan, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3 observed samples"), std::string::npos);
  }
  o.start.position = Eigen::Vector3d::Zero();
  o.boundary = JaBoundary::given;
  EXPECT_THROW(ja_smooth(t, y, o), OptionError);
}

// Every argument's shape is checked and named (issue 20): no read past an array, no segfault.
TEST(JaSmooth, ShapesAreCheckedAndNamed) {
  auto message = [](auto&& call) {
    try {
      call();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(100, 0.0, 0.99);
  JaOptions o;
  EXPECT_EQ(message([&] { ja_smooth(t, Eigen::MatrixXd::Zero(50, 1), o); }),
            "JA smoothing: t has 100 times but y has 50 rows; one row per time");
  Eigen::VectorXd uneven = t;
  uneven(50) += 0.003;
  EXPECT_EQ(message([&] { ja_smooth(uneven, Eigen::MatrixXd::Zero(100, 4), o); }),
            "JA smoothing: y has 4 columns; 1 to 3 coordinates are supported");
  EXPECT_EQ(message([&] { ja_smooth(t, Eigen::MatrixXd::Zero(100, 4), o); }),
            "JA smoothing: y has 4 columns; 1 to 3 coordinates are supported");
  Eigen::VectorXd backwards = t;
  backwards(10) = backwards(9);
  EXPECT_EQ(message([&] { ja_smooth(backwards, Eigen::MatrixXd::Zero(100, 1), o); }),
            "JA smoothing: t[10] = 0.09: times must be finite and strictly increasing");
  o.spline = false;
  const JaResult r = ja_smooth(t, Eigen::MatrixXd::Zero(100, 2), o);
  EXPECT_EQ(message([&] { evaluate(r.spline, t); }),
            "evaluate: the spline is empty (JaOptions::spline was false, or no fit made it)");
}

}  // namespace
}  // namespace motionkit
