#pragma once
// Constants of motion, duration predictions and smoothness metrics of one movement (paper 000
// §II-E/F; formulas.md §2–3; docs/invariants.md), from a smoothed trajectory's derivatives.

#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/table.hpp"

namespace motionkit {

// The time series of the minimum-jerk constants of motion at the trajectory's times:
// G5 = ½ r5·r5, G3 = r3·r5 − ½ r4·r4, G1 = r1·r5 − r2·r4 + ½ r3·r3, D3 = 2 G1 (formulas.md §3).
struct InvariantSeries {
  Eigen::VectorXd G5, G3, G1, D3;
};
InvariantSeries invariant_series(const Kinematics& k);

// Derivative `order` (0–5) at time t, from the Taylor expansion of the sample at `anchor`
// (its orders up to 5): exact within a piece of a piecewise quintic (the JA spline, the
// minimum-jerk profile), so integrals and onset values do not depend on the sampling.
// One point's coordinates (d ≤ 3) without a heap allocation: the integrals below evaluate it
// at six points per sample interval.
using CoordinateVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
CoordinateVector derivative_at(const Kinematics& k, Eigen::Index anchor, double t, int order);

// A_n = ∫ |r^(n)|² dt over [a, b] (n = 1…5), by 6-point Gauss–Legendre per sample interval
// on the Taylor expansion of the interval's inner sample: exact for piecewise quintics.
double mean_squared_derivative_cost(const Kinematics& k, double a, double b, int n);

// (1/(b − a)) ∫ D3 dt over [a, b], by the same quadrature: the time average for which the
// duration identity D3·T = 5 A3 + [2 r1·r4 − 4 r2·r3] (eq. 21–23) holds for any trajectory.
double d3_time_average(const Kinematics& k, double a, double b);

// The movement's trajectory the invariants are computed on: the JA fit (paper 000 eq. 28–30)
// of the samples (t, y; NaN rows are gaps) strictly inside (start_t, stop_t), with rest
// (zero velocity and acceleration) at `start` and `end` at the two ends, at `lambda` s⁻¹, or,
// with lambda ≤ 0, at the λ GCV chooses for this boundary-value problem (times
// `lambda_factor`). Unlike the trial's free-boundary smooth, it does not blur the jerk step at
// the onset. Throws InputError for fewer than 3 samples inside.
Kinematics rest_to_rest_kinematics(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double start_t, double stop_t,
                                   const Eigen::VectorXd& start, const Eigen::VectorXd& end, double lambda,
                                   double lambda_factor = 1.0);

struct InvariantOptions {
  double middle_fraction = 0.8;  // statistics of G5, G3, G1, D3 over the middle part, in (0, 1]
  double sparc_cutoff_hz = 10.0;        // Balasubramanian et al. 2015
  double sparc_amplitude_threshold = 0.05;
  int sparc_padding = 4;                // zero padding level: FFT length 2^(ceil(log2 n) + padding)
  // The rest-to-rest fit's λ: gcv (chosen for the movement's boundary-value problem) or
  // crackle (the trial's automatic order-5 λ), times lambda_factor.
  std::string lambda = "gcv";
  double lambda_factor = 1.0;           // > 0
  void validate() const;
};

struct MovementInvariants {
  int index = 0;
  double start_t = 0.0, stop_t = 0.0;  // s, the window used (the minimum-jerk fit's t0, t0 + T)
  double L = 0.0;                      // unit, distance between the positions at start and stop
  double D3_mean = 0.0, D3_sd = 0.0, D3_cv = 0.0;  // over the middle fraction
  double G5_mean = 0.0, G5_cv = 0.0, G3_mean = 0.0, G3_cv = 0.0, G1_mean = 0.0, G1_cv = 0.0;
  double A2 = 0.0, A3 = 0.0;           // unit²/s³, unit²/s⁵
  double T_measured = 0.0;             // s, stop − start
  double T_eq18_jerk = 0.0;            // (60 L / |r3(start)|)^(1/3)
  double T_eq18_r5 = 0.0;              // (720 L / mean |r5|)^(1/5), |r5| averaged over the middle
  double T_eq19_A2 = 0.0;              // (120 L² / (7 A2))^(1/3)
  double T_eq19_A3 = 0.0;              // (720 L² / A3)^(1/5)
  double T_eq23 = 0.0;                 // (5 A3 + [2 r1·r4 − 4 r2·r3]) / D3_mean
  double T_eq20 = 0.0;                 // (6 L / |r2(start)|)^(1/2): minimum acceleration (∞ for minimum jerk)
  double power_law_exponent = 0.0;     // β of log v = log k + β log κ (two-thirds law: β = −1/3)
  double power_law_gain = 0.0;         // k
  double power_law_r2 = 0.0;           // NaN for 1-D or straight movements
  double sparc = 0.0;                  // spectral arc length of the speed (≤ 0; closer to 0 is smoother)
  double ldlj = 0.0;                   // −ln( T³ / v_peak² ∫ |r3|² dt )
};

// The invariants of the movement occupying [start_t, stop_t] of `k` (N ≥ 2 samples inside).
// Throws InputError when the window holds fewer than 2 samples.
MovementInvariants movement_invariants(const Kinematics& k, double start_t, double stop_t, const InvariantOptions& options);

// SPARC of a speed profile sampled evenly at `rate_hz` (Balasubramanian et al. 2015).
double sparc(const Eigen::VectorXd& speed, double rate_hz, const InvariantOptions& options);

// The `invariants` table of docs/hdf5-schema.md.
Table invariants_table(const std::vector<MovementInvariants>& rows);

}  // namespace motionkit
