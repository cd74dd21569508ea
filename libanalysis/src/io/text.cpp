#include "text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"

namespace motionkit::detail {

std::string read_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(path.string() + ": is a directory; expected a file");
  }
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path.string() + ": cannot open for reading");
  const std::streamoff size = in.tellg();
  if (size < 0) throw InputError(path.string() + ": cannot tell the file size");
  std::string bytes(static_cast<size_t>(size), '\0');
  in.seekg(0);
  if (size > 0 && !in.read(bytes.data(), size)) throw InputError(path.string() + ": read failed");
  return bytes;
}

void require_text(const std::string& bytes, const std::string& label) {
  if (bytes.empty()) throw InputError(label + ": file is empty; expected a header line");
  size_t n = std::min<size_t>(bytes.size(), 65536);
  for (size_t i = 0; i < n; ++i) {
    unsigned char c = static_cast<unsigned char>(bytes[i]);
    if (c == 0 || (c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f')) {
      throw InputError(label + ": binary data at byte " + std::to_string(i) +
                       "; expected delimited text");
    }
  }
}

std::vector<std::string_view> split_lines(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (end == text.size()) break;
    start = end + 1;
  }
  while (!lines.empty() && trim(lines.back()).empty()) lines.pop_back();
  return lines;
}

std::string_view trim(std::string_view text) {
  size_t b = 0, e = text.size();
  while (b < e && (text[b] == ' ' || text[b] == '\t')) ++b;
  while (e > b && (text[e - 1] == ' ' || text[e - 1] == '\t')) --e;
  return text.substr(b, e - b);
}

static std::string_view unquote(std::string_view field, Blanks blanks) {
  const std::string_view inner = trim(field);
  if (inner.size() >= 2 && inner.front() == '"' && inner.back() == '"') return inner.substr(1, inner.size() - 2);
  return blanks == Blanks::trim ? inner : field;
}

void split_fields(std::string_view line, char delimiter, std::vector<std::string_view>& fields, Blanks blanks) {
  fields.clear();
  if (delimiter == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      if (i == line.size()) break;
      size_t j = i;
      while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
      fields.push_back(unquote(line.substr(i, j - i), blanks));
      i = j;
    }
    return;
  }
  size_t start = 0;
  while (true) {
    size_t end = line.find(delimiter, start);
    if (end == std::string_view::npos) {
      fields.push_back(unquote(line.substr(start), blanks));
      return;
    }
    fields.push_back(unquote(line.substr(start, end - start), blanks));
    start = end + 1;
  }
}

std::vector<std::string_view> split_fields(std::string_view line, char delimiter, Blanks blanks) {
  std::vector<std::string_view> fields;
  split_fields(line, delimiter, fields, blanks);
  return fields;
}

char detect_delimiter(std::string_view header) {
  const char candidates[] = {'\t', ',', ';'};
  char best = 0;
  long best_count = 0;
  for (char c : candidates) {
    long count = std::count(header.begin(), header.end(), c);
    if (count > best_count) {
      best = c;
      best_count = count;
    }
  }
  if (best) return best;
  return split_fields(header, ' ').size() > 1 ? ' ' : ',';
}

std::vector<std::string_view> row_fields(const DelimitedText& text, size_t index, const std::string& label) {
  auto fields = split_fields(text.lines[index], text.delimiter, Blanks::keep);
  if (fields.size() != text.header.size()) {
    throw InputError(label + ":" + std::to_string(index + 1) + ": has " + std::to_string(fields.size()) +
                     " fields but the header has " + std::to_string(text.header.size()));
  }
  return fields;
}

DelimitedText read_delimited(const std::filesystem::path& path) {
  const std::string label = path.string();
  DelimitedText text;
  text.bytes = read_file(path);
  require_text(text.bytes, label);
  text.lines = split_lines(text.bytes);
  if (text.lines.empty()) throw InputError(label + ": file is empty; expected a header line");
  text.delimiter = detect_delimiter(text.lines[0]);
  for (auto f : split_fields(text.lines[0], text.delimiter)) text.header.emplace_back(f);
  return text;
}

ParseStatus parse_double(std::string_view field, double& value) {
  field = trim(field);
  if (field.empty()) return ParseStatus::empty;
  if (field == "nan" || field == "NaN" || field == "NAN" || field == "NA" || field == "-nan") {
    value = std::numeric_limits<double>::quiet_NaN();
    return ParseStatus::ok;
  }
  const char* first = field.data();
  const char* last = field.data() + field.size();
  if (*first == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, last, value);
  if (ec == std::errc::result_out_of_range) return ParseStatus::out_of_range;
  if (ec != std::errc() || ptr != last) return ParseStatus::not_a_number;
  if (!std::isfinite(value)) return ParseStatus::not_finite;
  return ParseStatus::ok;
}

std::string parse_error(ParseStatus status, std::string_view field) {
  std::string quoted = "'" + std::string(field.substr(0, 40)) + (field.size() > 40 ? "...'" : "'");
  switch (status) {
    case ParseStatus::empty: return "empty cell";
    case ParseStatus::not_a_number: return quoted + " is not a number";
    case ParseStatus::out_of_range: return quoted + " is out of the range of a double";
    case ParseStatus::not_finite: return quoted + " is not finite";
    case ParseStatus::ok: break;
  }
  return "no error";
}

std::string join(const std::vector<std::string>& names, const std::string& separator) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) out += (i ? separator : "") + names[i];
  return out;
}

std::vector<size_t> choose_markers(const std::vector<std::string>& available, const std::vector<std::string>& wanted,
                                   const std::string& label) {
  std::vector<size_t> chosen;
  if (wanted.empty()) {
    for (size_t m = 0; m < available.size(); ++m) chosen.push_back(m);
    return chosen;
  }
  for (const auto& name : wanted) {
    auto it = std::find(available.begin(), available.end(), name);
    if (it == available.end()) throw InputError(label + ": no marker '" + name + "'; markers are: " + join(available));
    chosen.push_back(static_cast<size_t>(it - available.begin()));
  }
  return chosen;
}

void finish_trials(std::vector<Trial> trials, const ReadOptions& options, ReadResult& result) {
  for (Trial& trial : trials) {
    try {
      if (!options.to_unit.empty() && options.to_unit != trial.unit) {
        trial.positions *= unit_conversion_factor(trial.unit, options.to_unit);
        trial.unit = options.to_unit;
      }
      trial.validate();
      result.trials.push_back(std::move(trial));
    } catch (const Error& e) {
      result.failures.push_back({trial.source_file, trial.subject, trial.id, e.what()});
    }
  }
}

}  // namespace motionkit::detail
