#pragma once
// C3D (c3d.org) point data, read from the format's documentation: the 512-byte header, the
// parameter section (groups and parameters) and the 3-D point frames. Supports the Intel,
// DEC (VAX F-float) and SGI/MIPS (big-endian) processor types, integer storage (scaled by
// POINT:SCALE) and float storage. A point whose residual word is negative is missing (NaN).
// Events come from the EVENT group (KINARM writes it as EVENTS), else from the header's event
// block; analog channels are decoded on request. docs/formats.md (## C3D) gives the rules.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

enum class C3dProcessor { intel, dec, mips };

// One event: EVENT:TIMES (minutes × 60 + seconds) with EVENT:CONTEXTS, LABELS, DESCRIPTIONS
// of the same index, or an event of the header's event block (label only).
struct C3dEvent {
  double t = 0.0;           // s, on the points' clock: frame f is at (f − 1) / POINT:RATE
  std::string context;      // e.g. "Left"; "" when none
  std::string label;        // e.g. "Foot Strike"; "EVENT<n>" (n 1-based) when the file names none
  std::string description;  // "" when none
  bool from_header = false;
  // "<context> <label>", or the label alone when there is no context: Event::label.
  std::string name() const { return context.empty() ? label : context + " " + label; }
};

// One analog channel of ANALOG:USED, described by ANALOG:LABELS, UNITS, SCALE, OFFSET.
struct C3dAnalogChannel {
  std::string label;  // trimmed; "ANALOG<n>" (n 1-based) when empty
  std::string unit;   // ANALOG:UNITS element n, or its only element; "" when absent
  double scale = 1.0;   // ANALOG:SCALE element n
  double offset = 0.0;  // ANALOG:OFFSET element n, counts
};

struct C3dPoints {
  C3dProcessor processor = C3dProcessor::intel;
  bool float_storage = false;
  double scale = 1.0;          // POINT:SCALE (header word 7–8); negative in the file = float storage
  double rate_hz = 0.0;        // POINT:RATE (else the header's frame rate)
  int first_frame = 1;         // 1-based frame number of the first stored frame
  std::string units;           // POINT:UNITS, e.g. "mm"
  std::vector<std::string> labels;   // POINT:LABELS (+ LABELS2, ...), trimmed
  // One matrix per point: frames × 3, in `units`; NaN where the marker is missing.
  std::vector<Eigen::MatrixXd> coordinates;
  Eigen::Index frames() const { return coordinates.empty() ? 0 : coordinates.front().rows(); }

  std::vector<C3dEvent> events;  // in time order (stable)

  // Analog: filled by read_c3d_points(path, true). samples_per_frame = ANALOG:RATE / POINT:RATE.
  double analog_rate_hz = 0.0;
  int analog_samples_per_frame = 0;
  double analog_gen_scale = 1.0;  // ANALOG:GEN_SCALE
  std::vector<C3dAnalogChannel> analog_channels;
  // frames × samples_per_frame rows, one column per channel: (raw − offset) × scale × gen_scale.
  // Row j is at (first_frame − 1) / rate_hz + j / analog_rate_hz s.
  Eigen::MatrixXd analog;

  // What was read around (a header event block that is not one), one line each naming the file.
  std::vector<std::string> warnings;
};

// Throws InputError naming the file and the broken rule: bad key or processor type, a parameter
// or the parameter section past its end, POINT:USED unlike the header, POINT:SCALE zero or not
// finite, a float residual outside −32768…65535, fewer frames than declared, ... Every offset,
// count and dimension product is checked against the file before it is used. Malformed EVENT
// parameters (TIMES not a 2 × n REAL array with n ≥ EVENT:USED, a time not finite, labels not
// characters) are errors too. `with_analog`: decode the analog channels; then ANALOG:RATE not a
// whole multiple of POINT:RATE, SCALE / OFFSET with fewer values than ANALOG:USED, a scale not
// finite, ... are errors (without it the ANALOG group only sizes the frames).
C3dPoints read_c3d_points(const std::filesystem::path& path, bool with_analog = false);

// One trial per chosen marker (ReadOptions::markers; all when empty), id "<stem>_<marker>",
// time (first_frame − 1 + i) / rate seconds, metadata `marker` and `rate_hz`. Each trial gets
// every event (Event::label = C3dEvent::name(), duration 0) and the analog channels named in
// ReadOptions::analog ("all": every one) as Channel{label, unit, own t, values}; an unknown name
// is an InputError listing the labels.
ReadResult read_c3d(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace motionkit
