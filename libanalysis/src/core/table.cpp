#include "motionkit/core/table.hpp"

#include <algorithm>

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

}  // namespace motionkit
