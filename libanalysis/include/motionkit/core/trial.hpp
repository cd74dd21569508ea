#pragma once
// The data model every reader produces and every stage consumes: one recorded trial.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <variant>
#include <vector>

namespace motionkit {

// A metadata value: a number or a string.
using MetaValue = std::variant<double, std::string>;

// A signal recorded beside the positions: pen pressure or pen status, a force plate, EMG, a
// robot's torque (docs/formats.md says which reader keeps which). Its samples are at the
// trial's times (t empty) or at its own (an analog channel at its own rate).
struct Channel {
  std::string name;        // unique within the trial, non-empty
  std::string unit;        // e.g. "N", "V", "device"; "" = dimensionless
  Eigen::VectorXd t;       // s, strictly increasing; empty = the trial's t
  Eigen::VectorXd values;  // one per time; NaN = missing, ±inf refused
  // What the signal is, as a BIDS motion channel type (VEL, ACCEL, ORNT, GYRO, MISC, ...) when
  // the source says; "" = unspecified. ASCII letters, digits and '_' only.
  std::string type;
};

// Something that happened during the trial: a C3D EVENT, a row of a BIDS events.tsv.
struct Event {
  double t = 0.0;         // s, on the trial's clock (the same origin as Trial::t)
  double duration = 0.0;  // s, ≥ 0 (0 = an instant)
  std::string label;      // non-empty, e.g. "Foot Strike", "start"
};

// One trial of one subject.
//
// Rules (checked by validate()):
//  - subject and id are non-empty;
//  - t has N ≥ 1 entries in seconds, finite, within ±kMaxTime, strictly increasing by steps of
//    at least kMinTimeStep (check_time);
//  - positions is N × d with d ∈ {1, 2, 3};
//  - a position entry is finite or NaN; NaN marks a gap (missing sample) and is kept as is,
//    never dropped; ±inf is refused;
//  - invalid is empty or has N entries (0 or 1);
//  - channels have distinct non-empty names, a type of letters, digits and '_' (or none), and
//    as many values as times (their own, or N),
//    their own times strictly increasing and finite, values finite or NaN;
//  - events have finite times, finite durations ≥ 0 and non-empty labels.
struct Trial {
  std::string subject = "subject";
  std::string id;
  Eigen::VectorXd t;          // seconds, strictly increasing
  Eigen::MatrixXd positions;  // N × d, in `unit`; NaN = gap
  std::string unit = "m";     // position unit: m, cm, mm, px or a device unit name
  // Per sample, 1 where the source marks the sample unreliable though it holds a position
  // (--invalid-when, e.g. an occluded marker held at its last value); empty = none. The data
  // quality step treats such samples as gaps (quality/quality.hpp); positions keep the values read.
  std::vector<std::uint8_t> invalid;
  std::map<std::string, MetaValue> metadata;
  std::vector<Channel> channels;  // signals beside the positions (none for most formats)
  std::vector<Event> events;      // in time order as read
  std::string source_file;     // where the samples came from
  std::string source_columns;  // which columns / markers / variables, e.g. "t=globalTime,x=indexXraw"

  Eigen::Index samples() const { return t.size(); }
  Eigen::Index dims() const { return positions.cols(); }
  // Number of samples with at least one NaN coordinate.
  Eigen::Index gap_samples() const;
  // Number of samples marked invalid.
  Eigen::Index invalid_samples() const;
  // t(N−1) − t(0), seconds.
  double duration() const;
  // Throws InputError "<source_file>: trial '<id>' of subject '<subject>': <rule>" when a rule
  // above is broken.
  void validate() const;
  // "<subject>/<id>", how messages name the trial.
  std::string label() const;
  // The channel named `name`, or nullptr.
  const Channel* channel(const std::string& name) const;
  // The trial without its samples (t, positions, invalid and channels empty): subject, id,
  // unit, metadata, events and source, for a derived trial (a cleaned copy, a window, a
  // resampled grid).
  Trial description() const;
};

// The limits of time stamps (s). A step below kMinTimeStep (a sample rate above 1 GHz; 1e-300 or
// a denormal) or a time beyond ±kMaxTime (about 31,700 years; e.g. Unix milliseconds read as
// seconds) is no recording's: the smoother scales time by the median step and raises steps to
// powers up to ±6, which must stay finite and normal.
inline constexpr double kMinTimeStep = 1e-9;
inline constexpr double kMaxTime = 1e12;

// The rule time t (s) of sample i breaks, given the time of sample i−1 (`previous`, ignored for
// i = 0): "" when none, else e.g. "time 1 s at sample 2 does not increase (previous 1 s); times
// must be strictly increasing".
std::string check_time(Eigen::Index i, double t, double previous);

// Summary of the sampling of a trial: the median, smallest and largest sample rate (Hz)
// from the time steps. All zero for a trial of one sample.
struct SamplingSummary {
  double median_hz = 0.0;
  double min_hz = 0.0;
  double max_hz = 0.0;
};
SamplingSummary sampling_summary(const Eigen::VectorXd& t);

// Renders a metadata value for messages and CSV ("3.5", "left").
std::string to_string(const MetaValue& value);

}  // namespace motionkit
