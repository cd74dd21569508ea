#pragma once
// Tidy CSV/TSV: a header line, then one sample per line. Columns t, x [, y [, z]] and
// optionally subject and trial (other names mapped with ReadOptions::columns); one file may
// hold many trials. The delimiter (tab, comma, semicolon or blanks) is detected from the
// header. Empty or "nan"/"NA" position cells are gaps (NaN). Fields are quoted as in RFC 4180
// (quoted delimiters, "" for a quote, quoted line ends; detail::Records in src/io/text.hpp).
// Times follow check_time (core/trial.hpp), checked row by row.

#include <filesystem>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

// Throws InputError for a file-level problem (unreadable, empty, binary, no time column, a
// quoting error, a column read twice, an id holding a line end); a problem on one trial's line
// (a bad cell, a time breaking check_time) moves that trial to ReadResult::failures, naming
// the file and line.
ReadResult read_csv(const std::filesystem::path& path, const ReadOptions& options);

// Writes trials as tidy CSV with columns subject, trial, t, x[, y[, z]] (full precision).
// All trials must have the same number of coordinates. Written through an OutputFile
// (motionkit/io/output.hpp) marked as the output of `command` ("" = unmarked). Throws
// IoError naming `path` and the OS error on write failure.
void write_csv(const std::filesystem::path& path, const std::vector<Trial>& trials, const std::string& command = "");
// The same to a stream (an OutputFile's, which the caller commits).
void write_csv(std::ostream& out, const std::vector<Trial>& trials);

}  // namespace motionkit
