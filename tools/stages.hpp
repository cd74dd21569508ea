#pragma once
// The flags of the analysis stages (motionkit/pipeline.hpp) and their mapping onto the
// stages' options: smoothing (denoise, segment, fit), segmentation (segment, fit), fits (fit),
// invariants and Fitts; running the stages on a trial, reusing what an HDF5 input already
// holds (smooth/, movements) unless told to recompute; writing their results.

#include <boost/program_options.hpp>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/fitts/fitts.hpp"
#include "motionkit/fitts/fitts_movement.hpp"
#include "motionkit/invariants/invariants.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/pipeline.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/segmentation/segmentation.hpp"
#include "motionkit/smoothing/smoother.hpp"
#include "cli.hpp"

namespace motionkit::cli {

namespace po = boost::program_options;

// --method, --lambda, --noise-sd, --boundary, --bands, --resample and the baselines' flags.
// `method_flag` is the name of the method flag ("method" for denoise, "smoother" elsewhere);
// `defaults` gives the defaults of --max-cutoff and --boundary (SmoothingOptions{} for denoise;
// movement_smoothing() elsewhere: movement analysis caps the automatic cutoff at human movement
// bandwidths, see docs/segmentation.md, and smooths with free ends).
po::options_description smoothing_flags(const std::string& method_flag, const SmoothingOptions& defaults);
// The options the flags give; --lambda, --boundary and the method parsed here (OptionError
// naming the flag's value).
SmoothingOptions smoothing_from(const po::variables_map& vm, const std::string& method_flag);

// The data quality step before smoothing (docs/data-quality.md): --max-gap (read by
// smoothing_from), --no-artefacts, --max-acceleration, --noise-factor, --max-burst,
// --sampling, --event-rate.
po::options_description quality_flags();
QualityOptions quality_from(const po::variables_map& vm);
// The same for a trial of `input`: --sampling auto takes the file's decision (input_event_driven).
QualityOptions quality_for(const po::variables_map& vm, const std::filesystem::path& input);

// --segment-method, --threshold, --hysteresis, --min-duration, --min-rest, --min-peak-speed,
// --max-deviation.
po::options_description segmentation_flags();
// The options for one trial: --min-peak-speed (m/s) converted to the trial's unit (taken as
// unit/s when the unit is not a length); the trial window from metadata start_t / stop_t;
// without --segment-method, default_segment_method(trial) (pen for pen recordings).
SegmentOptions segmentation_from(const po::variables_map& vm, const Trial& trial);

// --model, --fit-data, --margin, --loss, --loss-scale, --macc-fit-timing, --max-submovements.
po::options_description fit_flags();
FitOptions fit_options_from(const po::variables_map& vm);

// The flags of the movement-analysis commands (segment, fit, invariants, fitts), in order:
// the batch flags (with --threads when `threads`), `own` (the command's), then segmentation,
// smoothing (--smoother, --max-cutoff 12) and reader flags.
po::options_description analysis_options(const std::string& title, const std::string& trials_help, bool threads,
                                         const po::options_description& own);
// The smoothing options of such a command; checks the segmentation flags too, so that bad
// options fail before any input is read.
SmoothingOptions analysis_smoothing(const po::variables_map& vm);

// Writes the smooth/ group (or `group`) of one trial: datasets position … crackle (and _sd,
// t when resampled), support, the segments table and the summary attributes.
void write_smoothing(ResultsWriter& writer, const Trial& trial, const SmoothingResult& result, const std::string& group);
// Writes the quality/ group of one trial: flags per sample and the report's counts.
void write_quality(ResultsWriter& writer, const Trial& trial, const CheckedRecording& checked);

// Fit options with only the minimum-jerk model (what the invariants stage needs).
FitOptions minimum_jerk_only();

// One trial's stages as a command ran them (motionkit/pipeline.hpp), with smooth/ and the
// movements taken from the input file when it holds them (result.given, result.movements;
// result.checked, .smoothed and .segmented then empty).
struct Analysed {
  std::filesystem::path input;  // where the trial was read from
  PipelineResult result;
};

// The pipeline options of an analysis command before the trial is known: `smoothing`, `fits`
// and `invariants` (prepare and segment_trial add the trial's quality and segmentation options).
PipelineOptions pipeline_options(const SmoothingOptions& smoothing, const FitOptions& fits = minimum_jerk_only(),
                                 const InvariantOptions& invariants = InvariantOptions{});

// Checks the recording and smooths it (unless `input` is a results file whose trial has
// smooth/: then that is result.given) and, when `segment` is set, segments (unless the input
// trial has a movements table and `resegment` is false) into `a`, which keeps what was done
// (the quality check) when a later step throws. Adds to `options` the trial's quality options
// (quality_for) and, for a trial smoothed here of at least kLongTrial samples, a progress line.
void prepare(Analysed& a, const Trial& trial, const std::filesystem::path& input, PipelineOptions& options,
             const po::variables_map& vm, bool segment, bool resegment);
Analysed prepare(const Trial& trial, const std::filesystem::path& input, PipelineOptions options,
                 const po::variables_map& vm, bool segment, bool resegment);
// The segmentation stage with the trial's options (segmentation_from) into `options` and `a`.
void segment_trial(Analysed& a, const Trial& trial, PipelineOptions& options, const po::variables_map& vm);

// Writes what `prepare` produced: quality/ and smooth/ (computed or copied) and the movements table.
void write_prepared(ResultsWriter& writer, const Trial& trial, const Analysed& a, bool with_movements);

// --series, --middle-fraction.
po::options_description invariant_flags();
InvariantOptions invariant_options_from(const po::variables_map& vm);

// A trial through the invariants stage: prepared (smoothed, segmented), each movement's
// minimum-jerk fit and its invariants (analyse_trial's stages). `options.fits`: the models to
// fit (minimum jerk is added when missing).
Analysed analyse(const Trial& trial, const std::filesystem::path& input, PipelineOptions options,
                 const po::variables_map& vm);

// The fit and invariants stages (minimum jerk added to options.fits) on a trial already
// prepared (smoothed and segmented) in `a`; prints the stages' warnings.
void analyse_prepared(Analysed& a, const Trial& trial, PipelineOptions options);

// Writes smooth/, movements, the fits/ tables and invariants (and invariant_series/ with --series).
void write_analysed(ResultsWriter& writer, const Trial& trial, const Analysed& analysed, bool series);

// The Fitts flags of `fitts` and `run` (docs/cli.md): --mt, --mt-from, --id, --fit-on,
// --deviation, --by.
po::options_description fitts_flags();

// The Fitts settings the flags give, each checked (OptionError naming flag, value and rule).
struct FittsSettings : FittsMovementOptions {
  FittsOptions statistics;
};
FittsSettings fitts_settings_from(const po::variables_map& vm);
// The same from the options' values as text (keys mt, mt-from, by, id, fit-on, deviation,
// misses; by "" = none), as a run's shard keeps them.
FittsSettings fitts_settings_from(const std::map<std::string, std::string>& values);

// One subject's Fitts statistics (fitts_statistics), written as /subjects/<s>/fitts (with
// attributes We, throughput, mt, id, fit_on, deviation, by) and fitts_conditions, their rows
// added (with a subject column) to `fitts` and `conditions` for /summary/fitts and
// /summary/fitts_conditions, and the subject's Shannon line printed.
void write_fitts(ResultsWriter& writer, const std::string& subject, const FittsResult& r, const FittsSettings& settings,
                 Table& fitts, Table& conditions);
// The Fitts columns of a /summary/subjects row: fitts_<model>_a, _b, _r2 of the pooled
// regressions, fitts_We, fitts_throughput.
void add_fitts_columns(std::map<std::string, MetaValue>& row, std::vector<std::string>& order, const FittsResult& r);
// Writes /summary/fitts and /summary/fitts_conditions (the rows write_fitts gathered; their
// columns even when no subject had statistics).
void write_fitts_summary(ResultsWriter& writer, const Table& fitts, const Table& conditions);

}  // namespace motionkit::cli
