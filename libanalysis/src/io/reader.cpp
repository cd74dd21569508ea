#include "motionkit/io/reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"
#include "motionkit/io/bids.hpp"
#include "motionkit/io/c3d.hpp"
#include "motionkit/io/csv.hpp"
#include "motionkit/io/mat.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/io/svc.hpp"
#include "motionkit/io/trc.hpp"
#include "text.hpp"

namespace motionkit {

void ReadOptions::validate() const {
  if (subject.empty()) throw OptionError("subject = '': must be a non-empty subject id");
  if (!time_unit.empty()) seconds_per_time_unit(time_unit);
  if (!(scale >= 0) || !std::isfinite(scale)) {
    throw OptionError("scale = " + format_number(scale) + ": must be a finite number > 0 (device units per mm; 0 = not given)");
  }
  if (!to_unit.empty() && !metres_per_unit(to_unit)) {
    throw OptionError("to-unit = '" + to_unit + "': must be m, cm or mm");
  }
  if (mat_orientation != "auto" && mat_orientation != "rows" && mat_orientation != "columns") {
    throw OptionError("mat-orientation = '" + mat_orientation + "': must be auto, rows or columns");
  }
  if (!(rate_hz >= 0) || !std::isfinite(rate_hz)) {
    throw OptionError("rate = " + format_number(rate_hz) + ": must be a finite number ≥ 0 (0 = time column)");
  }
  if (!std::isfinite(start_time)) throw OptionError("start-time = " + format_number(start_time) + ": must be finite (s)");
  for (const auto& v : invalid_when) {
    if (v.column.empty()) throw OptionError("invalid-when: empty column name; give COLUMN or COLUMN=VALUE");
  }
  static const std::vector<std::string> roles = {"t", "x", "y", "z", "trial", "subject"};
  std::vector<std::string> groups;  // markers with MARKER.x/y/z roles
  for (const auto& [role, name] : columns) {
    const size_t dot = role.rfind('.');
    const bool grouped = dot != std::string::npos && dot > 0 &&
                         (role.substr(dot + 1) == "x" || role.substr(dot + 1) == "y" || role.substr(dot + 1) == "z");
    if (grouped) {
      if (std::find(groups.begin(), groups.end(), role.substr(0, dot)) == groups.end()) groups.push_back(role.substr(0, dot));
    } else if (std::find(roles.begin(), roles.end(), role) == roles.end()) {
      throw OptionError("columns: unknown role '" + role +
                        "'; roles are t, x, y, z, trial, subject, or MARKER.x, MARKER.y, MARKER.z for marker columns");
    }
    if (name.empty()) throw OptionError("columns: role '" + role + "' maps to an empty column name");
  }
  if (columns.count("z") && !columns.count("y")) throw OptionError("columns: z is mapped but y is not");
  if (!groups.empty() && (columns.count("x") || columns.count("y") || columns.count("z"))) {
    throw OptionError("columns: x, y, z and marker columns (" + groups.front() +
                      ".x, ...) are both mapped; give one or the other");
  }
  for (const std::string& g : groups) {
    if (!columns.count(g + ".x")) throw OptionError("columns: marker '" + g + "' has no " + g + ".x column");
    if (columns.count(g + ".z") && !columns.count(g + ".y")) {
      throw OptionError("columns: " + g + ".z is mapped but " + g + ".y is not");
    }
  }
  validate_derive_list(derive);
  if (derive_only && derive.empty()) throw OptionError("derive-only: true needs at least one derive");
}

ReadOptions::Validity parse_validity(const std::string& text) {
  const size_t eq = text.find('=');
  ReadOptions::Validity v;
  v.column = std::string(detail::trim(std::string_view(text).substr(0, eq)));
  if (eq != std::string::npos) v.value = std::string(detail::trim(std::string_view(text).substr(eq + 1)));
  if (v.column.empty()) throw OptionError("invalid-when = '" + text + "': give COLUMN or COLUMN=VALUE");
  return v;
}

std::map<std::string, std::string> parse_column_map(const std::string& text) {
  std::map<std::string, std::string> map;
  const auto blank = [](char c) { return c == ' ' || c == '\t'; };
  size_t i = 0;
  while (i <= text.size()) {
    const size_t entry_start = i;
    while (i < text.size() && blank(text[i])) ++i;
    if (i == text.size() || text[i] == ',') {  // an empty entry
      ++i;
      continue;
    }
    const size_t eq = text.find('=', i);
    const size_t comma = text.find(',', i);
    if (eq == std::string::npos || (comma != std::string::npos && comma < eq)) {
      const std::string entry(detail::trim(std::string_view(text).substr(entry_start, comma == std::string::npos ? std::string::npos : comma - entry_start)));
      throw OptionError("columns: '" + entry + "' is not ROLE=NAME (e.g. t=globalTime)");
    }
    const std::string role(detail::trim(std::string_view(text).substr(i, eq - i)));
    i = eq + 1;
    while (i < text.size() && blank(text[i])) ++i;
    std::string name;
    if (i < text.size() && text[i] == '"') {
      // A quoted name keeps its commas, '=' and blanks; "" is one quote.
      ++i;
      while (true) {
        if (i >= text.size()) throw OptionError("columns: " + role + "=" + text.substr(eq + 1) + ": the quoted name has no closing \"");
        if (text[i] == '"') {
          if (i + 1 < text.size() && text[i + 1] == '"') {
            name += '"';
            i += 2;
            continue;
          }
          ++i;
          break;
        }
        name += text[i++];
      }
      while (i < text.size() && blank(text[i])) ++i;
      if (i < text.size() && text[i] != ',') {
        throw OptionError("columns: " + role + "=\"" + name + "\": text after the closing quote (expected ',' or the end)");
      }
    } else {
      const size_t end = std::min(text.find(',', i), text.size());
      name = std::string(detail::trim(std::string_view(text).substr(i, end - i)));
      i = end;
    }
    if (role.empty() || name.empty()) {
      throw OptionError("columns: '" + std::string(detail::trim(std::string_view(text).substr(entry_start, i - entry_start))) +
                        "' is not ROLE=NAME (e.g. t=globalTime)");
    }
    if (!map.emplace(role, name).second) throw OptionError("columns: role '" + role + "' given twice");
    ++i;  // past the ','
  }
  return map;
}

const char* format_name(InputFormat format) {
  switch (format) {
    case InputFormat::csv: return "csv";
    case InputFormat::mat: return "mat";
    case InputFormat::trc: return "trc";
    case InputFormat::c3d: return "c3d";
    case InputFormat::svc: return "svc";
    case InputFormat::results: return "motionkit-hdf5";
    case InputFormat::bids: return "bids";
  }
  return "unknown";
}

InputFormat detect_format(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open for reading");
  char head[128] = {};
  in.read(head, sizeof head);
  const auto got = static_cast<size_t>(in.gcount());
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (got >= 6 && std::memcmp(head, "MATLAB", 6) == 0) return InputFormat::mat;
  if (is_hdf5_file(path)) return InputFormat::results;
  if (got >= 12 && std::memcmp(head, "PathFileType", 12) == 0) return InputFormat::trc;
  if (ext == ".c3d") return InputFormat::c3d;
  if (ext == ".mat") return InputFormat::mat;
  if (ext == ".trc") return InputFormat::trc;
  if (is_bids_motion_file(path)) return InputFormat::bids;
  if (ext == ".svc") return InputFormat::svc;
  if (ext == ".csv" || ext == ".tsv" || ext == ".txt" || ext == ".dat") return InputFormat::csv;
  if (got >= 2 && static_cast<unsigned char>(head[1]) == 0x50 && ext.empty()) return InputFormat::c3d;
  throw InputError(path.string() + ": unknown format (extension '" + ext +
                   "'); expected .csv, .tsv, .txt, .mat, .trc, .c3d, .svc or a motionkit .h5 file");
}

namespace {

ReadResult read_format(const std::filesystem::path& path, const ReadOptions& options) {
  switch (detect_format(path)) {
    case InputFormat::csv: return read_csv(path, options);
    case InputFormat::mat: return read_mat(path, options);
    case InputFormat::trc: return read_trc(path, options);
    case InputFormat::c3d: return read_c3d(path, options);
    case InputFormat::svc: return read_svc(path, options);
    case InputFormat::results: return read_results(path, options);
    case InputFormat::bids: return read_bids(path, options);
  }
  throw Error("internal: unhandled input format");
}

}  // namespace

ReadResult read_input(const std::filesystem::path& path, const ReadOptions& options) {
  if (options.derive.empty()) return read_format(path, options);
  // With a marker choice, the markers the derivations name are read too.
  ReadOptions reading = options;
  if (!reading.markers.empty()) {
    for (const DeriveSpec& spec : options.derive) {
      for (const std::string& m : spec.markers) {
        if (std::find(reading.markers.begin(), reading.markers.end(), m) == reading.markers.end()) reading.markers.push_back(m);
      }
    }
  }
  ReadResult result = read_format(path, reading);
  apply_derive(result, options.derive, options.derive_only, options.markers);
  return result;
}

std::vector<std::filesystem::path> expand_inputs(const std::vector<std::string>& arguments) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (const auto& argument : arguments) {
    fs::path path(argument);
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(argument + ": no such file or directory");
    if (!fs::is_directory(path, ec)) {
      files.push_back(path);
      continue;
    }
    if (is_bids_directory(path)) {
      const auto recordings = bids_motion_files(path);
      files.insert(files.end(), recordings.begin(), recordings.end());
      continue;
    }
    std::vector<fs::path> found;
    for (const auto& entry : fs::directory_iterator(path, ec)) {
      if (!entry.is_regular_file(ec)) continue;
      try {
        detect_format(entry.path());
        found.push_back(entry.path());
      } catch (const InputError&) {
        // Files of no known format in a directory (README, licences) are not inputs.
      }
    }
    if (ec) throw InputError(argument + ": cannot list the directory: " + ec.message());
    std::sort(found.begin(), found.end());
    if (found.empty()) throw InputError(argument + ": directory holds no readable input files");
    files.insert(files.end(), found.begin(), found.end());
  }
  return files;
}

}  // namespace motionkit
