#pragma once
// Constants of motion, duration predictions and smoothness metrics of one movement (paper 000
// §II-E/F; formulas.md §2–3; docs/invariants.md), from a smoothed trajectory's derivatives.

#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/table.hpp"
#include "motionkit/core/trial.hpp"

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

// The smoothing behind SPARC and LDLJ (`--metrics-smoothing`), parsed from
//   trial            the trial's own smooth (`--smoother`, `--lambda`)
//   ja:HZ            the JA smoother at λ = 2π HZ s⁻¹ (cutoff HZ Hz), corrected ends
//   ja:auto          the JA smoother at the λ `--lambda auto` chooses for velocity (the default)
//   butterworth:HZ   scipy.signal.butter(4, HZ, fs) + filtfilt of the positions on an even grid at
//                    the median step (linear interpolation over gaps), speed by central differences
// HZ > 0 and finite. Default ja:auto (docs/invariants.md says why).
struct MetricsSmoothing {
  std::string method = "ja";  // trial | ja | butterworth
  double cutoff_hz = 0.0;     // ja, butterworth: Hz; ja: 0 = auto
  // Throws OptionError naming the value and the rule.
  static MetricsSmoothing parse(const std::string& text);
  std::string str() const;
};

struct InvariantOptions {
  double middle_fraction = 0.8;  // statistics of G5, G3, G1, D3 over the middle part, in (0, 1]
  double sparc_cutoff_hz = 10.0;        // Balasubramanian et al. 2015
  double sparc_amplitude_threshold = 0.05;
  int sparc_padding = 4;                // zero padding level: FFT length 2^(ceil(log2 n) + padding)
  // The movement's trajectory: `corrected` = the JA smooth of its samples with free ends
  // corrected for the natural spline's end bias (movement_kinematics; the default), `rest` =
  // the rest-to-rest JA fit between the minimum-jerk fit's end states (rest_to_rest_kinematics;
  // it imposes the model's boundary conditions).
  std::string ends = "corrected";
  // Its λ: crackle (the trial's automatic order-5 λ) or gcv (chosen for the movement's own
  // problem), times lambda_factor, then at most invariant_lambda_cap (corrected ends).
  std::string lambda = "crackle";
  double lambda_factor = 1.0;           // > 0
  std::string metrics_smoothing = "ja:auto";  // MetricsSmoothing::parse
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
  double ldlj = 0.0;                   // −ln( T³ / v_peak² ∫ (d²v/dt²)² dt ), v the speed (2015; log_dimensionless_jerk)
  double ldlj_jerk = 0.0;              // −ln( T³ / v_peak² ∫ |r3|² dt ), r3 the jerk vector
  double lambda = 0.0;                 // s⁻¹, λ of the movement's trajectory (NaN: the trial's smooth)
};

// The invariants of the movement occupying [start_t, stop_t] of `k` (N ≥ 2 samples inside).
// Throws InputError when the window holds fewer than 2 samples.
MovementInvariants movement_invariants(const Kinematics& k, double start_t, double stop_t, const InvariantOptions& options);

// The largest λ (s⁻¹) at which the 5th derivative of a JA smooth of a movement (extent L,
// duration T, coordinates up to `scale` in magnitude, sample interval dt) stays above the
// rounding floor: (λ dt)⁶ ε scale ≤ 1e-3 · 720 L (dt/T)⁵, and λ dt ≤ 1 (docs/invariants.md,
// "The λ rule"). All arguments > 0.
double invariant_lambda_cap(double dt, double L, double T, double scale);

// The movement's trajectory the invariants are computed on by default: the JA smooth (corrected
// free ends: a quintic is kept up to the ends, nothing is imposed there) of the samples (t, y;
// NaN rows are gaps) in [start_t, stop_t] at `lambda` s⁻¹ × lambda_factor, or,
// with lambda ≤ 0, at the λ GCV chooses for these samples (× lambda_factor), in either case at
// most invariant_lambda_cap. The λ used is returned in *used when given. Throws InputError for
// fewer than 4 observed samples inside.
Kinematics movement_kinematics(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double start_t, double stop_t,
                               double lambda, double lambda_factor = 1.0, double* used = nullptr);

// SPARC of a speed profile sampled evenly at `rate_hz` (Balasubramanian et al. 2015).
double sparc(const Eigen::VectorXd& speed, double rate_hz, const InvariantOptions& options);

// The dimensionless jerk of a speed profile sampled evenly at `rate_hz`, as the authors'
// reference code computes it: −(N dt)³ / v_peak² Σ (Δ²v / dt²)² dt (second differences), and
// its log form LDLJ = −ln |DJ| (Balasubramanian et al. 2012, 2015).
double dimensionless_jerk(const Eigen::VectorXd& speed, double rate_hz);
double log_dimensionless_jerk(const Eigen::VectorXd& speed, double rate_hz);

// The trajectory SPARC and LDLJ are computed from, for a trial's samples (NaN rows = gaps):
// ja and butterworth as MetricsSmoothing says; `trial` is not handled here (the caller has it).
// max_gap (s): ja bridges gaps up to it; breaks: as for smooth() (ja only). ja:auto fits every
// order at the automatic velocity λ (order 1 of `--lambda auto`): `velocity_lambda` (s⁻¹) when
// the caller has it (the trial's own smooth), else chosen here with max_cutoff_hz as the search
// cap (0 = none). Throws InputError when the samples cannot be smoothed (too few; too short to
// filter).
Kinematics metrics_kinematics(const Trial& samples, const MetricsSmoothing& smoothing, double max_gap,
                              double max_cutoff_hz, const std::vector<Eigen::Index>& breaks = {},
                              double velocity_lambda = 0.0);

// metrics_kinematics of the samples within [start_t − 80/λ, stop_t + 80/λ] only, for the ja
// methods when λ is known (a fixed cutoff, or velocity_lambda > 0), in memory proportional to
// the window. Inside [start_t, stop_t] the values equal those of the whole trial's smooth to
// rounding (the JA fit's influence decays as e^{−λ|t|/2}, so the cut ends change them by
// < e^{−40}: docs/smoothing.md, "Long trials"; tested to 1e-9 in SPARC and LDLJ), except for a
// movement whose window reaches the recording's last sample: there the corrected end differs
// (measured: LDLJ 2e-3 relative, SPARC 1e-6, on the last of 4,007 movements; not explained
// yet). Falls back to metrics_kinematics of all samples otherwise.
Kinematics metrics_kinematics_around(const Trial& samples, const MetricsSmoothing& smoothing, double max_gap,
                                     double max_cutoff_hz, const std::vector<Eigen::Index>& breaks,
                                     double velocity_lambda, double start_t, double stop_t);

// SPARC, LDLJ (speed) and LDLJ (jerk vector) of the movement occupying [start_t, stop_t] of k:
// on k's samples inside the window when k is evenly sampled, else on an even grid at k's median
// step from the Taylor expansion of the nearest sample (exact for the JA spline); a window
// reaching beyond k's support (NaN: no data there) is cut to it. Sets
// sparc, ldlj, ldlj_jerk of `out` (NaN with fewer than 4 points or a gap inside).
void movement_smoothness(const Kinematics& k, double start_t, double stop_t, const InvariantOptions& options,
                         MovementInvariants& out);

// One movement as `motionkit invariants` computes it (tools/stages.cpp calls this): on the
// samples (t, y) of the trial, over [start_t, stop_t], the trajectory options.ends and
// options.lambda say (crackle_lambda: the trial's automatic order-5 λ, s⁻¹, used by
// lambda = crackle; start, end: the minimum-jerk fit's end positions, used by ends = rest),
// its constants and predictions (movement_invariants), then SPARC and LDLJ from `metrics`
// (metrics_kinematics or the trial's smooth; movement_smoothness). Throws InputError as
// movement_kinematics does.
MovementInvariants analyse_movement(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double start_t, double stop_t,
                                    double crackle_lambda, const Eigen::VectorXd& start, const Eigen::VectorXd& end,
                                    const Kinematics& metrics, const InvariantOptions& options);

// The `invariants` table of docs/hdf5-schema.md.
Table invariants_table(const std::vector<MovementInvariants>& rows);

}  // namespace motionkit
