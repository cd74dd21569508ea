#pragma once
// Options shared by every reader, and what a reader returns.

#include <map>
#include <string>
#include <vector>

#include "motionkit/core/trial.hpp"
#include "motionkit/io/derive.hpp"

namespace motionkit {

struct ReadOptions {
  // Subject id for trials whose file names none (no subject column). Non-empty.
  std::string subject = "subject";
  // Position unit of CSV/TSV and .mat inputs (they do not state one). For TRC and C3D, which
  // state their own, a non-empty value overrides the file. Empty: "m" for CSV/.mat; for SVC
  // "device" or "mm" by the file's time unit (io/svc.hpp).
  std::string unit;
  // Convert lengths to this unit (m, cm or mm). Empty: keep the input's unit.
  std::string to_unit;
  // Unit of the times in CSV/TSV, .mat and SVC files: "s", "ms", or empty: "s" for CSV/TSV and
  // .mat, detected from the time steps for SVC (io/svc.hpp).
  std::string time_unit;
  // SVC positions in device units: device units per mm (> 0); positions are divided by it and
  // read in mm. 0 = not given (positions stay in device units).
  double scale = 0.0;
  // CSV/TSV: role → column name, roles t, x, y, z, trial, subject. A role not given maps to
  // the column of the same name. Marker column groups instead of x, y, z: roles MARKER.x,
  // MARKER.y, MARKER.z (e.g. index.x=indexXraw), one trial per marker and recording, with id
  // "<trial>_<MARKER>" and metadata "marker" (as TRC/C3D markers).
  std::map<std::string, std::string> columns;
  // TRC/C3D markers, CSV marker groups: markers to import; empty = every marker, one trial each.
  std::vector<std::string> markers;
  // Derived signals formed from the markers of each recording right after reading
  // (motionkit/io/derive.hpp); empty = none. With `markers` given, the markers the derivations
  // name are read too and dropped after deriving unless `markers` names them.
  std::vector<DeriveSpec> derive;
  // Keep only the derived trials (not the markers they come from). Needs `derive`.
  bool derive_only = false;
  // C3D: analog channels to read into Trial::channels, by ANALOG:LABELS ("all": every one);
  // empty = none. Other formats have none.
  std::vector<std::string> analog;
  // .mat: variable to read; empty = `demos` when present (LASA layout), else the only
  // numeric matrix in the file.
  std::string mat_variable;
  // .mat numeric matrices: "auto", "rows" (one sample per row) or "columns".
  std::string mat_orientation = "auto";
  // CSV/TSV without a time column and .mat numeric matrices without a time row/column: the
  // sample rate in Hz, sample i at start_time + i / rate_hz s; 0 = the file holds the times.
  double rate_hz = 0.0;
  double start_time = 0.0;  // s, with rate_hz
  // CSV/TSV: samples whose column COLUMN holds VALUE (a number, or text compared exactly) are
  // invalid (Trial::invalid); without a value, a nonzero number or any text but "", "0",
  // "false", "no". E.g. {"fingersOccluded", "1"}.
  struct Validity {
    std::string column;
    std::string value;  // "" = any "true" value
  };
  std::vector<Validity> invalid_when;

  // Throws OptionError naming the field, its value and the rule.
  void validate() const;
};

// Parses "COLUMN[=VALUE]" (--invalid-when). Throws OptionError for an empty column name.
ReadOptions::Validity parse_validity(const std::string& text);

// Parses "t=globalTime,x=indexXraw" into a role → column map. Blanks around roles and names
// are dropped; a name in double quotes keeps its commas, '=' and blanks, with "" for a quote
// (x="hand, x"). Throws OptionError for a malformed entry, an unclosed quote or a role given twice.
std::map<std::string, std::string> parse_column_map(const std::string& text);

// A trial that could not be read; the file's other trials still are.
struct TrialFailure {
  std::string source_file;
  std::string subject;  // may be empty when unknown
  std::string trial;    // may be empty when unknown
  std::string message;  // one line naming the file, line or trial, and the rule
};

struct ReadResult {
  std::vector<Trial> trials;
  std::vector<TrialFailure> failures;
  // What a reader read around and counted, one line each naming the file, e.g. a TRC file whose
  // NumFrames differs from the frames it holds. The data read are unaffected.
  std::vector<std::string> warnings;
};

}  // namespace motionkit
