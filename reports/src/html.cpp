#include "motionkit/report/html.hpp"

#include <cmath>
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>

#include "motionkit/io/output.hpp"

namespace motionkit::report {

namespace {

const char* kStyle = R"(
body { font-family: sans-serif; margin: 24px auto; max-width: 1400px; color: #222; padding: 0 16px; }
h1 { font-size: 22px; } h2 { font-size: 18px; margin-top: 32px; border-bottom: 1px solid #ddd; } h3 { font-size: 15px; }
table { border-collapse: collapse; font-size: 13px; margin: 8px 0; }
th, td { border: 1px solid #ddd; padding: 3px 8px; text-align: left; }
th { background: #f3f3f3; }
td.n { text-align: right; font-variant-numeric: tabular-nums; }
.figures { display: flex; flex-wrap: wrap; gap: 12px; }
figure.figure { margin: 0; width: min-content; }
figure.figure figcaption { font-size: 12px; color: #555; }
p.row-caption { font-size: 12px; color: #555; max-width: 1000px; margin: 4px 0 16px; }
p.note { font-size: 13px; color: #555; }
p.missing { max-width: 440px; margin: 0; padding: 8px; border: 1px dashed #bbb; }
code { background: #f3f3f3; padding: 0 3px; }
.trial-head, details.trial > summary { font-size: 13px; white-space: nowrap; }
.trial-head { padding-left: 16px; font-weight: bold; border-bottom: 1px solid #ddd; }
.trial-head span, details.trial > summary span { display: inline-block; width: 6.5em; padding: 1px 6px;
  vertical-align: bottom; text-align: right; font-variant-numeric: tabular-nums; }
.trial-head span { white-space: normal; }
.trial-head span:nth-child(1), details.trial > summary span:nth-child(1) { width: 3.5em; }
.trial-head span:nth-child(2), details.trial > summary span:nth-child(2) { width: 16em; text-align: left;
  overflow: hidden; text-overflow: ellipsis; }
.trial-head span:nth-child(8), details.trial > summary span:nth-child(8) { width: auto; max-width: 36em;
  text-align: left; white-space: normal; }
details.trial > summary { cursor: pointer; }
details.trial[open] > summary { background: #f3f3f3; }
details.trial > .trial-figures { margin: 6px 0 18px 16px; }
details.trial-group > summary { font-weight: bold; font-size: 14px; margin: 8px 0 4px; cursor: pointer; }
)";

bool numeric_text(const std::string& s) {
  if (s.empty() || s == "–") return !s.empty();
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

}  // namespace

std::string html_page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + escape_xml(title) +
         "</title><style>" + kStyle + "</style></head><body>\n" + body + "\n</body></html>\n";
}

std::string html_figure(const Plot& plot, const std::string& id, const std::string& caption) {
  return "<figure class=\"figure\" data-figure=\"" + escape_xml(id) + "\">" + plot.svg(id) + "<figcaption>" +
         escape_xml(readable_numbers(caption)) + "</figcaption></figure>\n";
}

std::string html_missing_figure(const std::string& id, const std::string& reason) {
  return "<p class=\"note missing\" data-figure-missing=\"" + escape_xml(id) + "\">" + escape_xml(readable_numbers(reason)) + "</p>\n";
}

std::string html_table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows) {
  std::string out = "<table>";
  if (std::any_of(header.begin(), header.end(), [](const std::string& h) { return !h.empty(); })) {
    out += "<thead><tr>";
    for (const auto& h : header) out += "<th>" + escape_xml(h) + "</th>";
    out += "</tr></thead>";
  }
  out += "<tbody>";
  for (const auto& row : rows) {
    out += "<tr>";
    for (const auto& c : row) out += (numeric_text(c) ? "<td class=\"n\">" : "<td>") + escape_xml(c) + "</td>";
    out += "</tr>";
  }
  return out + "</tbody></table>\n";
}

std::string subject_page_name(const std::string& subject) {
  std::string out;
  for (unsigned char c : subject) {
    if (std::isalnum(c) || c == '-' || c == '_') {
      out += static_cast<char>(c);
    } else {
      char buffer[4];
      std::snprintf(buffer, sizeof buffer, "~%02X", c);
      out += buffer;
    }
  }
  // Long names are cut and given a hash, so that every file system takes the page's name.
  return "subject-" + bounded_file_name(out, 200) + ".html";
}

std::string cell(double value) {
  if (std::isnan(value)) return "–";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", value);
  return buffer;
}

std::string cell_ci(double mean, double lo, double hi) {
  const double half = (hi - lo) / 2;
  if (!std::isfinite(mean) || !std::isfinite(half) || !(half > 0)) return cell(mean);
  char buffer[96];
  const double size = std::max({std::abs(mean), std::abs(lo), std::abs(hi)});
  if (size < 1e-3 || size >= 1e6) {
    std::snprintf(buffer, sizeof buffer, "%.4g [%.4g, %.4g]", mean, lo, hi);
  } else {
    const int decimals = std::clamp(1 - static_cast<int>(std::floor(std::log10(half))), 0, 9);
    std::snprintf(buffer, sizeof buffer, "%.*f [%.*f, %.*f]", decimals, mean, decimals, lo, decimals, hi);
  }
  return buffer;
}

std::string readable_numbers(const std::string& text) {
  auto digit = [&](size_t i) { return i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); };
  auto word = [&](size_t i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    return std::isalnum(c) || c == '_' || c == '.' || c >= 0x80;
  };
  std::string out;
  size_t i = 0;
  while (i < text.size()) {
    if (!digit(i) || (i > 0 && word(i - 1))) {
      out += text[i++];
      continue;
    }
    // A number starts here: digits, a fraction, an exponent.
    size_t end = i;
    while (digit(end)) ++end;
    bool decimal = false;
    if (end < text.size() && text[end] == '.' && digit(end + 1)) {
      decimal = true;
      ++end;
      while (digit(end)) ++end;
    }
    if (end < text.size() && (text[end] == 'e' || text[end] == 'E')) {
      size_t e = end + 1;
      if (e < text.size() && (text[e] == '+' || text[e] == '-')) ++e;
      if (digit(e)) {
        decimal = true;
        end = e;
        while (digit(end)) ++end;
      }
    }
    const std::string number = text.substr(i, end - i);
    size_t significant = 0;
    bool leading = true;
    for (char c : number) {
      if (c == 'e' || c == 'E') break;
      if (!std::isdigit(static_cast<unsigned char>(c))) continue;
      leading = leading && c == '0';
      if (!leading) ++significant;
    }
    if (decimal && significant > 6 && (end >= text.size() || !word(end) || text[end] == '.')) {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%.4g", std::strtod(number.c_str(), nullptr));
      out += buffer;
    } else {
      out += number;
    }
    i = end;
  }
  return out;
}

}  // namespace motionkit::report
