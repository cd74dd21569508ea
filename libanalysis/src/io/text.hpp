#pragma once
// Internal helpers for the text readers (CSV/TSV, trial sheets, TRC) and the shared end of
// every reader: unit conversion and validation.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "motionkit/io/read_options.hpp"

namespace motionkit::detail {

// Reads a whole file. Throws InputError "<path>: cannot open ..." when it is unreadable.
std::string read_file(const std::filesystem::path& path);

// Throws InputError "<label>: ..." when `bytes` is empty or looks binary (NUL bytes or
// invalid control characters in the first 64 KiB).
void require_text(const std::string& bytes, const std::string& label);

// Splits text into lines (LF or CRLF), dropping a UTF-8 byte-order mark.
std::vector<std::string_view> split_lines(std::string_view text);

// What split_fields does with the blanks around a field: `trim` drops them (header lines, TRC);
// `keep` leaves a field as the file has it, as pandas and R read CSV, so that ids keep their
// spaces. Either way a field in a pair of double quotes is what the quotes hold.
enum class Blanks { trim, keep };

// Splits one line by `delimiter`; ' ' means runs of spaces or tabs.
std::vector<std::string_view> split_fields(std::string_view line, char delimiter, Blanks blanks = Blanks::trim);
// The same into `fields` (cleared first), reusing its storage on hot paths.
void split_fields(std::string_view line, char delimiter, std::vector<std::string_view>& fields,
                  Blanks blanks = Blanks::trim);

std::string_view trim(std::string_view text);

// The delimiter of a header line: the most frequent of tab, comma, semicolon; ' ' when none
// occurs but blanks separate several names; ',' for a single name.
char detect_delimiter(std::string_view header);

// A delimited text file with a header line (trial sheets, Fitts tables): its bytes, lines
// (views into bytes), delimiter and header fields. Throws InputError naming the file when it is
// not text or is empty.
struct DelimitedText {
  std::string bytes;
  std::vector<std::string_view> lines;
  char delimiter = ',';
  std::vector<std::string> header;
};
DelimitedText read_delimited(const std::filesystem::path& path);
// The fields of line `index` (0-based; 0 is the header) with their blanks kept; throws
// InputError "<label>:<line>: has K fields but the header has H" when the counts differ.
std::vector<std::string_view> row_fields(const DelimitedText& text, size_t index, const std::string& label);

enum class ParseStatus { ok, empty, not_a_number, out_of_range, not_finite };

// Parses a whole field (blanks around it ignored) as a double. "nan"/"NaN"/"NA" give NaN
// with status ok; "" gives status empty; "inf" gives not_finite.
ParseStatus parse_double(std::string_view field, double& value);

// The message for a failed parse of `field`: "'abc' is not a number" etc.
std::string parse_error(ParseStatus status, std::string_view field);

// Joins names as "a, b, c".
std::string join(const std::vector<std::string>& names, const std::string& separator = ", ");

// Indices into `available` of the `wanted` names (all of them when `wanted` is empty). Throws
// InputError "<label>: no marker 'X'; markers are: ..." for a name not available.
std::vector<size_t> choose_markers(const std::vector<std::string>& available, const std::vector<std::string>& wanted,
                                   const std::string& label);

// Converts units and validates every trial; a trial that breaks a rule moves to
// result.failures with the rule as its message.
void finish_trials(std::vector<Trial> trials, const ReadOptions& options, ReadResult& result);

}  // namespace motionkit::detail
