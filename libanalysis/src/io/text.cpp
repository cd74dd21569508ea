#include "text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"

namespace motionkit::detail {

std::string ascii_printable(const std::string& s) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : s) {
    if (c >= 0x20 && c < 0x7F) out += static_cast<char>(c);
    else out += std::string("\\x") + hex[c >> 4] + hex[c & 15];
  }
  return out;
}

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
  if (bytes.size() >= 2 && ((bytes[0] == '\xFF' && bytes[1] == '\xFE') || (bytes[0] == '\xFE' && bytes[1] == '\xFF'))) {
    throw InputError(label + ": is UTF-16 or UTF-32 text (byte-order mark); expected UTF-8 or ASCII text");
  }
  size_t line = 1;
  for (size_t i = 0; i < bytes.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(bytes[i]);
    if (c >= 0x20) continue;
    if (c == '\n') {
      ++line;
    } else if (c == 0 || (c != '\t' && c != '\r' && c != '\f')) {
      throw InputError(label + ":" + std::to_string(line) + ": " + (c == 0 ? "NUL byte" : "control character") +
                       " at byte " + std::to_string(i) + "; expected delimited text (binary data, or UTF-16?)");
    }
  }
}

namespace {

std::string_view drop_bom(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

// The line-end character: LF, or CR for a text with CR but no LF.
char line_end(std::string_view text) {
  return text.find('\n') == std::string_view::npos && text.find('\r') != std::string_view::npos ? '\r' : '\n';
}

bool is_blank(char c) { return c == ' ' || c == '\t'; }

// Calls add(field) for each field of `line` split by `delimiter` without quoting rules: ' '
// splits at runs of blanks (blanks at the ends separate nothing), any other delimiter at each
// occurrence (n delimiters, n + 1 fields).
template <class Add>
void for_each_field(std::string_view line, char delimiter, Add add) {
  if (delimiter == ' ') {
    size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && is_blank(line[i])) ++i;
      if (i == line.size()) break;
      size_t j = i;
      while (j < line.size() && !is_blank(line[j])) ++j;
      add(line.substr(i, j - i));
      i = j;
    }
    return;
  }
  size_t start = 0;
  while (true) {
    const size_t end = line.find(delimiter, start);
    add(line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start));
    if (end == std::string_view::npos) return;
    start = end + 1;
  }
}

}  // namespace

std::vector<std::string_view> split_lines(std::string_view text) {
  text = drop_bom(text);
  const char eol = line_end(text);
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(eol, start);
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
  while (b < e && is_blank(text[b])) ++b;
  while (e > b && is_blank(text[e - 1])) --e;
  return text.substr(b, e - b);
}

std::vector<std::string_view> split_fields(std::string_view line, char delimiter, Blanks blanks) {
  auto unquote = [blanks](std::string_view field) {
    const std::string_view inner = trim(field);
    if (inner.size() >= 2 && inner.front() == '"' && inner.back() == '"') return inner.substr(1, inner.size() - 2);
    return blanks == Blanks::trim ? inner : field;
  };
  std::vector<std::string_view> fields;
  for_each_field(line, delimiter, [&](std::string_view field) { fields.push_back(unquote(field)); });
  return fields;
}

char detect_delimiter(std::string_view header) {
  long counts[3] = {0, 0, 0};  // tab, comma, semicolon
  const char candidates[] = {'\t', ',', ';'};
  long blank_gaps = 0;  // blanks outside quotes between two names
  bool quoted = false, seen_name = false, in_gap = false;
  for (char c : header) {
    if (c == '"') quoted = !quoted;
    if (quoted && c != '"') continue;
    for (int k = 0; k < 3; ++k) counts[k] += c == candidates[k];
    if (is_blank(c)) {
      in_gap = seen_name;
    } else {
      if (in_gap) ++blank_gaps;
      in_gap = false;
      seen_name = true;
    }
  }
  char best = 0;
  long best_count = 0;
  for (int k = 0; k < 3; ++k) {
    if (counts[k] > best_count) {
      best = candidates[k];
      best_count = counts[k];
    }
  }
  if (best) return best;
  return blank_gaps > 0 ? ' ' : ',';
}

std::string_view first_line(std::string_view text) {
  text = drop_bom(text);
  const char eol = line_end(text);
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find(eol, start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (!trim(line).empty()) return line;
    start = end + 1;
  }
  return {};
}

Records::Records(std::string_view text, char delimiter, std::string label)
    : text_(drop_bom(text)), delimiter_(delimiter), eol_(line_end(text_)), label_(std::move(label)) {}

std::string_view Records::parse_quoted(size_t& pos, size_t open_line) {
  size_t i = pos + 1, segment = i;
  std::string* buffer = nullptr;
  while (true) {
    const size_t j = text_.find('"', i);
    if (j == std::string_view::npos) {
      throw InputError(label_ + ":" + std::to_string(open_line) +
                       ": quoted field never closes (no closing '\"' before the end of the file)");
    }
    line_ += static_cast<size_t>(std::count(text_.begin() + static_cast<long>(i), text_.begin() + static_cast<long>(j), eol_));
    if (j + 1 < text_.size() && text_[j + 1] == '"') {  // "" is one quote
      if (!buffer) buffer = &unescaped_.emplace_back();
      buffer->append(text_.substr(segment, j + 1 - segment));
      i = segment = j + 2;
      continue;
    }
    pos = j + 1;
    if (!buffer) return text_.substr(segment, j - segment);
    buffer->append(text_.substr(segment, j - segment));
    return *buffer;
  }
}

bool Records::next(std::vector<std::string_view>& fields, Blanks blanks) {
  fields.clear();
  const size_t size = text_.size();
  // Whether text_[q] ends the line (LF, CRLF, a CR at the end, or CR in a CR-only text).
  const auto at_eol = [&](size_t q) {
    return q == size || text_[q] == eol_ || (text_[q] == '\r' && (q + 1 == size || text_[q + 1] == '\n'));
  };
  const auto shape = [&](std::string_view field) { return blanks == Blanks::trim ? trim(field) : field; };
  while (pos_ < size) {
    size_t eol = text_.find(eol_, pos_);
    if (eol == std::string_view::npos) eol = size;
    std::string_view line = text_.substr(pos_, eol - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (trim(line).empty()) {
      pos_ = eol == size ? size : eol + 1;
      ++line_;
      continue;
    }
    record_line_ = line_;
    if (line.find('"') == std::string_view::npos) {
      for_each_field(line, delimiter_, [&](std::string_view field) { fields.push_back(shape(field)); });
      pos_ = eol == size ? size : eol + 1;
      ++line_;
      return true;
    }
    // A line with quotes: field by field, a quoted field possibly running over line ends.
    const auto skip_blanks = [&](size_t q) {
      while (q < size && is_blank(text_[q]) && (delimiter_ == ' ' || text_[q] != delimiter_)) ++q;
      return q;
    };
    size_t p = pos_, stop = size;  // stop: the line end that ends the record
    while (true) {
      size_t q = skip_blanks(p);
      if (delimiter_ == ' ' && at_eol(q)) {  // blanks before the line end separate nothing
        stop = q;
        break;
      }
      if (q < size && text_[q] == '"') {
        const std::string_view value = parse_quoted(q, line_);
        const size_t after = q;
        q = skip_blanks(q);
        fields.push_back(value);
        if (at_eol(q)) {
          stop = q;
          break;
        }
        if (text_[q] == delimiter_ || (delimiter_ == ' ' && q > after)) {
          p = delimiter_ == ' ' ? q : q + 1;
          continue;
        }
        throw InputError(label_ + ":" + std::to_string(line_) + ": text after the closing quote of field " +
                         std::to_string(fields.size()) + " (a quote inside a quoted field is written \"\")");
      }
      // Unquoted: up to the delimiter or the line end.
      const size_t begin = delimiter_ == ' ' ? q : p;
      size_t end = begin;
      while (!at_eol(end) && text_[end] != delimiter_ && !(delimiter_ == ' ' && is_blank(text_[end]))) ++end;
      const std::string_view field = text_.substr(begin, end - begin);
      fields.push_back(delimiter_ == ' ' ? field : shape(field));
      if (at_eol(end)) {
        stop = end;
        break;
      }
      p = end + 1;
    }
    if (stop == size) pos_ = size;
    else pos_ = text_[stop] == '\r' && stop + 1 < size && text_[stop + 1] == '\n' ? stop + 2 : stop + 1;
    ++line_;
    return true;
  }
  return false;
}

DelimitedText read_delimited(const std::filesystem::path& path) {
  const std::string label = path.string();
  DelimitedText text;
  const std::string& bytes = text.bytes.emplace_back(read_file(path));
  require_text(bytes, label);
  const std::string_view header = first_line(bytes);
  if (header.empty()) throw InputError(label + ": file is empty; expected a header line");
  text.delimiter = detect_delimiter(header);
  Records records(bytes, text.delimiter, label);
  std::vector<std::string_view> fields;
  records.next(fields, Blanks::trim);
  text.header_line = records.line();
  for (auto f : fields) {
    require_one_line(f, label + ":" + std::to_string(text.header_line) + ": ", "column name");
    text.header.emplace_back(f);
  }
  while (records.next(fields, Blanks::keep)) text.rows.push_back({records.line(), fields});
  text.unescaped = records.take_unescaped();
  return text;
}

const std::vector<std::string_view>& row_fields(const DelimitedText& text, const DelimitedText::Row& row,
                                                const std::string& label) {
  if (row.fields.size() != text.header.size()) {
    throw InputError(label + ":" + std::to_string(row.line) + ": has " + std::to_string(row.fields.size()) +
                     " fields but the header has " + std::to_string(text.header.size()));
  }
  return row.fields;
}

void require_unique_columns(const std::vector<std::string>& header, const std::vector<std::string>& used,
                            const std::string& label, size_t line) {
  for (const std::string& name : used) {
    const auto first = std::find(header.begin(), header.end(), name);
    if (first == header.end()) continue;
    const auto second = std::find(first + 1, header.end(), name);
    if (second != header.end()) {
      throw InputError(label + ":" + std::to_string(line) + ": column '" + name + "' appears twice (columns " +
                       std::to_string(first - header.begin() + 1) + " and " +
                       std::to_string(second - header.begin() + 1) + "); which one to read is ambiguous");
    }
  }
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

std::string printable(std::string_view field, size_t limit) {
  std::string out;
  for (char c : field.substr(0, limit)) {
    if (c == '\n') out += "\\n";
    else if (c == '\r') out += "\\r";
    else if (static_cast<unsigned char>(c) < 0x20) out += '?';
    else out += c;
  }
  return field.size() > limit ? out + "..." : out;
}

void require_one_line(std::string_view value, const std::string& where, const std::string& what) {
  if (value.find_first_of("\n\r") != std::string_view::npos) {
    throw InputError(where + what + " '" + printable(value, 40) + "' holds a line end (a quoted field); " + what +
                     "s must be one line");
  }
}

std::string parse_error(ParseStatus status, std::string_view field) {
  std::string quoted = "'" + printable(field, 40) + "'";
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
