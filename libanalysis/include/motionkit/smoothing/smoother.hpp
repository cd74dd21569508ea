#pragma once
// One entry point for every smoothing method, so that consumers (denoise, segmentation, the
// pipeline) can swap methods: smooth(trial, options) → kinematics + summary.

#include <array>
#include <map>
#include <string>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/trial.hpp"
#include "motionkit/smoothing/baselines.hpp"

namespace motionkit {

struct SmoothingOptions {
  std::string method = "ja";      // ja, fir, butterworth or savgol
  // JA (smoothing/ja.hpp, lambda_selection.hpp)
  std::string lambda = "auto";    // auto | gcv | ml | discrepancy | a number in s⁻¹ (> 0)
  double noise_sd = 0.0;          // known per-sample noise SD in the trial's unit; 0 = estimate
  std::string boundary = "corrected";  // corrected (free ends, boundary bias removed) | free (natural) | rest
  bool bands = false;             // posterior SDs for every order
  double resample_hz = 0.0;       // JA only: > 0 evaluates on an even grid at this rate
  double max_cutoff_hz = 0.0;     // JA automatic λ: largest cutoff λ/2π searched, Hz (0 = 0.45 × the rate)
  // Baselines (smoothing/baselines.hpp); they need even sampling and no gaps.
  FirOptions fir;
  ButterworthOptions butterworth;
  SavitzkyGolayOptions savgol;

  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

struct SmoothingSummary {
  std::string method;                  // ja, fir, butterworth, savgol
  std::string lambda_mode;             // JA: auto, gcv, ml, discrepancy or fixed
  std::array<double, 6> lambda{};      // s⁻¹ per derivative order (JA)
  std::array<double, 6> cutoff_hz{};   // cutoff per order, Hz (JA: λ/2π; filters: their cutoff; savgol: 0)
  double dof = 0.0;                    // effective degrees of freedom per coordinate (of the order-0 fit)
  double noise_sd = 0.0;               // per-sample noise SD, trial unit
  Eigen::Index gaps = 0;               // samples bridged
  std::map<std::string, MetaValue> parameters;  // every option that shaped the result
  bool per_order() const { return lambda[5] != lambda[0] || cutoff_hz[5] != cutoff_hz[0]; }
};

struct SmoothingResult {
  Kinematics kinematics;  // at the sample times, or on the resampling grid
  SmoothingSummary summary;
};

// Throws InputError naming the trial when its data cannot be smoothed (too few samples).
SmoothingResult smooth(const Trial& trial, const SmoothingOptions& options);

}  // namespace motionkit
