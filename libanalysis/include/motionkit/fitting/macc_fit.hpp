#pragma once
// MACC jerk-limit fit of one movement (paper 001 §4; formulas.md §5): the upper jerk limit
// u = u_m2 fitted by least squares to the measured speed from the MACC onset to peak speed,
// with T = 2 (t_peak − onset) and L the movement's amplitude. u is reparameterised as
// u = 24 L/T³ (1 + e^θ), so every iterate is feasible (u > 24 L/T³). Minimum jerk (peak speed
// 1.875 L/T) is compared on the same window.

#include <limits>
#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/table.hpp"
#include "motionkit/fitting/fitting.hpp"

namespace motionkit {

struct MaccFitOptions {
  // position: t0, T, u and the start fitted to the positions (the FitOptions data) from
  // timing_margin·T before the onset to peak speed — unbiased by the smoother's blur of the
  // onset (docs/fitting.md). speed: u (and t0, T with fit_timing) fitted to the smoothed speed
  // from onset to peak speed, as paper 001 §4.2 does.
  std::string data = "position";
  // position: half = onset to peak speed (paper 001, avoids end-of-movement corrections);
  // full = onset to offset, each with timing_margin·T of rest.
  std::string window = "full";
  bool fit_timing = false;      // speed: also fit the onset t0 and T (window then starts earlier)
  double max_deviation = 0.2;   // onset rule: path-direction bound, rad, in (0, π)
  double timing_margin = 0.15;  // fit_timing: rest before the onset used, as a fraction of T, ≥ 0
  int max_iterations = 100;     // ≥ 1
  double min_r2 = 0.9;          // validity: share of the fitted data's variance explained, in [0, 1)
  void validate() const;
};

struct MaccFit {
  int index = 0;
  double L = 0.0;          // unit
  double T = 0.0;          // s
  double t0 = 0.0;         // s, onset
  double u_max = 0.0;      // unit/s³, the fitted upper jerk limit u_m2
  double u_norm = 0.0;     // u_max in units of L/T³
  double t1 = 0.0, t2 = 0.0;  // s after t0, switching times
  double c0 = 0.0;         // unit/s³, middle-segment jerk
  double vmax_pred = 0.0;  // unit/s, the fitted profile's peak speed
  double vmax_meas = 0.0;  // unit/s
  double vel_mse_macc = 0.0;  // (unit/s)², mean squared speed error on the window
  double vel_mse_mjc = 0.0;   // same for minimum jerk with this L, T and t0
  bool outlier = false;       // u_norm < 27 or > 65 (paper 001 §4.2)
  bool lower_limit_feasible = true;  // with symmetric limits (u_m1 = u_m2): c0 ≥ −u
  std::string better_model;   // "macc" or "mjc": the smaller mean squared speed error; "none" unless valid
  double r2 = 0.0;            // 1 − SS_res / SS_tot of the fitted positions (speed: of the speed)
  // Standard errors from the Fisher information of the position samples at the estimate
  // ((JᵀJ)⁻¹ σ², σ² from the residuals); NaN for the speed fit or a singular information.
  double u_norm_se = std::numeric_limits<double>::quiet_NaN();
  double t0_se = std::numeric_limits<double>::quiet_NaN();  // s
  double T_se = std::numeric_limits<double>::quiet_NaN();   // s
  int samples = 0;
  FitSummary summary;
  bool valid = false;         // converged; t0, T, L inside fit_bounds and u_norm inside its range, at no bound; r² ≥ min_r2
  std::string reason;         // why not valid ("" when valid)
};

// Fits the movement `m` of the smoothed trajectory `k`. The onset is the MACC rule's
// (segmentation's macc_onset) within the movement; the peak is the movement's, refined
// between samples by a parabola; T starts as 2 (t_peak − onset), L is the amplitude. A window too
// short to fit returns converged = false with a message.
// `t_x`, `x` (N × d): the positions a position-domain fit uses (smoothed or raw samples).
MaccFit fit_macc(const Kinematics& k, const Eigen::VectorXd& t_x, const Eigen::MatrixXd& x, const Movement& m,
                 const FitWindow& window, const MaccFitOptions& options);

// The fits/macc table: index, L, T, t0, u_max, u_norm, t1, t2, c0, vmax_pred, vmax_meas,
// vel_mse_macc, vel_mse_mjc, outlier, lower_limit_feasible, better_model, r2, u_norm_se,
// t0_se, T_se, converged, valid, reason, iterations, samples, message.
Table macc_table(const std::vector<MaccFit>& fits);

}  // namespace motionkit
