#pragma once
// What every per-movement model fit shares: the summary it returns (like
// ceres::Solver::Summary) and the stretch of data it may use.

#include <string>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/segmentation/segmentation.hpp"

namespace motionkit {

struct FitSummary {
  bool converged = false;   // the solver reported convergence (not a hit iteration limit)
  double cost = 0.0;        // final ½ Σ r², in the residuals' unit squared
  int iterations = 0;
  std::string message;      // the solver's own words, or why the fit was not attempted
};

// The data a movement's fit may use: from the previous movement's offset to the next one's
// onset (the recording's ends for the first and last), so margins never reach a neighbour.
struct FitWindow {
  double start = 0.0;  // s
  double stop = 0.0;   // s
};

// The ranges a model fit of one movement is held to, derived from its segmentation
// (docs/fitting.md, "Bounds and validity"). With d = offset − onset and A the movement's
// amplitude: onset t0 in onset ± d/2, duration T in [d/2, 2d], amplitude L in [A/2, 2A]. For
// a movement of segmentation method "trial" (the window is the trial or a metadata window,
// which the movement may fill only in part) t0 runs from onset − d/2 to offset and T from 0.
// An amplitude that is not positive and finite leaves L unbounded. Throws InputError when
// offset ≤ onset.
struct FitBounds {
  double t0_min = 0.0, t0_max = 0.0;  // s
  double T_min = 0.0, T_max = 0.0;    // s
  double L_min = 0.0, L_max = 0.0;    // unit
};
FitBounds fit_bounds(const Movement& m);

// Why a fit cannot be used, or "" when it can: not converged, a parameter at one of its
// bounds (within 1e-6 of the range: the data pushed it there, so the bound and not the data
// decided it), or r² below `min_r2`. `at_bound` lists (name, value, lower, upper).
struct BoundedValue {
  const char* name;
  double value, lower, upper;
};
std::string fit_invalid_reason(const FitSummary& summary, const std::vector<BoundedValue>& at_bound, double r2,
                               double min_r2);

// Appends the columns every fit table ends with: converged (0/1), valid (0/1), reason (why
// not valid; "" when valid), iterations, samples, message. `Fit` has `summary`
// (FitSummary), `valid`, `reason` and `samples`.
template <class Fit>
void add_fit_columns(Table& table, const std::vector<Fit>& fits) {
  table.add_column("converged", fits, [](const Fit& f) { return f.summary.converged; });
  table.add_column("valid", fits, [](const Fit& f) { return f.valid; });
  table.add_column("reason", fits, [](const Fit& f) { return f.reason; });
  table.add_column("iterations", fits, [](const Fit& f) { return f.summary.iterations; });
  table.add_column("samples", fits, [](const Fit& f) { return f.samples; });
  table.add_column("message", fits, [](const Fit& f) { return f.summary.message; });
}

// One window per movement (movements sorted by onset), within [t_first, t_last].
std::vector<FitWindow> fit_windows(const std::vector<Movement>& movements, double t_first, double t_last);

}  // namespace motionkit
