#pragma once
// The /summary tables of `motionkit run` (docs/hdf5-schema.md): rows gathered as trials are
// written, turned into tables at the end. Rows are small (one per movement, subject or
// failure), so memory grows with movements, not with samples.

#include <cstdint>
#include <map>
#include <string>
#include <unordered_map>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/core/trial.hpp"

namespace motionkit::cli {

// Rows with named cells, kept as columns (a long trial has tens of thousands of movements);
// columns in first-seen order. A column that holds a string in any row is a string column
// (missing cells ""), else float64 (missing cells NaN).
class RowSet {
 public:
  using Row = std::map<std::string, MetaValue>;
  void add(const Row& row, const std::vector<std::string>& order);
  // Appends row i of `table` to `row` with every column name prefixed by `prefix`.
  static void take(Row& row, std::vector<std::string>& order, const Table& table, size_t i, const std::string& prefix);
  // `required` columns first, even with no rows; the `text` columns are strings even when
  // empty, so a table's layout does not depend on its row count.
  Table table(const std::vector<std::string>& required, const std::vector<std::string>& text) const;
  size_t size() const { return rows_; }

 private:
  struct Column {
    bool text = false;
    std::vector<double> numbers;       // while no string has come
    std::vector<std::string> strings;  // once one has (numbers written as format_number)
  };
  Column& column(const std::string& key);  // created (filled with missing cells) when new
  static void make_text(Column& c);
  std::vector<std::string> order_;
  std::unordered_map<std::string, size_t> index_;
  std::vector<Column> columns_;
  size_t rows_ = 0;
};

// The tables a run's summary rows go to.
enum class SummaryTable : std::uint8_t { movements = 0, failures = 1, trials = 2, fitts = 3 };

// RowSet::add calls recorded as bytes, in call order, each with the sequence number of the
// trial whose row it is, so that another process replays them into RowSets that give the same
// tables bit for bit: the rows of a run's part file, of a shard (docs/scale-out.md).
// Format: "MKRL" and a version byte (1), then per call the table byte, the sequence, the
// `order` keys and the row's cells (key, then 0 and the double's 8 bytes, or 1 and the
// string); counts, lengths and sequences as LEB128, a key as its index among the log's keys
// so far (the next index is a new key, followed by its length and bytes).
class RowLog {
 public:
  RowLog();
  void add(SummaryTable table, std::uint64_t sequence, const RowSet::Row& row, const std::vector<std::string>& order);
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

  struct Record {
    SummaryTable table = SummaryTable::movements;
    std::uint64_t sequence = 0;
    RowSet::Row row;
    std::vector<std::string> order;
  };
  // The calls recorded in `bytes`. Throws InputError "<where>: <rule>" on bytes that are not
  // a RowLog's.
  static std::vector<Record> parse(const std::vector<std::uint8_t>& bytes, const std::string& where);

 private:
  void key(const std::string& name);
  std::vector<std::uint8_t> bytes_;
  std::unordered_map<std::string, std::uint64_t> keys_;
};

}  // namespace motionkit::cli
