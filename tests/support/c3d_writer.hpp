#pragma once
// A small C3D writer for tests: builds files in every processor type and storage mode so the
// reader can be checked by round trip, not only on the few sample files.

#include <Eigen/Core>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "motionkit/io/c3d.hpp"

namespace motionkit::test {

struct C3dSpec {
  C3dProcessor processor = C3dProcessor::intel;
  bool float_storage = false;
  double scale = 0.1;     // integer storage: units per count
  double rate_hz = 100.0;
  int first_frame = 1;
  std::string units = "mm";
  std::vector<std::string> labels;
  std::vector<Eigen::MatrixXd> coordinates;  // frames × 3 per point; NaN rows are written as missing
  int analog_per_frame = 2;                  // analog words per frame, written as zeros (no analog_labels)
  int frames = 0;                            // frames when there are no points (else the coordinates' rows)
  // More POINT parameters, name → body (c3d_parameter_body), written after the standard ones;
  // the reader keeps the last of two parameters with one name.
  std::vector<std::pair<std::string, std::string>> extra_point_parameters;

  // Analog channels (written when analog_labels is not empty; analog_per_frame is then
  // channels × analog_ratio): group ANALOG with USED, RATE (rate_hz × analog_ratio), SCALE,
  // OFFSET, GEN_SCALE, LABELS, UNITS, and analog_raw ((frames × ratio) × channels) as the
  // stored words (int16 or float as the points).
  std::vector<std::string> analog_labels;
  std::vector<std::string> analog_units;
  std::vector<double> analog_scale, analog_offset;  // per channel
  double analog_gen_scale = 1.0;
  int analog_ratio = 1;
  Eigen::MatrixXd analog_raw;

  // EVENT group (written when events is not empty): USED, TIMES (2 × n: minutes, seconds),
  // LABELS, CONTEXTS, DESCRIPTIONS.
  struct EventSpec {
    double t = 0.0;  // s
    std::string context, label, description;
  };
  std::vector<EventSpec> events;
  // Header event block (words 150–234): time (s) and label (≤ 4 characters).
  std::vector<std::pair<double, std::string>> header_events;
  // Parameters of other groups, (group, name, body): group ANALOG, EVENT, EVENTS or TRIAL;
  // written after the rest (the reader keeps the last of two with one name).
  std::vector<std::tuple<std::string, std::string, std::string>> extra_parameters;
};

// The bytes of a C3D file.
std::string make_c3d(const C3dSpec& spec);

// The body of a parameter entry: type (-1 char, 1 byte, 2 int16, 4 float), dimensions, the
// value's bytes as given and an empty description.
std::string c3d_parameter_body(int type, const std::vector<int>& dims, const std::string& value);
// The body of a character parameter of labels.size() columns, each padded to the longest.
std::string c3d_labels_body(const std::vector<std::string>& labels);
// One int16 or float in a processor type's encoding.
std::string c3d_int16(C3dProcessor processor, int value);
std::string c3d_float(C3dProcessor processor, double value);
// Byte offset in `file` of the body (the type byte) of the first parameter `name` of `group`
// (POINT, ANALOG, EVENT, TRIAL, EVENTS) written by make_c3d; throws std::runtime_error when
// there is none.
size_t c3d_parameter_offset(const std::string& file, const std::string& name, const std::string& group = "POINT");

}  // namespace motionkit::test
