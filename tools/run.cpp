// motionkit run: the whole job. Every trial: import → denoise (JA auto) → segment → fits
// (minimum jerk, MACC, submovements) → invariants; then Fitts per subject where the trial sheet
// gives target widths; then the /summary tables (movements, subjects, failures). A trial that
// fails a stage keeps the stages before it and is listed in /summary/failures.

#include <algorithm>
#include <cmath>
#include <limits>
#include <iostream>
#include <map>

#include "cli.hpp"
#include "motionkit/fitts/fitts.hpp"
#include "stages.hpp"
#include "summary.hpp"

namespace motionkit::cli {

namespace {

struct RunTrial {
  Analysed analysed;
  bool smoothed = false, segmented = false, complete = false;
  std::string failed_stage, message;
};

RunTrial run_trial(const Trial& trial, const std::filesystem::path& input, const SmoothingOptions& smoothing,
                   const po::variables_map& vm, const InvariantOptions& invariants, const FitOptions& fits) {
  RunTrial r;
  Prepared& p = r.analysed.prepared;
  std::string stage = "denoise";
  try {
    p = prepare(trial, input, smoothing, vm, false, false);
    r.smoothed = true;
    stage = "segment";
    p.segmented = segment(p.kinematics, segmentation_from(vm, trial));
    p.movements = p.segmented->movements;
    r.segmented = true;
    stage = "fit";
    analyse_prepared(r.analysed, trial, smoothing, invariants, fits);
    r.complete = true;
  } catch (const InputError& e) {
    r.failed_stage = stage;
    r.message = e.what();
  }
  return r;
}

std::string text(const MetaValue& v) {
  if (const auto* s = std::get_if<std::string>(&v)) return *s;
  return format_number(std::get<double>(v));
}

// Row i of `table` without its index and message columns, under `prefix`.
void take(RowSet::Row& row, std::vector<std::string>& order, const Table& table, size_t i, const std::string& prefix) {
  Table kept;
  for (size_t c = 0; c < table.names.size(); ++c) {
    const std::string& name = table.names[c];
    if (name == "index" || name == "message") continue;
    kept.names.push_back(name);
    kept.columns.push_back(table.columns[c]);
  }
  RowSet::take(row, order, kept, i, prefix);
}

}  // namespace

int run_run(const std::vector<std::string>& args) {
  const Command& command = command_named("run");
  po::options_description own = fitts_flags();
  own.add(fit_flags());
  own.add(invariant_flags());
  const po::options_description options =
      analysis_options("Run options", "trial sheet (target_width etc. for Fitts; start_t/stop_t)", false, own);
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const std::string mt = fitts_mt_from(vm);
  const SmoothingOptions smoothing = analysis_smoothing(vm);
  const InvariantOptions invariants = invariant_options_from(vm);
  FitOptions fits = fit_options_from(vm);
  const unsigned threads = fits.threads;
  fits.threads = 1;
  Batch batch(command, args, vm);
  RowSet movements, failures;
  std::map<std::string, std::vector<FittsMovement>> fitts_movements;
  std::map<std::string, std::pair<int, int>> trial_counts;  // subject → (trials, failed)
  std::map<std::string, std::vector<size_t>> subject_rows;  // subject → its rows of /summary/movements
  batch.for_each_trial<RunTrial>(
      threads,
      [&](const Trial& trial, const std::filesystem::path& input) {
        return run_trial(trial, input, smoothing, vm, invariants, fits);
      },
      [&](const Trial& trial, RunTrial& r) {
        ResultsWriter& w = batch.writer();
        w.write_trial(trial);
        if (r.complete) {
          write_analysed(w, trial, r.analysed, vm["series"].as<bool>());
        } else if (r.smoothed) {
          write_prepared(w, trial, r.analysed.prepared, r.segmented);
        }
        auto& counts = trial_counts[trial.subject];
        ++counts.first;
        if (!r.complete) {
          ++counts.second;
          failures.add({{"subject", trial.subject}, {"trial", trial.id}, {"stage", r.failed_stage}, {"message", r.message}},
                       {"subject", "trial", "stage", "message"});
          batch.mark_failed(trial.label() + ": " + r.failed_stage + ": " + r.message);
          return;
        }
        const Analysed& a = r.analysed;
        const int dims = static_cast<int>(trial.dims());
        const Table m = movements_table(a.prepared.movements), mj = minimum_jerk_table(a.fits.minjerk, dims),
                    mc = macc_table(a.fits.macc), inv = invariants_table(a.invariants);
        for (size_t i = 0; i < a.prepared.movements.size(); ++i) {
          RowSet::Row row{{"subject", trial.subject}, {"trial", trial.id}, {"movement", static_cast<double>(i)}};
          std::vector<std::string> order = {"subject", "trial", "movement"};
          take(row, order, m, i, "");
          take(row, order, mj, i, "minjerk_");
          if (!a.fits.macc.empty()) take(row, order, mc, i, "macc_");
          if (!a.fits.submovements.empty()) {
            row["submovements_K"] = static_cast<double>(a.fits.submovements[i].parts.size());
            order.push_back("submovements_K");
          }
          take(row, order, inv, i, "inv_");
          for (const auto& [key, value] : trial.metadata) {
            row["meta_" + key] = value;
            order.push_back("meta_" + key);
          }
          subject_rows[trial.subject].push_back(movements.size());
          movements.add(row, order);
        }
        if (trial.metadata.count("target_width")) {
          try {
            // The Fitts stage of one trial: its main movement (as motionkit fitts takes it).
            const auto fm = fitts_main_movement(trial, a, mt);
            if (fm) fitts_movements[trial.subject].push_back(*fm);
          } catch (const InputError& e) {
            ++counts.second;
            failures.add({{"subject", trial.subject}, {"trial", trial.id}, {"stage", std::string("fitts")},
                          {"message", std::string(e.what())}},
                         {"subject", "trial", "stage", "message"});
            batch.mark_failed(trial.label() + ": fitts: " + e.what());
          }
        }
      });
  // The batch's own failures: files or trials that could not be read or written (stage import).
  for (const auto& message : batch.tally().messages) {
    failures.add({{"subject", std::string()}, {"trial", std::string()}, {"stage", std::string("import")}, {"message", message}},
                 {"subject", "trial", "stage", "message"});
  }
  // Per subject: counts, medians of the numeric movement columns, Fitts results.
  RowSet subjects;
  const Table all = movements.table({"subject", "trial", "movement"}, {"subject", "trial"});
  for (const auto& [subject, counts] : trial_counts) {
    RowSet::Row row{{"subject", subject}, {"trials", static_cast<double>(counts.first)},
                    {"failed_trials", static_cast<double>(counts.second)}};
    std::vector<std::string> order = {"subject", "trials", "failed_trials", "movements"};
    const std::vector<size_t>& mine = subject_rows[subject];
    row["movements"] = static_cast<double>(mine.size());
    for (size_t c = 0; c < all.names.size(); ++c) {
      const auto* values = std::get_if<std::vector<double>>(&all.columns[c]);
      if (!values || all.names[c] == "movement" || all.names[c].rfind("meta_", 0) == 0) continue;
      std::vector<double> v;
      for (size_t i : mine) {
        if (std::isfinite((*values)[i])) v.push_back((*values)[i]);
      }
      double median = std::numeric_limits<double>::quiet_NaN();
      if (!v.empty()) {
        std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
        median = v[v.size() / 2];
      }
      row["median_" + all.names[c]] = median;
      order.push_back("median_" + all.names[c]);
    }
    const auto f = fitts_movements.find(subject);
    if (f != fitts_movements.end()) {
      try {
        const FittsResult r = write_fitts(batch.writer(), subject, f->second, mt);
        for (const auto& fit : r.fits) {
          if (fit.model != "shannon" && fit.model != "fitts" && fit.model != "sqrt") continue;
          for (const auto& [name, value] : {std::pair<std::string, double>{"a", fit.a}, {"b", fit.b}, {"r2", fit.r2}}) {
            row["fitts_" + fit.model + "_" + name] = value;
            order.push_back("fitts_" + fit.model + "_" + name);
          }
        }
        row["fitts_We"] = r.We;
        row["fitts_throughput"] = r.throughput;
        order.push_back("fitts_We");
        order.push_back("fitts_throughput");
      } catch (const InputError& e) {
        std::cerr << "warning: subject " << subject << ": no Fitts statistics: " << e.what() << "\n";
      }
    }
    subjects.add(row, order);
  }
  ResultsWriter& w = batch.writer();
  w.write_table("summary/movements", all);
  w.write_table("summary/subjects", subjects.table({"subject", "trials", "failed_trials", "movements"}, {"subject"}));
  w.write_table("summary/failures",
                failures.table({"subject", "trial", "stage", "message"}, {"subject", "trial", "stage", "message"}));
  const int code = batch.finish("analysed");
  std::cout << "summary: " << movements.size() << " movements, " << subjects.size() << " subjects, " << failures.size()
            << " failures (/summary/movements, /summary/subjects, /summary/failures)\n";
  return code;
}

}  // namespace motionkit::cli
