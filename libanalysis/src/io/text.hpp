#pragma once
// Internal helpers for the text readers (CSV/TSV, trial sheets, TRC) and the shared end of
// every reader: unit conversion and validation.

#include <deque>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "motionkit/io/read_options.hpp"

namespace motionkit::detail {

// A name from a binary file (C3D, MAT) as it may appear in a message: printable ASCII kept,
// other bytes as \xHH.
std::string ascii_printable(const std::string& s);

// Reads a whole file. Throws InputError "<path>: cannot open ..." when it is unreadable.
std::string read_file(const std::filesystem::path& path);

// Throws InputError "<label>: ..." when `bytes` is empty, is UTF-16/UTF-32 (a byte-order mark
// or NUL bytes), or holds a NUL byte or a control character other than tab, LF, CR and form
// feed anywhere in the file.
void require_text(const std::string& bytes, const std::string& label);

// Splits text into lines, dropping a UTF-8 byte-order mark and trailing blank lines. Lines end
// in LF or CRLF; a text with CR but no LF (classic Mac) has lines ending in CR.
std::vector<std::string_view> split_lines(std::string_view text);

// What the field splitters do with the blanks around a field: `trim` drops them (header lines,
// TRC); `keep` leaves a field as the file has it, as pandas and R read CSV, so that ids keep
// their spaces. Either way a quoted field is what the quotes hold.
enum class Blanks { trim, keep };

// Splits one line by `delimiter` (' ' means runs of spaces or tabs), without quoting rules: a
// field wholly in double quotes loses them. For TRC, whose fields are never quoted.
std::vector<std::string_view> split_fields(std::string_view line, char delimiter, Blanks blanks = Blanks::trim);

std::string_view trim(std::string_view text);

// The delimiter of a header line: the most frequent of tab, comma, semicolon outside double
// quotes; ' ' when none occurs but blanks separate several names; ',' for a single name.
char detect_delimiter(std::string_view header);

// The records of a delimited text (CSV/TSV, trial sheets, Fitts tables), RFC 4180 quoting:
//  - a field whose first non-blank character is '"' is quoted: it runs to the next lone '"',
//    "" inside it is one '"', and it may hold delimiters and line ends (the record then spans
//    lines); only blanks may follow the closing quote before the delimiter or the line end;
//  - a '"' elsewhere in an unquoted field is an ordinary character;
//  - lines end in LF or CRLF (CR alone when the text has no LF); blank lines are skipped;
//    a UTF-8 byte-order mark at the start is dropped.
// Throws InputError "<label>:<line>: ..." for a quoted field that never closes (naming the line
// it opens on) or text after a closing quote.
class Records {
 public:
  Records(std::string_view text, char delimiter, std::string label);
  // The next non-blank record's fields (cleared first); false after the last. The views stay
  // valid while `text` and this object live.
  bool next(std::vector<std::string_view>& fields, Blanks blanks = Blanks::keep);
  // 1-based line on which the record last returned by next() starts.
  size_t line() const { return record_line_; }
  // The unescaped quoted fields (the views into them move with the deque).
  std::deque<std::string> take_unescaped() { return std::move(unescaped_); }

 private:
  std::string_view parse_quoted(size_t& pos, size_t open_line);
  std::string_view text_;
  char delimiter_;
  char eol_;
  std::string label_;
  size_t pos_ = 0;
  size_t line_ = 1;  // line of text_[pos_]
  size_t record_line_ = 0;
  std::deque<std::string> unescaped_;  // quoted fields holding "" (a deque: its strings never move)
};

// The first line of `text` (after a byte-order mark and blank lines), for detect_delimiter.
std::string_view first_line(std::string_view text);

// A delimited text file with a header line (trial sheets, Fitts tables): its delimiter, header
// fields (trimmed) and data rows. Throws InputError naming the file when it is not text, is
// empty or breaks a quoting rule.
struct DelimitedText {
  struct Row {
    size_t line = 0;  // 1-based line the row starts on
    std::vector<std::string_view> fields;  // blanks kept; views into `bytes` or `unescaped`
  };
  char delimiter = ',';
  size_t header_line = 1;
  std::vector<std::string> header;
  std::vector<Row> rows;
  // The file's bytes (one string) and the quoted fields that held "": deques, whose strings
  // stay in place when the struct moves, so that the views stay valid.
  std::deque<std::string> bytes;
  std::deque<std::string> unescaped;
};
DelimitedText read_delimited(const std::filesystem::path& path);
// The fields of `row`; throws InputError "<label>:<line>: has K fields but the header has H"
// when the counts differ.
const std::vector<std::string_view>& row_fields(const DelimitedText& text, const DelimitedText::Row& row,
                                                const std::string& label);

// Throws InputError "<label>:<line>: column 'X' appears twice (columns I and J)" when a name
// in `used` (the columns a reader reads) occurs more than once in `header`.
void require_unique_columns(const std::vector<std::string>& header, const std::vector<std::string>& used,
                            const std::string& label, size_t line);

enum class ParseStatus { ok, empty, not_a_number, out_of_range, not_finite };

// Parses a whole field (blanks around it ignored) as a double. "nan"/"NaN"/"NA" give NaN
// with status ok; "" gives status empty; "inf" gives not_finite.
ParseStatus parse_double(std::string_view field, double& value);

// `field` for a one-line message: at most `limit` characters ("..." after), line ends as \n
// and \r, other control characters as '?'.
std::string printable(std::string_view field, size_t limit);

// Throws InputError "<where><what> '<value>' holds a line end ...; <what>s must be one line"
// when `value` holds LF or CR (an id or a column name from a quoted field).
void require_one_line(std::string_view value, const std::string& where, const std::string& what);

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
