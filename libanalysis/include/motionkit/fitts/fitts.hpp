#pragma once
// Fitts'-law statistics of one subject (formulas.md §4; docs/fitts.md): movement time
// regressions on the Shannon, Fitts and square-root indices of difficulty, effective width and
// throughput, and the Table 1 rules of paper 000 relating A3, A2, D3 to W and A.

#include <limits>
#include <string>
#include <vector>

#include "motionkit/core/table.hpp"

namespace motionkit {

// One aimed movement of a subject.
struct FittsMovement {
  std::string trial;
  double MT = 0.0;         // s
  double A = 0.0;          // unit, start to end point
  double W = 0.0;          // unit, target width (metadata target_width), > 0
  std::string condition;   // the A × W condition (metadata `condition`, else from the sheet's amplitude and W)
  // From the invariants stage (NaN when absent): for the Table 1 rules.
  double A2 = std::numeric_limits<double>::quiet_NaN();
  double A3 = std::numeric_limits<double>::quiet_NaN();
  double D3 = std::numeric_limits<double>::quiet_NaN();
};

// y = a + b x by ordinary least squares, with standard errors.
struct LinearFit {
  std::string model;  // shannon, fitts, sqrt, or the rule's name
  double a = 0.0, b = 0.0, a_se = 0.0, b_se = 0.0, r2 = 0.0;
  int n = 0;
  double theory = std::numeric_limits<double>::quiet_NaN();  // the rule's theoretical slope
};
LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y);

struct FittsCondition {
  std::string condition;
  double W = 0.0;     // nominal width
  double Ae = 0.0;    // mean amplitude
  double We = 0.0;    // 4.133 × SD of the amplitude along the task axis
  double IDe = 0.0;   // log2(Ae / We + 1)
  double MT = 0.0;    // mean movement time
  double throughput = 0.0;  // IDe / MT, bits/s
  int n = 0;
};

struct FittsResult {
  std::vector<LinearFit> fits;            // shannon, fitts, sqrt, then the rules
  std::vector<FittsCondition> conditions;
  double We = 0.0;          // mean over conditions
  double throughput = 0.0;  // mean of the per-condition throughputs, bits/s
};

// Throws InputError (naming the trial) for a movement without a positive width or amplitude,
// and when fewer than 3 movements remain.
FittsResult fitts_statistics(const std::vector<FittsMovement>& movements);

// The /subjects/<s>/fitts table (model, a, b, a_se, b_se, r2, n, theory) and the per-condition
// table /subjects/<s>/fitts_conditions.
Table fitts_table(const FittsResult& result);
Table fitts_conditions_table(const FittsResult& result);

}  // namespace motionkit
