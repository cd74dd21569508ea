#include "motionkit/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>

#include "motionkit/core/error.hpp"
#include "motionkit/invariants/invariants.hpp"
#include "motionkit/io/output.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/models/macc.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/regeneration/benchmark.hpp"
#include "motionkit/report/html.hpp"
#include "motionkit/report/plot.hpp"
#include "motionkit/smoothing/baselines.hpp"
#include "motionkit/smoothing/filtering.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/smoother.hpp"

namespace motionkit::report {

void ReportOptions::validate() const {
  if (max_trials < 1) throw OptionError("max_trials = 0: must be at least 1");
  if (lambda_points < 3) throw OptionError("lambda_points = " + std::to_string(lambda_points) + ": must be at least 3");
  if (!trial.empty() && (trial.find('/') == std::string::npos || trial.front() == '/' || trial.back() == '/')) {
    throw OptionError("trial = '" + trial + "': must be SUBJECT/TRIAL");
  }
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* kGrey = "#a0a0a0";

const std::vector<std::string>& colours() { return palette(); }

Series make_series(Series::Kind kind, const std::string& label, const std::string& colour, double width = 1.5,
                   bool dashed = false) {
  Series s;
  s.kind = kind;
  s.label = label;
  s.color = colour;
  s.width = width;
  s.dashed = dashed;
  return s;
}

std::vector<double> to_vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

Eigen::VectorXd row_norms(const Eigen::MatrixXd& m) { return m.rowwise().norm(); }

// The column `name` of `table` as numbers, or NaNs when it is absent or holds text.
std::vector<double> numbers_or_nan(const Table& table, const std::string& name) {
  if (!table.has(name)) return std::vector<double>(table.rows(), kNaN);
  try {
    return table.numbers(name);
  } catch (const InputError&) {
    return std::vector<double>(table.rows(), kNaN);
  }
}

std::vector<std::string> strings_or_empty(const Table& table, const std::string& name) {
  if (!table.has(name)) return std::vector<std::string>(table.rows());
  try {
    return table.strings(name);
  } catch (const InputError&) {
    return std::vector<std::string>(table.rows());
  }
}

std::vector<double> finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v) {
    if (std::isfinite(x)) out.push_back(x);
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  v = finite(v);
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(at);
  return i + 1 < v.size() ? v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
}

// Shared bin edges over every group's finite values: about sqrt(n) bins, 6 to 30.
std::vector<double> bin_edges(const std::vector<std::vector<double>>& groups, double cap) {
  std::vector<double> all;
  for (const auto& g : groups) {
    for (double v : finite(g)) all.push_back(v);
  }
  if (all.empty()) return {};
  // The 1st–99th percentile, so that a few wild values do not squeeze the rest into one bin;
  // no further than `cap`.
  double lo = quantile(all, 0.01), hi = std::min(quantile(all, 0.99), cap);
  lo = std::min(lo, hi);
  if (!(hi > lo)) {
    lo -= 0.5;
    hi += 0.5;
  }
  const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(all.size()))), 6, 30);
  std::vector<double> edges;
  for (int i = 0; i <= bins; ++i) edges.push_back(lo + (hi - lo) * i / bins);
  return edges;
}

std::vector<double> histogram(const std::vector<double>& values, const std::vector<double>& edges) {
  std::vector<double> counts(edges.size() - 1, 0.0);
  for (double v : finite(values)) {
    const double clamped = std::clamp(v, edges.front(), edges.back());
    size_t i = static_cast<size_t>(std::upper_bound(edges.begin(), edges.end(), clamped) - edges.begin());
    i = std::clamp<size_t>(i, 1, counts.size()) - 1;
    counts[i] += 1;
  }
  return counts;
}

// A histogram figure of `groups` (one colour each; the legend names them) on shared bins that
// end at `cap` at the latest (larger values are counted in the last bin).
std::optional<Plot> distribution(const std::string& title, const std::string& x_label,
                                 const std::vector<std::pair<std::string, std::vector<double>>>& groups,
                                 double cap = std::numeric_limits<double>::infinity()) {
  std::vector<std::vector<double>> values;
  for (const auto& g : groups) values.push_back(g.second);
  const auto edges = bin_edges(values, cap);
  if (edges.empty()) return std::nullopt;
  Plot p;
  p.title = title;
  p.x.label = x_label;
  p.y.label = "movements";
  const bool many = groups.size() > colours().size();
  if (many) {
    std::vector<double> all;
    for (const auto& g : groups) all.insert(all.end(), g.second.begin(), g.second.end());
    Series s = make_series(Series::Kind::bars, "all subjects", colours()[0]);
    s.opacity = 0.7;
    s.x = edges;
    s.y = histogram(all, edges);
    p.series.push_back(s);
    return p;
  }
  for (size_t i = 0; i < groups.size(); ++i) {
    Series s = make_series(Series::Kind::bars, groups[i].first, colours()[i % colours().size()]);
    s.opacity = groups.size() > 1 ? 0.45 : 0.75;
    s.x = edges;
    s.y = histogram(groups[i].second, edges);
    p.series.push_back(s);
  }
  return p;
}

struct TrialRef {
  std::string subject, trial;
  size_t index;  // in file order, for read_results(path, {}, index, 1)
};

struct Page {
  std::string body;
  size_t figures = 0;
  void figure(const Plot& plot, const std::string& id, const std::string& caption) {
    body += html_figure(plot, id, caption);
    ++figures;
  }
};

// Speed and its posterior SD (delta method: sd|v| = sqrt(Σ (v_c / |v|)² sd_c²)).
std::pair<Eigen::VectorXd, Eigen::VectorXd> speed_with_sd(const Kinematics& k) {
  const Eigen::MatrixXd& v = k.value[1];
  Eigen::VectorXd speed = row_norms(v), sd;
  if (k.has_bands() && k.sd[1].size() == v.size()) {
    sd.resize(speed.size());
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
      double s2 = 0;
      for (Eigen::Index c = 0; c < v.cols(); ++c) {
        const double share = speed[i] > 0 ? v(i, c) / speed[i] : 1.0 / std::sqrt(static_cast<double>(v.cols()));
        s2 += share * share * k.sd[1](i, c) * k.sd[1](i, c);
      }
      sd[i] = std::sqrt(s2);
    }
  }
  return {speed, sd};
}

// `values` at `t`, NaN outside the movements [onset, offset].
std::vector<double> within(const Eigen::VectorXd& t, const Eigen::VectorXd& values, const std::vector<double>& onsets,
                           const std::vector<double>& offsets) {
  std::vector<double> out(static_cast<size_t>(t.size()), kNaN);
  for (size_t m = 0; m < onsets.size(); ++m) {
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      if (t[i] >= onsets[m] && t[i] <= offsets[m]) out[static_cast<size_t>(i)] = values[i];
    }
  }
  return out;
}

std::string unit_per(const std::string& unit, int order) {
  if (order == 0) return unit;
  return unit + "/s" + (order > 1 ? "^" + std::to_string(order) : "");
}

class Reporter {
 public:
  Reporter(std::filesystem::path results, const ReportOptions& options)
      : path_(std::move(results)), options_(options), contents_(inspect_results(path_)) {
    for (const char* scenario : {"none", "push", "target", "generalization", "continuous"}) {
      if (auto t = read_table(path_, std::string("benchmark/") + scenario)) benchmark_.emplace_back(scenario, std::move(*t));
    }
    tradeoff_ = read_table(path_, "benchmark/tradeoff");
    benchmark_summary_ = read_table(path_, "benchmark/summary");
    benchmark_tests_ = read_table(path_, "benchmark/wilcoxon");
    if (!contents_.has_summary && benchmark_.empty()) {
      throw InputError(path_.string() + ": no /summary tables (motionkit run) and no /benchmark tables "
                       "(motionkit benchmark-mg): nothing to report");
    }
    movements_ = read_table(path_, "summary/movements").value_or(Table());
    subjects_ = read_table(path_, "summary/subjects").value_or(Table());
    failures_ = read_table(path_, "summary/failures").value_or(Table());
    fitts_ = read_table(path_, "summary/fitts").value_or(Table());
    fitts_conditions_ = read_table(path_, "summary/fitts_conditions").value_or(Table());
    for (size_t i = 0; i < contents_.trials.size(); ++i) {
      const auto& tc = contents_.trials[i];
      if (!trials_of_.count(tc.subject)) subject_order_.push_back(tc.subject);
      trials_of_[tc.subject].push_back({tc.subject, tc.trial, i});
    }
    if (!options_.trial.empty()) {
      const size_t slash = options_.trial.find('/');
      chosen_subject_ = options_.trial.substr(0, slash);
      chosen_trial_ = options_.trial.substr(slash + 1);
      bool found = false;
      for (const auto& ref : trials_of_[chosen_subject_]) found |= ref.trial == chosen_trial_;
      if (!found) throw OptionError("trial = '" + options_.trial + "': " + path_.string() + " has no such trial");
    }
  }

  ReportSummary write(OutputDirectory& directory) {
    ReportSummary summary;
    std::vector<std::pair<std::string, std::string>> pages;  // file name, HTML
    Page index = index_page();
    pages.emplace_back("index.html", html_page("motionkit report: " + path_.filename().string(), index.body));
    summary.figures += index.figures;
    for (const auto& subject : subject_order_) {
      if (!contents_.has_summary) break;  // a benchmark file: the index only
      Page page = subject_page(subject);
      pages.emplace_back(subject_page_name(subject), html_page("motionkit report: " + subject, page.body));
      summary.figures += page.figures;
    }
    for (const auto& [name, html] : pages) {
      directory.write_file(name, html);
      summary.pages.push_back(directory.path() / name);
    }
    return summary;
  }

 private:
  std::filesystem::path path_;
  ReportOptions options_;
  ResultsContents contents_;
  Table movements_, subjects_, failures_, fitts_, fitts_conditions_;
  // The index page draws one Fitts panel per subject above this many subjects.
  static constexpr size_t kFittsPanelsFrom = 4;
  // The subjects with Fitts statistics: in the file's order, then those without trials
  // (motionkit fitts --table).
  std::vector<std::string> fitts_subjects() const {
    std::vector<std::string> out;
    const auto names = strings_or_empty(fitts_conditions_, "subject");
    for (const auto& s : subject_order_) {
      if (std::find(names.begin(), names.end(), s) != names.end()) out.push_back(s);
    }
    for (const auto& s : names) {
      if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
    }
    return out;
  }
  std::vector<std::pair<std::string, Table>> benchmark_;  // scenario → runs
  std::optional<Table> tradeoff_, benchmark_summary_, benchmark_tests_;
  std::map<std::string, std::vector<TrialRef>> trials_of_;
  std::vector<std::string> subject_order_;
  std::string chosen_subject_, chosen_trial_;

  // Rows of /summary/movements of `subject` ("" = all) for column `name`.
  std::vector<double> movement_column(const std::string& subject, const std::string& name) const {
    const auto values = numbers_or_nan(movements_, name);
    if (subject.empty()) return values;
    const auto subjects = strings_or_empty(movements_, "subject");
    std::vector<double> out;
    for (size_t i = 0; i < values.size(); ++i) {
      if (subjects[i] == subject) out.push_back(values[i]);
    }
    return out;
  }

  double subject_value(const std::string& subject, const std::string& name) const {
    const auto names = strings_or_empty(subjects_, "subject");
    const auto values = numbers_or_nan(subjects_, name);
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == subject) return values[i];
    }
    return kNaN;
  }

  void distributions(Page& page, const std::vector<std::string>& subjects, const std::string& prefix) const {
    std::vector<std::pair<std::string, std::vector<double>>> u, d3;
    for (const auto& s : subjects) {
      u.emplace_back(s, movement_column(s, "macc_u_norm"));
      d3.emplace_back(s, movement_column(s, "inv_D3_cv"));
    }
    Page local;
    if (auto p = distribution("MACC normalised jerk limit u_norm", "u_norm = u T³ / L (1)", u, 100.0)) {
      local.figure(*p, prefix + "u-norm", "u_norm of every movement's MACC fit (paper 001): at least 24 (the "
                                          "feasibility limit, u = 24 L/T³); the fit flags values below 27 or above 65 "
                                          "as outliers. Bins span the 1st–99th percentile, up to 100; values outside "
                                          "fall in the end bins.");
    }
    if (auto p = distribution("Coefficient of variation of D3", "D3_cv (1)", d3)) {
      local.figure(*p, prefix + "d3-cv", "D3_cv over the middle of each movement (paper 000): near 0 when D3 is "
                                         "constant, as for minimum-jerk movements. Bins span the 1st–99th percentile.");
    }
    if (local.figures == 0) {
      page.body += "<p class=\"note\">No movement has a MACC fit or D3: no distributions to draw.</p>\n";
      return;
    }
    page.body += "<div class=\"figures\">" + local.body + "</div>\n";
    page.figures += local.figures;
  }

  // Fitts: per condition the mean MT ± 1 SE (MT_sd / sqrt(n)) against the ID the regressions
  // used (the `id` of /summary/fitts: effective IDe = log2(Ae/We + 1) or nominal log2(A/W + 1)),
  // with the Shannon fit; with --by groups, one colour per group. Subjects: one colour each in
  // one plot, or (`panels`) one plot per subject.
  std::vector<Plot> fitts_plots(const std::vector<std::string>& subjects, bool panels) const {
    std::vector<Plot> out;
    if (!fitts_conditions_.rows()) return out;
    const auto c_subject = strings_or_empty(fitts_conditions_, "subject"),
               c_group = strings_or_empty(fitts_conditions_, "group");
    const auto ID = numbers_or_nan(fitts_conditions_, "ID"), IDe = numbers_or_nan(fitts_conditions_, "IDe"),
               MT = numbers_or_nan(fitts_conditions_, "MT"), MT_sd = numbers_or_nan(fitts_conditions_, "MT_sd"),
               n = numbers_or_nan(fitts_conditions_, "n");
    const auto f_subject = strings_or_empty(fitts_, "subject"), f_model = strings_or_empty(fitts_, "model"),
               f_group = strings_or_empty(fitts_, "group");
    const auto a = numbers_or_nan(fitts_, "a"), b = numbers_or_nan(fitts_, "b");
    const bool effective = fitts_id() != "nominal";
    auto new_plot = [&](const std::string& title) {
      Plot p;
      p.title = title;
      p.x.label = effective ? "effective IDe = log2(Ae/We + 1) (bits)" : "nominal ID = log2(A/W + 1) (bits)";
      p.y.label = "movement time (s)";
      return p;
    };
    Plot shared = new_plot("Fitts' law (Shannon form, " + fitts_id() + " ID)");
    for (size_t i = 0; i < subjects.size(); ++i) {
      Plot own = new_plot(subjects[i] + ": Fitts' law (" + fitts_id() + " ID)");
      Plot& p = panels ? own : shared;
      std::vector<std::string> groups;
      for (size_t r = 0; r < c_subject.size(); ++r) {
        if (c_subject[r] == subjects[i] && std::find(groups.begin(), groups.end(), c_group[r]) == groups.end()) {
          groups.push_back(c_group[r]);
        }
      }
      for (size_t g = 0; g < groups.size(); ++g) {
        const bool by_group = panels || subjects.size() == 1;
        // One colour per group on a subject's own plot, else per subject (× group).
        const size_t colour_index = by_group ? g : groups.size() > 1 ? i * groups.size() + g : i;
        const std::string colour = colours()[colour_index % colours().size()];
        std::string label = by_group ? groups[g] : subjects[i];
        if (groups.size() > 1 && !by_group) label = subjects[i] + " " + groups[g];
        if (label.empty()) label = "condition means ± 1 SE";
        Series points = make_series(Series::Kind::points, label, colour, 2.0);
        Series bars = make_series(Series::Kind::line, "", colour, 1.0);
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (size_t r = 0; r < c_subject.size(); ++r) {
          if (c_subject[r] != subjects[i] || c_group[r] != groups[g]) continue;
          const double x = effective ? IDe[r] : ID[r];
          if (!std::isfinite(x) || !std::isfinite(MT[r])) continue;
          points.x.push_back(x);
          points.y.push_back(MT[r]);
          const double se = n[r] > 1 ? MT_sd[r] / std::sqrt(n[r]) : 0.0;
          if (std::isfinite(se)) {
            bars.x.insert(bars.x.end(), {x, x, kNaN});
            bars.y.insert(bars.y.end(), {MT[r] - se, MT[r] + se, kNaN});
          }
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        if (points.x.empty()) continue;
        p.series.push_back(points);
        p.series.push_back(bars);
        // The group's Shannon fit (its own group; "all" without groups).
        const std::string fit_group = groups.size() == 1 ? "all" : groups[g];
        for (size_t r = 0; r < f_model.size(); ++r) {
          if (f_subject[r] != subjects[i] || f_model[r] != "shannon" || f_group[r] != fit_group || !(hi > lo)) continue;
          Series line = make_series(Series::Kind::line, "", colour, 1.5);
          line.x = {lo, hi};
          line.y = {a[r] + b[r] * lo, a[r] + b[r] * hi};
          p.series.push_back(line);
        }
      }
      if (panels && !own.series.empty()) out.push_back(own);
    }
    if (!panels && !shared.series.empty()) out.push_back(shared);
    return out;
  }

  // The ID of the file's Shannon regressions (the `id` column of /summary/fitts).
  std::string fitts_id() const {
    const auto model = strings_or_empty(fitts_, "model"), id = strings_or_empty(fitts_, "id");
    for (size_t r = 0; r < model.size(); ++r) {
      if (model[r] == "shannon" && !id[r].empty()) return id[r];
    }
    return "effective";
  }

  std::string fitts_caption(bool panels) const {
    const bool nominal = fitts_id() == "nominal";
    std::string on = "condition means";
    const auto model = strings_or_empty(fitts_, "model"), fit_on = strings_or_empty(fitts_, "on");
    for (size_t r = 0; r < model.size(); ++r) {
      if (model[r] == "shannon" && fit_on[r] == "trials") on = "trials";
    }
    return std::string("Mean movement time per condition (± 1 SE over its trials) against the ") +
           (nominal ? "nominal ID = log2(A/W + 1)" : "effective IDe = log2(Ae/We + 1) (ISO 9241-9)") +
           ", the ID of the regressions, with the Shannon fit over the " + on +
           (panels ? "; one panel per subject." : ".");
  }

  // Paper 000 Fig. 8: per metric, every method's per-draw medians over the demonstrations
  // (benchmark_units) pooled over the perturbation scenarios, with the means ± SE and the
  // Wilcoxon tests that benchmark-mg wrote (/benchmark/summary, /benchmark/wilcoxon).
  void figure8(Page& page, const std::vector<std::string>& methods) const {
    if (!benchmark_summary_ || !benchmark_summary_->rows() || methods.empty()) return;
    std::vector<BenchmarkRun> runs;
    for (const auto& [scenario, t] : benchmark_) {
      if (scenario == "none") continue;
      const auto method = strings_or_empty(t, "method"), shape = strings_or_empty(t, "shape");
      const auto draw = numbers_or_nan(t, "draw");
      std::vector<std::vector<double>> metric;
      for (const auto& name : kBenchmarkMetrics) metric.push_back(numbers_or_nan(t, name));
      for (size_t i = 0; i < t.rows(); ++i) {
        BenchmarkRun r;
        r.scenario = scenario;
        r.method = method[i];
        r.shape = shape[i];
        r.draw = std::isfinite(draw[i]) ? static_cast<int>(draw[i]) : 0;
        r.spatial_error = metric[0][i];
        r.speed_error = metric[1][i];
        r.mean_jerk = metric[2][i];
        r.max_jerk = metric[3][i];
        runs.push_back(r);
      }
    }
    const auto units = benchmark_units(runs);
    const Table& st = *benchmark_summary_;
    const auto scenario = strings_or_empty(st, "scenario"), metric = strings_or_empty(st, "metric"),
               method = strings_or_empty(st, "method");
    const auto mean = numbers_or_nan(st, "mean"), se = numbers_or_nan(st, "se");
    const std::string pooled = std::find(scenario.begin(), scenario.end(), "all") != scenario.end() ? "all" : scenario[0];
    const std::vector<std::string> titles = {"Spatial error", "Speed error", "Mean jerk", "Max jerk"};
    const std::vector<std::string> units_of = {"unit", "unit/s", "unit/s³", "unit/s³"};
    page.body += "<h3>Comparison of the movement generators (paper 000 Fig. 8)</h3>\n<p class=\"note\">Each point is "
                 "one draw of one shape in one scenario: the median over the shape's demonstrations; " +
                 escape_xml(pooled == "all" ? "all perturbation scenarios pooled" : "scenario " + pooled) +
                 ". Bars: mean ± SE. Logarithmic axes stand for the paper's power transform.</p>\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& m : methods) {
      std::vector<std::string> row = {m};
      for (const auto& name : kBenchmarkMetrics) {
        std::string text = "–";
        for (size_t i = 0; i < st.rows(); ++i) {
          if (scenario[i] == pooled && metric[i] == name && method[i] == m) text = cell(mean[i]) + " ± " + cell(se[i]);
        }
        row.push_back(text);
      }
      rows.push_back(row);
    }
    page.body += html_table({"method", "spatial error (unit)", "speed error (unit/s)", "mean jerk (unit/s³)",
                             "max jerk (unit/s³)"},
                            rows);
    page.body += "<div class=\"figures\">";
    for (size_t k = 0; k < kBenchmarkMetrics.size(); ++k) {
      Plot p;
      p.title = titles[k];
      p.x.label = "method (legend)";
      p.y.label = titles[k] + " (" + units_of[k] + ")";
      p.y.log = true;
      p.x.min = 0.3;
      p.x.max = static_cast<double>(methods.size()) + 0.7;
      for (size_t m = 0; m < methods.size(); ++m) {
        const std::string& colour = colours()[m % colours().size()];
        Series dots = make_series(Series::Kind::points, methods[m], colour, 1.0);
        dots.opacity = 0.35;
        std::vector<double> v;
        for (const auto& u : units) {
          if (u.method == methods[m] && u.scenario != "none") v.push_back(u.metrics[k]);
        }
        const size_t stride = std::max<size_t>(1, v.size() / 300);  // at most about 300 dots per method
        for (size_t i = 0; i < v.size(); i += stride) {
          dots.x.push_back(static_cast<double>(m + 1) + 0.3 * (static_cast<double>((i * 7919) % 101) / 100.0 - 0.5));
          dots.y.push_back(v[i]);
        }
        p.series.push_back(dots);
        for (size_t i = 0; i < st.rows(); ++i) {
          if (scenario[i] != pooled || metric[i] != kBenchmarkMetrics[k] || method[i] != methods[m]) continue;
          Series bar = make_series(Series::Kind::line, "", "#000000", 2.0);
          const double x = static_cast<double>(m + 1);
          bar.x = {x - 0.25, x + 0.25, kNaN, x, x};
          bar.y = {mean[i], mean[i], kNaN, mean[i] - se[i], mean[i] + se[i]};
          p.series.push_back(bar);
        }
      }
      page.figure(p, "figure8-" + kBenchmarkMetrics[k], titles[k] + " per method: per-draw medians and mean ± SE.");
    }
    page.body += "</div>\n";
    if (benchmark_tests_ && benchmark_tests_->rows()) {
      const Table& t = *benchmark_tests_;
      const auto ts = strings_or_empty(t, "scenario"), tm = strings_or_empty(t, "metric"),
                 tc = strings_or_empty(t, "comparison"), a = strings_or_empty(t, "method_a"),
                 b = strings_or_empty(t, "method_b");
      const auto pairs = numbers_or_nan(t, "pairs"), pv = numbers_or_nan(t, "p_value"),
                 log10_p = numbers_or_nan(t, "log10_p");
      std::vector<std::vector<std::string>> test_rows;
      for (size_t i = 0; i < t.rows(); ++i) {
        // Below the doubles p is shown by its exponent.
        const std::string p = pv[i] > 0 || !std::isfinite(log10_p[i]) ? cell(pv[i]) : "10^" + cell(log10_p[i]);
        test_rows.push_back({ts[i], tm[i], tc[i], a[i] + " < " + b[i], cell(pairs[i]), p});
      }
      page.body += "<p class=\"note\">Wilcoxon signed-rank tests (two-sided, paired by shape, draw and scenario): "
                   "the two methods with the smallest means of each metric, and rtjamg against tpgmm.</p>\n";
      page.body += html_table({"scenario", "metric", "comparison", "smaller mean", "pairs", "p"}, test_rows);
    }
  }

  // The movement-generation benchmark (motionkit benchmark-mg): per scenario a table of the
  // methods' mean metrics and the distributions of the spatial error; the Fig. 7 trade-off.
  void benchmark_section(Page& page) const {
    if (benchmark_.empty() && !tradeoff_) return;
    page.body += "<h2>Movement generation benchmark</h2>\n<p class=\"note\">Errors are in % of each "
                 "demonstration's extent (bounding-box diagonal); jerk is the commanded jerk, unit/s³.</p>\n";
    std::vector<std::string> methods;  // in the files' order
    for (const auto& [scenario, t] : benchmark_) {
      for (const auto& m : strings_or_empty(t, "method")) {
        if (!m.empty() && std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
      }
    }
    figure8(page, methods);
    for (const auto& [scenario, t] : benchmark_) {
      const auto method = strings_or_empty(t, "method");
      const auto extent = numbers_or_nan(t, "extent");
      std::vector<std::vector<std::string>> rows;
      std::vector<std::pair<std::string, std::vector<double>>> spread;
      for (const auto& m : methods) {
        double n = 0, spatial = 0, speed = 0, mean_jerk = 0, max_jerk = 0, final_error = 0;
        std::vector<double> relative;
        const auto sp = numbers_or_nan(t, "spatial_error"), sd = numbers_or_nan(t, "speed_error"),
                   mj = numbers_or_nan(t, "mean_jerk"), xj = numbers_or_nan(t, "max_jerk"),
                   fe = numbers_or_nan(t, "final_error");
        for (size_t i = 0; i < t.rows(); ++i) {
          if (method[i] != m) continue;
          ++n;
          spatial += 100 * sp[i] / extent[i];
          speed += sd[i];
          mean_jerk += mj[i];
          max_jerk += xj[i];
          final_error += 100 * fe[i] / extent[i];
          relative.push_back(100 * sp[i] / extent[i]);
        }
        if (n == 0) continue;
        rows.push_back({m, cell(n), cell(spatial / n), cell(speed / n), cell(mean_jerk / n), cell(max_jerk / n),
                        cell(final_error / n)});
        spread.emplace_back(m, relative);
      }
      page.body += "<h3>Scenario " + escape_xml(scenario) + "</h3>\n";
      page.body += html_table({"method", "runs", "spatial error (%)", "speed error (unit/s)", "mean jerk", "max jerk",
                               "final error (%)"},
                              rows);
      if (auto p = distribution("Spatial error: " + scenario, "mean distance to the demonstration (% of extent)", spread)) {
        p->y.label = "runs";
        page.body += "<div class=\"figures\">";
        page.figure(*p, "benchmark-" + scenario, "Spatial error of every run (paper 000 §V-C), per method.");
        page.body += "</div>\n";
      }
    }
    if (tradeoff_ && tradeoff_->rows()) {
      const Table& t = *tradeoff_;
      const auto subject = strings_or_empty(t, "subject"), trial = strings_or_empty(t, "trial");
      const auto lambda = numbers_or_nan(t, "lambda"), jerk = numbers_or_nan(t, "total_jerk"),
                 error = numbers_or_nan(t, "error"), own = numbers_or_nan(t, "demonstration_jerk"),
                 minimum = numbers_or_nan(t, "minimum_jerk");
      Plot j, e;
      j.title = "Total jerk against λ";
      j.x.label = e.x.label = "λ (1/s)";
      j.x.log = e.x.log = e.y.log = true;
      j.y.label = "total jerk / the demonstration's (1)";
      e.title = "Error against λ";
      e.y.label = "RMS distance to the demonstration (unit)";
      std::map<std::string, size_t> index;
      for (size_t i = 0; i < t.rows(); ++i) {
        const std::string key = subject[i] + "/" + trial[i];
        if (!index.count(key)) {
          if (index.size() >= 24) continue;  // 24 demonstrations are enough to see the shape
          index[key] = index.size();
          j.series.push_back(make_series(Series::Kind::line, "", colours()[index[key] % colours().size()], 1.0));
          e.series.push_back(make_series(Series::Kind::line, "", colours()[index[key] % colours().size()], 1.0));
          Series floor = make_series(Series::Kind::points, "", colours()[index[key] % colours().size()], 1.0);
          j.series.push_back(floor);
        }
        const size_t k = index[key];
        j.series[2 * k].x.push_back(lambda[i]);
        j.series[2 * k].y.push_back(jerk[i] / own[i]);
        if (j.series[2 * k + 1].x.empty() || lambda[i] < j.series[2 * k + 1].x[0]) {
          j.series[2 * k + 1].x = {lambda[i]};  // the minimum-jerk limit, drawn at the smallest λ
          j.series[2 * k + 1].y = {minimum[i] / own[i]};
        }
        e.series[k].x.push_back(lambda[i]);
        e.series[k].y.push_back(error[i]);
      }
      page.body += "<h3>Smoothness against accuracy (paper 000 Fig. 7)</h3>\n<div class=\"figures\">";
      page.figure(j, "tradeoff-jerk", "Each demonstration regenerated with its own endpoint kinematics over λ: total "
                                      "jerk relative to the demonstration's own, rising from the point-to-point "
                                      "minimum-jerk value (dots, drawn at the smallest λ) towards 1.");
      page.figure(e, "tradeoff-error", "RMS distance between the regeneration and the demonstration over λ: it falls "
                                       "towards 0.");
      page.body += "</div>\n";
    }
  }

  Page index_page() const {
    Page page;
    page.body += "<h1>motionkit report</h1>\n";
    if (!contents_.has_summary) {
      page.body += html_table({"", ""}, {{"results file", path_.string()},
                                         {"created", contents_.created},
                                         {"software", "motionkit " + contents_.software_version},
                                         {"command", contents_.command_line},
                                         {"demonstrations", std::to_string(contents_.trials.size())}});
      benchmark_section(page);
      return page;
    }
    size_t trials = contents_.trials.size();
    page.body += html_table({"", ""}, {{"results file", path_.string()},
                                       {"created", contents_.created},
                                       {"software", "motionkit " + contents_.software_version},
                                       {"command", contents_.command_line},
                                       {"subjects", std::to_string(subject_order_.size())},
                                       {"trials", std::to_string(trials)},
                                       {"movements", std::to_string(movements_.rows())},
                                       {"failures", std::to_string(failures_.rows())}});
    page.body += "<h2>Subjects</h2>\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& s : subject_order_) {
      rows.push_back({s, cell(subject_value(s, "trials")), cell(subject_value(s, "failed_trials")),
                      cell(subject_value(s, "movements")), cell(subject_value(s, "median_minjerk_T")),
                      cell(subject_value(s, "median_peak_speed")), cell(subject_value(s, "median_macc_u_norm")),
                      cell(subject_value(s, "median_inv_D3_cv")), cell(subject_value(s, "fitts_shannon_b")),
                      cell(subject_value(s, "fitts_throughput"))});
    }
    std::string table = html_table({"subject", "trials", "failed", "movements", "median T (s)", "median peak speed",
                                    "median u_norm", "median D3_cv", "Fitts b (s/bit)", "throughput (bits/s)"},
                                   rows);
    // Link each subject to its page.
    for (const auto& s : subject_order_) {
      const std::string plain = "<tr><td>" + escape_xml(s) + "</td>";
      const size_t at = table.find(plain);
      if (at != std::string::npos) {
        table.replace(at, plain.size(), "<tr><td><a href=\"" + escape_xml(subject_page_name(s)) + "\">" + escape_xml(s) +
                                            "</a></td>");
      }
    }
    page.body += table;
    page.body += "<h2>Distributions</h2>\n";
    distributions(page, subject_order_, "all-");
    {
      const std::vector<std::string> subjects = fitts_subjects();
      const bool many = subjects.size() > kFittsPanelsFrom;
      const auto plots = fitts_plots(subjects, many);
      if (!plots.empty()) {
        page.body += "<h2>Fitts' law</h2>\n<div class=\"figures\">";
        for (size_t k = 0; k < plots.size(); ++k) {
          page.figure(plots[k], "fitts-all" + (k ? "-" + std::to_string(k) : std::string()), fitts_caption(many));
        }
        page.body += "</div>\n";
      }
    }
    benchmark_section(page);
    if (failures_.rows()) {
      page.body += "<h2>Failures</h2>\n";
      std::vector<std::vector<std::string>> f;
      const auto subject = strings_or_empty(failures_, "subject"), trial = strings_or_empty(failures_, "trial"),
                 stage = strings_or_empty(failures_, "stage"), message = strings_or_empty(failures_, "message");
      for (size_t i = 0; i < failures_.rows() && i < 500; ++i) f.push_back({subject[i], trial[i], stage[i], message[i]});
      page.body += html_table({"subject", "trial", "stage", "message"}, f);
      if (failures_.rows() > 500) {
        page.body += "<p class=\"note\">First 500 of " + std::to_string(failures_.rows()) +
                     " failures; motionkit export --table failures lists all.</p>\n";
      }
    }
    return page;
  }

  Page subject_page(const std::string& subject) const {
    Page page;
    const auto& refs = trials_of_.at(subject);
    page.body += "<p><a href=\"index.html\">← study overview</a></p>\n<h1>Subject " + escape_xml(subject) + "</h1>\n";
    page.body += html_table({"trials", "failed", "movements", "median T (s)", "median u_norm", "median D3_cv"},
                            {{cell(subject_value(subject, "trials")), cell(subject_value(subject, "failed_trials")),
                              cell(subject_value(subject, "movements")), cell(subject_value(subject, "median_minjerk_T")),
                              cell(subject_value(subject, "median_macc_u_norm")),
                              cell(subject_value(subject, "median_inv_D3_cv"))}});
    distributions(page, {subject}, "subject-");
    for (const Plot& p : fitts_plots({subject}, false)) {
      page.body += "<div class=\"figures\">";
      page.figure(p, "fitts", fitts_caption(false));
      page.body += "</div>\n";
    }

    // The trial of the derivative and λ panels.
    std::optional<size_t> chosen;
    for (size_t i = 0; i < refs.size(); ++i) {
      if (!chosen_subject_.empty()) {
        if (subject == chosen_subject_ && refs[i].trial == chosen_trial_) chosen = i;
        continue;
      }
      Trial named;  // read_trial_table needs the subject and id only
      named.subject = refs[i].subject;
      named.id = refs[i].trial;
      const auto m = read_trial_table(path_, named, "movements");
      if (m && m->rows() > 0) {
        chosen = i;
        break;
      }
    }
    if (chosen) derivative_section(page, refs[*chosen]);

    page.body += "<h2>Trials</h2>\n";
    const size_t shown = std::min(options_.max_trials, refs.size());
    if (shown < refs.size()) {
      page.body += "<p class=\"note\">The first " + std::to_string(shown) + " of " + std::to_string(refs.size()) +
                   " trials (motionkit report --max-trials N shows more).</p>\n";
    }
    for (size_t i = 0; i < shown; ++i) trial_section(page, refs[i], std::string("t") + std::to_string(i));
    return page;
  }

  Trial read_trial(const TrialRef& ref) const {
    ReadResult r = read_results(path_, {}, ref.index, 1);
    if (r.trials.empty()) throw InputError(path_.string() + ": trial " + ref.subject + "/" + ref.trial + " cannot be read");
    return std::move(r.trials.front());
  }

  void trial_section(Page& page, const TrialRef& ref, const std::string& id) const {
    page.body += "<h3>" + escape_xml(ref.trial) + "</h3>\n";
    Trial trial;
    std::optional<Kinematics> k;
    try {
      trial = read_trial(ref);
      k = read_trial_kinematics(path_, trial, "smooth");
    } catch (const InputError& e) {
      page.body += "<p class=\"note\">Not drawn: " + escape_xml(e.what()) + "</p>\n";
      return;
    }
    if (!k) {
      page.body += "<p class=\"note\">No smoothed trajectory (the trial failed before the denoise stage finished; see "
                   "the failures table).</p>\n";
      return;
    }
    const auto movements = read_trial_table(path_, trial, "movements");
    std::vector<double> onsets, offsets;
    if (movements) {
      onsets = numbers_or_nan(*movements, "onset_t");
      offsets = numbers_or_nan(*movements, "offset_t");
    }
    const std::string unit = trial.unit.empty() ? "unit" : trial.unit;
    Page local;

    // Path: raw samples and the smoothed trajectory (x–y; position against time for 1-D).
    Plot path;
    path.title = "Path";
    Series raw = make_series(Series::Kind::line, "raw", kGrey, 1.0);
    Series smooth = make_series(Series::Kind::line, "smoothed", colours()[0], 1.5);
    if (trial.dims() >= 2) {
      path.equal_aspect = true;
      path.x.label = "x (" + unit + ")";
      path.y.label = "y (" + unit + ")";
      raw.x = to_vector(trial.positions.col(0));
      raw.y = to_vector(trial.positions.col(1));
      smooth.x = to_vector(k->value[0].col(0));
      smooth.y = to_vector(k->value[0].col(1));
    } else {
      path.x.label = "time (s)";
      path.y.label = "position (" + unit + ")";
      raw.x = to_vector(trial.t);
      raw.y = to_vector(trial.positions.col(0));
      smooth.x = to_vector(k->t);
      smooth.y = to_vector(k->value[0].col(0));
    }
    path.series = {raw, smooth};
    local.figure(path, id + "-path", trial.dims() > 2 ? "Raw and smoothed path, x–y projection." : "Raw and smoothed path.");

    // Speed: finite differences of the raw samples, the smoothed speed (± 2 SD when the file
    // has bands), movement onsets and offsets.
    const auto [speed, speed_sd] = speed_with_sd(*k);
    Plot sp;
    sp.title = "Speed";
    sp.x.label = "time (s)";
    sp.y.label = "speed (" + unit_per(unit, 1) + ")";
    Series raw_speed = make_series(Series::Kind::line, "raw (differences)", kGrey, 1.0);
    raw_speed.sets_range = false;
    raw_speed.x = to_vector(trial.t);
    raw_speed.y = to_vector(row_norms(gradient(trial.positions, trial.t)));
    sp.series.push_back(raw_speed);
    if (speed_sd.size() == speed.size()) {
      Series band = make_series(Series::Kind::band, "± 2 SD", colours()[0]);
      band.opacity = 0.25;
      band.x = to_vector(k->t);
      band.y = to_vector((speed - 2 * speed_sd).cwiseMax(0.0));
      band.y2 = to_vector(speed + 2 * speed_sd);
      sp.series.push_back(band);
    }
    // Stretches the data do not support (a long gap, before the first or after the last
    // observed sample): shaded, and the smoothed speed is not drawn through them.
    const double top = speed.array().isFinite().any() ? speed.array().isFinite().select(speed.array(), 0.0).maxCoeff() : 0.0;
    if (!speed.array().isFinite().all() && top > 0) {
      Series none = make_series(Series::Kind::band, "no data support", kGrey);
      none.opacity = 0.2;
      none.sets_range = false;
      none.x = to_vector(k->t);
      for (Eigen::Index i = 0; i < speed.size(); ++i) {
        const bool unsupported = !std::isfinite(speed(i));
        none.y.push_back(unsupported ? 0.0 : std::numeric_limits<double>::quiet_NaN());
        none.y2.push_back(unsupported ? top : std::numeric_limits<double>::quiet_NaN());
      }
      sp.series.push_back(none);
    }
    Series smooth_speed = make_series(Series::Kind::line, "smoothed", colours()[0], 1.5);
    smooth_speed.x = to_vector(k->t);
    smooth_speed.y = to_vector(speed);
    sp.series.push_back(smooth_speed);
    Series on = make_series(Series::Kind::vlines, "onset", colours()[2], 1.2);
    on.x = onsets;
    Series off = make_series(Series::Kind::vlines, "offset", colours()[1], 1.2, true);
    off.x = offsets;
    if (!onsets.empty()) sp.series.push_back(on);
    if (!offsets.empty()) sp.series.push_back(off);
    local.figure(sp, id + "-speed", std::to_string(onsets.size()) + " movement" + (onsets.size() == 1 ? "" : "s") +
                                        " segmented; the raw speed is the central difference of the samples.");

    // Minimum-jerk and MACC fits over the measured speed (paper 001 Fig. 6).
    const auto minjerk = read_trial_table(path_, trial, "fits/minjerk");
    const auto macc = read_trial_table(path_, trial, "fits/macc");
    if (minjerk && minjerk->rows() > 0) {
      Plot fits;
      fits.title = "Model fits over the speed";
      fits.x.label = "time (s)";
      fits.y.label = "speed (" + unit_per(unit, 1) + ")";
      Series measured = make_series(Series::Kind::line, "measured (smoothed)", kGrey, 2.0);
      measured.x = to_vector(k->t);
      measured.y = within(k->t, speed, onsets, offsets);
      fits.series.push_back(measured);
      Series mj = make_series(Series::Kind::line, "minimum jerk", colours()[0], 1.5);
      Series mc = make_series(Series::Kind::line, "MACC", colours()[1], 1.5, true);
      const Eigen::Index d = trial.dims();
      const char* names[3] = {"x", "y", "z"};
      // Only valid fits are drawn (a fit that drifted off its movement would set the axes);
      // the others are listed under the figure with the reason.
      std::vector<std::string> not_fitted;
      auto valid_rows = [&](const Table& table, const char* model) {
        const auto valid = numbers_or_nan(table, "valid");
        const auto reason = strings_or_empty(table, "reason");
        const auto index = numbers_or_nan(table, "index");
        std::vector<bool> out(table.rows());
        for (size_t m = 0; m < table.rows(); ++m) {
          out[m] = !table.has("valid") || valid[m] == 1.0;
          if (!out[m]) {
            not_fitted.push_back("movement " + format_number(index[m]) + " " + model + ": " +
                                 (reason[m].empty() ? std::string("not valid") : reason[m]));
          }
        }
        return out;
      };
      const std::vector<bool> mj_valid = valid_rows(*minjerk, "minimum jerk");
      const std::vector<bool> mc_valid = macc ? valid_rows(*macc, "MACC") : std::vector<bool>();
      const auto t0 = numbers_or_nan(*minjerk, "t0"), T = numbers_or_nan(*minjerk, "T");
      for (size_t m = 0; m < minjerk->rows(); ++m) {
        if (!mj_valid[m] || !(T[m] > 0)) continue;
        MinimumJerkReach reach{Eigen::VectorXd(d), Eigen::VectorXd(d), t0[m], T[m]};
        for (Eigen::Index c = 0; c < d; ++c) {
          reach.start[c] = numbers_or_nan(*minjerk, std::string("start_") + names[std::min<Eigen::Index>(c, 2)])[m];
          reach.end[c] = numbers_or_nan(*minjerk, std::string("end_") + names[std::min<Eigen::Index>(c, 2)])[m];
        }
        Eigen::VectorXd tt = Eigen::VectorXd::LinSpaced(120, t0[m], t0[m] + T[m]);
        const Eigen::VectorXd v = row_norms(evaluate(reach, tt, 1));
        mj.x.insert(mj.x.end(), tt.data(), tt.data() + tt.size());
        mj.y.insert(mj.y.end(), v.data(), v.data() + v.size());
        mj.x.push_back(kNaN);
        mj.y.push_back(kNaN);
      }
      if (macc) {
        const auto L = numbers_or_nan(*macc, "L"), TM = numbers_or_nan(*macc, "T"), t0M = numbers_or_nan(*macc, "t0"),
                   u = numbers_or_nan(*macc, "u_max");
        for (size_t m = 0; m < macc->rows(); ++m) {
          if (!mc_valid[m]) continue;
          try {
            const MaccProfile profile = macc_profile(L[m], TM[m], u[m]);
            Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(120, 0.0, TM[m]);
            const Eigen::VectorXd v = evaluate(profile, tau, 1);
            for (Eigen::Index i = 0; i < tau.size(); ++i) {
              mc.x.push_back(t0M[m] + tau[i]);
              mc.y.push_back(v[i]);
            }
            mc.x.push_back(kNaN);
            mc.y.push_back(kNaN);
          } catch (const Error&) {
            // A fit without a feasible profile (NaN parameters) is not drawn.
          }
        }
      }
      fits.series.push_back(mj);
      if (!mc.x.empty()) fits.series.push_back(mc);
      std::string caption = "Speed of each movement's minimum-jerk fit and MACC fit (paper 001 Fig. 6) "
                            "over the smoothed speed within the movements; only valid fits are drawn.";
      if (!not_fitted.empty()) {
        constexpr size_t kListed = 10;  // a long trial can have thousands
        caption += " Not fitted: ";
        for (size_t i = 0; i < std::min(kListed, not_fitted.size()); ++i) caption += (i ? "; " : "") + not_fitted[i];
        if (not_fitted.size() > kListed) caption += "; and " + std::to_string(not_fitted.size() - kListed) + " more";
        caption += ".";
      }
      local.figure(fits, id + "-fits", caption);
    }

    // D3 over each movement: constant for a minimum-jerk movement (paper 000 §IV).
    if (!onsets.empty()) {
      const InvariantSeries s = invariant_series(*k);
      Plot d3;
      d3.title = "D3 over each movement";
      d3.x.label = "time (s)";
      d3.y.label = "D3 (" + unit + "²/s^6)";
      Series line = make_series(Series::Kind::line, "", colours()[3], 1.5);
      line.x = to_vector(k->t);
      line.y = within(k->t, s.D3, onsets, offsets);
      // The ends of a movement, where speed and jerk vanish, can make D3 swing: the axis
      // covers the 5th–95th percentile, widened by half its span.
      const double lo = quantile(line.y, 0.05), hi = quantile(line.y, 0.95);
      if (std::isfinite(lo) && std::isfinite(hi) && hi > lo) {
        d3.y.min = lo - 0.5 * (hi - lo);
        d3.y.max = hi + 0.5 * (hi - lo);
      }
      d3.series.push_back(line);
      local.figure(d3, id + "-d3", "D3 within each movement (paper 000): flat for minimum-jerk movements.");
    }
    page.body += "<div class=\"figures\">" + local.body + "</div>\n";
    page.figures += local.figures;
  }

  void derivative_section(Page& page, const TrialRef& ref) const {
    Trial trial;
    std::optional<Kinematics> k;
    try {
      trial = read_trial(ref);
      k = read_trial_kinematics(path_, trial, "smooth");
    } catch (const InputError&) {
      return;
    }
    if (!k || k->t.size() != trial.t.size()) return;  // resampled smooths are not compared sample by sample
    page.body += "<h2>Derivatives and the λ trade-off: trial " + escape_xml(ref.trial) + "</h2>\n";
    const std::string unit = trial.unit.empty() ? "unit" : trial.unit;
    const Eigen::VectorXd& t = trial.t;
    // JA λ by GCV on this trial, the centre of the trade-off grid and the FIR's cutoff.
    SmoothingOptions gcv;
    gcv.lambda = Lambda::automatic(LambdaMode::gcv);
    gcv.boundary = JaBoundary::free;  // the trade-off curves below are the natural fit's (its penalty and residuals)
    double lambda = kNaN;
    try {
      lambda = smooth(trial, gcv).summary.lambda[0];
    } catch (const InputError&) {
    }
    // FIR at the JA's cutoff, its taps spanning about one period of the cutoff.
    std::optional<Kinematics> fir;
    std::string fir_missing;
    FirOptions fo;
    try {
      const double rate = even_rate(t, trial.positions, "fir");
      fo.cutoff_hz = std::min(std::isfinite(lambda) ? lambda / (2 * M_PI) : 6.0, 0.4 * rate);
      int taps = static_cast<int>(std::round(rate / fo.cutoff_hz)) | 1;
      taps = std::clamp(taps, 3, std::max(3, (static_cast<int>(t.size()) / 3) | 1));
      if (taps % 2 == 0) --taps;
      fo.taps = taps;
      fir = fir_smooth(t, trial.positions, fo);
    } catch (const Error& e) {
      fir_missing = std::string(" No FIR: ") + e.what() + ".";
    }
    std::vector<Eigen::MatrixXd> fd = {trial.positions};
    for (int order = 1; order <= 5; ++order) fd.push_back(gradient(fd.back(), t));
    Page local;
    for (int order = 1; order <= 5; ++order) {
      Plot p;
      p.title = std::string(kDerivativeNames[static_cast<size_t>(order)]) + " (x)";
      p.x.label = "time (s)";
      p.y.label = std::string(kDerivativeNames[static_cast<size_t>(order)]) + " (" + unit_per(unit, order) + ")";
      Series f = make_series(Series::Kind::line, "finite differences", kGrey, 0.8);
      f.opacity = 0.6;
      f.sets_range = false;
      f.x = to_vector(t);
      f.y = to_vector(fd[static_cast<size_t>(order)].col(0));
      p.series.push_back(f);
      if (fir) {
        Series s = make_series(Series::Kind::line, "FIR " + std::to_string(fo.taps) + " taps", colours()[1], 1.2);
        s.x = to_vector(fir->t);
        s.y = to_vector(fir->value[static_cast<size_t>(order)].col(0));
        p.series.push_back(s);
      }
      Series ja = make_series(Series::Kind::line, "JA", colours()[0], 1.5);
      ja.x = to_vector(k->t);
      ja.y = to_vector(k->value[static_cast<size_t>(order)].col(0));
      p.series.push_back(ja);
      local.figure(p, "order" + std::to_string(order),
                   std::string(kDerivativeNames[static_cast<size_t>(order)]) + " of x: finite differences of the raw samples (clipped), " +
                       (fir ? "windowed-sinc FIR (" + std::to_string(fo.taps) + " taps, " + cell(fo.cutoff_hz) +
                                  " Hz, zero phase) with central differences, "
                            : std::string()) +
                       "and the JA spline's analytic derivative (as paper 000 Fig. 5)." + fir_missing);
    }
    if (std::isfinite(lambda)) {
      Plot jerk, error;
      jerk.title = "Total jerk against λ";
      jerk.x.label = "λ (1/s)";
      jerk.x.log = jerk.y.log = true;
      jerk.y.label = "∫|r'''|² dt (" + unit + "²/s^5)";
      error.title = "Error against λ";
      error.x.label = "λ (1/s)";
      error.x.log = error.y.log = true;
      error.y.label = "RMS distance to the samples (" + unit + ")";
      Series js = make_series(Series::Kind::line, "JA", colours()[0], 1.5);
      Series es = make_series(Series::Kind::line, "JA", colours()[1], 1.5);
      for (int i = 0; i < options_.lambda_points; ++i) {
        const double l = lambda * std::pow(16.0, 2.0 * i / (options_.lambda_points - 1) - 1.0);
        JaOptions o;
        o.lambda = l;
        try {
          const JaResult r = ja_smooth(t, trial.positions, o);
          js.x.push_back(l);
          js.y.push_back(r.summary.penalty);
          es.x.push_back(l);
          es.y.push_back(std::sqrt(r.summary.rss / static_cast<double>(t.size())));
        } catch (const Error&) {
        }
      }
      Series mark = make_series(Series::Kind::vlines, "GCV λ", kGrey, 1.0, true);
      mark.x = {lambda};
      jerk.series = {js, mark};
      error.series = {es, mark};
      local.figure(jerk, "lambda-jerk", "Total squared jerk of the JA fit over λ (paper 000 Fig. 7): it rises with λ "
                                        "from the smoothest fit towards the jerk of the noisy samples.");
      local.figure(error, "lambda-error", "RMS distance of the JA fit to the samples over λ: it falls as λ grows. The "
                                          "dashed line is the GCV λ = " + cell(lambda) + " 1/s.");
    }
    page.body += "<div class=\"figures\">" + local.body + "</div>\n";
    page.figures += local.figures;
  }
};

}  // namespace

ReportSummary write_report(const std::filesystem::path& results, const std::filesystem::path& directory,
                           const ReportOptions& options) {
  options.validate();
  check_output_path(directory, {results}, options.force, "report", OutputKind::directory);
  Reporter reporter(results, options);
  OutputDirectory output(directory, "report");
  ReportSummary summary = reporter.write(output);
  output.commit();
  return summary;
}

}  // namespace motionkit::report
