#pragma once
// Movement segmentation of a smoothed trajectory (docs/segmentation.md): where each movement
// starts and ends. Four rules: speed threshold relative to each movement's peak speed; the
// MACC onset rule of paper 001 §4.2; the whole trial / a metadata window; or windows given
// (pen strokes, event pairs, movements found elsewhere), or made from the trial's events.

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/table.hpp"
#include "motionkit/core/trial.hpp"

namespace motionkit {

struct SegmentOptions {
  // speed | macc | trial | windows | pen | events. pen (pen strokes) and events (spelled
  // "events:START,END") are turned into windows by segmentation_for_trial();
  // default_segment_method() gives pen for pen recordings.
  std::string method = "speed";
  // speed, macc: onset and offset where the speed crosses threshold × the movement's peak speed.
  double threshold = 0.05;       // fraction of peak speed, in (0, 1)
  // Two movements are split only when the speed between them falls below
  // (1 − hysteresis) × threshold × the larger peak and stays below threshold for min_rest.
  double hysteresis = 0.5;       // in [0, 1)
  double min_duration = 0.1;     // s, ≥ 0; shorter movements are rejected (and counted)
  double min_rest = 0.05;        // s, ≥ 0; shorter rests merge their two movements
  double min_peak_speed = 0.02;  // in the trajectory's unit per s, ≥ 0; slower peaks are rest
  double min_amplitude = 0.005;  // in the trajectory's unit, ≥ 0; smaller movements are rejected (and counted)
  double max_deviation = 0.2;    // macc: path-direction deviation bound, rad, in (0, π)
  // trial: the window [window_start, window_stop] in s (NaN = the trial's first/last time).
  double window_start = std::numeric_limits<double>::quiet_NaN();
  double window_stop = std::numeric_limits<double>::quiet_NaN();
  // windows: each [onset, offset] (s, onset < offset, finite) is one movement, in time order
  // after sorting; a window is cut to the stretch of supported trajectory it overlaps most
  // (truncated when cut), and one that overlaps none is counted in rejected_unsupported.
  std::vector<std::pair<double, double>> windows;
  std::string windows_label = "windows";  // the movements' `method`, e.g. "pen", "events"
  // windows: strokes found before segment() that have no duration (method pen: a run of a single
  // pen-down sample) and so are no window; segment() counts them in rejected_short. ≥ 0.
  int single_sample_strokes = 0;
  // events (spelled "events:START,END"): segmentation_for_trial makes the windows from the
  // trial's events, each event labelled event_start to the next labelled event_end, and counts
  // the events it could not pair in unpaired_events (added to rejected_unsupported by segment()).
  std::string event_start, event_end;
  int unpaired_events = 0;

  // Sets method from its spelling: "speed", "macc", ..., or "events:START,END" (labels trimmed;
  // a label may hold blanks, not commas). Throws OptionError for events without two labels.
  void set_method(const std::string& spelling);
  // The spelling set_method reads: method, or "events:START,END".
  std::string method_spelling() const;

  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

struct Movement {
  int index = 0;              // 0-based, in time order
  double onset_t = 0.0;       // s
  double offset_t = 0.0;      // s
  double peak_speed_t = 0.0;  // s
  double peak_speed = 0.0;    // unit/s
  double amplitude = 0.0;     // unit: distance between the positions at onset and offset
  double path_length = 0.0;   // unit
  std::string method;         // the rule that found it
  bool truncated = false;     // cut by the start or the end of the recording
  double duration() const { return offset_t - onset_t; }  // s
};

struct SegmentationResult {
  std::vector<Movement> movements;
  int rejected_short = 0;     // candidates shorter than min_duration; windows: single_sample_strokes
  int rejected_small = 0;     // candidates with amplitude and path length below min_amplitude
  int merged = 0;             // candidates merged into a neighbour (touching it, or the rest between too short or shallow)
  int rejected_held = 0;      // candidates inside a hold of an event-driven recording
  int rejected_unsupported = 0;  // windows (method windows) over no supported trajectory
};

// `options` with its lengths given in metres (min_peak_speed in m/s, min_amplitude in m)
// converted to the trial's unit (kept as given when the unit is not a length: unit/s, unit),
// and for method trial its window from the trial's metadata start_t and stop_t (s; NaN when
// absent), for method pen the windows of its strokes and for method events the windows from the
// trial's events (method windows, labels "pen" and "events"; docs/segmentation.md gives the
// pairing rule), validated. What the commands (and the Python package) give segment(). Throws
// InputError naming the trial for a window value that is not a number, and for an events trial
// without a pair (naming the event labels it has).
//
// pen: one window per run of pen-down samples (channel pen_status > 0), from the run's first
// sample time to its last; pen-up (hover) samples between runs belong to no movement. A run of
// one sample has no duration and is counted in single_sample_strokes. Throws InputError naming
// the trial when it has no pen_status channel.
SegmentOptions segmentation_for_trial(SegmentOptions options, const Trial& trial);

// The segmentation method of a trial for which none is given: "pen" (its strokes) when it has a
// pen_status channel (SVC recordings, and results files read from them), else "speed".
std::string default_segment_method(const Trial& trial);

// Segments `k` (position, velocity, acceleration used; N ≥ 2 samples). Samples with NaN (no
// support from the data) separate runs that are segmented on their own: no movement spans
// them. `holds`: for an event-driven recording, the silences [from, to] (s) between reports
// (quality/quality.hpp); a movement whose onset falls in one starts at its end instead. Throws
// OptionError for bad options and InputError when the trial window lies outside the recording.
SegmentationResult segment(const Kinematics& k, const SegmentOptions& options,
                           const std::vector<std::pair<double, double>>& holds = {});

// The MACC onset (paper 001 §4.2) before `peak_index`: the earliest time from which, up to the
// peak, the acceleration along the peak-velocity direction is ≥ 0 and the velocity direction
// deviates from it by less than `max_deviation` rad. Interpolated between samples, s.
double macc_onset(const Kinematics& k, Eigen::Index peak_index, double max_deviation);

// Linear interpolation of row-wise samples `values` (N × d) at time `t` within `times`.
Eigen::VectorXd interpolate_row(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, double t);

// The `movements` table of docs/hdf5-schema.md (its duration column is offset_t − onset_t),
// and back.
Table movements_table(const std::vector<Movement>& movements);
std::vector<Movement> movements_from_table(const Table& table);

}  // namespace motionkit
