#pragma once
// What the report's pages show, as plain structs: everything read from a results file, and
// what the library computes from a trial for its derivative and λ panels (the GCV λ, the
// matched FIR, the λ trade-off). Nothing here builds figures or HTML (figures.hpp, report.cpp).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/table.hpp"
#include "motionkit/core/trial.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/smoothing/baselines.hpp"
#include "motionkit/smoothing/lambda_tradeoff.hpp"

namespace motionkit::report {

struct TrialRef {
  std::string subject, trial;
  size_t index = 0;  // in file order, for read_results(path, {}, index, 1)
};

// The file-wide tables and the trial index. A table the file lacks is empty (no rows).
struct StudyData {
  std::filesystem::path path;
  ResultsContents contents;
  Table movements, subjects, failures, fitts, fitts_conditions;  // /summary/...
  std::vector<std::pair<std::string, Table>> benchmark;          // /benchmark/<scenario>, scenario → runs
  std::optional<Table> tradeoff, benchmark_summary, benchmark_tests;  // /benchmark/{tradeoff,summary,wilcoxon}
  std::vector<std::string> subject_order;                        // subjects in file order
  std::map<std::string, std::vector<TrialRef>> trials_of;        // subject → its trials in file order
};

// Reads the contents and tables of the file `file` has open (its label is StudyData::path).
// Throws InputError for a file that has neither /summary nor /benchmark tables.
StudyData read_study(const ResultsReader& file);

// One trial's samples and what `run` stored for it; an absent stage is nullopt.
struct TrialData {
  TrialRef ref;
  Trial trial;
  std::optional<Kinematics> smooth;                // smooth/
  std::optional<Table> movements, minjerk, macc;   // movements, fits/minjerk, fits/macc
};

// Throws InputError when the trial cannot be read.
TrialData read_trial_data(const ResultsReader& file, const TrialRef& ref);
// The data of `ref` whose samples `trial` were read (e.g. by one ResultsReader::trials call
// for many trials): its stored stages read here.
TrialData trial_data(const ResultsReader& file, const TrialRef& ref, Trial trial);

// Whether the trial has a movements table with at least one row (read_trial_table; cheap).
bool has_movements(const ResultsReader& file, const TrialRef& ref);

// The derivative comparison (paper 000 Fig. 5) and the λ trade-off (Fig. 7) of one trial: the
// stored JA smooth beside repeated finite differences and a FIR at the JA's cutoff, and the
// fixed-λ JA fit over a λ grid around the GCV λ. A part that cannot be computed has its
// reason instead ("" when computed).
struct DerivativeData {
  TrialRef ref;
  std::string unit;                          // the trial's unit ("unit" when it has none)
  Eigen::VectorXd t;                         // s, the trial's samples
  std::vector<Eigen::MatrixXd> differences;  // orders 0–5: the raw samples, then repeated central differences
  Kinematics ja;                             // the stored smooth, at the trial's samples
  double gcv_lambda = 0.0;                   // s⁻¹, GCV on the natural (free-end) fit of the whole trial
  std::string gcv_missing;
  std::optional<Kinematics> fir;             // FIR at min(λ_GCV/2π (6 Hz without a GCV λ), 0.4 × rate)
  FirOptions fir_options;
  std::string fir_missing;
  LambdaTradeoff tradeoff;                   // over lambda_grid(gcv_lambda, points)
  std::string tradeoff_missing;
};

// The derivative data of a read trial, with `lambda_points` λ values in the trade-off. Throws
// InputError when the trial has no stored smooth or one resampled off its samples (they are
// not compared sample by sample); the message is the reason to show.
DerivativeData derivative_data(const TrialData& data, int lambda_points);

}  // namespace motionkit::report
