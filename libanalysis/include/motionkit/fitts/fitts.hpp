#pragma once
// Fitts'-law statistics of one subject (formulas.md §4; docs/fitts.md): ISO 9241-9 effective
// measures per condition (Soukoreff & MacKenzie 2004), movement time regressions on the
// Shannon, Fitts and square-root indices of difficulty (nominal or effective, on condition means
// or on trials, per group and pooled), throughput as the mean of the conditions' means, and the
// Table 1 rules of paper 000 relating A3, A2, D3 to W and A.

#include <limits>
#include <string>
#include <vector>

#include "motionkit/core/table.hpp"

namespace motionkit {

// One aimed movement (a trial) of a subject.
struct FittsMovement {
  std::string trial;
  double MT = 0.0;         // s, > 0
  // unit, the movement's measured amplitude (start to end point of the main movement); NaN
  // when unknown (a trial-level table without trajectories).
  double A = std::numeric_limits<double>::quiet_NaN();
  // unit, the nominal amplitude (the sheet's or table's `amplitude`); NaN: |target − start|
  // when both are known, else A (nominal_amplitude).
  double A_nominal = std::numeric_limits<double>::quiet_NaN();
  double W = 0.0;          // unit, nominal target width, > 0
  std::string condition;   // the A × W condition (`condition`, else A<amplitude>_W<width>, else W<width>)
  std::string group;       // the values of the --by columns joined by "," ("" without --by)
  // Task-space coordinates (unit; all empty or all of one size 1–3): the movement's start, the
  // target centre and the endpoint (the selection, e.g. the click, else the movement's end).
  std::vector<double> start, target, end;
  int hit = -1;            // 1 hit, 0 miss, -1 unknown (then judged from the endpoint when known)
  std::string endpoint;    // where `end` comes from: "selection", "movement end" or ""
  // From the invariants stage (NaN when absent): for the Table 1 rules.
  double A2 = std::numeric_limits<double>::quiet_NaN();
  double A3 = std::numeric_limits<double>::quiet_NaN();
  double D3 = std::numeric_limits<double>::quiet_NaN();
};

// The nominal amplitude: A_nominal, else |target − start|, else A (NaN when none is known).
double nominal_amplitude(const FittsMovement& m);

// y = a + b x by ordinary least squares, with standard errors.
struct LinearFit {
  std::string model;  // shannon, fitts, sqrt, or the rule's name
  std::string group;  // the --by group, "all" = every trial of the subject (pooled)
  std::string id;     // nominal | effective (the regressions), "" for the rules
  std::string on;     // means (one point per condition) | trials
  double a = 0.0, b = 0.0, a_se = 0.0, b_se = 0.0, r2 = 0.0;
  int n = 0;
  double theory = std::numeric_limits<double>::quiet_NaN();  // the rule's theoretical slope
};
LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y);

struct FittsOptions {
  // The index of difficulty of the regressions: effective (default; IDe = log2(Ae/We + 1),
  // Soukoreff & MacKenzie 2004's recommendation and ISO 9241-9's) or nominal (log2(A/W + 1)).
  std::string id = "effective";
  // means (default, as usually reported: one point per condition, x its ID, y its mean MT) or
  // trials (one point per trial; under id effective its condition's IDe).
  std::string fit_on = "means";
  // univariate (default, ISO 9241-9: SD of the endpoints projected on the task axis) or
  // bivariate (SD of the endpoints' distance from their centroid, Wobbrock et al. 2011).
  std::string deviation = "univariate";
  // include (default, ISO 9241-9: a miss's endpoint is part of the spread produced) or
  // exclude (misses left out of Ae, We, MT and n; still counted in misses and error_rate).
  std::string misses = "include";
  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

struct FittsCondition {
  std::string group;    // the --by group ("" without --by)
  std::string condition;
  double A = 0.0;       // mean nominal amplitude
  double W = 0.0;       // nominal width
  double ID = 0.0;      // nominal log2(A/W + 1)
  // The effective amplitude: mean of the trials' distances |target − start| + dx, dx the
  // endpoint's deviation from the target centre projected on the task axis (start → target);
  // without endpoints the mean measured amplitude.
  double Ae = 0.0;
  double We = 0.0;      // 4.133 × SD of dx (univariate) or of the bivariate deviation; misses included
  double IDe = 0.0;     // log2(Ae / We + 1)
  double MT = 0.0;      // mean movement time, s
  double MT_sd = 0.0;   // its SD over the trials (n − 1), s
  double throughput = 0.0;  // IDe / MT, bits/s
  int n = 0;                // trials in Ae, We, MT (all, or the hits under misses = exclude)
  int misses = 0;           // trials with hit = 0 (given, or the endpoint outside W/2 on the axis)
  double error_rate = 0.0;  // misses / trials whose hit is known, misses included (NaN when none is)
  std::string endpoint;     // selection, movement end, or amplitude (no endpoints: measured amplitudes)
};

struct FittsResult {
  // shannon, fitts, sqrt per group (groups in order, then "all" when there are several), then
  // the rules (over every movement).
  std::vector<LinearFit> fits;
  std::vector<FittsCondition> conditions;  // by group, then condition
  FittsOptions options;
  double We = 0.0;          // mean over conditions (every group)
  double throughput = 0.0;  // mean of the per-condition throughputs ("mean of means"), bits/s
};

// Throws InputError (naming the trial) for a movement without a positive width, movement time
// or amplitude, for coordinates of different sizes, when fewer than 3 movements remain, and for
// id effective when no condition has an effective width. Throws OptionError for bad options.
FittsResult fitts_statistics(const std::vector<FittsMovement>& movements, const FittsOptions& options = {});

// The /subjects/<s>/fitts table (model, group, id, on, a, b, a_se, b_se, r2, n, theory) and the
// per-condition table /subjects/<s>/fitts_conditions (group, condition, A, W, ID, Ae, We, IDe,
// MT, MT_sd, throughput, n, misses, error_rate, endpoint).
Table fitts_table(const FittsResult& result);
Table fitts_conditions_table(const FittsResult& result);

}  // namespace motionkit
