#include "motionkit/core/table.hpp"

#include <algorithm>
#include <limits>

#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {
size_t column_size(const Table::Column& c) {
  return std::visit([](const auto& v) { return v.size(); }, c);
}
}  // namespace

size_t Table::rows() const { return columns.empty() ? 0 : column_size(columns.front()); }

void Table::add(const std::string& name, Column column) {
  if (has(name)) throw Error("internal: table column '" + name + "' added twice");
  if (!columns.empty() && column_size(column) != rows()) {
    throw Error("internal: table column '" + name + "' has " + std::to_string(column_size(column)) + " rows, not " +
                std::to_string(rows()));
  }
  names.push_back(name);
  columns.push_back(std::move(column));
}

bool Table::has(const std::string& name) const { return std::find(names.begin(), names.end(), name) != names.end(); }

std::vector<double> Table::numbers(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw InputError("table has no column '" + name + "'");
  const Column& c = columns[static_cast<size_t>(it - names.begin())];
  if (const auto* d = std::get_if<std::vector<double>>(&c)) return *d;
  if (const auto* i = std::get_if<std::vector<int64_t>>(&c)) return std::vector<double>(i->begin(), i->end());
  throw InputError("table column '" + name + "' holds strings, not numbers");
}

const std::vector<std::string>& Table::strings(const std::string& name) const {
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw InputError("table has no column '" + name + "'");
  const Column& c = columns[static_cast<size_t>(it - names.begin())];
  if (const auto* s = std::get_if<std::vector<std::string>>(&c)) return *s;
  throw InputError("table column '" + name + "' holds numbers, not strings");
}

void TableLayout::add(const Table& piece) {
  for (size_t c = 0; c < piece.names.size(); ++c) {
    const auto at = std::find(names.begin(), names.end(), piece.names[c]);
    size_t i = static_cast<size_t>(at - names.begin());
    if (at == names.end()) {
      names.push_back(piece.names[c]);
      kinds.push_back(Kind::int64);
      widths.push_back(0);
      numbers.push_back(false);
    }
    const Table::Column& column = piece.columns[c];
    if (const auto* s = std::get_if<std::vector<std::string>>(&column)) {
      kinds[i] = Kind::text;
      widths[i] = std::max<size_t>(widths[i], 1);
      for (const auto& v : *s) widths[i] = std::max(widths[i], v.size());
    } else if (kinds[i] != Kind::text && std::holds_alternative<std::vector<double>>(column)) {
      kinds[i] = Kind::float64;
    }
    if (!std::holds_alternative<std::vector<std::string>>(column)) numbers[i] = true;
    // A number written into a text column (format_number) takes at most 24 characters.
    if (kinds[i] == Kind::text && numbers[i]) widths[i] = std::max<size_t>(widths[i], 24);
  }
}

Table TableLayout::conform(const Table& piece) const {
  const size_t rows = piece.rows();
  Table out;
  for (size_t i = 0; i < names.size(); ++i) {
    const bool present = piece.has(names[i]);
    if (kinds[i] == Kind::text) {
      std::vector<std::string> column(rows);
      if (present) {
        const Table::Column& c = piece.columns[static_cast<size_t>(
            std::find(piece.names.begin(), piece.names.end(), names[i]) - piece.names.begin())];
        if (const auto* s = std::get_if<std::vector<std::string>>(&c)) {
          column = *s;
        } else {
          const std::vector<double> v = piece.numbers(names[i]);
          for (size_t r = 0; r < rows; ++r) column[r] = format_number(v[r]);
        }
      }
      out.add(names[i], std::move(column));
    } else if (kinds[i] == Kind::int64) {
      std::vector<int64_t> column(rows, 0);
      if (present) {
        const std::vector<double> v = piece.numbers(names[i]);
        for (size_t r = 0; r < rows; ++r) column[r] = static_cast<int64_t>(v[r]);
      }
      out.add(names[i], std::move(column));
    } else {
      out.add(names[i], present ? piece.numbers(names[i])
                                : std::vector<double>(rows, std::numeric_limits<double>::quiet_NaN()));
    }
  }
  return out;
}

}  // namespace motionkit
