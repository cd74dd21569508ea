#pragma once
// One trial through every analysis stage (docs/architecture.md "Data flow"): the data quality
// step and smoothing, segmentation, the model fits of each movement and its invariants. This
// is what `motionkit run` computes per trial; the commands map their flags onto
// PipelineOptions and write the PipelineResult.
//
//   PipelineResult r = analyse_trial(trial, PipelineOptions{});
//
// The stages can also be run one at a time on a PipelineResult (smooth_stage, segment_stage,
// fit_stage, invariants_stage), e.g. to supply a trajectory or movements computed elsewhere
// (PipelineResult::given, ::movements) or to keep the earlier stages of a trial when a later one
// throws.

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/trial.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/invariants/invariants.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/segmentation/segmentation.hpp"
#include "motionkit/smoothing/smoother.hpp"

namespace motionkit {

// SmoothingOptions for movement analysis: SmoothingOptions{} except
//  - max_cutoff_hz = 12 Hz. Voluntary arm and hand movements carry little power above 10 Hz;
//    without a cap, GCV follows timing jitter and dropped-frame artefacts of real recordings
//    (rtgData: λ ≈ 230 s⁻¹, 36 Hz) and segmentation splits reaches.
//  - boundary = free ends. This smoothing feeds the segmentation (speed) and the movements' own
//    rest-to-rest fits, which the trial's end bias does not reach, and corrected ends would
//    double its cost (10,000-trial pipeline target); `motionkit denoise`, whose output is the
//    derivatives, corrects them (SmoothingOptions{}).
SmoothingOptions movement_smoothing();

struct PipelineOptions {
  QualityOptions quality;                       // the data quality step (quality/quality.hpp)
  SmoothingOptions smoothing = movement_smoothing();
  // In the trajectory's unit (min_peak_speed unit/s, min_amplitude unit); the trial window
  // (method trial) in s.
  SegmentOptions segmentation;
  // The models to fit. analyse_trial fits minjerk even when it is not listed: its [t0, t0 + T]
  // is each movement's window for the invariants.
  FitOptions fits;
  InvariantOptions invariants;
  // Called from the calling thread (and from the fitting threads, one call at a time) as a
  // trial's stages progress: (stage, done, total) with stages "data quality" (once, 0 of the
  // samples), "smoothing" (samples, for a trial longer than smoothing.selection_samples),
  // "fits" and "invariants" (movements). It replaces smoothing.progress and fits.progress.
  // Empty = none.
  std::function<void(const std::string& stage, Eigen::Index done, Eigen::Index total)> progress;

  // Each stage's validate(): throws OptionError naming the field, the value and the rule.
  void validate() const;
};

struct PipelineResult {
  std::optional<CheckedRecording> checked;   // the data quality step (smooth_stage)
  std::optional<SmoothingResult> smoothed;   // smooth_stage's trajectory
  // A trajectory supplied instead of smooth_stage's (e.g. a results file's smooth/); used
  // when `smoothed` is empty.
  Kinematics given;
  std::optional<SegmentationResult> segmented;  // segment_stage's counts (and movements)
  std::vector<Movement> movements;              // segment_stage's, or supplied
  FitOptions fitted;                            // the fit options fit_stage used
  MovementFits fits;                            // fit_stage: per movement, in the order of `movements`
  std::vector<MovementInvariants> invariants;   // invariants_stage: per movement
  // What a stage could not compute without failing the trial (a movement whose invariants or
  // metrics smoothing failed: its row is NaN), one line each.
  std::vector<std::string> warnings;

  // The trajectory the later stages use: smoothed->kinematics, else `given`.
  const Kinematics& kinematics() const { return smoothed ? smoothed->kinematics : given; }
  // The samples the fits see: the recording without the samples the quality step removed.
  const Trial& samples(const Trial& trial) const { return checked ? checked->samples(trial) : trial; }
};

// The data quality step (check_recording with options.quality) and the smoothing of its
// output (smooth with options.smoothing and the step's breaks): r.checked, r.smoothed. The
// check is kept in r when the smoothing throws.
void smooth_stage(const Trial& trial, const PipelineOptions& options, PipelineResult& r);

// segment(r.kinematics(), options.segmentation) with the holds of an event-driven recording:
// r.segmented, r.movements.
void segment_stage(const Trial& trial, const PipelineOptions& options, PipelineResult& r);

// fit_movements of r.movements with options.fits on r.samples(trial) and r.kinematics(); the
// submovement criterion's σ is the smoothing's noise SD when smooth_stage ran: r.fitted, r.fits.
void fit_stage(const Trial& trial, const PipelineOptions& options, PipelineResult& r);

// Each movement's invariants (analyse_movement) on the window of its minimum-jerk fit (its
// [t0, t0 + T] when valid and covering at least half of onset..offset, else onset..offset), at
// the λ of options.invariants (crackle: the trial's automatic order-5 λ, from r.smoothed when
// it is an automatic JA smooth, else chosen on the samples), with SPARC and LDLJ from the
// trajectory of options.invariants.metrics_smoothing. A movement whose samples do not allow
// them gets a row of NaN and a warning. Needs r.fits.minjerk (OptionError otherwise).
void invariants_stage(const Trial& trial, const PipelineOptions& options, PipelineResult& r);

// Every stage into `r` (minjerk added to the fitted models); `r` keeps the stages done when a
// later one throws. Throws OptionError for bad options, InputError for data a stage cannot use.
void analyse_trial(const Trial& trial, const PipelineOptions& options, PipelineResult& r);
PipelineResult analyse_trial(const Trial& trial, const PipelineOptions& options);

}  // namespace motionkit
