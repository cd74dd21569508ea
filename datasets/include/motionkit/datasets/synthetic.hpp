#pragma once
// Synthetic recordings with exact ground truth, behind `motionkit generate`. Every kind
// samples a closed-form trajectory (models/), adds Gaussian noise of SD `noise_sd` to each
// coordinate, and keeps the noise-free position and derivatives 1–5 as truth.

#include <array>
#include <filesystem>
#include <limits>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "motionkit/core/trial.hpp"

namespace motionkit {

class ResultsWriter;  // motionkit/io/results.hpp

struct GenerateOptions {
  // reach: rest-to-rest minimum jerk; macc: MACC profile; via: minimum jerk through via
  // points; sines: sums of sinusoids; recording: rests and several reaches in one trial;
  // fitts: blocks of reaches whose movement times follow `law`; submovements: one movement of
  // `submovements` overlapping minimum-jerk submovements (make_submovements says how drawn).
  std::string kind = "reach";
  uint64_t seed = 1;
  double rate_hz = 200.0;      // sample rate, Hz, > 0
  double noise_sd = 0.0;       // position noise SD, m, ≥ 0
  int subjects = 1;            // ≥ 1
  int trials = 1;              // per subject (fitts: repetitions per condition), ≥ 1
  int dims = 2;                // 1, 2 or 3
  double amplitude = 0.1;      // movement extent, m, > 0 (fitts: see amplitudes)
  double duration = 0.0;       // movement duration, s; 0 = the kind's default (reach, macc,
                               // recording 0.8; via 2.0; sines 4.0)
  double rest = 0.3;           // rest before and after each movement, s, ≥ 0
  double jerk_limit = 40.0;    // macc: u_m2 in units of L/T³, ≥ 24
  int via_points = 2;          // via: interior via points, ≥ 0
  int movements = 4;           // recording: reaches per trial, ≥ 1
  // recording: the ranges each reach draws from (uniformly); 0 = the classic spread around the
  // single value (movements exactly; duration ×0.8–1.2; amplitude ×0.7–1.3; rest ×1–2;
  // jerk_limit exactly).
  int movements_max = 0;       // reaches per trial in [movements, movements_max]
  double duration_max = 0.0;   // s, durations in [duration, duration_max]
  double amplitude_max = 0.0;  // m, extents in [amplitude, amplitude_max]
  double rest_max = 0.0;       // s, rests between reaches in [rest, rest_max]
  double jerk_limit_max = 0.0; // recording: MACC u_norm in [jerk_limit, jerk_limit_max]
  std::string models = "minjerk";  // recording: minjerk, macc or mixed (half each, in random order)
  // submovements: K per trial, in [1, 8]; each submovement's share of the amplitude is at least
  // min(submovement_fraction, 0.8 / K), submovement_fraction in [0, 0.5]. Durations and the
  // amplitude are drawn as for recording (duration_max, amplitude_max).
  int submovements = 2;
  double submovement_fraction = 0.3;
  std::vector<double> frequencies = {0.3, 0.7, 1.1, 1.4};     // sines: Hz, > 0
  std::vector<double> widths = {0.01, 0.02, 0.04};            // fitts: target widths, m
  std::vector<double> amplitudes = {0.1, 0.2};                // fitts: target distances, m
  std::string law = "shannon";  // fitts: shannon (log2(A/W+1)), fitts (log2(2A/W)) or sqrt (sqrt(A/W))
  double fitts_a = 0.2;         // fitts: MT = a + b · ID, s
  double fitts_b = 0.15;        // s per unit of ID
  double mt_noise = 0.0;        // fitts: each reach's MT × (1 + mt_noise · N(0, 1)), ≥ 0

  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
  double movement_duration() const;
};

struct GeneratedMovement {
  double onset_t = 0.0;   // s
  double offset_t = 0.0;  // s
  double amplitude = 0.0; // m, start-to-end distance
  std::string model = "minjerk";  // minjerk, macc or via
  double u_norm = std::numeric_limits<double>::quiet_NaN();  // macc: u_m2 in units of L/T³
};

// One minimum-jerk submovement of a `submovements` trial: x(t) += D s((t − t0) / T).
struct GeneratedSubmovement {
  double t0 = 0.0;               // s
  double T = 0.0;                // s
  Eigen::VectorXd displacement;  // m, d
};

struct GeneratedTrial {
  Trial trial;                            // noisy samples, unit m
  std::array<Eigen::MatrixXd, 6> truth;   // noise-free position and derivatives 1–5, N × d
  std::vector<GeneratedMovement> movements;
  std::vector<GeneratedSubmovement> submovements;  // kind submovements, in onset order; else empty
  // Times (s) where a derivative of order ≤ 5 of the truth jumps: movement onsets and
  // offsets, MACC switching times, via points. Finite differences are not valid across them.
  std::vector<double> breakpoints;
  std::map<std::string, MetaValue> parameters;  // what produced the trial
  std::map<std::string, MetaValue> sheet;       // trial-sheet columns (fitts), else empty
};

std::vector<GeneratedTrial> generate(const GenerateOptions& options);

// The continuous recordings the segmentation and fit targets are stated on: 4–8 reaches of
// 0.3–0.8 s and 5–25 cm in random directions, rests of 0.25–0.8 s, half minimum jerk and half
// MACC with u_norm 34–60, 200 Hz, noise SD 0.3 mm (kind "recording").
GenerateOptions target_recordings(uint64_t seed, int trials);

// The paths of the files `motionkit generate -o FILE.csv` writes beside FILE.csv.
std::filesystem::path truth_path_for(const std::filesystem::path& csv);   // FILE.truth.h5
std::filesystem::path sheet_path_for(const std::filesystem::path& csv);   // FILE.trials.csv

// Writes FILE.truth.h5: each trial's raw samples as in a results file, plus a `truth` group
// (position … crackle, N × d; movements, a table with onset_t, offset_t, amplitude, model,
// u_norm; breakpoints [B]; submovements (kind submovements), a table with submovement, t0, T,
// displacement_<c>; the parameters as attributes). `config` is the JSON stored as the root attribute.
void write_truth(const std::filesystem::path& path, const std::vector<GeneratedTrial>& trials,
                 const std::string& command_line, const std::string& config);
// The same into a writer the caller commits (format "motionkit-truth").
void write_truth(ResultsWriter& writer, const std::vector<GeneratedTrial>& trials);

// The trial sheet's columns besides subject and trial, in first-seen order ({} = no sheet).
std::vector<std::string> trial_sheet_columns(const std::vector<GeneratedTrial>& trials);
// Writes the trial sheet (subject, trial, then the sheet columns) to `out`.
void write_trial_sheet(std::ostream& out, const std::vector<GeneratedTrial>& trials);
// The same to `path` through an OutputFile marked as `command`'s output
// (motionkit/io/output.hpp); nothing when no trial has sheet values. Returns whether a file
// was written.
bool write_trial_sheet(const std::filesystem::path& path, const std::vector<GeneratedTrial>& trials,
                       const std::string& command = "");

}  // namespace motionkit
