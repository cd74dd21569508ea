#include "motionkit/io/metadata.hpp"

#include <algorithm>
#include <set>

#include "motionkit/core/error.hpp"
#include "text.hpp"

namespace motionkit {

const std::vector<std::string>& numeric_sheet_columns() {
  static const std::vector<std::string> names = {"target_width", "target_x", "target_y",
                                                 "target_z", "start_t", "stop_t"};
  return names;
}

const std::vector<std::string>& reserved_metadata_keys() {
  static const std::vector<std::string> names = {"name", "unit", "source_file", "source_columns",
                                                 "metadata_keys", "subject", "trial"};
  return names;
}

TrialSheet read_trial_sheet(const std::filesystem::path& path) {
  const std::string label = path.string();
  const detail::DelimitedText text = detail::read_delimited(path);
  const std::vector<std::string>& header = text.header;
  detail::require_unique_columns(header, {"subject", "trial"}, label, text.header_line);

  int subject_col = -1, trial_col = -1;
  TrialSheet sheet;
  sheet.source_file = label;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "subject") subject_col = static_cast<int>(i);
    else if (header[i] == "trial") trial_col = static_cast<int>(i);
    else {
      const auto& reserved = reserved_metadata_keys();
      const std::string at = label + ":" + std::to_string(text.header_line) + ": ";
      if (header[i].empty()) throw InputError(at + "column " + std::to_string(i + 1) + " has no name");
      if (std::find(reserved.begin(), reserved.end(), header[i]) != reserved.end()) {
        throw InputError(at + "column name '" + header[i] + "' is reserved; rename it");
      }
      if (std::find(sheet.columns.begin(), sheet.columns.end(), header[i]) != sheet.columns.end()) {
        throw InputError(at + "column '" + header[i] + "' appears twice");
      }
      sheet.columns.push_back(header[i]);
    }
  }
  if (trial_col < 0) {
    throw InputError(label + ": no trial column; columns are: " + detail::join(header));
  }
  const auto& numeric = numeric_sheet_columns();
  std::set<std::pair<std::string, std::string>> seen;
  if (text.rows.empty()) throw InputError(label + ": header only; no trial rows");
  for (const auto& text_row : text.rows) {
    const auto& fields = detail::row_fields(text, text_row, label);
    const std::string where = label + ":" + std::to_string(text_row.line) + ": ";
    TrialSheetRow row;
    row.line = text_row.line;
    row.trial = std::string(fields[static_cast<size_t>(trial_col)]);
    if (subject_col >= 0) row.subject = std::string(fields[static_cast<size_t>(subject_col)]);
    if (row.trial.empty()) throw InputError(where + "empty trial cell");
    detail::require_one_line(row.trial, where, "trial id");
    detail::require_one_line(row.subject, where, "subject id");
    if (!seen.insert({row.subject, row.trial}).second) {
      throw InputError(where + "trial '" + row.trial + "' of subject '" + row.subject + "' appears twice");
    }
    for (size_t i = 0; i < header.size(); ++i) {
      if (static_cast<int>(i) == subject_col || static_cast<int>(i) == trial_col) continue;
      std::string_view cell = fields[i];
      double value;
      auto status = detail::parse_double(cell, value);
      bool must_be_number = std::find(numeric.begin(), numeric.end(), header[i]) != numeric.end();
      if (status == detail::ParseStatus::ok) {
        row.values[header[i]] = value;
      } else if (must_be_number && status != detail::ParseStatus::empty) {
        throw InputError(where + header[i] + ": " + detail::parse_error(status, cell) +
                         "; " + header[i] + " must be a number");
      } else if (status != detail::ParseStatus::empty) {
        row.values[header[i]] = std::string(cell);
      }
    }
    sheet.rows.push_back(std::move(row));
  }
  return sheet;
}

SheetMatch apply_trial_sheet(const TrialSheet& sheet, std::vector<Trial>& trials) {
  SheetMatch match;
  std::map<std::pair<std::string, std::string>, size_t> row_of;  // (subject, trial) → row
  for (size_t r = 0; r < sheet.rows.size(); ++r) row_of[{sheet.rows[r].subject, sheet.rows[r].trial}] = r;
  std::vector<bool> used(sheet.rows.size(), false);
  for (Trial& trial : trials) {
    auto it = row_of.find({trial.subject, trial.id});
    if (it == row_of.end()) it = row_of.find({std::string(), trial.id});
    if (it == row_of.end()) {
      match.trials_without_row.push_back(trial.label());
      continue;
    }
    used[it->second] = true;
    for (const auto& [key, value] : sheet.rows[it->second].values) trial.metadata[key] = value;
  }
  for (size_t r = 0; r < sheet.rows.size(); ++r) {
    if (!used[r]) match.unused_rows.push_back(sheet.rows[r].line);
  }
  return match;
}

Table events_table(const std::vector<Event>& events) {
  Table table;
  table.add_column("t", events, [](const Event& e) { return e.t; });
  table.add_column("duration", events, [](const Event& e) { return e.duration; });
  table.add_column("label", events, [](const Event& e) { return e.label; });
  return table;
}

std::vector<Event> events_from_table(const Table& table) {
  const std::vector<double> t = table.numbers("t"), duration = table.numbers("duration");
  const std::vector<std::string>& label = table.strings("label");
  std::vector<Event> events(t.size());
  for (size_t i = 0; i < t.size(); ++i) events[i] = {t[i], duration[i], label[i]};
  return events;
}

}  // namespace motionkit

