#pragma once
// Trial sheets (`--trials META.csv`): one row per trial with columns `subject` (optional),
// `trial` and any others (target_width, target_x, target_y, target_z, condition, ...). Every
// column is carried into the matching trial's metadata; a cell that parses as a number is
// stored as a number, otherwise as a string.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/core/trial.hpp"

namespace motionkit {

struct TrialSheetRow {
  std::string subject;  // empty: the row matches this trial id in every subject
  std::string trial;
  std::map<std::string, MetaValue> values;
  size_t line = 0;      // 1-based line in the sheet
};

struct TrialSheet {
  std::string source_file;
  std::vector<std::string> columns;  // in file order, without subject and trial
  std::vector<TrialSheetRow> rows;
};

// Columns that must hold numbers when present.
const std::vector<std::string>& numeric_sheet_columns();
// Names a sheet column may not take: the trial group's own attributes in results files.
const std::vector<std::string>& reserved_metadata_keys();

// Throws InputError naming the file, the line and the rule (no trial column, a
// non-numeric target_width, a duplicate subject/trial row, a reserved column name, a column
// named twice, no rows, a quoting error, an id holding a line end). Cells are quoted as in
// RFC 4180, as in CSV (csv.hpp).
TrialSheet read_trial_sheet(const std::filesystem::path& path);

struct SheetMatch {
  std::vector<std::string> trials_without_row;  // "subject/trial" labels
  std::vector<size_t> unused_rows;              // line numbers of rows that matched no trial
};

// Copies each row's values into the metadata of the trials it matches.
SheetMatch apply_trial_sheet(const TrialSheet& sheet, std::vector<Trial>& trials);

// A trial's events as the `events` table of docs/hdf5-schema.md (t, duration in s; label),
// and back (InputError naming the column when one is missing or of the wrong kind).
Table events_table(const std::vector<Event>& events);
std::vector<Event> events_from_table(const Table& table);

}  // namespace motionkit
