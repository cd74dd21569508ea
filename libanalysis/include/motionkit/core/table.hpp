#pragma once
// A column table: what every per-movement result (movements, fits/…) is before it becomes an
// HDF5 compound dataset or CSV rows. Columns are float64, int64 or strings, all of one length.

#include <cstdint>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace motionkit {

struct Table {
  using Column = std::variant<std::vector<double>, std::vector<int64_t>, std::vector<std::string>>;
  std::vector<std::string> names;
  std::vector<Column> columns;

  size_t rows() const;
  // Appends a column. Throws Error when the name repeats or the length differs from the others.
  void add(const std::string& name, Column column);
  // Appends a column holding value(row) for each of `rows`: floating point → float64, integers
  // and bool → int64, strings → strings.
  template <class Row, class F>
  void add_column(const std::string& name, const std::vector<Row>& rows, F value);
  bool has(const std::string& name) const;
  // The column `name` as numbers (int64 converted). Throws InputError naming the column when it
  // is missing or holds strings.
  std::vector<double> numbers(const std::string& name) const;
  // The column `name` as strings. Throws InputError when missing or numeric.
  const std::vector<std::string>& strings(const std::string& name) const;
};

// The columns of a table assembled from pieces (a summary written part by part): names in
// first-seen order; a column is text when it is text in any piece, else float64 when it is
// float64 in any piece, else int64; `widths` is the longest string of each text column
// (bytes, at least 1), 0 for numbers.
struct TableLayout {
  enum class Kind { float64, int64, text };
  std::vector<std::string> names;
  std::vector<Kind> kinds;
  std::vector<size_t> widths;
  std::vector<bool> numbers;  // whether any piece held numbers in the column
  void add(const Table& piece);
  // `piece` with exactly the layout's columns: missing ones filled with NaN, 0 or "", numbers
  // in a text column written with format_number.
  Table conform(const Table& piece) const;
};

template <class Row, class F>
void Table::add_column(const std::string& name, const std::vector<Row>& rows, F value) {
  using V = std::decay_t<std::invoke_result_t<F, const Row&>>;
  if constexpr (std::is_floating_point_v<V>) {
    std::vector<double> out;
    for (const auto& r : rows) out.push_back(static_cast<double>(value(r)));
    add(name, std::move(out));
  } else if constexpr (std::is_integral_v<V>) {
    std::vector<int64_t> out;
    for (const auto& r : rows) out.push_back(static_cast<int64_t>(value(r)));
    add(name, std::move(out));
  } else {
    std::vector<std::string> out;
    for (const auto& r : rows) out.push_back(std::string(value(r)));
    add(name, std::move(out));
  }
}

}  // namespace motionkit
