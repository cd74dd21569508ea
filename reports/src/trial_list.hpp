#pragma once
// A subject page's list of all its trials (docs/report.md, "Trials"): one <details> element
// per trial whose summary line holds the trial's key numbers; the figures of the first
// --max-trials trials inline, those of the others packed into scripts in the report folder
// ("<page stem>.trials-NNNN.js", `kChunkTrials` trials each: the figures' HTML as a JSON array,
// deflated and Z85-encoded) and drawn by the page's inline script when the trial is opened.
// The packed figures are the same HTML as the inline ones (trial_figures, Plot::svg) with
// each SVG path rewritten by compact_paths.

#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "motionkit/core/table.hpp"
#include "report_data.hpp"

namespace motionkit::report {

// The key numbers of one trial in its subject's list; NaN (shown "–") or "" when unknown.
struct TrialRow {
  std::string trial;
  double samples = std::numeric_limits<double>::quiet_NaN();
  double duration = std::numeric_limits<double>::quiet_NaN();  // s, last sample's time − first's
  double movements = std::numeric_limits<double>::quiet_NaN();
  double movement_duration = std::numeric_limits<double>::quiet_NaN();  // s, median over the movements
  double peak_speed = std::numeric_limits<double>::quiet_NaN();         // unit/s, largest over the movements
  std::vector<std::string> failures;                                    // "stage: message", file order
};

// Every trial of every subject, in file order, with its samples and movements from
// /summary/trials (`trials`; when it lacks a trial, the movements are counted in
// /summary/movements), its movements' median duration and largest peak speed from
// /summary/movements and its failures from /summary/failures. The duration needs the
// trial's samples: the page fills it in when it reads the trial.
std::map<std::string, std::vector<TrialRow>> trial_rows(const StudyData& study, const Table& trials);

// Trials per packed script.
inline constexpr size_t kChunkTrials = 64;

// The packed script's file name for chunk `chunk` of the page `page` ("subject-S01.html" →
// "subject-S01.trials-0003.js").
std::string chunk_file_name(const std::string& page, size_t chunk);

// The script file holding `fragments` (one trial's figures' HTML each, in slot order):
// `motionkitTrials("<file name>", "<deflate_z85(JSON array)>");`.
std::string chunk_script(const std::string& file_name, const std::vector<std::string>& fragments);

// One trial of the list. `figures` is its figures' HTML (inline, `open`) or "" for a trial
// drawn on opening, which `chunk` and `slot` locate.
std::string trial_details(size_t number, const TrialRow& row, const std::string& id, const std::string& figures,
                          const std::string& chunk, size_t slot);

// The list's column header, and the inline script that draws an opened trial from its chunk
// (once per page, after the list).
std::string trial_list_header(const std::string& unit);
std::string trial_list_script();

// `html` with every SVG path `d="M x y L x y …[Z]"` (absolute coordinates to a tenth of a
// pixel, space- or comma-separated, as Plot::svg writes them) made smaller: each point moved
// to the nearest half pixel (≤ 0.35 px), the line simplified (Ramer–Douglas–Peucker: no
// rounded point further than `tolerance` px from the simplified line, the first and last
// kept; so no original point further than `tolerance` + 0.36 px) and written with relative
// coordinates ("M12.5,4l1.5-.5 …"). A `d` of any other form is kept.
std::string compact_paths(const std::string& html, double tolerance = 0.5);

// zlib-format deflate at level 6 (RFC 1950, what DecompressionStream("deflate") reads) in
// Z85 (ZeroMQ RFC 32: 5 characters per 4 bytes, 25% over the bytes where base64 takes 33%),
// after one digit: the zero bytes (0–3) appended to make the length a multiple of 4, which the
// reader drops. Throws Error when zlib fails.
std::string deflate_z85(const std::string& bytes);

}  // namespace motionkit::report
