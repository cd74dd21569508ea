#pragma once
// The HTML around the report's figures: pages with one shared inline stylesheet, figures
// with captions, tables. Everything inline, nothing fetched.

#include <string>
#include <vector>

#include "motionkit/report/plot.hpp"

namespace motionkit::report {

// A complete HTML5 document with the report's stylesheet; `body` is inserted as is.
std::string html_page(const std::string& title, const std::string& body);

// `plot` as <figure class="figure" data-figure="id"> with its caption (readable_numbers, escaped).
std::string html_figure(const Plot& plot, const std::string& id, const std::string& caption);

// In place of a figure that could not be drawn: <p class="note missing" data-figure-missing="id">
// with the reason (readable_numbers, escaped), e.g. "No FIR comparison: … uneven step …".
std::string html_missing_figure(const std::string& id, const std::string& reason);

// A table; cells are escaped, so pass text. Cells that read as numbers are right-aligned.
std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

// A file name for a subject's page: "subject-" + the name with characters other than
// letters, digits, '-' and '_' written as ~XX (hex; '~' is not decoded in links) + ".html";
// a name of more than 200 bytes so written is cut, with a hash of the whole (bounded_file_name).
std::string subject_page_name(const std::string& subject);

// A number for a table cell: 4 significant digits, "–" for NaN.
std::string cell(double value);

// A mean with its confidence interval, "mean [lo, hi]", all three to the decimals that give the
// interval's half-width two significant digits (4 significant digits in exponent notation
// below 10⁻³ or from 10⁶); cell(mean) when the interval is not finite.
std::string cell_ci(double mean, double lo, double hi);

// `text` with every decimal number of more than 6 significant digits written to 4
// ("mean step 0.016999408571428575 s" → "mean step 0.017 s"): for the library's messages,
// which give numbers exactly, in captions and notes. Numbers inside words (S01, trial_2.5) and
// integers are left alone.
std::string readable_numbers(const std::string& text);

}  // namespace motionkit::report
