#pragma once
// Experimental conditions in the report: which trial metadata columns of /summary/movements
// (`meta_<column>`, from a trial sheet) name conditions, and per condition value the number of
// trials and the means with t-based 95% confidence intervals of the trials' main movements.
// Plain computation on the tables of report_data.hpp: no file is read, no HTML written.

#include <cstddef>
#include <string>
#include <vector>

#include "report_data.hpp"

namespace motionkit::report {

// The mean of the finite values with its two-sided t-based confidence interval
// mean ± t(1 − (1 − level)/2, n − 1) · s/√n (s the sample SD). lo and hi are NaN for n < 2,
// mean NaN for n = 0.
struct MeanCi {
  size_t n = 0;
  double mean = 0, lo = 0, hi = 0;
};
MeanCi mean_ci(const std::vector<double>& values, double level = 0.95);

// A way the trials are split into conditions, with each /summary/movements row's value ("" =
// the trial has none).
struct ConditionColumn {
  std::string name;                 // as the page shows it: the sheet column ("condition"), or "A × W"
  std::vector<std::string> values;  // one per row of StudyData::movements
};

// The condition columns of the study's movements, in this order:
// - every text metadata column (a trial sheet's `condition`, `instruction`, …; not the readers'
//   `marker`) with 2 to 30 distinct values and fewer distinct values than trials;
// - metadata columns named by the run's `--by` (its `config` attribute, which holds a --config
//   file's options too; else its command line), numbers too;
// - without a text `condition` column, the amplitude × width condition of the Fitts statistics
//   (`A<amplitude>_W<target_width>`, or `W<target_width>` without amplitudes) when it has 2 or
//   more values.
std::vector<ConditionColumn> condition_columns(const StudyData& study);

// One condition value: its trials and the means with CIs of `measures` (condition_measures()).
struct ConditionRow {
  std::string value;
  size_t trials = 0, subjects = 0;
  std::vector<MeanCi> measures;
};

// The measures of the condition tables: a /summary/movements column, its label and whether its
// unit is the trial's unit per second (else `unit` is the unit itself, "" for dimensionless).
struct ConditionMeasure {
  std::string column, label, unit;
  bool per_second_of_position = false;
};
const std::vector<ConditionMeasure>& condition_measures();

// Per value of `column` (natural order: digit runs compared as numbers), the trials of
// `subject` ("" = every subject) with a movement, each counted once by its main movement
// (the largest amplitude, as the Fitts statistics take it). `without` receives the number of
// such trials that have no value.
std::vector<ConditionRow> condition_summary(const StudyData& study, const ConditionColumn& column,
                                            const std::string& subject, size_t* without = nullptr);

// Whether a sorts before b with digit runs compared as numbers ("W20" < "W100").
bool natural_less(const std::string& a, const std::string& b);

}  // namespace motionkit::report
