#include "summary.hpp"

#include "motionkit/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace motionkit::cli {

void RowSet::add(const Row& row, const std::vector<std::string>& order) {
  for (const auto& key : order) {
    if (std::find(order_.begin(), order_.end(), key) == order_.end()) order_.push_back(key);
  }
  rows_.push_back(row);
}

void RowSet::take(Row& row, std::vector<std::string>& order, const Table& table, size_t i, const std::string& prefix) {
  for (size_t c = 0; c < table.names.size(); ++c) {
    const std::string key = prefix + table.names[c];
    std::visit(
        [&](const auto& values) {
          using V = std::decay_t<decltype(values)>;
          if constexpr (std::is_same_v<V, std::vector<std::string>>) row[key] = values[i];
          else row[key] = static_cast<double>(values[i]);
        },
        table.columns[c]);
    order.push_back(key);
  }
}

Table RowSet::table(const std::vector<std::string>& required, const std::vector<std::string>& text_columns) const {
  std::vector<std::string> order = required;
  for (const auto& key : order_) {
    if (std::find(order.begin(), order.end(), key) == order.end()) order.push_back(key);
  }
  Table t;
  for (const auto& key : order) {
    bool text = std::find(text_columns.begin(), text_columns.end(), key) != text_columns.end();
    for (const auto& r : rows_) {
      const auto it = r.find(key);
      text |= it != r.end() && std::holds_alternative<std::string>(it->second);
    }
    if (text) {
      std::vector<std::string> column;
      for (const auto& r : rows_) {
        const auto it = r.find(key);
        if (it == r.end()) column.emplace_back();
        else if (const auto* s = std::get_if<std::string>(&it->second)) column.push_back(*s);
        else column.push_back(format_number(std::get<double>(it->second)));
      }
      t.add(key, std::move(column));
    } else {
      std::vector<double> column;
      for (const auto& r : rows_) {
        const auto it = r.find(key);
        column.push_back(it == r.end() ? std::numeric_limits<double>::quiet_NaN() : std::get<double>(it->second));
      }
      t.add(key, std::move(column));
    }
  }
  return t;
}

}  // namespace motionkit::cli
