// The report's pages: the reading (report_data.hpp) and the figures (figures.hpp) put together
// with the tables and notes into HTML (html.hpp), and written through an OutputDirectory.

#include "motionkit/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "conditions.hpp"
#include "figures.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/output.hpp"
#include "motionkit/regeneration/benchmark.hpp"
#include "motionkit/report/html.hpp"
#include "report_data.hpp"
#include "trial_list.hpp"

namespace motionkit::report {

void ReportOptions::validate() const {
  if (max_trials < 1) throw OptionError("max_trials = 0: must be at least 1");
  if (lambda_points < 3) throw OptionError("lambda_points = " + std::to_string(lambda_points) + ": must be at least 3");
  if (!trial.empty() && (trial.find('/') == std::string::npos || trial.front() == '/' || trial.back() == '/')) {
    throw OptionError("trial = '" + trial + "': must be SUBJECT/TRIAL");
  }
}

namespace {

// A page's HTML as it is built, with the number of figures drawn on it.
struct Page {
  std::string body;
  size_t figures = 0;
  // Files beside the page (the packed figures of its trial list): name, content.
  std::vector<std::pair<std::string, std::string>> files;
  size_t deferred_trials = 0;  // trials whose figures are in `files`, drawn when opened
  void add(const Figure& f) {
    if (f.drawn()) {
      body += html_figure(*f.plot, f.id, f.text);
      ++figures;
    } else {
      body += html_missing_figure(f.id, f.text);
    }
  }
  // `figures` in one flex row.
  void row(const std::vector<Figure>& figures) {
    body += "<div class=\"figures\">";
    for (const Figure& f : figures) add(f);
    body += "</div>\n";
  }
  // A row of small multiples, with its caption under it.
  void row(const FigureRow& r) {
    row(r.figures);
    if (!r.caption.empty()) body += "<p class=\"row-caption\">" + escape_xml(readable_numbers(r.caption)) + "</p>\n";
  }
};

class Reporter {
 public:
  Reporter(std::filesystem::path results, const ReportOptions& options)
      : options_(options),
        file_(results),
        study_(read_study(file_)),
        trial_rows_(trial_rows(study_, file_.table("summary/trials").value_or(Table()))) {
    if (!options_.trial.empty()) {
      const size_t slash = options_.trial.find('/');
      chosen_subject_ = options_.trial.substr(0, slash);
      chosen_trial_ = options_.trial.substr(slash + 1);
      bool found = false;
      const auto refs = study_.trials_of.find(chosen_subject_);
      if (refs != study_.trials_of.end()) {
        for (const auto& ref : refs->second) found |= ref.trial == chosen_trial_;
      }
      if (!found) throw OptionError("trial = '" + options_.trial + "': " + study_.path.string() + " has no such trial");
    }
  }

  ReportSummary write(OutputDirectory& directory) const {
    ReportSummary summary;
    std::vector<std::pair<std::string, std::string>> pages;  // file name, HTML
    const Page index = index_page();
    pages.emplace_back("index.html", html_page("motionkit report: " + study_.path.filename().string(), index.body));
    summary.figures += index.figures;
    if (study_.contents.has_summary) {  // a benchmark file: the index only
      for (const auto& subject : study_.subject_order) {
        const Page page = subject_page(subject);
        pages.emplace_back(subject_page_name(subject), html_page("motionkit report: " + subject, page.body));
        summary.figures += page.figures;
        summary.deferred_trials += page.deferred_trials;
        for (const auto& [name, script] : page.files) {
          directory.write_file(name, script);
          summary.scripts.push_back(directory.path() / name);
        }
      }
    }
    for (const auto& [name, html] : pages) {
      directory.write_file(name, html);
      summary.pages.push_back(directory.path() / name);
    }
    return summary;
  }

 private:
  ReportOptions options_;
  ResultsReader file_;  // the results file, open for the whole report
  StudyData study_;
  mutable TruthFiles truth_{study_.path};  // ground-truth companions of the inputs, each opened once (reading thread)
  std::map<std::string, std::vector<TrialRow>> trial_rows_;  // subject → the key numbers of its trials
  std::string chosen_subject_, chosen_trial_;
  // The index page draws one Fitts panel per subject above this many subjects.
  static constexpr size_t kFittsPanelsFrom = 4;

  // The subjects with Fitts statistics: in the file's order, then those without trials
  // (motionkit fitts --table).
  std::vector<std::string> fitts_subjects() const {
    std::vector<std::string> out;
    const auto names = strings_or_empty(study_.fitts_conditions, "subject");
    for (const auto& s : study_.subject_order) {
      if (std::find(names.begin(), names.end(), s) != names.end()) out.push_back(s);
    }
    for (const auto& s : names) {
      if (std::find(out.begin(), out.end(), s) == out.end()) out.push_back(s);
    }
    return out;
  }

  double subject_value(const std::string& subject, const std::string& name) const {
    const auto names = strings_or_empty(study_.subjects, "subject");
    const auto values = numbers_or_nan(study_.subjects, name);
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == subject) return values[i];
    }
    return std::nan("");
  }

  void distributions(Page& page, const std::vector<std::string>& subjects, const std::string& prefix) const {
    const std::vector<FigureRow> rows = distribution_figures(study_, subjects, prefix);
    if (rows.empty()) {
      page.body += "<p class=\"note\">No movement has a value to draw: no distributions.</p>\n";
      return;
    }
    // Overlaid figures share rows; small multiples have a row of their own.
    std::vector<Figure> pending;
    for (const FigureRow& r : rows) {
      if (r.figures.size() == 1 && r.caption.empty()) {
        pending.push_back(r.figures.front());
        continue;
      }
      if (!pending.empty()) page.row(pending);
      pending.clear();
      page.row(r);
    }
    if (!pending.empty()) page.row(pending);
  }

  // The speed unit of the study's movements.
  std::string speed_unit() const { return study_.unit + "/s"; }

  // The summary columns of a subject (its row of /summary/subjects), with their headers.
  std::vector<std::string> summary_header() const {
    return {"trials", "failed", "movements", "median T (s)", "median peak speed (" + speed_unit() + ")",
            "median u_norm", "median D3_cv", "median SPARC", "Fitts a (s)", "Fitts b (s/bit)", "Fitts R²",
            "throughput (bits/s)"};
  }
  std::vector<std::string> summary_cells(const std::string& s) const {
    return {cell(subject_value(s, "trials")), cell(subject_value(s, "failed_trials")),
            cell(subject_value(s, "movements")), cell(subject_value(s, "median_minjerk_T")),
            cell(subject_value(s, "median_peak_speed")), cell(subject_value(s, "median_macc_u_norm")),
            cell(subject_value(s, "median_inv_D3_cv")), cell(subject_value(s, "median_inv_sparc")),
            cell(subject_value(s, "fitts_shannon_a")), cell(subject_value(s, "fitts_shannon_b")),
            cell(subject_value(s, "fitts_shannon_r2")), cell(subject_value(s, "fitts_throughput"))};
  }

  // Per condition column (condition_columns) a table of each value's trials and the means with
  // 95% CIs of condition_measures(), over the trials of `subject` ("" = all subjects).
  void conditions(Page& page, const std::string& subject) const {
    const std::vector<ConditionColumn> columns = condition_columns(study_);
    if (columns.empty()) return;
    page.body += "<h2>Conditions</h2>\n<p class=\"note\">Per condition, the trials with a movement, each counted once "
                 "by its main movement (the largest amplitude, as the Fitts statistics take it); mean [95% CI: mean ± "
                 "t(0.975, n − 1) · SD/√n] over the trials with a value, with n where fewer trials have one (a MACC "
                 "fit that is not valid has no u_norm)" +
                 std::string(subject.empty() ? "; every subject's trials pooled." : ".") + "</p>\n";
    for (const ConditionColumn& column : columns) {
      size_t without = 0;
      const std::vector<ConditionRow> rows = condition_summary(study_, column, subject, &without);
      if (rows.empty()) continue;
      std::vector<std::string> header = {column.name, "trials"};
      if (subject.empty()) header.push_back("subjects");
      for (const auto& m : condition_measures()) {
        const std::string unit = m.per_second_of_position ? speed_unit() : m.unit;
        header.push_back(m.label + (unit.empty() ? std::string() : " (" + unit + ")"));
      }
      std::vector<std::vector<std::string>> cells;
      for (const ConditionRow& r : rows) {
        std::vector<std::string> row = {r.value, std::to_string(r.trials)};
        if (subject.empty()) row.push_back(std::to_string(r.subjects));
        for (const MeanCi& m : r.measures) {
          std::string text = cell_ci(m.mean, m.lo, m.hi);
          if (m.n > 0 && m.n < r.trials) text += " (n = " + std::to_string(m.n) + ")";
          row.push_back(text);
        }
        cells.push_back(row);
      }
      page.body += "<h3>By " + escape_xml(column.name) + "</h3>\n" + html_table(header, cells);
      if (without) {
        page.body += "<p class=\"note\">" + std::to_string(without) + " trial" + (without == 1 ? " has" : "s have") +
                     " no " + escape_xml(column.name) + " and " + (without == 1 ? "is" : "are") + " left out.</p>\n";
      }
    }
  }

  // Paper 000 Fig. 8 (figure8_figures) with the table of means ± SE and the Wilcoxon tests that
  // benchmark-mg wrote (/benchmark/summary, /benchmark/wilcoxon).
  void figure8(Page& page, const std::vector<std::string>& methods) const {
    if (!study_.benchmark_summary || !study_.benchmark_summary->rows() || methods.empty()) {
      page.body += "<h3>Comparison of the movement generators (paper 000 Fig. 8)</h3>\n";
      page.add(missing_figure("figure8", methods.empty() ? "No Fig. 8: the benchmark tables name no method."
                                                         : "No Fig. 8: the file has no /benchmark/summary table."));
      return;
    }
    const Table& st = *study_.benchmark_summary;
    const auto scenario = strings_or_empty(st, "scenario"), metric = strings_or_empty(st, "metric"),
               method = strings_or_empty(st, "method");
    const auto mean = numbers_or_nan(st, "mean"), se = numbers_or_nan(st, "se");
    const std::string pooled = std::find(scenario.begin(), scenario.end(), "all") != scenario.end() ? "all" : scenario[0];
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
    page.row(figure8_figures(study_, methods, pooled));
    if (study_.benchmark_tests && study_.benchmark_tests->rows()) {
      const Table& t = *study_.benchmark_tests;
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
    if (study_.benchmark.empty() && !study_.tradeoff) return;
    page.body += "<h2>Movement generation benchmark</h2>\n<p class=\"note\">Errors are in % of each "
                 "demonstration's extent (bounding-box diagonal); jerk is the commanded jerk, unit/s³.</p>\n";
    std::vector<std::string> methods;  // in the files' order
    for (const auto& [scenario, t] : study_.benchmark) {
      for (const auto& m : strings_or_empty(t, "method")) {
        if (!m.empty() && std::find(methods.begin(), methods.end(), m) == methods.end()) methods.push_back(m);
      }
    }
    if (!study_.benchmark.empty()) figure8(page, methods);
    for (const auto& [scenario, t] : study_.benchmark) {
      const auto method = strings_or_empty(t, "method");
      const auto extent = numbers_or_nan(t, "extent");
      const auto sp = numbers_or_nan(t, "spatial_error"), sd = numbers_or_nan(t, "speed_error"),
                 mj = numbers_or_nan(t, "mean_jerk"), xj = numbers_or_nan(t, "max_jerk"),
                 fe = numbers_or_nan(t, "final_error");
      std::vector<std::vector<std::string>> rows;
      std::vector<std::pair<std::string, std::vector<double>>> spread;
      for (const auto& m : methods) {
        double n = 0, spatial = 0, speed = 0, mean_jerk = 0, max_jerk = 0, final_error = 0;
        std::vector<double> relative;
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
      page.body += html_table({"method", "runs", "spatial error (%)", "speed error (unit/s)", "mean jerk (unit/s³)",
                               "max jerk (unit/s³)", "final error (%)"},
                              rows);
      page.row(benchmark_spread_figure(scenario, spread));
    }
    if (study_.tradeoff) {
      page.body += "<h3>Smoothness against accuracy (paper 000 Fig. 7)</h3>\n";
      if (study_.tradeoff->rows()) {
        page.row(benchmark_tradeoff_figures(*study_.tradeoff));
      } else {
        page.row({missing_figure("tradeoff", "No trade-off figure: /benchmark/tradeoff has no rows.")});
      }
    }
  }

  Page index_page() const {
    Page page;
    const ResultsContents& contents = study_.contents;
    page.body += "<h1>motionkit report</h1>\n";
    if (!contents.has_summary) {
      page.body += html_table({"", ""}, {{"results file", study_.path.string()},
                                         {"created", contents.created},
                                         {"software", "motionkit " + contents.software_version},
                                         {"command", contents.command_line},
                                         {"demonstrations", std::to_string(contents.trials.size())}});
      benchmark_section(page);
      return page;
    }
    page.body += html_table({"", ""}, {{"results file", study_.path.string()},
                                       {"created", contents.created},
                                       {"software", "motionkit " + contents.software_version},
                                       {"command", contents.command_line},
                                       {"subjects", std::to_string(study_.subject_order.size())},
                                       {"trials", std::to_string(contents.trials.size())},
                                       {"movements", std::to_string(study_.movements.rows())},
                                       {"failures", std::to_string(study_.failures.rows())}});
    page.body += "<h2>Subjects</h2>\n";
    std::vector<std::vector<std::string>> rows;
    for (const auto& s : study_.subject_order) {
      std::vector<std::string> row = {s};
      for (auto& c : summary_cells(s)) row.push_back(std::move(c));
      rows.push_back(std::move(row));
    }
    std::vector<std::string> header = {"subject"};
    for (auto& h : summary_header()) header.push_back(std::move(h));
    std::string table = html_table(header, rows);
    // Link each subject to its page.
    for (const auto& s : study_.subject_order) {
      const std::string plain = "<tr><td>" + escape_xml(s) + "</td>";
      const size_t at = table.find(plain);
      if (at != std::string::npos) {
        table.replace(at, plain.size(), "<tr><td><a href=\"" + escape_xml(subject_page_name(s)) + "\">" + escape_xml(s) +
                                            "</a></td>");
      }
    }
    page.body += table;
    page.body += "<p class=\"note\">Medians over each subject's movements (T: the minimum-jerk fit's duration; "
                 "invalid fits left out); Fitts: the pooled Shannon fit MT = a + b·ID and the throughput.</p>\n";
    page.body += "<h2>Distributions</h2>\n";
    distributions(page, study_.subject_order, "all-");
    conditions(page, "");
    const std::vector<std::string> subjects = fitts_subjects();
    page.body += "<h2>Fitts' law</h2>\n";
    page.row(fitts_figures(study_, subjects, subjects.size() > kFittsPanelsFrom, "fitts-all"));
    benchmark_section(page);
    if (study_.failures.rows()) {
      const Table& failures = study_.failures;
      page.body += "<h2>Failures</h2>\n";
      std::vector<std::vector<std::string>> f;
      const auto subject = strings_or_empty(failures, "subject"), trial = strings_or_empty(failures, "trial"),
                 stage = strings_or_empty(failures, "stage"), message = strings_or_empty(failures, "message");
      for (size_t i = 0; i < failures.rows() && i < 500; ++i) {
        f.push_back({subject[i], trial[i], stage[i], readable_numbers(message[i])});
      }
      page.body += html_table({"subject", "trial", "stage", "message"}, f);
      if (failures.rows() > 500) {
        page.body += "<p class=\"note\">First 500 of " + std::to_string(failures.rows()) +
                     " failures; motionkit export --table failures lists all.</p>\n";
      }
    }
    return page;
  }

  Page subject_page(const std::string& subject) const {
    Page page;
    const auto& refs = study_.trials_of.at(subject);
    page.body += "<p><a href=\"index.html\">← study overview</a></p>\n<h1>Subject " + escape_xml(subject) + "</h1>\n";
    page.body += html_table(summary_header(), {summary_cells(subject)});
    page.body += "<h2>Distributions</h2>\n";
    distributions(page, {subject}, "subject-");
    conditions(page, subject);
    page.body += "<h2>Fitts' law</h2>\n";
    page.row(fitts_figures(study_, {subject}, false, "fitts"));

    // The trial of the derivative and λ panels.
    std::optional<size_t> chosen;
    for (size_t i = 0; i < refs.size() && !chosen; ++i) {
      if (!chosen_subject_.empty()) {
        if (subject == chosen_subject_ && refs[i].trial == chosen_trial_) chosen = i;
      } else if (has_movements(file_, refs[i])) {
        chosen = i;
      }
    }
    if (chosen) {
      derivative_section(page, refs[*chosen]);
    } else {
      page.body += "<h2>Derivatives and the λ trade-off</h2>\n";
      page.add(missing_figure("derivatives", chosen_subject_.empty()
                                                 ? "No derivative or λ panels: no trial of this subject has a movement."
                                                 : "No derivative or λ panels on this page: --trial " + options_.trial +
                                                       " chose a trial of subject " + chosen_subject_ + "."));
    }

    page.body += "<h2>Trials</h2>\n";
    trial_list(page, subject, refs);
    return page;
  }

  // Trials per collapsible group of the list.
  static constexpr size_t kGroupTrials = 100;
  // px: how far compact_paths may move a packed trial's line points (plus ≤ 0.36 px for the
  // half-pixel grid), under the 1–2 px width of the lines.
  static constexpr double kPackedTolerance = 0.65;

  // Every trial of the subject in a list (trial_list.hpp), in groups of kGroupTrials: the
  // first max_trials with their figures inline and open, the others' figures packed into
  // scripts beside the page and drawn when the trial is opened.
  void trial_list(Page& page, const std::string& subject, const std::vector<TrialRef>& refs) const {
    const size_t inline_trials = std::min(options_.max_trials, refs.size());
    std::vector<TrialRow> rows = trial_rows_.at(subject);
    const std::string page_name = subject_page_name(subject);
    std::string files = chunk_file_name(page_name, 0);
    files.replace(files.rfind("0000"), 4, "NNNN");
    page.body += "<p class=\"note\">" + std::to_string(refs.size()) + (refs.size() == 1 ? " trial" : " trials") +
                 "; open one to see its figures" +
                 (inline_trials < refs.size()
                      ? " (the first " + (inline_trials == 1 ? std::string("is") : std::to_string(inline_trials) + " are") +
                            " open, motionkit report --max-trials N sets how many; the others are drawn when opened, " +
                            "from the files " + files + " beside this page, which needs JavaScript)"
                      : "") +
                 ".</p>\n";

    // The trials are read here (HDF5, one thread) and drawn on a second thread, which turns
    // each read trial into its figures' HTML: kept for the inline ones, packed (compact_paths,
    // chunk_script) for the others, kChunkTrials at a time into page.files, as they come.
    struct Drawn {
      std::string html;  // inline trials, and the notes of trials that cannot be read
      size_t figures = 0;
    };
    std::vector<Drawn> drawn(refs.size());
    std::vector<std::string> packed;  // the current chunk's figures
    size_t chunks = 0;
    auto flush = [&] {
      if (packed.empty()) return;
      std::vector<std::string> chunk;
      chunk.swap(packed);  // emptied even when packing throws
      const std::string name = chunk_file_name(page_name, chunks++);
      page.files.emplace_back(name, chunk_script(name, chunk));
    };
    struct Job {
      size_t trial = 0;                // refs.size(): the end
      std::optional<TrialData> data;   // nullopt: the trial could not be read (its note is in `drawn`)
    };
    std::deque<Job> queue;
    std::mutex mutex;
    std::condition_variable changed;
    std::exception_ptr failure;
    std::thread drawer([&] {
      for (;;) {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return !queue.empty(); });
        auto [i, data] = std::move(queue.front());
        queue.pop_front();
        lock.unlock();
        changed.notify_all();
        // The end marker ends the thread whatever flush() does (nothing else will be queued).
        const bool end = i == refs.size();
        try {
          if (end) {
            flush();
            return;
          }
          Page figures;
          if (data) draw_trial(figures, *data, "t" + std::to_string(i));
          if (i < inline_trials) {
            if (data) drawn[i] = {std::move(figures.body), figures.figures};
          } else {
            packed.push_back(data ? compact_paths(figures.body, kPackedTolerance) : "");  // a slot for every trial
            if (packed.size() == kChunkTrials) flush();
          }
        } catch (...) {
          const std::lock_guard guard(mutex);
          if (!failure) failure = std::current_exception();
        }
        if (end) return;
      }
    });
    std::string unit;
    auto hand_over = [&](size_t i, std::optional<TrialData> data) {
      std::unique_lock lock(mutex);
      changed.wait(lock, [&] { return queue.size() < 8; });  // a few trials read ahead, not the study
      queue.push_back({i, std::move(data)});
      lock.unlock();
      changed.notify_all();
    };
    // The samples of kChunkTrials trials at a time in one call (each call lists the file's
    // trials); a trial not among them is read alone, which names why it cannot be read.
    std::map<std::string, Trial> block;  // trial id → samples, of the trials of the current block
    auto read = [&](size_t i) {
      if (i % kChunkTrials == 0) {
        block.clear();
        const size_t n = std::min(kChunkTrials, refs.size() - i);
        if (refs[i + n - 1].index == refs[i].index + n - 1) {  // consecutive in the file
          for (Trial& trial : file_.trials({}, refs[i].index, n).trials) block[trial.id] = std::move(trial);
        }
      }
      const auto found = block.find(refs[i].trial);
      if (found == block.end()) return read_trial_data(file_, refs[i], &truth_);
      TrialData data = trial_data(file_, refs[i], std::move(found->second), &truth_);
      block.erase(found);
      return data;
    };
    try {
      for (size_t i = 0; i < refs.size(); ++i) {
        try {
          TrialData data = read(i);
          const auto& t = data.trial.t;
          if (t.size() > 0) rows[i].duration = t(t.size() - 1) - t(0);
          if (unit.empty()) unit = data.trial.unit;
          hand_over(i, std::move(data));
        } catch (const InputError& e) {
          Page note;
          note.add(missing_figure("t" + std::to_string(i), std::string("Not drawn: ") + e.what()));
          {
            const std::lock_guard guard(mutex);
            drawn[i] = {note.body, 0};
          }
          hand_over(i, std::nullopt);
        }
      }
    } catch (...) {
      hand_over(refs.size(), std::nullopt);
      drawer.join();
      throw;
    }
    hand_over(refs.size(), std::nullopt);
    drawer.join();
    if (failure) std::rethrow_exception(failure);

    std::string list;
    for (size_t i = 0; i < refs.size(); ++i) {
      if (refs.size() > kGroupTrials && i % kGroupTrials == 0) {
        if (i) list += "</details>\n";
        const size_t last = std::min(refs.size(), i + kGroupTrials);
        list += std::string("<details class=\"trial-group\"") + (i == 0 ? " open" : "") + "><summary>Trials " +
                std::to_string(i + 1) + "–" + std::to_string(last) + "</summary>\n";
      }
      const std::string id = "t" + std::to_string(i);
      if (i < inline_trials) {
        list += trial_details(i + 1, rows[i], id, drawn[i].html, "", 0);
        page.figures += drawn[i].figures;
      } else if (!drawn[i].html.empty()) {  // not read: the note in the list
        list += trial_details(i + 1, rows[i], id, drawn[i].html, "", 0);
      } else {
        const size_t k = i - inline_trials;
        list += trial_details(i + 1, rows[i], id, "", chunk_file_name(page_name, k / kChunkTrials), k % kChunkTrials);
        ++page.deferred_trials;
      }
    }
    if (refs.size() > kGroupTrials) list += "</details>\n";
    page.body += "<div class=\"trial-list\">\n" + trial_list_header(unit.empty() ? "unit" : unit) + list + "</div>\n";
    if (inline_trials < refs.size()) page.body += trial_list_script();
  }

  // One read trial's figures into `page` (no file is read: safe on the drawing thread).
  static void draw_trial(Page& page, const TrialData& data, const std::string& id) {
    const std::vector<Figure> figures = trial_figures(data, id);
    if (figures.size() == 1 && !figures.front().drawn()) {  // nothing to draw: the reason alone
      page.add(figures.front());
      return;
    }
    page.row(figures);
  }

  void derivative_section(Page& page, const TrialRef& ref) const {
    page.body += "<h2>Derivatives and the λ trade-off: trial " + escape_xml(ref.trial) + "</h2>\n";
    DerivativeData data;
    try {
      data = derivative_data(read_trial_data(file_, ref, &truth_), options_.lambda_points);
    } catch (const InputError& e) {
      page.add(missing_figure("derivatives", std::string("No derivative or λ panels: ") + e.what() + "."));
      return;
    }
    page.row(derivative_figures(data));
  }
};

}  // namespace

ReportSummary write_report(const std::filesystem::path& results, const std::filesystem::path& directory,
                           const ReportOptions& options) {
  options.validate();
  const OutputLock claimed(directory);
  check_output_path(directory, {results}, options.force, "report", OutputKind::directory);
  const Reporter reporter(results, options);
  OutputDirectory output(directory, "report");
  ReportSummary summary = reporter.write(output);
  output.commit();
  return summary;
}

}  // namespace motionkit::report
