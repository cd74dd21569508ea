#pragma once
// Closed forms of the JA boundary-value problem (paper 000 §IV; formulas.md §1): the minimiser
// of ∫ |r'''|² dt + λ⁶ ∫ |r − r0|² dt on [0, T] with position, velocity and acceleration
// given at both ends, for a template r0 that is a time polynomial of degree ≤ 5 (eq. 32–34;
// a constant template is the fixed-target reach of eq. 31). The Euler–Lagrange equation
// r⁽⁶⁾ = λ⁶ (r − r0) gives r = r0 + a sum of the six modes exp(λ ρ t), ρ⁶ = 1.
//
// Numerically stable for any λT: growing modes are anchored at T (exp(λρ (t − T))), decaying
// ones at 0, so no term exceeds 1 on [0, T] and the 6 × 6 system stays well conditioned.

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>

#include "motionkit/smoothing/ja.hpp"

namespace motionkit {

// r0(t) = Σ_i coefficients(i, c) t^i for coordinate c (t in s from the start of the window).
struct PolynomialTemplate {
  Eigen::MatrixXd coefficients;  // (degree + 1) × d, degree ≤ 5

  // Derivative `order` (0–5) at times t: N × d.
  Eigen::MatrixXd evaluate(const Eigen::VectorXd& t, int order) const;
  // The position, velocity and acceleration at time t.
  EndState state(double t) const;
};

// The quintic with the given position, velocity and acceleration at 0 and T (the minimum-
// jerk trajectory between the two states; T > 0).
PolynomialTemplate quintic_between(const EndState& start, const EndState& end, double T);

// The solution r(t) = r0(t) + Σ_m φ_m(t) coefficients(m, ·) on the real, anchored basis
//   φ1 = e^{λ(t−T)},  φ2 = e^{−λt},  φ3,4 = e^{−λt/2} (cos, sin)(θt),
//   φ5,6 = e^{λ(t−T)/2} (cos, sin)(θ(t−T)),   θ = λ√3/2   (eq. 31 and 34).
struct JaClosedForm {
  PolynomialTemplate r0;
  double lambda = 0.0;  // s⁻¹
  double T = 0.0;       // s
  Eigen::Matrix<double, 6, Eigen::Dynamic> coefficients;  // 6 × d

  // Derivative `order` (0–5) at times t (any t; the modes are continued outside [0, T]).
  Eigen::MatrixXd evaluate(const Eigen::VectorXd& t, int order) const;
};

// The six basis functions' derivative `order` (0–5) at t, for λ and T.
std::array<double, 6> ja_mode_values(double lambda, double T, double t, int order);

// Solves the boundary-value problem for `r0` on [0, T]; every entry of `start` and `end`
// must be set (d entries each). Throws OptionError for λ ≤ 0, T ≤ 0, a degree above 5 or a
// missing or wrongly sized boundary condition.
JaClosedForm ja_closed_form(const PolynomialTemplate& r0, double T, double lambda, const EndState& start,
                            const EndState& end);

// The same solve with the 6 × 6 system of one (λ, T) factorised once: for solving many
// problems of one window length (RTJAMG's control loop).
class JaBoundarySolver {
 public:
  JaBoundarySolver(double lambda, double T);  // throws OptionError for λ ≤ 0 or T ≤ 0
  JaClosedForm solve(const PolynomialTemplate& r0, const EndState& start, const EndState& end) const;
  double lambda() const { return lambda_; }
  double T() const { return T_; }

 private:
  double lambda_, T_;
  Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu_;
};

// The fixed-target reach of eq. 31: template ≡ `target`, rest at both ends, from `start` to
// `target` over [0, T].
JaClosedForm ja_reach(const Eigen::VectorXd& start, const Eigen::VectorXd& target, double T, double lambda);

// ---- d = 2: the affine-orbit form (eq. 35–39) ----

// ζ = [[0, 1], [−1, 1]], the generator of a cyclic group of order 6 (ζ⁶ = I, eq. 37–38).
Eigen::Matrix2d zeta();
// ζ^k for any integer k (exact: integer entries).
Eigen::Matrix2d zeta_power(int k);
// exp(s ζ^k), from ζ^k's trace τ = ±1 and (ζ^k − τ/2 I)² = −¾ I (k = 3, 6: e^{∓s} I).
Eigen::Matrix2d orbit_exponential(int k, double s);

// r(t) = r0(t) + Σ_{k=1..6} exp(λ ζ^k t) p_k: six affine orbits superimposed on the template.
// Stored anchored: orbit k is exp(λ ζ^k (t − anchor[k])) q_k with anchor T for the growing
// orbits (k = 1, 5, 6) and 0 for the others, so p_k = exp(−λ ζ^k anchor_k) q_k (which may
// underflow to 0 for the growing orbits when λT is large; the anchored q_k do not).
struct AffineOrbits {
  PolynomialTemplate r0;  // d = 2
  double lambda = 0.0;
  double T = 0.0;
  std::array<Eigen::Matrix2d, 6> generator;  // ζ^k, k = 1…6 (index k − 1)
  std::array<Eigen::Vector2d, 6> p;          // the six points of eq. 39
  std::array<Eigen::Vector2d, 6> q;          // the same orbits anchored
  std::array<double, 6> anchor{};            // s: 0 or T

  // Derivative `order` (0–5) at times t: N × 2.
  Eigen::MatrixXd evaluate(const Eigen::VectorXd& t, int order) const;
  // Orbit k (1–6) alone, exp(λ ζ^k t) p_k, at times t: N × 2.
  Eigen::MatrixXd orbit(int k, const Eigen::VectorXd& t) const;
};

// The affine-orbit solution of the same problem (d must be 2). Throws OptionError otherwise.
AffineOrbits ja_affine_orbits(const PolynomialTemplate& r0, double T, double lambda, const EndState& start,
                              const EndState& end);

}  // namespace motionkit
