#pragma once
// Closed-form minimum-jerk trajectories (paper 000 §II; formulas.md §2): the rest-to-rest
// reach and the minimum-jerk path through via points. Written once here; generators, fits and
// tests use these.

#include <Eigen/Core>
#include <vector>

namespace motionkit {

// Rest-to-rest minimum-jerk reach from `start` to `end` (d-vectors) over [t0, t0 + T].
// Before t0 the position is `start`, after t0 + T it is `end`, all derivatives zero.
struct MinimumJerkReach {
  Eigen::VectorXd start;
  Eigen::VectorXd end;
  double t0 = 0.0;  // s
  double T = 1.0;   // s, > 0
};

// Derivative `order` (0 = position … 5 = crackle) at times `t`: N × d.
// x(τ) = x0 + (x1 − x0)(10τ³ − 15τ⁴ + 6τ⁵), τ = (t − t0)/T.
Eigen::MatrixXd evaluate(const MinimumJerkReach& reach, const Eigen::VectorXd& t, int order);

// A piecewise quintic: segment i covers [knots[i], knots[i+1]] with
// x(t) = Σ_k coefficients[i](k, c) (t − knots[i])^k for coordinate c.
struct PiecewiseQuintic {
  std::vector<double> knots;                    // strictly increasing, ≥ 2
  std::vector<Eigen::Matrix<double, 6, Eigen::Dynamic>> coefficients;  // one 6 × d per segment
};

// Derivative `order` (0–5) at times `t` (clamped to [knots.front(), knots.back()] with the
// end state held: zero derivatives outside).
Eigen::MatrixXd evaluate(const PiecewiseQuintic& path, const Eigen::VectorXd& t, int order);

// The minimum-jerk path through `points` (rows, m + 1 of them, d columns) at `times`
// (m + 1 strictly increasing), at rest (zero velocity and acceleration) at both ends: a
// quintic per segment, continuous to the 4th derivative at interior via points
// (Flash & Hogan 1985). Throws OptionError for fewer than 2 points or non-increasing times.
PiecewiseQuintic minimum_jerk_through(const std::vector<double>& times, const Eigen::MatrixXd& points);

}  // namespace motionkit
