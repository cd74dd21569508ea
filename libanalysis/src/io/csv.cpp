#include "motionkit/io/csv.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"
#include "motionkit/io/output.hpp"
#include "text.hpp"

namespace motionkit {
namespace {

struct TrialRows {
  std::string subject;
  std::string id;
  std::vector<double> t;
  std::vector<double> xyz;            // row-major, d per sample
  std::vector<std::uint8_t> invalid;  // per sample, with --invalid-when
  std::string error;                  // first problem met on one of this trial's lines
};

// Whether `cell` meets a --invalid-when rule: equal to its value (as numbers when both are
// numbers), or "true" when it has none (a nonzero number, or text other than no/false).
bool meets(const ReadOptions::Validity& rule, std::string_view cell) {
  cell = detail::trim(cell);
  double number = 0, wanted = 0;
  const bool numeric = detail::parse_double(cell, number) == detail::ParseStatus::ok && !std::isnan(number);
  if (rule.value.empty()) {
    if (numeric) return number != 0;
    std::string lower(cell);
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return !(lower.empty() || lower == "false" || lower == "no" || lower == "nan" || lower == "na");
  }
  if (numeric && detail::parse_double(rule.value, wanted) == detail::ParseStatus::ok) return number == wanted;
  return cell == rule.value;
}

// Index of `name` in `header`, or -1.
int find_column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

}  // namespace

ReadResult read_csv(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string label = path.string();
  const std::string bytes = detail::read_file(path);
  detail::require_text(bytes, label);
  const std::string_view header_text = detail::first_line(bytes);
  if (header_text.empty()) throw InputError(label + ": file is empty; expected a header line");
  const char delimiter = detail::detect_delimiter(header_text);
  detail::Records records(bytes, delimiter, label);
  std::vector<std::string_view> fields;
  records.next(fields, detail::Blanks::trim);
  const size_t header_line = records.line();
  std::vector<std::string> header;
  for (auto field : fields) {
    detail::require_one_line(field, label + ":" + std::to_string(header_line) + ": ", "column name");
    header.emplace_back(field);
  }

  auto column_for = [&](const std::string& role) {
    auto it = options.columns.find(role);
    const std::string name = it == options.columns.end() ? role : it->second;
    int index = find_column(header, name);
    if (index < 0 && it != options.columns.end()) {
      throw InputError(label + ": column '" + name + "' mapped to " + role +
                       " by --columns is not in the header; columns are: " + detail::join(header));
    }
    return index;
  };
  const int t_col = column_for("t");
  if (t_col < 0 && !(options.rate_hz > 0)) {
    throw InputError(label + ": no time column; columns are: " + detail::join(header) +
                     "; map one with --columns t=NAME, or give the sample rate with --rate HZ");
  }
  if (t_col >= 0 && options.rate_hz > 0) {
    throw InputError(label + ": has a time column ('" + header[static_cast<size_t>(t_col)] +
                     "') and --rate was given; use one of them");
  }
  std::vector<int> validity_cols;
  for (const auto& rule : options.invalid_when) {
    const int c = find_column(header, rule.column);
    if (c < 0) {
      throw InputError(label + ": column '" + rule.column + "' of --invalid-when is not in the header; columns are: " +
                       detail::join(header));
    }
    validity_cols.push_back(c);
  }
  // Marker column groups (MARKER.x, ...) in the map's order, else one unnamed marker (x, y, z).
  std::vector<std::string> marker_names;
  for (const auto& [role, name] : options.columns) {
    const size_t dot = role.rfind('.');
    if (dot == std::string::npos || dot == 0) continue;
    const std::string marker = role.substr(0, dot);
    if (std::find(marker_names.begin(), marker_names.end(), marker) == marker_names.end()) marker_names.push_back(marker);
  }
  std::vector<size_t> chosen = {0};
  if (!marker_names.empty()) chosen = detail::choose_markers(marker_names, options.markers, label);
  std::vector<int> pos_cols;               // every chosen marker's columns, marker after marker
  std::vector<size_t> marker_first = {0};  // marker m's columns: [marker_first[m], marker_first[m + 1])
  for (size_t m : chosen) {
    const std::string prefix = marker_names.empty() ? std::string() : marker_names[m] + ".";
    for (const char* axis : {"x", "y", "z"}) {
      int c = column_for(prefix + axis);
      if (c < 0) break;
      pos_cols.push_back(c);
    }
    marker_first.push_back(pos_cols.size());
  }
  if (pos_cols.empty()) {
    throw InputError(label + ": no x column; columns are: " + detail::join(header) +
                     "; map one with --columns x=NAME");
  }
  const int trial_col = column_for("trial");
  const int subject_col = column_for("subject");
  std::vector<std::string> used;
  for (int c : pos_cols) used.push_back(header[static_cast<size_t>(c)]);
  for (int c : validity_cols) used.push_back(header[static_cast<size_t>(c)]);
  for (int c : {t_col, trial_col, subject_col}) {
    if (c >= 0) used.push_back(header[static_cast<size_t>(c)]);
  }
  detail::require_unique_columns(header, used, label, header_line);
  const double time_scale = seconds_per_time_unit(options.time_unit.empty() ? "s" : options.time_unit);
  const size_t d = pos_cols.size();

  std::string source_columns = t_col >= 0 ? "t=" + header[static_cast<size_t>(t_col)]
                                          : "t=" + format_number(options.start_time) + "+i/" + format_number(options.rate_hz);
  std::string identity_columns;
  if (trial_col >= 0) identity_columns += ",trial=" + header[static_cast<size_t>(trial_col)];
  if (subject_col >= 0) identity_columns += ",subject=" + header[static_cast<size_t>(subject_col)];
  for (size_t r = 0; r < validity_cols.size(); ++r) {
    identity_columns += ",invalid=" + header[static_cast<size_t>(validity_cols[r])] +
                        (options.invalid_when[r].value.empty() ? "" : "==" + options.invalid_when[r].value);
  }
  // Per marker: t, its coordinates as x, y, z, the identity and validity columns, and its name.
  std::vector<std::string> marker_columns;
  const char* axis_names[] = {"x", "y", "z"};
  for (size_t m = 0; m + 1 < marker_first.size(); ++m) {
    std::string s = source_columns;
    for (size_t k = marker_first[m]; k < marker_first[m + 1]; ++k) {
      s += std::string(",") + axis_names[k - marker_first[m]] + "=" + header[static_cast<size_t>(pos_cols[k])];
    }
    s += identity_columns;
    if (!marker_names.empty()) s += ",marker=" + marker_names[chosen[m]];
    marker_columns.push_back(std::move(s));
  }

  std::vector<TrialRows> groups;
  std::unordered_map<std::string, size_t> group_of;  // subject + '\x1f' + trial → index
  const std::string stem = path.stem().string();
  size_t last_group = std::numeric_limits<size_t>::max();
  std::string_view last_subject, last_trial;  // the previous row's ids (views kept valid by `records`)

  while (records.next(fields, detail::Blanks::keep)) {
    const size_t line = records.line();
    auto where = [&] { return label + ":" + std::to_string(line) + ": "; };
    std::string_view subject = options.subject;
    std::string_view trial = stem;
    bool identity_known = true;
    if (subject_col >= 0) {
      if (static_cast<size_t>(subject_col) < fields.size()) subject = fields[static_cast<size_t>(subject_col)];
      else identity_known = false;
    }
    if (trial_col >= 0) {
      if (static_cast<size_t>(trial_col) < fields.size()) trial = fields[static_cast<size_t>(trial_col)];
      else identity_known = false;
    }
    if (fields.size() != header.size() && (!identity_known || groups.empty())) {
      throw InputError(where() + "has " + std::to_string(fields.size()) + " fields but the header has " +
                       std::to_string(header.size()) + " (delimiter '" +
                       (delimiter == '\t' ? std::string("\\t") : std::string(1, delimiter)) + "')");
    }
    size_t gi = last_group;
    if (gi >= groups.size() || subject != last_subject || trial != last_trial) {
      std::string key = std::string(subject) + '\x1f' + std::string(trial);
      auto [it, inserted] = group_of.try_emplace(std::move(key), groups.size());
      if (inserted) {
        detail::require_one_line(subject, where(), "subject id");
        detail::require_one_line(trial, where(), "trial id");
        groups.push_back({std::string(subject), std::string(trial), {}, {}, {}, {}});
      }
      gi = it->second;
      last_group = gi;
      last_subject = subject;
      last_trial = trial;
    }
    TrialRows& g = groups[gi];
    if (!g.error.empty()) continue;
    if (fields.size() != header.size()) {
      g.error = where() + "has " + std::to_string(fields.size()) + " fields but the header has " +
                std::to_string(header.size());
      continue;
    }
    double value;
    if (t_col >= 0) {
      auto status = detail::parse_double(fields[static_cast<size_t>(t_col)], value);
      if (status != detail::ParseStatus::ok || std::isnan(value)) {
        g.error = where() + "time " + (status == detail::ParseStatus::ok ? std::string("is NaN")
                                                                       : detail::parse_error(status, fields[static_cast<size_t>(t_col)]));
        continue;
      }
      value *= time_scale;
    } else {
      value = options.start_time + static_cast<double>(g.t.size()) / options.rate_hz;
    }
    const std::string broken = check_time(static_cast<Eigen::Index>(g.t.size()), value, g.t.empty() ? 0.0 : g.t.back());
    if (!broken.empty()) {
      g.error = where() + "trial '" + g.id + "' of subject '" + g.subject + "': " + broken;
      continue;
    }
    g.t.push_back(value);
    if (!validity_cols.empty()) {
      bool bad = false;
      for (size_t r = 0; r < validity_cols.size(); ++r) {
        bad = bad || meets(options.invalid_when[r], fields[static_cast<size_t>(validity_cols[r])]);
      }
      g.invalid.push_back(bad ? 1 : 0);
    }
    for (size_t k = 0; k < d; ++k) {
      std::string_view cell = fields[static_cast<size_t>(pos_cols[k])];
      const auto status = detail::parse_double(cell, value);
      if (status == detail::ParseStatus::empty) {
        value = std::numeric_limits<double>::quiet_NaN();
      } else if (status != detail::ParseStatus::ok) {
        g.error = where() + "column " + header[static_cast<size_t>(pos_cols[k])] + ": " + detail::parse_error(status, cell);
        break;
      }
      g.xyz.push_back(value);
    }
  }
  if (groups.empty()) throw InputError(label + ": header only; no data lines");

  ReadResult result;
  std::vector<Trial> trials;
  for (TrialRows& g : groups) {
    if (!g.error.empty()) {
      result.failures.push_back({label, g.subject, g.id, g.error + " (trial '" + g.id + "' skipped)"});
      continue;
    }
    const Eigen::Index n = static_cast<Eigen::Index>(g.t.size());
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> all(
        g.xyz.data(), n, static_cast<Eigen::Index>(d));
    const bool any_invalid = std::any_of(g.invalid.begin(), g.invalid.end(), [](std::uint8_t v) { return v != 0; });
    for (size_t m = 0; m + 1 < marker_first.size(); ++m) {
      Trial trial;
      trial.subject = g.subject;
      trial.id = marker_names.empty() ? g.id : g.id + "_" + marker_names[chosen[m]];
      if (!marker_names.empty()) trial.metadata["marker"] = marker_names[chosen[m]];
      trial.unit = options.unit.empty() ? "m" : options.unit;
      trial.source_file = label;
      trial.source_columns = marker_columns[m];
      trial.t = Eigen::Map<const Eigen::VectorXd>(g.t.data(), n);
      trial.positions = all.middleCols(static_cast<Eigen::Index>(marker_first[m]),
                                       static_cast<Eigen::Index>(marker_first[m + 1] - marker_first[m]));
      if (any_invalid) trial.invalid = g.invalid;
      trials.push_back(std::move(trial));
    }
  }
  detail::finish_trials(std::move(trials), options, result);
  return result;
}

void write_csv(const std::filesystem::path& path, const std::vector<Trial>& trials, const std::string& command) {
  OutputFile file(path, command);
  try {
    write_csv(file.stream(), trials);
  } catch (const IoError& e) {
    throw IoError(path.string() + ": " + e.what());
  }
  file.commit();
}

void write_csv(std::ostream& out, const std::vector<Trial>& trials) {
  const Eigen::Index d = trials.empty() ? 2 : trials.front().dims();
  for (const Trial& trial : trials) {
    if (trial.dims() != d) {
      throw IoError("trial '" + trial.id + "' has " + std::to_string(trial.dims()) + " coordinates, the others " +
                    std::to_string(d));
    }
  }
  out << "subject,trial,t";
  const char* axis_names[] = {"x", "y", "z"};
  for (Eigen::Index k = 0; k < d; ++k) out << ',' << axis_names[k];
  out << '\n';
  char buf[32];
  auto put = [&](double v) {
    if (std::isnan(v)) return;  // empty cell = gap
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.write(buf, r.ptr - buf);
  };
  for (const Trial& trial : trials) {
    for (Eigen::Index i = 0; i < trial.samples() && out; ++i) {
      out << trial.subject << ',' << trial.id << ',';
      put(trial.t(i));
      for (Eigen::Index k = 0; k < d; ++k) {
        out << ',';
        put(trial.positions(i, k));
      }
      out << '\n';
    }
  }
}

}  // namespace motionkit
