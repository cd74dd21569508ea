#pragma once
// `motionkit report`: a self-contained HTML report of a results file (docs/report.md).
// index.html has the study overview, the per-subject statistics, the distributions of
// u_norm, D3_cv, peak speed, duration, SPARC, LDLJ and fit validity, the per-condition means
// with 95% CIs when the trials carry conditions, and the Fitts regressions; subject-<name>.html
// a page per subject with the list of all its trials (key numbers; figures inline for the first
// max_trials, packed into subject-<name>.trials-NNNN.js beside the page and drawn on opening for
// the others): the raw and smoothed path, the speed with movement onsets and
// offsets (and bands when the file has them), the minimum-jerk and MACC fits over the
// measured speed and D3 over each movement; and for one trial per subject the derivative
// panels (finite differences, FIR, JA; paper 000 Fig. 5) and the JA jerk-vs-error trade-off
// over λ (paper 000 Fig. 7). A figure that cannot be drawn (a trial sampled unevenly has no
// FIR; a trial without movements no D3) is replaced by a note on the page naming the reason.

#include <filesystem>
#include <string>
#include <vector>

namespace motionkit::report {

struct ReportOptions {
  // Trials per subject page whose figures are inline (open in the list), ≥ 1; every other
  // trial's figures are packed beside the page and drawn when it is opened.
  size_t max_trials = 12;
  // "SUBJECT/TRIAL": the trial of the derivative and λ panels on its subject's page; "" =
  // each subject's first trial with a movement.
  std::string trial;
  int lambda_points = 17;  // λ values of the trade-off panel, ≥ 3, log-spaced over ×1/16 … ×16 the GCV λ
  bool force = false;      // replace an earlier report in the directory (never a directory holding other files)
  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

struct ReportSummary {
  std::vector<std::filesystem::path> pages;  // written, index.html first
  size_t figures = 0;  // drawn inline (the notes of figures not drawn are not counted)
  std::vector<std::filesystem::path> scripts;  // the packed figures of the trials not inline
  size_t deferred_trials = 0;                  // trials whose figures are in `scripts`
};

// Writes the report for `results` into `directory` through an OutputDirectory
// (motionkit/io/output.hpp: written beside it under a temporary name, synced and swapped into
// place, so a failed run leaves no half report). `directory` is checked first by
// check_output_path: never `results`' own directory or a parent of it, and an existing one
// only with `force` and when it holds nothing but an earlier report. Throws InputError for
// such a directory, a file that is not a motionkit results file or lacks /summary (made by
// `motionkit run`), IoError when the directory cannot be written, OptionError for a --trial
// that names no trial.
ReportSummary write_report(const std::filesystem::path& results, const std::filesystem::path& directory,
                           const ReportOptions& options);

}  // namespace motionkit::report
