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

// Appends the columns every fit table ends with: converged (0/1), iterations, samples,
// message. `Fit` has `summary` (FitSummary) and `samples`.
template <class Fit>
void add_fit_columns(Table& table, const std::vector<Fit>& fits) {
  table.add_column("converged", fits, [](const Fit& f) { return f.summary.converged; });
  table.add_column("iterations", fits, [](const Fit& f) { return f.summary.iterations; });
  table.add_column("samples", fits, [](const Fit& f) { return f.samples; });
  table.add_column("message", fits, [](const Fit& f) { return f.summary.message; });
}

// One window per movement (movements sorted by onset), within [t_first, t_last].
std::vector<FitWindow> fit_windows(const std::vector<Movement>& movements, double t_first, double t_last);

}  // namespace motionkit
