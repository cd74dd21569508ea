#pragma once
// The HTML around the report's figures: pages with one shared inline stylesheet, figures
// with captions, tables. Everything inline, nothing fetched.

#include <string>
#include <vector>

#include "motionkit/report/plot.hpp"

namespace motionkit::report {

// A complete HTML5 document with the report's stylesheet; `body` is inserted as is.
std::string html_page(const std::string& title, const std::string& body);

// `plot` as <figure class="figure" data-figure="id"> with its caption (escaped).
std::string html_figure(const Plot& plot, const std::string& id, const std::string& caption);

// In place of a figure that could not be drawn: <p class="note missing" data-figure-missing="id">
// with the reason (escaped), e.g. "No FIR comparison: … uneven step …".
std::string html_missing_figure(const std::string& id, const std::string& reason);

// A table; cells are escaped, so pass text. Cells that read as numbers are right-aligned.
std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows);

// A file name for a subject's page: "subject-" + the name with characters other than
// letters, digits, '-' and '_' written as ~XX (hex; '~' is not decoded in links) + ".html";
// a name of more than 200 bytes so written is cut, with a hash of the whole (bounded_file_name).
std::string subject_page_name(const std::string& subject);

// A number for a table cell: 4 significant digits, "–" for NaN.
std::string cell(double value);

}  // namespace motionkit::report
