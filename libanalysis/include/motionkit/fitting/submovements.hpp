#pragma once
// Submovement decomposition: the observed positions of one movement as a sum of K overlapping
// minimum-jerk submovements,
//   x(t) = x0 + Σ_k D_k s((t − t0_k) / T_k),  s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ held at 0 / 1 outside [0, 1],
// fitted by least squares to the raw samples (independent residuals of known SD σ) for
// K = 1, 2, … and K chosen by the Bayesian information criterion with σ known:
//   BIC_K = RSS_K / σ² + p_K ln(n d),  p_K = d + K (2 + d),
// where σ is the measurement noise (the smoother's per-sample noise SD), never the fit's own
// residual. K + 1 is kept only when it lowers the BIC, every one of its submovements moves at
// least min_fraction of the movement's path length, all together travel at most 1.5 × the
// path length (no opposed submovements cancelling each other), and none of its parameters sits
// at a bound; the first K + 1 that fails ends the search. docs/fitting.md gives the reasons and the
// starts that keep a local minimum from passing for a further submovement.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/fitting/fitting.hpp"
#include "motionkit/fitting/minimum_jerk_fit.hpp"

namespace motionkit {

struct SubmovementOptions {
  int max_submovements = 4;    // K tried 1 … at most this, in [1, 8]
  double margin = 0.1;         // s of rest each side, as for the minimum-jerk fit, ≥ 0
  double min_duration = 0.05;  // s, lower bound of each T_k, > 0
  // Smallest submovement kept: |D_k| ≥ min_fraction × the movement's path length, in [0, 1).
  double min_fraction = 0.05;
  // Per-sample position noise SD σ in the data's unit (the smoother's summary.noise_sd), ≥ 0;
  // 0 = estimated from the window's samples (third differences, median absolute deviation).
  double noise_sd = 0.0;
  // σ used = max(noise_sd, noise_floor × path length): noise-free data are exact only to the
  // precision of the numbers and of the fit, in (0, 0.01].
  double noise_floor = 1e-6;
  int max_iterations = 100;    // per Levenberg–Marquardt run, ≥ 1
  void validate() const;       // throws OptionError naming the field, the value and the rule
};

struct Submovement {
  double t0 = 0.0;               // s
  double T = 0.0;                // s
  Eigen::VectorXd displacement;  // d, the data's unit
};

struct SubmovementFit {
  int index = 0;                       // the movement's index
  std::vector<Submovement> parts;      // the chosen K, sorted by t0
  std::vector<double> bic;             // BIC_K for each K fitted, K = 1, 2, … (the last one the rejected K + 1, unless max)
  double rmse = 0.0;                   // data unit, of the chosen K (RMS over samples and coordinates)
  double noise_sd = 0.0;               // σ the criterion used, data unit
  double reduced_chi2 = 0.0;           // RSS_K / σ² / (n d − p_K) of the chosen K (≈ 1 when the model explains the data)
  std::string stopped_by;              // why not K + 1: criterion, size, cancelling, bound, max, samples
  int samples = 0;
  FitSummary summary;                  // of the chosen K's fit
  bool valid = false;                  // the chosen K's fit converged with no part's t0 or T at its bound
  std::string reason;                  // why not valid ("" when valid)
};

// Fits the observed positions `x` (N × d, samples with NaN left out by the caller) at times `t`
// (ascending, s) on the movement's samples with margins. `seed` (the minimum-jerk fit of the
// same movement, may be null) gives the K = 1 start.
SubmovementFit fit_submovements(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, const Movement& m,
                                const FitWindow& window, const SubmovementOptions& options,
                                const MinimumJerkFit* seed);

// The fits/submovements table: movement, submovement, t0, T, displacement_<c>…, K, bic,
// reduced_chi2, noise_sd, stopped_by.
Table submovements_table(const std::vector<SubmovementFit>& fits, int dims);

}  // namespace motionkit
