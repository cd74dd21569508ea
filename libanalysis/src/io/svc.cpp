#include "motionkit/io/svc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"
#include "text.hpp"

namespace motionkit {

namespace {

constexpr size_t kFields = 7;
constexpr std::array<const char*, kFields> kFieldNames = {"x", "y", "time", "pen_status", "azimuth", "altitude", "pressure"};

}  // namespace

std::string svc_time_unit(const std::vector<double>& times) {
  if (times.size() < 2) return "s";
  std::vector<double> steps(times.size() - 1);
  for (size_t i = 1; i < times.size(); ++i) steps[i - 1] = times[i] - times[i - 1];
  const auto middle = steps.begin() + static_cast<std::ptrdiff_t>(steps.size() / 2);
  std::nth_element(steps.begin(), middle, steps.end());
  double median = *middle;
  if (steps.size() % 2 == 0) median = (median + *std::max_element(steps.begin(), middle)) / 2;
  return median >= kSvcMillisecondStep ? "ms" : "s";
}

ReadResult read_svc(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string label = path.string();
  const std::string bytes = detail::read_file(path);
  detail::require_text(bytes, label);
  const auto lines = detail::split_lines(bytes);
  if (lines.empty()) throw InputError(label + ": empty; an SVC file starts with its sample count");

  // Line 1: the number of samples, a whole number ≥ 0.
  const std::string_view count_field = detail::trim(lines[0]);
  double declared = 0;
  if (detail::parse_double(count_field, declared) != detail::ParseStatus::ok || !(declared >= 0) ||
      declared != std::floor(declared) || declared > 1e15) {
    throw InputError(label + ":1: '" + detail::printable(count_field, 40) +
                     "' is not a sample count; line 1 of an SVC file is the number of samples (a whole number ≥ 0)");
  }

  std::array<std::vector<double>, kFields> columns;
  std::vector<size_t> line_of;  // 1-based line of each sample
  for (size_t li = 1; li < lines.size(); ++li) {
    if (detail::trim(lines[li]).empty()) continue;
    const auto fields = detail::split_fields(lines[li], ' ');
    const std::string where = label + ":" + std::to_string(li + 1) + ": ";
    if (fields.size() != kFields) {
      throw InputError(where + "has " + std::to_string(fields.size()) +
                       " fields; an SVC sample has 7: x y time pen_status azimuth altitude pressure");
    }
    for (size_t c = 0; c < kFields; ++c) {
      double v = 0;
      const auto status = detail::parse_double(fields[c], v);
      if (status != detail::ParseStatus::ok) throw InputError(where + kFieldNames[c] + ": " + detail::parse_error(status, fields[c]));
      if (std::isnan(v)) throw InputError(where + kFieldNames[c] + " is NaN; SVC values must be finite numbers");
      columns[c].push_back(v);
    }
    line_of.push_back(li + 1);
  }
  const size_t n = line_of.size();
  if (n == 0) throw InputError(label + ": no samples after the sample count on line 1");

  const std::string time_unit = options.time_unit.empty() ? svc_time_unit(columns[2]) : options.time_unit;
  const double seconds = seconds_per_time_unit(time_unit);
  std::string unit = options.unit;
  if (unit.empty()) unit = time_unit == "ms" ? "device" : "mm";
  if (options.scale > 0) {
    if (unit != "device") {
      throw InputError(label + ": scale = " + format_number(options.scale) + " converts positions in device units, but " +
                       (options.unit.empty() ? "these are in mm (times in s: a converted file)" : "unit is " + unit) +
                       "; give unit device to read them as device units");
    }
    unit = "mm";
  }
  const double units_per_position = options.scale > 0 ? options.scale : 1.0;  // device units per mm, or 1

  Trial trial;
  trial.subject = options.subject;
  trial.id = path.stem().string();
  trial.unit = unit;
  trial.source_file = label;
  trial.source_columns = "x y time pen_status azimuth altitude pressure";
  trial.metadata["svc_time_unit"] = time_unit;
  if (options.scale > 0) trial.metadata["device_units_per_mm"] = options.scale;
  const auto size = static_cast<Eigen::Index>(n);
  trial.t.resize(size);
  trial.positions.resize(size, 2);
  for (Eigen::Index i = 0; i < size; ++i) {
    const auto k = static_cast<size_t>(i);
    const double t = columns[2][k] * seconds;
    const std::string broken = check_time(i, t, i == 0 ? 0.0 : trial.t(i - 1));
    if (!broken.empty()) throw InputError(label + ":" + std::to_string(line_of[k]) + ": " + broken);
    trial.t(i) = t;
    trial.positions(i, 0) = columns[0][k] / units_per_position;
    trial.positions(i, 1) = columns[1][k] / units_per_position;
  }
  auto channel = [&](const char* name, const char* channel_unit, size_t column) {
    Channel c;
    c.name = name;
    c.unit = channel_unit;
    c.values = Eigen::Map<const Eigen::VectorXd>(columns[column].data(), size);
    trial.channels.push_back(std::move(c));
  };
  channel("pen_status", "", 3);
  channel("pressure", "device", 6);
  channel("azimuth", "device", 4);
  channel("altitude", "device", 5);

  ReadResult result;
  if (static_cast<double>(n) != declared) {
    result.warnings.push_back(label + ": line 1 declares " + std::string(count_field) + " samples but the file holds " +
                              std::to_string(n) + (static_cast<double>(n) < declared ? " (truncated?)" : "") + "; the " + std::to_string(n) +
                              " held are read");
  }
  std::vector<Trial> trials;
  trials.push_back(std::move(trial));
  detail::finish_trials(std::move(trials), options, result);
  return result;
}

}  // namespace motionkit
