#pragma once
// Trial-level Fitts tables (`motionkit fitts --table FILE`, docs/fitts.md): one row per trial,
// no trajectories. CSV/TSV (delimiter detected as for trial sheets). Roles and their default
// column names:
//   subject (optional; "" = one subject), trial (optional; else the line number),
//   A (amplitude; else `amplitude`), W (target width; else `target_width`), MT (s; else `mt`),
//   condition (optional; else A<A>_W<W>), hit (optional; 1/0),
//   start_x, start_y, start_z, target_x, target_y, target_z, end_x, end_y, end_z (optional
//   task-space coordinates; the endpoint is the selection, e.g. the click).
// Other columns are kept as values for --by.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "motionkit/fitts/fitts.hpp"

namespace motionkit {

struct FittsTableOptions {
  std::map<std::string, std::string> columns;  // role → the file's column name (--columns)
  std::vector<std::string> by;                 // grouping columns (--by), values joined by ","
  // Throws OptionError for an unknown role (naming the roles) or an empty name.
  void validate() const;
};

// The roles of a Fitts table, in the order above.
const std::vector<std::string>& fitts_table_roles();

struct FittsTableTrial {
  std::string subject;
  FittsMovement movement;  // endpoint "selection" when end coordinates are given
  size_t line = 0;         // 1-based line in the file
};

// Throws InputError naming the file, the line and the rule: a missing required column (A, W,
// MT, naming the columns found), a cell that is not a number, a non-positive A, W or MT, a hit
// that is not 0 or 1, coordinates given for start or end but not for the target (or of different
// sizes), a --by column that is absent, a duplicate subject/trial, a column read that appears
// twice, a quoting error (RFC 4180, as in CSV), an id, condition or --by value holding a line end.
std::vector<FittsTableTrial> read_fitts_table(const std::filesystem::path& path, const FittsTableOptions& options);

}  // namespace motionkit
