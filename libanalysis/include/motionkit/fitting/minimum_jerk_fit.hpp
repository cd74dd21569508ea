#pragma once
// Minimum-jerk fit of one movement (paper 000 §II; formulas.md §2): t0, T and the start and
// end positions fitted to the positions over the movement plus a margin of rest each side,
// by Ceres with automatic derivatives; standard errors from ceres::Covariance.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/fitting/fitting.hpp"

namespace motionkit {

struct MinimumJerkFitOptions {
  double margin = 0.1;        // s of rest used before onset and after offset (within the FitWindow), ≥ 0
  std::string loss = "none";  // none | huber | cauchy | soft_l1 (robust loss on each sample's residual)
  double loss_scale = 0.0;    // the loss's scale in the data's unit, ≥ 0; 0 = 2 × the robust SD of a plain fit's residuals
  int max_iterations = 100;   // ≥ 1
  bool standard_errors = true;  // t0_se and T_se (their covariance costs about a third of the fit); NaN when off
  double min_r2 = 0.9;        // validity: the fit explains at least this share of the positions' variance, in [0, 1)
  void validate() const;      // throws OptionError naming the field
};

struct MinimumJerkFit {
  int index = 0;                 // the movement's index
  double t0 = 0.0, T = 0.0;      // s
  double t0_se = 0.0, T_se = 0.0;  // s; NaN when the covariance is rank deficient
  Eigen::VectorXd start, end;    // d, the data's unit
  double rmse = 0.0;             // unit: sqrt(mean over samples of |x − x̂|²)
  double r2 = 0.0;               // 1 − SS_res / SS_tot over the fitted samples
  int samples = 0;               // samples fitted
  FitSummary summary;
  bool valid = false;            // converged, inside fit_bounds and at none of them, r² ≥ min_r2
  std::string reason;            // why not valid ("" when valid)
};

// Fits the movement `m` to positions `x` (N × d, d = 1…3) at times `t`, using samples in
// [onset − margin, offset + margin] ∩ window, with t0 and T held to fit_bounds(m) and the
// amplitude |end − start| checked against them. A movement with fewer samples than
// parameters returns converged = false and a message, not an exception.
MinimumJerkFit fit_minimum_jerk(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, const Movement& m,
                                const FitWindow& window, const MinimumJerkFitOptions& options);

// The fits/minjerk table (docs/hdf5-schema.md): index, t0, T, t0_se, T_se, start_<c>…, end_<c>…,
// rmse, r2, converged, valid, reason, iterations, samples, message; coordinates named x, y, z.
Table minimum_jerk_table(const std::vector<MinimumJerkFit>& fits, int dims);

// τ at which a minimum-jerk speed profile crosses `fraction` of its peak (rising side).
double minimum_jerk_threshold_phase(double fraction);

}  // namespace motionkit
