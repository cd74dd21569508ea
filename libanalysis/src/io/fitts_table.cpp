#include "motionkit/io/fitts_table.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "motionkit/core/error.hpp"
#include "text.hpp"

namespace motionkit {

const std::vector<std::string>& fitts_table_roles() {
  static const std::vector<std::string> roles = {
      "subject", "trial",   "A",       "W",       "MT",      "condition", "hit",   "start_x", "start_y",
      "start_z", "target_x", "target_y", "target_z", "end_x", "end_y",     "end_z"};
  return roles;
}

void FittsTableOptions::validate() const {
  const auto& roles = fitts_table_roles();
  for (const auto& [role, name] : columns) {
    if (std::find(roles.begin(), roles.end(), role) == roles.end()) {
      throw OptionError("columns: role '" + role + "': must be one of " + detail::join(roles));
    }
    if (name.empty()) throw OptionError("columns: role '" + role + "' = '': must name a column");
  }
  for (const auto& b : by) {
    if (b.empty()) throw OptionError("by = '': must name columns, e.g. --by instruction");
  }
}

std::vector<FittsTableTrial> read_fitts_table(const std::filesystem::path& path, const FittsTableOptions& options) {
  options.validate();
  const std::string label = path.string();
  const detail::DelimitedText text = detail::read_delimited(path);
  const std::vector<std::string>& header = text.header;
  auto index_of = [&](const std::string& name) -> int {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  };
  // Each role's column: the mapped name (which must exist), else its own name, else the alias.
  std::map<std::string, int> column;
  const std::map<std::string, std::string> alias = {{"A", "amplitude"}, {"W", "target_width"}, {"MT", "mt"}};
  for (const auto& role : fitts_table_roles()) {
    const auto mapped = options.columns.find(role);
    if (mapped != options.columns.end()) {
      const int i = index_of(mapped->second);
      if (i < 0) {
        throw InputError(label + ": no column '" + mapped->second + "' (--columns " + role + "=" + mapped->second +
                         "); columns are: " + detail::join(header));
      }
      column[role] = i;
      continue;
    }
    int i = index_of(role);
    if (i < 0 && alias.count(role)) i = index_of(alias.at(role));
    column[role] = i;
  }
  for (const std::string role : {"A", "W", "MT"}) {
    if (column[role] < 0) {
      throw InputError(label + ": no " + role + " column (name it " + role +
                       (alias.count(role) ? " or " + alias.at(role) : std::string()) + ", or map it with --columns " +
                       role + "=NAME); columns are: " + detail::join(header));
    }
  }
  std::vector<std::string> used(options.by.begin(), options.by.end());
  for (const auto& [role, i] : column) {
    if (i >= 0) used.push_back(header[static_cast<size_t>(i)]);
  }
  detail::require_unique_columns(header, used, label, text.header_line);
  std::vector<int> by;
  for (const auto& b : options.by) {
    const int i = index_of(b);
    if (i < 0) throw InputError(label + ": no column '" + b + "' (--by); columns are: " + detail::join(header));
    by.push_back(i);
  }
  const auto coordinates = [&](const std::string& what) {
    std::vector<int> out;
    for (const char* axis : {"_x", "_y", "_z"}) {
      const int i = column[what + axis];
      if (i < 0) break;
      out.push_back(i);
    }
    return out;
  };
  const std::vector<int> start = coordinates("start"), target = coordinates("target"), end = coordinates("end");
  if ((!start.empty() || !end.empty()) && (start.size() != target.size() || (!end.empty() && end.size() != target.size()))) {
    throw InputError(label + ": start, target and end coordinates must come together with the same axes (found " +
                     std::to_string(start.size()) + " start, " + std::to_string(target.size()) + " target, " +
                     std::to_string(end.size()) + " end columns)");
  }

  std::vector<FittsTableTrial> out;
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& row : text.rows) {
    const auto& fields = detail::row_fields(text, row, label);
    const size_t li = row.line;
    const std::string where = label + ":" + std::to_string(li) + ": ";
    const auto text = [&](int i) { return std::string(detail::trim(fields[static_cast<size_t>(i)])); };
    const auto number = [&](int i) {
      double v = std::numeric_limits<double>::quiet_NaN();
      const auto status = detail::parse_double(fields[static_cast<size_t>(i)], v);
      if (status != detail::ParseStatus::ok) {
        throw InputError(where + header[static_cast<size_t>(i)] + ": " +
                         detail::parse_error(status, fields[static_cast<size_t>(i)]) + "; it must be a number");
      }
      return v;
    };
    FittsTableTrial t;
    t.line = li;
    if (column["subject"] >= 0) t.subject = text(column["subject"]);
    FittsMovement& m = t.movement;
    m.trial = column["trial"] >= 0 ? text(column["trial"]) : "line" + std::to_string(li);
    detail::require_one_line(t.subject, where, "subject id");
    detail::require_one_line(m.trial, where, "trial id");
    if (!seen.insert({t.subject, m.trial}).second) {
      throw InputError(where + "trial '" + m.trial + "' of subject '" + t.subject + "' appears twice");
    }
    m.trial = (t.subject.empty() ? "" : t.subject + "/") + m.trial + " (" + label + ":" + std::to_string(li) + ")";
    m.A_nominal = number(column["A"]);
    m.W = number(column["W"]);
    m.MT = number(column["MT"]);
    for (const auto& [role, value] : {std::pair<std::string, double>{"A", m.A_nominal}, {"W", m.W}, {"MT", m.MT}}) {
      if (!(value > 0) || !std::isfinite(value)) {
        throw InputError(where + header[static_cast<size_t>(column[role])] + " = " + format_number(value) + ": " + role +
                         " must be a finite number > 0");
      }
    }
    if (column["hit"] >= 0) {
      const double hit = number(column["hit"]);
      if (hit != 0 && hit != 1) {
        throw InputError(where + header[static_cast<size_t>(column["hit"])] + " = " + format_number(hit) +
                         ": hit must be 1 (hit) or 0 (miss)");
      }
      m.hit = static_cast<int>(hit);
    }
    for (int i : start) m.start.push_back(number(i));
    for (int i : target) m.target.push_back(number(i));
    for (int i : end) m.end.push_back(number(i));
    if (!m.end.empty()) m.endpoint = "selection";
    m.condition = column["condition"] >= 0 ? text(column["condition"]) : std::string();
    if (m.condition.empty()) m.condition = "A" + format_number(m.A_nominal) + "_W" + format_number(m.W);
    for (size_t k = 0; k < by.size(); ++k) m.group += (k ? "," : "") + text(by[k]);
    detail::require_one_line(m.condition, where, "condition");
    detail::require_one_line(m.group, where, "--by value");
    out.push_back(std::move(t));
  }
  if (out.empty()) throw InputError(label + ": no trial rows after the header");
  return out;
}

}  // namespace motionkit
