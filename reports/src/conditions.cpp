#include "conditions.hpp"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cctype>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "figures.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit::report {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr size_t kMaxValues = 30;  // more distinct values than this is not a condition column

// The values of a metadata column as text ("" where a trial has none).
std::vector<std::string> as_text(const Table& table, size_t column) {
  return std::visit(
      [](const auto& values) {
        std::vector<std::string> out;
        for (const auto& v : values) {
          using V = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<V, std::string>) {
            out.push_back(v);
          } else {
            const double d = static_cast<double>(v);
            out.push_back(std::isfinite(d) ? format_number(d) : std::string());
          }
        }
        return out;
      },
      table.columns[column]);
}

// The trials of the rows, "subject\ntrial" each.
std::vector<std::string> trial_keys(const Table& movements) {
  const auto subject = strings_or_empty(movements, "subject"), trial = strings_or_empty(movements, "trial");
  std::vector<std::string> out(movements.rows());
  for (size_t i = 0; i < out.size(); ++i) out[i] = subject[i] + "\n" + trial[i];
  return out;
}

// Distinct non-empty values and the number of distinct trials that have one.
std::pair<size_t, size_t> distinct(const std::vector<std::string>& values, const std::vector<std::string>& trials) {
  std::set<std::string> v, t;
  for (size_t i = 0; i < values.size(); ++i) {
    if (values[i].empty()) continue;
    v.insert(values[i]);
    t.insert(trials[i]);
  }
  return {v.size(), t.size()};
}

// The string value of `"key":"..."` in the compact JSON of a config attribute (its escaped
// quotes and backslashes unescaped), or nullopt when the key is absent or not a string.
std::optional<std::string> config_string(const std::string& json, const std::string& key) {
  const std::string quoted = "\"" + key + "\":\"";
  const size_t at = json.find(quoted);
  if (at == std::string::npos) return std::nullopt;
  std::string value;
  for (size_t i = at + quoted.size(); i < json.size(); ++i) {
    if (json[i] == '"') return value;
    if (json[i] == '\\' && i + 1 < json.size()) ++i;
    value += json[i];
  }
  return std::nullopt;
}

// The `--by` columns of the run: its effective options (the `config` attribute, which holds
// a --config file's too), else its command line ("--by a,b" or "--by=a,b").
std::vector<std::string> by_columns(const StudyData& study) {
  std::vector<std::string> out;
  auto add = [&](const std::string& list) {
    std::stringstream names(list);
    for (std::string name; std::getline(names, name, ',');) {
      if (!name.empty() && std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
    }
  };
  if (const auto by = config_string(study.config, "by")) {
    add(*by);
    return out;
  }
  std::istringstream words(study.contents.command_line);
  std::string word;
  bool next = false;
  while (words >> word) {
    if (next) {
      add(word);
    } else if (word.rfind("--by=", 0) == 0) {
      add(word.substr(5));
    } else {
      next = word == "--by";
      continue;
    }
    next = false;
  }
  return out;
}

}  // namespace

MeanCi mean_ci(const std::vector<double>& values, double level) {
  MeanCi out;
  double sum = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++out.n;
    sum += v;
  }
  if (out.n == 0) {
    out.mean = out.lo = out.hi = kNaN;
    return out;
  }
  out.mean = sum / static_cast<double>(out.n);
  if (out.n < 2) {
    out.lo = out.hi = kNaN;
    return out;
  }
  double ss = 0;
  for (double v : values) {
    if (std::isfinite(v)) ss += (v - out.mean) * (v - out.mean);
  }
  const double n = static_cast<double>(out.n);
  const double se = std::sqrt(ss / (n - 1)) / std::sqrt(n);
  const boost::math::students_t t(n - 1);
  const double half = boost::math::quantile(t, 1 - (1 - level) / 2) * se;
  out.lo = out.mean - half;
  out.hi = out.mean + half;
  return out;
}

bool natural_less(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    const bool da = std::isdigit(static_cast<unsigned char>(a[i])), db = std::isdigit(static_cast<unsigned char>(b[j]));
    if (da && db) {
      size_t ei = i, ej = j;
      while (ei < a.size() && (std::isdigit(static_cast<unsigned char>(a[ei])) || a[ei] == '.')) ++ei;
      while (ej < b.size() && (std::isdigit(static_cast<unsigned char>(b[ej])) || b[ej] == '.')) ++ej;
      const double x = std::strtod(a.substr(i, ei - i).c_str(), nullptr), y = std::strtod(b.substr(j, ej - j).c_str(), nullptr);
      if (x != y) return x < y;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<ConditionColumn> condition_columns(const StudyData& study) {
  const Table& m = study.movements;
  const auto trials = trial_keys(m);
  std::vector<ConditionColumn> out;
  auto take = [&](const std::string& name, std::vector<std::string> values) {
    const auto [n_values, n_trials] = distinct(values, trials);
    if (n_values < 2 || n_values > kMaxValues || n_values >= n_trials) return;
    for (const auto& c : out) {
      if (c.name == name) return;
    }
    out.push_back({name, std::move(values)});
  };
  for (size_t c = 0; c < m.names.size(); ++c) {
    const std::string& name = m.names[c];
    if (name.rfind("meta_", 0) != 0 || name == "meta_marker") continue;
    if (std::holds_alternative<std::vector<std::string>>(m.columns[c])) take(name.substr(5), as_text(m, c));
  }
  for (const auto& by : by_columns(study)) {
    const auto at = std::find(m.names.begin(), m.names.end(), "meta_" + by);
    if (at != m.names.end()) take(by, as_text(m, static_cast<size_t>(at - m.names.begin())));
  }
  const bool text_condition = m.has("meta_condition") &&
                              std::holds_alternative<std::vector<std::string>>(
                                  m.columns[static_cast<size_t>(std::find(m.names.begin(), m.names.end(), "meta_condition") -
                                                                m.names.begin())]);
  if (!text_condition && m.has("meta_target_width")) {
    bool numeric = true;
    for (const char* name : {"meta_target_width", "meta_amplitude"}) {
      const auto at = std::find(m.names.begin(), m.names.end(), name);
      if (at != m.names.end()) numeric &= !std::holds_alternative<std::vector<std::string>>(m.columns[static_cast<size_t>(at - m.names.begin())]);
    }
    if (numeric) {
      const auto W = numbers_or_nan(m, "meta_target_width"), A = numbers_or_nan(m, "meta_amplitude");
      std::vector<std::string> values(m.rows());
      for (size_t i = 0; i < values.size(); ++i) {
        if (!std::isfinite(W[i])) continue;
        values[i] = std::isfinite(A[i]) ? "A" + format_number(A[i]) + "_W" + format_number(W[i]) : "W" + format_number(W[i]);
      }
      take("A × W", std::move(values));
    }
  }
  return out;
}

const std::vector<ConditionMeasure>& condition_measures() {
  static const std::vector<ConditionMeasure> measures = {
      {"duration", "duration", "s", false},      {"peak_speed", "peak speed", "", true},
      {"macc_u_norm", "u_norm", "", false},      {"inv_D3_cv", "D3_cv", "", false},
      {"inv_sparc", "SPARC", "", false},         {"inv_ldlj", "LDLJ", "", false},
  };
  return measures;
}

std::vector<ConditionRow> condition_summary(const StudyData& study, const ConditionColumn& column,
                                            const std::string& subject, size_t* without) {
  const Table& m = study.movements;
  const auto subjects = strings_or_empty(m, "subject");
  const auto trials = trial_keys(m);
  const auto amplitude = numbers_or_nan(m, "amplitude");
  // Each trial's main movement: its row of largest amplitude (the first when none is finite).
  std::map<std::string, size_t> main;
  for (size_t i = 0; i < m.rows(); ++i) {
    if (!subject.empty() && subjects[i] != subject) continue;
    const auto it = main.find(trials[i]);
    if (it == main.end()) {
      main.emplace(trials[i], i);
    } else if (std::isfinite(amplitude[i]) && !(amplitude[it->second] >= amplitude[i])) {
      it->second = i;
    }
  }
  std::vector<std::vector<double>> measure_values;
  for (const auto& measure : condition_measures()) measure_values.push_back(numbers_or_nan(m, measure.column));
  std::map<std::string, std::vector<size_t>> rows_of;
  size_t none = 0;
  for (const auto& [trial, row] : main) {
    if (column.values[row].empty()) {
      ++none;
    } else {
      rows_of[column.values[row]].push_back(row);
    }
  }
  if (without) *without = none;
  std::vector<ConditionRow> out;
  for (const auto& [value, rows] : rows_of) {
    ConditionRow r;
    r.value = value;
    r.trials = rows.size();
    std::set<std::string> who;
    for (size_t row : rows) who.insert(subjects[row]);
    r.subjects = who.size();
    for (const auto& values : measure_values) {
      std::vector<double> v;
      for (size_t row : rows) v.push_back(values[row]);
      r.measures.push_back(mean_ci(v));
    }
    out.push_back(std::move(r));
  }
  std::sort(out.begin(), out.end(), [](const ConditionRow& a, const ConditionRow& b) { return natural_less(a.value, b.value); });
  return out;
}

}  // namespace motionkit::report
