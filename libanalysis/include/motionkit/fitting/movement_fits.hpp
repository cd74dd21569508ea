#pragma once
// Every model fit of every movement of one trial: the entry point of `motionkit fit` and of
// the pipeline. Movements are fitted in parallel; each writes only its own slot, so results
// are identical whatever the thread count.

#include <functional>
#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/trial.hpp"
#include "motionkit/fitting/macc_fit.hpp"
#include "motionkit/fitting/minimum_jerk_fit.hpp"
#include "motionkit/fitting/submovements.hpp"

namespace motionkit {

struct FitOptions {
  std::vector<std::string> models = {"minjerk", "macc", "submovements"};  // any of these
  std::string data = "raw";     // minjerk and macc positions: raw samples (independent residuals) or smooth
  MinimumJerkFitOptions minjerk;
  MaccFitOptions macc;
  SubmovementOptions submovements;
  unsigned threads = 1;         // 0 = all cores
  // Called as movements are fitted: (stage "fits", movements done, movements in all), from the
  // fitting threads one call at a time. Empty = none.
  std::function<void(const std::string& stage, Eigen::Index done, Eigen::Index total)> progress;
  void validate() const;        // throws OptionError naming the field
  bool wants(const std::string& model) const;
};

struct MovementFits {
  std::vector<MinimumJerkFit> minjerk;         // one per movement when asked for, else empty
  std::vector<MaccFit> macc;
  std::vector<SubmovementFit> submovements;
};

// Fits `movements` of the trial; `k` is its smoothed trajectory (velocity and speed for MACC;
// positions unless options.data = raw). Raw samples with a NaN coordinate are left out of a
// raw fit; the submovement fit always uses the raw samples (options.submovements.noise_sd: the
// smoother's noise SD).
MovementFits fit_movements(const Trial& trial, const Kinematics& k, const std::vector<Movement>& movements,
                           const FitOptions& options);

}  // namespace motionkit
