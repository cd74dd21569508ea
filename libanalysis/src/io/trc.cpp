#include "motionkit/io/trc.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "motionkit/core/error.hpp"
#include "text.hpp"

namespace motionkit {

ReadResult read_trc(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string label = path.string();
  const std::string bytes = detail::read_file(path);
  detail::require_text(bytes, label);
  const auto lines = detail::split_lines(bytes);
  if (lines.size() < 5 || detail::trim(lines[0]).substr(0, 12) != "PathFileType") {
    throw InputError(label + ":1: not a TRC file; expected 'PathFileType' and a 5-line header");
  }
  auto names = detail::split_fields(lines[1], '\t');
  auto values = detail::split_fields(lines[2], '\t');
  auto header_value = [&](std::string_view key) -> std::string_view {
    for (size_t i = 0; i < names.size() && i < values.size(); ++i) {
      if (names[i] == key) return values[i];
    }
    return {};
  };
  double rate = 0;
  if (detail::parse_double(header_value("DataRate"), rate) != detail::ParseStatus::ok || !(rate > 0)) {
    throw InputError(label + ":3: DataRate '" + std::string(header_value("DataRate")) +
                     "' is not a positive number");
  }
  std::string unit = std::string(header_value("Units"));
  if (unit.empty()) throw InputError(label + ":3: no Units value");
  if (!options.unit.empty()) unit = options.unit;

  // Line 4: Frame# Time name _ _ name _ _ ... (a name every three fields).
  const auto marker_fields = detail::split_fields(lines[3], '\t');
  if (marker_fields.size() < 3 || marker_fields[0] != "Frame#") {
    throw InputError(label + ":4: expected 'Frame#<TAB>Time<TAB>marker names'");
  }
  // Marker k's name stands in field 2 + 3k. A file may declare more markers (NumMarkers) than
  // it names: those are called "marker<k>" (1-based). NumMarkers may not exceed the markers the
  // file holds (named, or with fields in a frame), which bounds it by the file size.
  std::vector<std::string> markers;
  for (size_t i = 2; i < marker_fields.size(); i += 3) markers.emplace_back(marker_fields[i]);
  while (!markers.empty() && markers.back().empty()) markers.pop_back();
  size_t widest = 0;  // fields of the widest frame
  for (size_t li = 5; li < lines.size(); ++li) {
    widest = std::max(widest, static_cast<size_t>(std::count(lines[li].begin(), lines[li].end(), '\t')) + 1);
  }
  const size_t held = widest > 2 ? (widest - 2 + 2) / 3 : 0;  // marker field triples in the widest frame
  auto whole_number = [&](std::string_view key, size_t& out) {
    const std::string_view cell = header_value(key);
    double value = 0;
    if (detail::trim(cell).empty()) return false;
    if (detail::parse_double(cell, value) != detail::ParseStatus::ok || !(value >= 0) || value != std::floor(value) ||
        value > 1e15) {
      throw InputError(label + ":3: " + std::string(key) + " '" + std::string(cell) + "' is not a whole number >= 0");
    }
    out = static_cast<size_t>(value);
    return true;
  };
  size_t declared = 0;
  if (whole_number("NumMarkers", declared) && declared > markers.size()) {
    if (declared > held) {
      throw InputError(label + ":3: NumMarkers " + std::to_string(declared) + " is more than the file holds (line 4 names " +
                       std::to_string(markers.size()) + ", the widest frame has fields for " + std::to_string(held) + ")");
    }
    markers.resize(declared);
  }
  size_t declared_frames = 0;
  const bool frames_declared = whole_number("NumFrames", declared_frames);
  for (size_t k = 0; k < markers.size(); ++k) {
    if (markers[k].empty()) markers[k] = "marker" + std::to_string(k + 1);
  }
  if (markers.empty()) throw InputError(label + ":4: no marker names");

  const std::vector<size_t> chosen = detail::choose_markers(markers, options.markers, label);

  std::vector<double> times;
  double first_frame = 0, first_time = 0;
  std::vector<std::vector<double>> coords(chosen.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const size_t marker_end = 2 + 3 * markers.size();  // fields past it belong to no marker
  size_t frames_past_markers = 0, short_frames = 0;
  for (size_t li = 5; li < lines.size(); ++li) {
    if (detail::trim(lines[li]).empty()) continue;
    const auto fields = detail::split_fields(lines[li], '\t');
    const std::string where = label + ":" + std::to_string(li + 1) + ": ";
    // TRC frames are evenly spaced at DataRate: time = first Time + (Frame# − first Frame#) / DataRate,
    // which avoids the rounding of the printed Time column (often 3 decimals).
    double frame;
    auto status = detail::parse_double(fields[0], frame);
    if (status != detail::ParseStatus::ok || std::isnan(frame)) {
      throw InputError(where + "Frame# " + (status == detail::ParseStatus::ok ? "is NaN" : detail::parse_error(status, fields[0])));
    }
    if (times.empty()) {
      first_frame = frame;
      // The first Time cell gives the offset; empty (or NaN), the frame number does.
      double t0 = std::numeric_limits<double>::quiet_NaN();
      const auto time_status = fields.size() > 1 ? detail::parse_double(fields[1], t0) : detail::ParseStatus::empty;
      if (time_status != detail::ParseStatus::ok && time_status != detail::ParseStatus::empty) {
        throw InputError(where + "Time " + detail::parse_error(time_status, fields[1]));
      }
      first_time = std::isnan(t0) ? (frame - 1.0) / rate : t0;
    }
    const double frame_time = first_time + (frame - first_frame) / rate;
    const std::string broken = check_time(static_cast<Eigen::Index>(times.size()), frame_time, times.empty() ? 0.0 : times.back());
    if (!broken.empty()) throw InputError(where + "Frame# " + std::string(detail::trim(fields[0])) + ": " + broken);
    times.push_back(frame_time);
    if (fields.size() < marker_end) ++short_frames;
    for (size_t fi = marker_end; fi < fields.size(); ++fi) {
      if (!fields[fi].empty()) {
        ++frames_past_markers;
        break;
      }
    }
    for (size_t c = 0; c < chosen.size(); ++c) {
      for (size_t k = 0; k < 3; ++k) {
        size_t fi = 2 + 3 * chosen[c] + k;
        double v = nan;
        if (fi < fields.size()) {
          auto status = detail::parse_double(fields[fi], v);
          if (status == detail::ParseStatus::empty) v = nan;
          else if (status != detail::ParseStatus::ok) {
            throw InputError(where + "marker " + markers[chosen[c]] + ": " + detail::parse_error(status, fields[fi]));
          }
        }
        coords[c].push_back(v);
      }
    }
  }
  if (times.empty()) throw InputError(label + ": header only; no frames");
  ReadResult result;
  if (frames_declared && declared_frames != times.size()) {
    result.warnings.push_back(label + ": NumFrames is " + std::to_string(declared_frames) + " but the file holds " +
                              std::to_string(times.size()) + " frames" +
                              (times.size() < declared_frames ? " (truncated?)" : "") + "; the frames held are read");
  }
  if (frames_past_markers > 0) {
    result.warnings.push_back(label + ": " + std::to_string(frames_past_markers) + " frame" +
                              (frames_past_markers == 1 ? " holds" : "s hold") + " values past the " +
                              std::to_string(markers.size()) + " markers (fields after " + std::to_string(marker_end) +
                              "); they belong to no marker and are not read");
  }
  if (short_frames > 0) {
    result.warnings.push_back(label + ": " + std::to_string(short_frames) + " frame" +
                              (short_frames == 1 ? " has" : "s have") + " fewer fields than the " +
                              std::to_string(markers.size()) + " markers need (" + std::to_string(marker_end) +
                              "); the missing coordinates are gaps");
  }

  std::vector<Trial> trials;
  const Eigen::Index n = static_cast<Eigen::Index>(times.size());
  for (size_t c = 0; c < chosen.size(); ++c) {
    Trial trial;
    trial.subject = options.subject;
    trial.id = path.stem().string() + "_" + markers[chosen[c]];
    trial.unit = unit;
    trial.source_file = label;
    trial.source_columns = "marker=" + markers[chosen[c]];
    trial.metadata["marker"] = markers[chosen[c]];
    trial.metadata["rate_hz"] = rate;
    trial.t = Eigen::Map<const Eigen::VectorXd>(times.data(), n);
    trial.positions = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>>(coords[c].data(), n, 3);
    trials.push_back(std::move(trial));
  }
  detail::finish_trials(std::move(trials), options, result);
  return result;
}

}  // namespace motionkit
