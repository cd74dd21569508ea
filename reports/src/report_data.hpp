#pragma once
// What the report's pages show, as plain structs: everything read from a results file, and
// what the library computes from a trial for its derivative and λ panels (the GCV λ, the
// matched FIR, the λ trade-off). Nothing here builds figures or HTML (figures.hpp, report.cpp).

#include <filesystem>
#include <cstdint>
#include <map>
#include <memory>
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
  // The trials' position unit (of each subject's first trial); "unit" when they differ or have none.
  std::string unit = "unit";
  std::string config;  // the root `config` attribute: the run's effective options as compact JSON ("" when absent)
};

// Reads the contents and tables of the file `file` has open (its label is StudyData::path).
// Throws InputError for a file that has neither /summary nor /benchmark tables.
StudyData read_study(const ResultsReader& file);

// The ground-truth companions of a study's inputs: `motionkit generate` writes FILE.truth.h5
// (format "motionkit-truth", docs/hdf5-schema.md) beside FILE.csv. Each companion is opened
// once (opening checks the whole file) and its trial index read once.
class TruthFiles {
 public:
  // `results`: the results file, whose folder is searched when a trial's source_file, as
  // recorded, is not found (the run was made from another working directory).
  explicit TruthFiles(std::filesystem::path results = {});
  TruthFiles(TruthFiles&&) noexcept;
  TruthFiles& operator=(TruthFiles&&) noexcept;
  ~TruthFiles();

  struct Found {
    std::optional<Kinematics> truth;  // position … crackle at the trial's samples, in the trial's unit
    std::string file;                 // the companion ("" when there is none)
    std::string missing;              // a companion that holds no usable truth of the trial: why
  };
  // The truth of `trial` (matched by subject and id; its times must equal the trial's).
  Found of(const Trial& trial);

 private:
  struct Companion;
  std::filesystem::path folder_;
  std::map<std::string, std::unique_ptr<Companion>> open_;  // by companion path ("" result cached too)
};

// One trial's samples and what `run` stored for it; an absent stage is nullopt.
struct TrialData {
  TrialRef ref;
  Trial trial;
  std::optional<Kinematics> smooth;                // smooth/
  std::optional<Table> movements, minjerk, macc;   // movements, fits/minjerk, fits/macc
  std::optional<Table> invariants;                 // invariants
  std::vector<std::uint8_t> quality_flags;         // quality/flags (SampleFlag bits); empty when absent
  double middle_fraction = 0.8;                    // the run's --middle-fraction (root config), for D3
  std::optional<Kinematics> truth;                 // ground truth (TruthFiles), in the trial's unit
  std::string truth_file;                          // its companion file ("" without)
  std::string truth_missing;                       // a companion without usable truth: why
};

// Throws InputError when the trial cannot be read. The ground truth is looked up in `truth`,
// the report's one TruthFiles; nullptr: not looked up (opening a companion checks the whole
// file, too slow to repeat per trial).
TrialData read_trial_data(const ResultsReader& file, const TrialRef& ref, TruthFiles* truth = nullptr);
// The data of `ref` whose samples `trial` were read (e.g. by one ResultsReader::trials call
// for many trials): its stored stages read here, its truth looked up in `truth` as above.
TrialData trial_data(const ResultsReader& file, const TrialRef& ref, Trial trial, TruthFiles* truth = nullptr);

// The samples the run's fits and invariants saw: the trial's positions with the samples the
// quality step removed (quality/flags: invalid, held, spike) set to NaN.
Eigen::MatrixXd fitted_samples(const TrialData& data);

// D3 of one movement on the trajectory its row of the invariants table was computed on
// (paper 000; docs/invariants.md): the JA smooth of the movement's samples with corrected free
// ends at the row's λ over [start_t, start_t + T_measured] (movement_kinematics), D3 = 2 G1 at
// its samples. D3_cv is SD / |mean| of D3 over the middle `middle_fraction` of the window,
// [from, to]; the values there are those movement_invariants took.
struct MovementD3 {
  double index = 0;                       // the movement's index
  double start_t = 0, stop_t = 0;         // s, the window
  double from = 0, to = 0;                // s, its middle
  double table_cv = 0;                    // D3_cv of the table
  Eigen::VectorXd t, D3;                  // s, unit²/s⁶: the trajectory's samples in the window
  std::string missing;                    // why not recomputed ("" when computed)
};
// One per row of data.invariants (none without the table).
std::vector<MovementD3> movement_d3(const TrialData& data);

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
  std::optional<Kinematics> truth;           // TrialData::truth
  std::string truth_file, truth_missing;
};

// The derivative data of a read trial, with `lambda_points` λ values in the trade-off. Throws
// InputError when the trial has no stored smooth or one resampled off its samples (they are
// not compared sample by sample); the message is the reason to show.
DerivativeData derivative_data(const TrialData& data, int lambda_points);

}  // namespace motionkit::report
