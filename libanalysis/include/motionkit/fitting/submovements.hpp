#pragma once
// Submovement decomposition: the velocity of one movement as a sum of K overlapping
// minimum-jerk submovements, v(t) = Σ_k D_k · 30 τ_k² (1 − τ_k)² / T_k with τ_k = (t − t0_k)/T_k
// in [0, 1], fitted with Ceres for K = 1 … max and K chosen by BIC (docs/fitting.md says how
// the initial guesses are made).

#include <Eigen/Core>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/fitting/fitting.hpp"
#include "motionkit/fitting/minimum_jerk_fit.hpp"

namespace motionkit {

struct SubmovementOptions {
  int max_submovements = 4;    // K tried 1 … this, in [1, 8]
  double margin = 0.1;         // s of rest each side, as for the minimum-jerk fit, ≥ 0
  double min_duration = 0.05;  // s, lower bound of each T_k, > 0
  int max_iterations = 100;    // per K, ≥ 1
  void validate() const;
};

struct Submovement {
  double t0 = 0.0;               // s
  double T = 0.0;                // s
  Eigen::VectorXd displacement;  // d, the data's unit
};

struct SubmovementFit {
  int index = 0;                       // the movement's index
  std::vector<Submovement> parts;      // the chosen K, sorted by t0
  std::vector<double> bic;             // BIC for K = 1 … (NaN where a fit failed)
  double rmse = 0.0;                   // unit/s, of the chosen K
  int samples = 0;
  FitSummary summary;                  // of the chosen K's fit
};

// Fits velocities `v` (N × d) at `t` on the movement's samples with margins. `seed` (the
// minimum-jerk fit of the same movement, may be null) gives the K = 1 start.
SubmovementFit fit_submovements(const Eigen::VectorXd& t, const Eigen::MatrixXd& v, const Movement& m,
                                const FitWindow& window, const SubmovementOptions& options,
                                const MinimumJerkFit* seed);

// The fits/submovements table: movement, submovement, t0, T, displacement_<c>…, K, bic.
Table submovements_table(const std::vector<SubmovementFit>& fits, int dims);

}  // namespace motionkit
