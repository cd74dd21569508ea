// motionkit run: the whole job. Every trial: import → denoise (JA auto) → segment → fits
// (minimum jerk, MACC, submovements) → invariants; then Fitts per subject where the trial sheet
// gives target widths; then the /summary tables (movements, subjects, failures). A trial that
// fails a stage keeps the stages before it and is listed in /summary/failures.
//
// Trials are written to part files of --part-size trials in <output>.parts/ (each renamed
// into place when complete, then its trials copied into the output's temporary while later
// trials are computed); the summary tables are assembled from the parts at the end, then the
// parts are removed. An interrupted run (SIGINT, SIGTERM, a kill) leaves complete parts,
// and --resume computes only the missing ones.

#include <signal.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <thread>

#include "cli.hpp"
#include "motionkit/fitts/fitts.hpp"
#include "motionkit/io/reader.hpp"
#include "mpi.hpp"
#include "stages.hpp"
#include "summary.hpp"

namespace motionkit::cli {

namespace {

struct RunTrial {
  bool skipped = false;  // in a part a resumed run already has
  Analysed analysed;
  bool smoothed = false, segmented = false, complete = false;
  std::string failed_stage, message;
};

RunTrial run_trial(const Trial& trial, const std::filesystem::path& input, PipelineOptions options,
                   const po::variables_map& vm) {
  RunTrial r;
  std::string stage = "denoise";
  try {
    prepare(r.analysed, trial, input, options, vm, false, false);
    r.smoothed = true;
    stage = "segment";
    segment_trial(r.analysed, trial, options, vm);
    r.segmented = true;
    stage = "fit";
    analyse_prepared(r.analysed, trial, std::move(options));
    r.complete = true;
  } catch (const InputError& e) {
    r.failed_stage = stage;
    r.message = e.what();
  }
  return r;
}

// Row i of `table` without its index and message columns, under `prefix`. In a fit table, a
// row that is not `valid` keeps only its validity columns: its estimates are NaN, so no
// median, regression or figure downstream takes them.
void take(RowSet::Row& row, std::vector<std::string>& order, const Table& table, size_t i, const std::string& prefix) {
  Table kept;
  bool invalid = false;
  for (size_t c = 0; c < table.names.size(); ++c) {
    if (table.names[c] != "valid") continue;
    if (const auto* v = std::get_if<std::vector<int64_t>>(&table.columns[c])) invalid = (*v)[i] == 0;
  }
  for (size_t c = 0; c < table.names.size(); ++c) {
    const std::string& name = table.names[c];
    if (name == "index" || name == "message") continue;
    kept.names.push_back(name);
    kept.columns.push_back(table.columns[c]);
    const bool keeps = name == "valid" || name == "reason" || name == "converged" || name == "iterations" ||
                       name == "samples" || name == "better_model";
    if (!invalid || keeps) continue;
    Table::Column& column = kept.columns.back();
    if (const auto* flags = std::get_if<std::vector<int64_t>>(&column)) {  // e.g. outlier: as numbers, to hold NaN
      column = std::vector<double>(flags->begin(), flags->end());
    }
    if (auto* v = std::get_if<std::vector<double>>(&column)) (*v)[i] = std::numeric_limits<double>::quiet_NaN();
  }
  RowSet::take(row, order, kept, i, prefix);
}

volatile std::sig_atomic_t interrupted = 0;

extern "C" void on_interrupt(int signal) {
  interrupted = 1;
  std::signal(signal, SIG_DFL);  // a second signal ends the process at once
}

struct Interrupted {};

std::filesystem::path parts_directory(const std::filesystem::path& output) {
  std::filesystem::path p = output;
  p += ".parts";
  return p;
}

std::filesystem::path part_path(const std::filesystem::path& dir, size_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "part-%06zu.h5", index);
  return dir / name;
}

// FNV-1a (64 bits) of a file's bytes, as 16 hex digits ("unreadable" when it cannot be read).
std::string content_hash(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return "unreadable";
  uint64_t h = 14695981039346656037ull;
  char buffer[1 << 16];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) h = (h ^ static_cast<unsigned char>(buffer[i])) * 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

// What a resumed run must share with the interrupted one, one line each: the effective
// options, each input's size and modification time, and the trial sheet's size and content
// hash (a sheet is small, and an edit that keeps its size and time must still count).
std::vector<std::string> manifest_lines(const po::variables_map& vm, const std::vector<std::filesystem::path>& inputs) {
  std::vector<std::string> lines = {"config " + config_json(vm, {"force"}).dump()};
  for (const auto& input : inputs) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(input, ec);
    const auto time = std::filesystem::last_write_time(input, ec).time_since_epoch().count();
    lines.push_back("input " + input.string() + " " + std::to_string(ec ? 0 : size) + " " + std::to_string(time));
  }
  if (vm.count("trials")) {
    const std::filesystem::path sheet = vm["trials"].as<std::string>();
    std::error_code ec;
    const auto size = std::filesystem::file_size(sheet, ec);
    lines.push_back("sheet " + sheet.string() + " " + std::to_string(ec ? 0 : size) + " " + content_hash(sheet));
  }
  return lines;
}

// The complete part files in `dir` (renamed into place), by index.
std::map<size_t, std::filesystem::path> complete_parts(const std::filesystem::path& dir) {
  std::map<size_t, std::filesystem::path> parts;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    size_t index = 0;
    if (std::sscanf(entry.path().filename().string().c_str(), "part-%zu.h5", &index) == 1 &&
        part_path(dir, index) == entry.path()) {
      parts[index] = entry.path();
    }
  }
  return parts;
}

std::vector<std::string> read_lines(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Whether `name` is a file a run writes in <output>.parts/: the manifest, a part, or the
// temporary of either.
bool is_parts_file(const std::string& name) {
  const std::string base = name.substr(0, name.find(".tmp-"));
  size_t index = 0;
  char rest = 0;
  return base == "run.manifest" ||
         (std::sscanf(base.c_str(), "part-%zu.h5%c", &index, &rest) == 1 && base == part_path("", index).string());
}

// Removes what a run wrote in <output>.parts/ and the directory itself; anything else in it is
// kept, with the directory (returns false then).
bool remove_parts(const std::filesystem::path& dir) {
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (is_parts_file(entry.path().filename().string()) && entry.is_regular_file(ec)) std::filesystem::remove(entry.path(), ec);
  }
  return std::filesystem::remove(dir, ec) && !ec;
}

// Prepares <output>.parts/: --resume checks that its parts come from the same options and
// inputs, drops the temporaries of processes that are gone and returns the indices of the
// complete parts; a fresh run starts it anew, and with `force` first removes an interrupted
// run's parts (never files a run did not write). Throws InputError when there is nothing to
// resume, the run differs, or an interrupted run's parts would be lost without `force`.
std::set<size_t> prepare_parts(const std::filesystem::path& dir, const std::vector<std::string>& manifest, bool resume,
                               bool force) {
  const std::filesystem::path manifest_path = dir / "run.manifest";
  std::set<size_t> done;
  if (resume) {
    if (!std::filesystem::exists(manifest_path)) {
      throw InputError(dir.string() + ": no interrupted run to resume (run without --resume)");
    }
    const auto old = read_lines(manifest_path);
    for (size_t i = 0; i < std::max(old.size(), manifest.size()); ++i) {
      const std::string was = i < old.size() ? old[i] : "(nothing)", now = i < manifest.size() ? manifest[i] : "(nothing)";
      if (was != now) {
        throw InputError(dir.string() + ": the interrupted run had other options or inputs (was '" + was.substr(0, 200) +
                         "', now '" + now.substr(0, 200) + "'); rerun without --resume to start over");
      }
    }
    // An output left half-assembled by a killed run, and its unfinished parts.
    remove_stale_temporaries(dir.parent_path() / dir.stem());
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      const size_t temp = name.find(".tmp-");
      if (temp != std::string::npos && is_parts_file(name)) remove_stale_temporaries(dir / name.substr(0, temp));
    }
    for (const auto& [index, path] : complete_parts(dir)) done.insert(index);
    return done;
  }
  if (std::filesystem::exists(dir) && !std::filesystem::exists(manifest_path)) {
    // A run killed before its manifest was in place leaves at most the manifest's temporary
    // (parts are written only after the manifest).
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().filename().string().rfind("run.manifest.tmp-", 0) != 0) {
        throw InputError(dir.string() + " exists and is not a motionkit run's parts directory; move it away");
      }
    }
    if (!remove_parts(dir)) throw IoError(dir.string() + ": cannot remove a killed run's empty parts directory");
  }
  if (std::filesystem::exists(dir)) {
    if (!force) {
      throw InputError(dir.string() + ": holds an interrupted run (" + std::to_string(complete_parts(dir).size()) +
                       " complete parts); pass --resume to finish it, or --force to discard it and start over");
    }
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (!is_parts_file(entry.path().filename().string())) {
        throw InputError(dir.string() + ": holds '" + entry.path().filename().string() +
                         "', which motionkit run did not write; move it away");
      }
    }
    if (!remove_parts(dir)) throw IoError(dir.string() + ": cannot remove the interrupted run's parts");
  }
  std::filesystem::create_directories(dir);
  try {
    OutputFile file(manifest_path, "run");
    for (const auto& line : manifest) file.stream() << line << "\n";
    file.commit();
  } catch (const IoError&) {
    remove_parts(dir);
    throw;
  }
  return done;
}

// The columns of a part's Fitts movements (FittsMovement and its subject).
const std::vector<std::string> kFittsColumns = {
    "subject", "trial",    "MT",       "A",        "A_nominal", "W",     "condition", "group", "endpoint",
    "hit",     "start_x",  "start_y",  "start_z",  "target_x",  "target_y", "target_z", "end_x", "end_y",
    "end_z",   "A2",       "A3",       "D3"};
const std::vector<std::string> kFittsText = {"subject", "trial", "condition", "group", "endpoint"};

// The columns of /summary/trials: what the data quality step and the smoother did to each
// trial (docs/hdf5-schema.md).
const std::vector<std::string> kTrialColumns = {"subject",  "trial",     "failed",      "samples",  "missing",
                                                "invalid",  "held",      "spikes",      "jumps",    "events",
                                                "bridged",  "unsupported", "segments",  "movements", "lambda",
                                                "noise_sd"};

const std::vector<std::string> kFailureColumns = {"subject", "trial", "stage", "message"};

// Where a part file keeps the summary rows of its trials in part `index` of the run
// (sequence / part size): one RowLog per such part.
std::string part_rows_name(size_t index) {
  char name[48];
  std::snprintf(name, sizeof name, "part/rows/part-%06zu", index);
  return name;
}

// The part being written: its trials through a ResultsWriter, and the rows the summary needs
// (movements, failures, trials, Fitts movements) recorded in a RowLog per part of the run its
// trials are in (one for a run; a shard's part holds trials of several), kept as part/rows/.
struct Part {
  size_t index;
  std::filesystem::path path;
  ResultsWriter writer;
  std::map<size_t, RowLog> rows;  // part of the run → its rows
  Part(const std::filesystem::path& file, size_t i, const ResultsHeader& header)
      : index(i), path(file), writer(file, header) {}
  void commit() {
    for (const auto& [run_part, log] : rows) writer.write_bytes(part_rows_name(run_part), log.bytes());
    writer.commit();
  }
};

// The summary tables of one part (its trials' rows, in sequence order).
struct PartTables {
  Table movements, failures, trials, fitts;
};

// The tables of the RowSets the records' add calls give, as a part of a single run has them.
PartTables replay(const std::vector<RowLog::Record>& records) {
  RowSet movements, failures, trials, fitts;
  RowSet* sets[] = {&movements, &failures, &trials, &fitts};
  for (const auto& r : records) sets[static_cast<size_t>(r.table)]->add(r.row, r.order);
  return {movements.table({"subject", "trial", "movement"}, {"subject", "trial"}), failures.table(kFailureColumns, kFailureColumns),
          trials.table(kTrialColumns, {"subject", "trial"}), fitts.table(kFittsColumns, kFittsText)};
}

RowSet::Row failure_row(const std::string& subject, const std::string& trial, const std::string& stage, const std::string& message) {
  return {{"subject", subject}, {"trial", trial}, {"stage", stage}, {"message", message}};
}

void add_failure(RowSet& failures, const std::string& subject, const std::string& trial, const std::string& stage,
                 const std::string& message) {
  failures.add(failure_row(subject, trial, stage, message), kFailureColumns);
}

// A trial's row of /summary/trials (`failed`: 1 when a stage failed).
RowSet::Row trial_row(const Trial& trial, const RunTrial& r, bool failed) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RowSet::Row row{{"subject", trial.subject}, {"trial", trial.id}, {"failed", failed ? 1.0 : 0.0},
                  {"samples", static_cast<double>(trial.samples())}};
  const PipelineResult& p = r.analysed.result;
  const auto number = [](auto v) { return static_cast<double>(v); };
  if (p.checked) {
    const QualityReport& q = p.checked->report;
    row["missing"] = number(q.missing);
    row["invalid"] = number(q.invalid);
    row["held"] = number(q.held);
    row["spikes"] = number(q.spikes);
    row["jumps"] = number(q.jumps);
    row["events"] = number(q.events);
  }
  if (p.smoothed) {
    const SmoothingSummary& s = p.smoothed->summary;
    row["bridged"] = number(s.gaps);
    row["unsupported"] = number(s.unsupported);
    row["segments"] = number(s.segments);
    row["lambda"] = s.method == "ja" ? s.lambda[0] : nan;
    row["noise_sd"] = s.noise_sd;
  }
  row["movements"] = r.segmented ? number(p.movements.size()) : nan;
  return row;
}

// The summary rows of one written trial (number `sequence`) go to `log`.
void summarise_trial(RowLog& log, Batch& batch, const Trial& trial, const RunTrial& r,
                     const FittsSettings& fitts_settings, size_t sequence) {
  if (!r.complete) {
    log.add(SummaryTable::trials, sequence, trial_row(trial, r, true), kTrialColumns);
    log.add(SummaryTable::failures, sequence, failure_row(trial.subject, trial.id, r.failed_stage, r.message), kFailureColumns);
    batch.mark_failed(trial.label() + ": " + r.failed_stage + ": " + r.message);
    return;
  }
  const Analysed& a = r.analysed;
  const int dims = static_cast<int>(trial.dims());
  const PipelineResult& p = a.result;
  const Table m = movements_table(p.movements), mj = minimum_jerk_table(p.fits.minjerk, dims),
              mc = macc_table(p.fits.macc), inv = invariants_table(p.invariants);
  for (size_t i = 0; i < p.movements.size(); ++i) {
    RowSet::Row row{{"subject", trial.subject}, {"trial", trial.id}, {"movement", static_cast<double>(i)}};
    std::vector<std::string> order = {"subject", "trial", "movement"};
    take(row, order, m, i, "");
    take(row, order, mj, i, "minjerk_");
    if (!p.fits.macc.empty()) take(row, order, mc, i, "macc_");
    if (!p.fits.submovements.empty()) {
      const SubmovementFit& sub = p.fits.submovements[i];
      row["submovements_K"] = sub.valid ? static_cast<double>(sub.parts.size()) : std::numeric_limits<double>::quiet_NaN();
      row["submovements_valid"] = sub.valid ? 1.0 : 0.0;
      order.push_back("submovements_K");
      order.push_back("submovements_valid");
    }
    take(row, order, inv, i, "inv_");
    for (const auto& [key, value] : trial.metadata) {
      row["meta_" + key] = value;
      order.push_back("meta_" + key);
    }
    log.add(SummaryTable::movements, sequence, row, order);
  }
  bool fitts_failed = false;
  if (trial.metadata.count("target_width")) {
    try {
      // The Fitts stage of one trial: its main movement (as motionkit fitts takes it).
      if (const auto fm = fitts_movement(trial, a.result, fitts_settings)) {
        RowSet::Row row{{"subject", trial.subject}, {"trial", fm->trial},       {"MT", fm->MT},
                        {"A", fm->A},               {"A_nominal", fm->A_nominal}, {"W", fm->W},
                        {"condition", fm->condition}, {"group", fm->group},     {"endpoint", fm->endpoint},
                        {"hit", static_cast<double>(fm->hit)}, {"A2", fm->A2}, {"A3", fm->A3},
                        {"D3", fm->D3}};
        const char* axes[] = {"_x", "_y", "_z"};
        for (size_t k = 0; k < fm->target.size(); ++k) {
          row[std::string("start") + axes[k]] = fm->start[k];
          row[std::string("target") + axes[k]] = fm->target[k];
          row[std::string("end") + axes[k]] = fm->end[k];
        }
        log.add(SummaryTable::fitts, sequence, row, kFittsColumns);
      }
    } catch (const InputError& e) {
      fitts_failed = true;
      log.add(SummaryTable::failures, sequence, failure_row(trial.subject, trial.id, "fitts", e.what()), kFailureColumns);
      batch.mark_failed(trial.label() + ": fitts: " + e.what());
    }
  }
  log.add(SummaryTable::trials, sequence, trial_row(trial, r, fitts_failed), kTrialColumns);
}

double median(std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Builds the output from the parts: trials, /summary/movements and /summary/failures streamed
// part by part, then per subject the counts, the medians (one column read back at a time)
// and the Fitts statistics.
struct Assembled {
  size_t movements = 0, subjects = 0, failures = 0;
};

// The summary of the parts `indices` (in order), their tables from `tables_of`; the trials
// are in the output already. `messages`: the batch's own failures (files or trials that could
// not be read or written), as /summary/failures rows of stage import.
Assembled assemble(ResultsWriter& w, Batch* batch, const std::vector<size_t>& indices,
                   const std::function<PartTables(size_t)>& tables_of, const std::vector<std::string>& messages,
                   const FittsSettings& fitts_settings) {
  // Two passes over the parts: the tables' layout (columns, string widths) and the Fitts
  // movements first, then the rows.
  TableLayout movements, failures, trials;
  std::map<std::string, std::vector<FittsMovement>> fitts_movements;
  for (const size_t index : indices) {
    const PartTables part = tables_of(index);
    movements.add(part.movements);
    failures.add(part.failures);
    trials.add(part.trials);
    const Table& fitts = part.fitts;
    const auto &subject = fitts.strings("subject"), &trial = fitts.strings("trial"),
               &condition = fitts.strings("condition"), &group = fitts.strings("group"),
               &endpoint = fitts.strings("endpoint");
    const auto MT = fitts.numbers("MT"), A = fitts.numbers("A"), A_nominal = fitts.numbers("A_nominal"),
               W = fitts.numbers("W"), hit = fitts.numbers("hit"), A2 = fitts.numbers("A2"), A3 = fitts.numbers("A3"),
               D3 = fitts.numbers("D3");
    std::vector<std::vector<double>> start, target, end;
    for (const char* axis : {"_x", "_y", "_z"}) {
      start.push_back(fitts.numbers(std::string("start") + axis));
      target.push_back(fitts.numbers(std::string("target") + axis));
      end.push_back(fitts.numbers(std::string("end") + axis));
    }
    for (size_t i = 0; i < fitts.rows(); ++i) {
      FittsMovement fm;
      fm.trial = trial[i];
      fm.MT = MT[i];
      fm.A = A[i];
      fm.A_nominal = A_nominal[i];
      fm.W = W[i];
      fm.condition = condition[i];
      fm.group = group[i];
      fm.endpoint = endpoint[i];
      fm.hit = static_cast<int>(hit[i]);
      for (size_t k = 0; k < 3 && std::isfinite(target[k][i]); ++k) {
        fm.start.push_back(start[k][i]);
        fm.target.push_back(target[k][i]);
        fm.end.push_back(end[k][i]);
      }
      fm.A2 = A2[i];
      fm.A3 = A3[i];
      fm.D3 = D3[i];
      fitts_movements[subject[i]].push_back(fm);
    }
  }
  // Per subject the Fitts statistics; a subject without them is a failure of stage fitts.
  std::map<std::string, FittsResult> fitts_results;
  RowSet other_failures;
  for (const auto& [subject, list] : fitts_movements) {
    try {
      fitts_results[subject] = fitts_statistics(list, fitts_settings.statistics);
    } catch (const InputError& e) {
      add_failure(other_failures, subject, "", "fitts", std::string("no Fitts statistics: ") + e.what());
      if (batch) batch->fail_other("subject " + subject + ": no Fitts statistics: " + e.what());
      else std::cerr << "error: subject " << subject << ": no Fitts statistics: " << e.what() << "\n";
    }
  }
  // The batch's own failures: files or trials that could not be read or written (stage import).
  for (const auto& message : messages) add_failure(other_failures, "", "", "import", message);
  const Table other_table =
      other_failures.table({"subject", "trial", "stage", "message"}, {"subject", "trial", "stage", "message"});
  failures.add(other_table);
  w.append_table("summary/movements", movements, Table());
  w.append_table("summary/failures", failures, Table());
  w.append_table("summary/trials", trials, Table());
  Assembled out;
  out.failures = other_table.rows();
  std::map<std::string, std::pair<int, int>> trial_counts;  // subject → (trials, failed)
  for (const size_t index : indices) {
    const PartTables part = tables_of(index);
    const Table& m = part.movements;
    out.movements += m.rows();
    w.append_table("summary/movements", movements, m);
    const Table& f = part.failures;
    out.failures += f.rows();
    w.append_table("summary/failures", failures, f);
    const Table& t = part.trials;
    w.append_table("summary/trials", trials, t);
    const auto& subjects = t.strings("subject");
    const auto failed = t.numbers("failed");
    for (size_t i = 0; i < subjects.size(); ++i) {
      ++trial_counts[subjects[i]].first;
      trial_counts[subjects[i]].second += failed[i] != 0.0;
    }
  }
  w.append_table("summary/failures", failures, other_table);

  // Per subject: counts, medians of the numeric movement columns, Fitts results.
  const ResultsReader written = w.reader();
  const Table subject_column = *written.table("summary/movements", {"subject"});
  const auto& subject_of_row = subject_column.strings("subject");
  std::map<std::string, std::vector<size_t>> subject_rows;
  for (size_t i = 0; i < subject_of_row.size(); ++i) subject_rows[subject_of_row[i]].push_back(i);
  std::map<std::string, RowSet::Row> rows_of;
  std::map<std::string, std::vector<std::string>> order_of;
  for (const auto& [subject, counts] : trial_counts) {
    rows_of[subject] = {{"subject", subject}, {"trials", static_cast<double>(counts.first)},
                        {"failed_trials", static_cast<double>(counts.second)},
                        {"movements", static_cast<double>(subject_rows[subject].size())}};
    order_of[subject] = {"subject", "trials", "failed_trials", "movements"};
  }
  // The numeric columns, 16 per read (each read converts the whole table: 16 at a time keeps
  // memory at 16 columns and the reads few).
  std::vector<std::string> numeric;
  for (size_t c = 0; c < movements.names.size(); ++c) {
    const std::string& name = movements.names[c];
    if (movements.kinds[c] == TableLayout::Kind::text || name == "movement" || name.rfind("meta_", 0) == 0) continue;
    numeric.push_back(name);
  }
  for (size_t begin = 0; begin < numeric.size(); begin += 16) {
    const std::vector<std::string> batch_names(numeric.begin() + static_cast<long>(begin),
                                               numeric.begin() + static_cast<long>(std::min(begin + 16, numeric.size())));
    const Table columns = *written.table("summary/movements", batch_names);
    for (size_t c = 0; c < columns.names.size(); ++c) {
      const std::string& name = columns.names[c];
      const auto* values = std::get_if<std::vector<double>>(&columns.columns[c]);
      if (!values) continue;
      for (const auto& [subject, counts] : trial_counts) {
        std::vector<double> v;
        for (size_t i : subject_rows[subject]) {
          if (std::isfinite((*values)[i])) v.push_back((*values)[i]);
        }
        if (name.size() > 6 && name.compare(name.size() - 6, 6, "_valid") == 0) {
          // invalid_<model>_fits: the movements whose <model> fit is not valid.
          double invalid = 0;
          for (size_t i : subject_rows[subject]) invalid += (*values)[i] == 0.0;
          const std::string key = "invalid_" + name.substr(0, name.size() - 6) + "_fits";
          rows_of[subject][key] = invalid;
          order_of[subject].push_back(key);
          continue;
        }
        rows_of[subject]["median_" + name] = median(v);
        order_of[subject].push_back("median_" + name);
      }
    }
  }
  RowSet subjects;
  Table fitts_summary, conditions_summary;
  for (const auto& [subject, counts] : trial_counts) {
    RowSet::Row& row = rows_of[subject];
    std::vector<std::string>& order = order_of[subject];
    const auto f = fitts_results.find(subject);
    if (f != fitts_results.end()) {
      write_fitts(w, subject, f->second, fitts_settings, fitts_summary, conditions_summary);
      add_fitts_columns(row, order, f->second);
    }
    subjects.add(row, order);
  }
  w.write_table("summary/subjects", subjects.table({"subject", "trials", "failed_trials", "movements"}, {"subject"}));
  write_fitts_summary(w, fitts_summary, conditions_summary);
  out.subjects = subjects.size();
  return out;
}

// A run's share (--shard K/N): which trials, by sequence number, this process computes.
struct Shard {
  size_t index = 0, count = 0;        // K (1-based) of N
  std::string run;                    // the identity of the whole run (run_identity)
  std::vector<Batch::Listed> listed;  // every trial of the run, in sequence order
  std::vector<std::uint32_t> owner;   // by sequence: the shard (1-based) that computes it
  // By sequence, for the shard's trials: its part file (the shard's trials in blocks of the
  // part size, so that a shard writes as few parts as a run of its trials would).
  std::vector<std::uint32_t> local_part;
  bool owns(size_t sequence) const { return sequence < owner.size() && owner[sequence] == index; }
  void set_local_parts(size_t part_size) {
    local_part.assign(owner.size(), 0);
    size_t mine = 0;
    for (size_t s = 0; s < owner.size(); ++s) {
      if (owns(s)) local_part[s] = static_cast<std::uint32_t>(mine++ / part_size);
    }
  }
};

// The shard of each trial: longest trials first (samples, then subject and id: an order that
// does not depend on the inputs' order), each to the shard with the fewest samples so far (the
// lowest index on a tie) — the LPT rule, within 4/3 of the best balance by samples.
std::vector<std::uint32_t> assign_shards(const std::vector<Batch::Listed>& trials, size_t count) {
  std::vector<size_t> order(trials.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    const auto& x = trials[a];
    const auto& y = trials[b];
    if (x.samples != y.samples) return x.samples > y.samples;
    if (x.subject != y.subject) return x.subject < y.subject;
    if (x.id != y.id) return x.id < y.id;
    return a < b;  // the same trial twice: the second is a failure (duplicate id) either way
  });
  std::vector<size_t> load(count, 0);
  std::vector<std::uint32_t> owner(trials.size(), 0);
  for (const size_t i : order) {
    const size_t k = static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
    owner[i] = static_cast<std::uint32_t>(k + 1);
    load[k] += std::max<size_t>(trials[i].samples, 1);
  }
  return owner;
}

// What makes shards one run's, hashed: the effective options but those that differ between
// its processes (output, shard, threads, force, resume), the inputs as a set (name, size,
// modification time), the trial sheet's content and the software version.
std::string run_identity(const po::variables_map& vm, const std::vector<std::string>& manifest) {
  std::vector<std::string> lines = {"config " + config_json(vm, {"force", "output", "shard", "threads", "input"}).dump(),
                                    std::string("software ") + MOTIONKIT_VERSION};
  for (const auto& line : manifest) {
    if (line.rfind("input ", 0) == 0 || line.rfind("sheet ", 0) == 0) lines.push_back(line);
  }
  std::sort(lines.begin() + 2, lines.end());
  uint64_t h = 14695981039346656037ull;
  for (const auto& line : lines) {
    for (const char c : line + "\n") h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return text;
}

// The rows a part file keeps of part `run_part` of the run.
std::vector<std::uint8_t> part_rows(const ResultsReader& part, size_t run_part) {
  const std::string name = part_rows_name(run_part);
  auto bytes = part.bytes(name);
  if (!bytes) throw InputError(part.label() + ": no " + name + " (not a part file of this run or motionkit version)");
  return std::move(*bytes);
}

// The name of part `index`'s rows in a shard file.
std::string shard_part_name(size_t index) {
  char name[48];
  std::snprintf(name, sizeof name, "shard/parts/part-%06zu", index);
  return name;
}

// The Fitts settings a merge needs, as the shard keeps them (attributes of shard/trials).
const std::vector<std::string> kFittsSettingKeys = {"mt", "mt-from", "by", "id", "fit-on", "deviation", "misses"};

// The shard file's own part (docs/scale-out.md): the rows of each of its parts, the batch's
// failures with their positions, and its trials with the run's identity.
// `done_parts`: the parts an earlier run wrote (--resume); the others this process wrote.
void write_shard(ResultsWriter& w, const Batch& batch, const std::map<size_t, std::filesystem::path>& parts,
                 const std::set<size_t>& done_parts, const Shard& shard, size_t part_size, const po::variables_map& vm) {
  // The rows by part of the run, gathered from the shard's part files (a part of the run can
  // span two of them; they hold its trials in sequence order).
  std::map<size_t, std::set<size_t>> run_parts;  // part file → parts of the run it has rows of
  for (size_t s = 0; s < shard.owner.size(); ++s) {
    if (shard.owns(s)) run_parts[shard.local_part[s]].insert(s / part_size);
  }
  std::map<size_t, RowLog> rows;
  for (const auto& [index, path] : parts) {
    const ResultsReader part(path, ResultsReader::Cache::standard,
                             done_parts.count(index) ? Origin::untrusted : Origin::written_by_this_process);
    for (const size_t run_part : run_parts[index]) {
      RowLog& log = rows[run_part];
      for (const auto& r : RowLog::parse(part_rows(part, run_part), path.string() + ": " + part_rows_name(run_part))) {
        log.add(r.table, r.sequence, r.row, r.order);
      }
    }
  }
  for (const auto& [run_part, log] : rows) w.write_bytes(shard_part_name(run_part), log.bytes(), {{"index", static_cast<double>(run_part)}});
  Table messages;
  messages.add("position", std::vector<int64_t>(batch.tally().positions.begin(), batch.tally().positions.end()));
  messages.add("message", batch.tally().messages);
  w.write_table("shard/messages", messages);
  // The run's options, for the merged file's config (that of one process: no shard).
  Table config;
  std::vector<std::string> keys, values;
  const JsonObject options = config_json(vm, {"shard"});
  for (const auto& [key, json] : options.members()) {
    keys.push_back(key);
    values.push_back(json);
  }
  config.add("key", std::move(keys));
  config.add("json", std::move(values));
  w.write_table("shard/config", config);
  std::vector<int64_t> sequence, samples;
  std::vector<std::string> subject, trial;
  for (size_t i = 0; i < shard.listed.size(); ++i) {
    if (!shard.owns(i)) continue;
    sequence.push_back(static_cast<int64_t>(i));
    subject.push_back(shard.listed[i].subject);
    trial.push_back(shard.listed[i].id);
    samples.push_back(static_cast<int64_t>(shard.listed[i].samples));
  }
  Table trials;
  trials.add("sequence", std::move(sequence));
  trials.add("subject", std::move(subject));
  trials.add("trial", std::move(trial));
  trials.add("samples", std::move(samples));
  std::map<std::string, MetaValue> attributes = {{"run", shard.run},
                                                 {"shard", static_cast<double>(shard.index)},
                                                 {"shards", static_cast<double>(shard.count)},
                                                 {"run_trials", static_cast<double>(shard.listed.size())},
                                                 {"part_size", static_cast<double>(part_size)}};
  for (const auto& key : kFittsSettingKeys) attributes["fitts_" + key] = vm.count(key) ? vm[key].as<std::string>() : std::string();
  w.write_table("shard/trials", trials, attributes);
}

// Computes every trial into parts, assembles the output and removes the parts; returns the
// exit code (130 when interrupted). With a shard, only its trials, and the output is a shard
// file for motionkit merge.
int run_parts(Batch& batch, const std::filesystem::path& dir, const std::set<size_t>& done_parts,
              const po::variables_map& vm, const PipelineOptions& options, unsigned threads, size_t part_size,
              const FittsSettings& fitts_settings, const Command& command, const std::vector<std::string>& args,
              const Shard* shard) {
  const ResultsHeader part_header{"motionkit-part", command_line(command.name, args), config_json(vm).dump()};
  std::optional<Part> part;
  std::set<std::pair<std::string, std::string>> seen;  // trial ids must be unique per subject
  interrupted = 0;
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
  // A complete part is renamed into place, then its trials are copied into the output at once:
  // the copying overlaps the computing of later trials instead of waiting for the end. (An
  // interrupted run's output is discarded; --resume copies the earlier run's parts at the end.)
  auto commit_part = [&] {
    part->commit();
    const std::filesystem::path path = part->path;
    part.reset();
    batch.writer().copy_trials(path, Origin::written_by_this_process);
  };
  try {
    batch.for_each_numbered_trial<RunTrial>(
        threads,
        [&](const Trial& trial, const std::filesystem::path& input, size_t sequence) {
          if ((shard && !shard->owns(sequence)) || done_parts.count(shard ? shard->local_part[sequence] : sequence / part_size)) {
            RunTrial skipped;
            skipped.skipped = true;
            return skipped;
          }
          // A long trial (one continuous session) fits its many movements on the batch's
          // threads; others fit theirs on their own, the batch parallel over trials.
          PipelineOptions trial_options = options;
          if (trial.samples() >= kLongTrial) trial_options.fits.threads = threads;
          return run_trial(trial, input, std::move(trial_options), vm);
        },
        [&](const Trial& trial, RunTrial& r, size_t sequence) {
          if (interrupted) throw Interrupted{};
          const bool ours = !shard || shard->owns(sequence);  // another shard's trial is its to report
          if (!seen.insert({trial.subject, trial.id}).second && ours) throw InputError(duplicate_trial_message(trial));
          if (!ours) return;
          if (r.skipped) {
            batch.count_done();
            return;
          }
          const size_t index = shard ? shard->local_part[sequence] : sequence / part_size;
          if (part && part->index != index) commit_part();
          if (!part) part.emplace(part_path(dir, index), index, part_header);
          part->writer.write_trial(trial);
          if (r.complete) {
            write_analysed(part->writer, trial, r.analysed, vm["series"].as<bool>());
          } else if (r.smoothed) {
            write_prepared(part->writer, trial, r.analysed, r.segmented);
          } else if (r.analysed.result.checked) {
            write_quality(part->writer, trial, *r.analysed.result.checked);
          }
          batch.count_done();
          summarise_trial(part->rows[sequence / part_size], batch, trial, r, fitts_settings, sequence);
        });
    if (interrupted) throw Interrupted{};
    if (part) commit_part();
  } catch (const Interrupted&) {
    part.reset();
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    std::cerr << "\ninterrupted: the complete parts are kept in " << dir.string() << "; rerun the same command with "
              << "--resume to finish " << batch.output().string() << "\n";
    return 130;
  }
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  const std::map<size_t, std::filesystem::path> parts = complete_parts(dir);
  std::cerr << "assembling " << batch.output().string() << " from " << parts.size() << " part"
            << (parts.size() == 1 ? "" : "s") << "\n";
  {
    Progress progress;  // copying the trials of a large study takes a while (≈ 1 ms per trial)
    size_t copied = 0;
    for (const auto& [index, path] : parts) {
      if (!done_parts.count(index)) continue;
      copied += batch.writer().copy_trials(path);
      progress.update(batch.output(), copied, batch.tally().total);
    }
    progress.finish();
  }
  Assembled summary;
  if (shard) {
    write_shard(batch.writer(), batch, parts, done_parts, *shard, part_size, vm);
  } else if (!parts.empty()) {
    std::vector<size_t> indices;
    for (const auto& entry : parts) indices.push_back(entry.first);
    const auto tables_of = [&parts, &done_parts](size_t index) {
      const std::filesystem::path& part = parts.at(index);
      const ResultsReader reader(part, ResultsReader::Cache::standard,
                                 done_parts.count(index) ? Origin::untrusted : Origin::written_by_this_process);
      return replay(RowLog::parse(part_rows(reader, index), part.string() + ": " + part_rows_name(index)));
    };
    summary = assemble(batch.writer(), &batch, indices, tables_of, batch.tally().messages, fitts_settings);
  }
  const int code = batch.finish("analysed", shard != nullptr);
  if (!remove_parts(dir)) {
    std::cerr << "warning: " << dir.string() << " holds files that motionkit run did not write; it is kept\n";
  }
  if (shard) {
    std::cout << "shard " << shard->index << "/" << shard->count << " of run " << shard->run << ": "
              << std::count(shard->owner.begin(), shard->owner.end(), shard->index) << " of " << shard->owner.size()
              << " trials; merge the shards with motionkit merge OUT.h5 SHARD...\n";
  } else if (!parts.empty()) {
    std::cout << "summary: " << summary.movements << " movements, " << summary.subjects << " subjects, "
              << summary.failures << " failures (/summary/movements, /summary/subjects, /summary/failures)\n";
  }
  return code;
}

// --resume when the output exists: a run killed after its output was in place but before it
// removed its parts left both. When the parts' manifest is this run's and the output is a
// run's, the output is complete: the parts go and the run has nothing left to do (true).
// Without parts there is nothing to resume (InputError); otherwise false, and the output is
// refused as any existing output is.
bool finish_completed_run(const std::filesystem::path& output, const po::variables_map& vm) {
  lock_output(output);
  const std::filesystem::path dir = parts_directory(output);
  if (!std::filesystem::exists(dir)) {
    throw InputError(output.string() + ": exists and " + dir.string() +
                     " does not: the run is complete, nothing to resume (pass --force to run it again)");
  }
  if (output_owner(output) != "run" || !vm.count("input")) return false;
  auto inputs = expand_inputs(vm["input"].as<std::vector<std::string>>());
  if (vm.count("shard")) std::sort(inputs.begin(), inputs.end());  // as run_run reads a shard's
  std::vector<std::string> stored = read_lines(dir / "run.manifest");
  if (!stored.empty() && stored.back().rfind("shard ", 0) == 0) stored.pop_back();  // a shard's (run_run adds it)
  if (stored != manifest_lines(vm, inputs)) return false;
  if (!remove_parts(dir)) throw IoError(dir.string() + ": cannot remove the completed run's parts");
  std::cerr << output.string() << " is complete (its run was stopped after writing it); removed " << dir.string()
            << "\n";
  return true;
}

// K and N of --shard K/N or auto: a Slurm array task's place in its array
// (SLURM_ARRAY_TASK_ID, _MIN, _STEP, _COUNT), else the rank and size of an MPI launch
// (OMPI_COMM_WORLD_RANK/SIZE, PMI_RANK/SIZE, PMIX_RANK with OMPI_COMM_WORLD_SIZE), else of an
// srun step (SLURM_PROCID/SLURM_NTASKS). Throws OptionError naming the rule broken.
std::pair<size_t, size_t> shard_spec(const std::string& text) {
  const auto number = [&text](const char* name, const char* value) {
    size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || value[used] != '\0' || v < 0) {
      throw OptionError("--shard " + text + ": " + name + " = '" + value + "' is not a whole number ≥ 0");
    }
    return static_cast<size_t>(v);
  };
  size_t k = 0, n = 0;
  if (text == "auto") {
    const auto env = [](const char* name) { return std::getenv(name); };
    if (env("SLURM_ARRAY_TASK_ID") && env("SLURM_ARRAY_TASK_COUNT")) {
      const size_t id = number("SLURM_ARRAY_TASK_ID", env("SLURM_ARRAY_TASK_ID"));
      const size_t first = env("SLURM_ARRAY_TASK_MIN") ? number("SLURM_ARRAY_TASK_MIN", env("SLURM_ARRAY_TASK_MIN")) : 0;
      const size_t step = env("SLURM_ARRAY_TASK_STEP") ? number("SLURM_ARRAY_TASK_STEP", env("SLURM_ARRAY_TASK_STEP")) : 1;
      n = number("SLURM_ARRAY_TASK_COUNT", env("SLURM_ARRAY_TASK_COUNT"));
      if (step == 0 || id < first || (id - first) % step != 0) {
        throw OptionError("--shard auto: SLURM_ARRAY_TASK_ID " + std::to_string(id) + " is not SLURM_ARRAY_TASK_MIN " +
                          std::to_string(first) + " plus a multiple of SLURM_ARRAY_TASK_STEP " + std::to_string(step));
      }
      k = (id - first) / step + 1;
    } else if (env("OMPI_COMM_WORLD_RANK") && env("OMPI_COMM_WORLD_SIZE")) {
      k = number("OMPI_COMM_WORLD_RANK", env("OMPI_COMM_WORLD_RANK")) + 1;
      n = number("OMPI_COMM_WORLD_SIZE", env("OMPI_COMM_WORLD_SIZE"));
    } else if (env("PMI_RANK") && env("PMI_SIZE")) {
      k = number("PMI_RANK", env("PMI_RANK")) + 1;
      n = number("PMI_SIZE", env("PMI_SIZE"));
    } else if (env("SLURM_PROCID") && env("SLURM_NTASKS")) {
      k = number("SLURM_PROCID", env("SLURM_PROCID")) + 1;
      n = number("SLURM_NTASKS", env("SLURM_NTASKS"));
    } else {
      throw OptionError("--shard auto: neither a Slurm array task (SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT), an MPI "
                        "launch (OMPI_COMM_WORLD_RANK/SIZE, PMI_RANK/SIZE) nor an srun step (SLURM_PROCID, SLURM_NTASKS) "
                        "is in the environment; pass --shard K/N");
    }
  } else {
    const size_t slash = text.find('/');
    if (slash == std::string::npos) throw OptionError("--shard " + text + ": must be K/N (1 ≤ K ≤ N) or auto");
    k = number("K", text.substr(0, slash).c_str());
    n = number("N", text.substr(slash + 1).c_str());
  }
  if (n < 1 || k < 1 || k > n) {
    throw OptionError("--shard " + text + ": shard " + std::to_string(k) + " of " + std::to_string(n) +
                      "; shards are numbered 1 to N, N ≥ 1");
  }
  return {k, n};
}

int run_process(const Command& command, const std::vector<std::string>& args, const po::variables_map& vm,
                const std::optional<std::pair<size_t, size_t>>& spec, const std::filesystem::path& output);
int run_mpi(const Command& command, const std::vector<std::string>& args, const po::variables_map& vm, const MpiLaunch& mpi);

}  // namespace

int run_run(const std::vector<std::string>& args) {
  const Command& command = command_named("run");
  po::options_description own = fitts_flags();
  own.add(fit_flags());
  own.add(invariant_flags());
  po::options_description resumable("Resuming");
  resumable.add_options()
    ("resume", po::bool_switch(), "complete an interrupted run of the same command: only the trials of its missing "
                                  "part files are computed")
    ("part-size", po::value<size_t>()->default_value(64)->value_name("N"),
     "trials per part file in OUT.h5.parts/ (what an interruption can lose)");
  own.add(resumable);
  po::options_description scale("Scaling out (docs/scale-out.md)");
  scale.add_options()
    ("shard", po::value<std::string>()->value_name("K/N|auto"),
     "compute shard K of N (1 ≤ K ≤ N) of the trials, balanced by samples, into a shard file for motionkit merge; "
     "auto: K and N of the Slurm array task, MPI rank or srun step");
  own.add(scale);
  const po::options_description options =
      analysis_options("Run options", "trial sheet (target_width etc. for Fitts; start_t/stop_t)", false, own);
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  std::optional<MpiLaunch> mpi;
  if (!vm.count("shard")) mpi = mpi_launch();
  if (mpi) return run_mpi(command, args, vm, *mpi);
  std::optional<std::pair<size_t, size_t>> spec;
  if (vm.count("shard")) spec = shard_spec(vm["shard"].as<std::string>());
  return run_process(command, args, vm, spec, {});
}

namespace {

// The run of this process: every trial, or shard `spec` (K, N). `output`: the file to write
// instead of -o (an MPI rank's shard).
int run_process(const Command& command, const std::vector<std::string>& args, const po::variables_map& vm,
                const std::optional<std::pair<size_t, size_t>>& spec, const std::filesystem::path& output) {
  const FittsSettings fitts_settings = fitts_settings_from(vm);
  const SmoothingOptions smoothing = analysis_smoothing(vm);
  const InvariantOptions invariants = invariant_options_from(vm);
  FitOptions fits = fit_options_from(vm);
  const size_t part_size = vm["part-size"].as<size_t>();
  if (part_size == 0) throw OptionError("--part-size = 0: must be at least 1");
  const unsigned threads = fits.threads;
  fits.threads = 1;
  if (output.empty() && vm["resume"].as<bool>() && vm.count("output") && std::filesystem::exists(vm["output"].as<std::string>()) &&
      finish_completed_run(vm["output"].as<std::string>(), vm)) {
    return 0;
  }
  Batch batch(command, args, vm, true, output);
  if (spec) batch.sort_inputs();
  const std::filesystem::path dir = parts_directory(batch.output());
  std::vector<std::string> manifest = manifest_lines(vm, batch.inputs());
  std::optional<Shard> shard;
  if (spec) {
    shard.emplace();
    shard->index = spec->first;
    shard->count = spec->second;
    shard->run = run_identity(vm, manifest);
    shard->listed = batch.list_trials();
    shard->owner = assign_shards(shard->listed, shard->count);
    shard->set_local_parts(part_size);
    manifest.push_back("shard " + std::to_string(shard->index) + "/" + std::to_string(shard->count) + " of " + shard->run);
    // The shard's config records the share it computed ("2/4", not "auto").
    JsonObject config;
    const JsonObject given = config_json(vm);
    for (const auto& [key, json] : given.members()) {
      if (key == "shard") config.set(key, std::to_string(shard->index) + "/" + std::to_string(shard->count));
      else config.set_json(key, json);
    }
    if (!vm.count("shard")) config.set("shard", std::to_string(shard->index) + "/" + std::to_string(shard->count) + " (MPI rank)");
    batch.set_config(config.dump());
  }
  const std::set<size_t> done_parts = prepare_parts(dir, manifest, vm["resume"].as<bool>(), vm["force"].as<bool>());
  if (!done_parts.empty()) {
    std::cerr << "resuming: " << done_parts.size() << " complete part" << (done_parts.size() == 1 ? "" : "s") << " in "
              << dir.string() << "\n";
  }
  // A write that fails (a full disk): the parts already complete stay for --resume, an empty
  // parts directory goes, and the error says which.
  try {
    return run_parts(batch, dir, done_parts, vm, pipeline_options(smoothing, fits, invariants), threads, part_size,
                     fitts_settings, command, args, shard ? &*shard : nullptr);
  } catch (const IoError& e) {
    const size_t kept = complete_parts(dir).size();
    if (kept == 0) {
      remove_parts(dir);
      throw;
    }
    throw IoError(std::string(e.what()) + " (the " + std::to_string(kept) + " complete parts are kept in " +
                  dir.string() + "; rerun with --resume once the cause is fixed)");
  }
}

// One shard file as motionkit merge reads it.
struct ShardFile {
  std::filesystem::path path;
  std::string run;
  size_t index = 0, count = 0, run_trials = 0, part_size = 0;
  std::map<std::string, std::string> fitts;  // kFittsSettingKeys → value
  std::vector<int64_t> sequences;            // its trials
  std::vector<std::string> subjects, trials;
  std::vector<int64_t> positions;            // its failures' (Tally::positions)
  std::vector<std::string> messages;
  std::vector<std::pair<std::string, std::string>> config;  // the run's options: key, JSON text
};

ShardFile read_shard(const std::filesystem::path& path) {
  ShardFile f;
  f.path = path;
  const ResultsReader reader(path);
  const std::string where = path.string();
  const auto table = reader.table("shard/trials");
  if (!table) throw InputError(where + ": not a shard (no /shard/trials): write shards with motionkit run --shard K/N");
  const auto text = [&](const std::string& key) {
    const auto v = reader.attribute("shard/trials", key);
    if (!v || !std::holds_alternative<std::string>(*v)) throw InputError(where + ": /shard/trials has no text attribute '" + key + "'");
    return std::get<std::string>(*v);
  };
  const auto count = [&](const std::string& key) {
    const auto v = reader.attribute("shard/trials", key);
    if (!v || !std::holds_alternative<double>(*v) || !(std::get<double>(*v) >= 0) || std::get<double>(*v) > 1e15 ||
        std::get<double>(*v) != std::floor(std::get<double>(*v))) {
      throw InputError(where + ": /shard/trials attribute '" + key + "' must be a whole number ≥ 0");
    }
    return static_cast<size_t>(std::get<double>(*v));
  };
  f.run = text("run");
  f.index = count("shard");
  f.count = count("shards");
  f.run_trials = count("run_trials");
  f.part_size = count("part_size");
  if (f.count < 1 || f.index < 1 || f.index > f.count || f.part_size < 1) {
    throw InputError(where + ": shard " + std::to_string(f.index) + " of " + std::to_string(f.count) + " with part size " +
                     std::to_string(f.part_size) + "; shards are numbered 1 to N and parts hold at least 1 trial");
  }
  for (const auto& key : kFittsSettingKeys) f.fitts[key] = text("fitts_" + key);
  if (!table->has("sequence") || !table->has("subject") || !table->has("trial")) {
    throw InputError(where + ": /shard/trials needs columns sequence, subject and trial");
  }
  const auto* sequence = std::get_if<std::vector<int64_t>>(&table->columns[static_cast<size_t>(
      std::find(table->names.begin(), table->names.end(), "sequence") - table->names.begin())]);
  if (!sequence) throw InputError(where + ": /shard/trials: sequence must be int64");
  f.sequences = *sequence;
  for (size_t i = 0; i < f.sequences.size(); ++i) {
    if (f.sequences[i] < 0 || static_cast<size_t>(f.sequences[i]) >= f.run_trials || (i > 0 && f.sequences[i] <= f.sequences[i - 1])) {
      throw InputError(where + ": /shard/trials row " + std::to_string(i) + ": sequence " + std::to_string(f.sequences[i]) +
                       " must increase and lie in [0, " + std::to_string(f.run_trials) + ")");
    }
  }
  f.subjects = table->strings("subject");
  f.trials = table->strings("trial");
  if (const auto m = reader.table("shard/messages")) {
    if (m->rows() > 0) {
      const auto* p = std::get_if<std::vector<int64_t>>(&m->columns[0]);
      if (!p || m->names[0] != "position") throw InputError(where + ": /shard/messages: position must be its int64 first column");
      f.positions = *p;
      f.messages = m->strings("message");
    }
  }
  if (const auto c = reader.table("shard/config"); c && c->has("key") && c->has("json")) {
    const auto& keys = c->strings("key");
    const auto& values = c->strings("json");
    for (size_t i = 0; i < keys.size(); ++i) f.config.emplace_back(keys[i], values[i]);
  }
  return f;
}

std::string shard_label(const ShardFile& f) {
  return f.path.string() + " (shard " + std::to_string(f.index) + "/" + std::to_string(f.count) + ")";
}

int merge_shards(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs, bool allow_partial,
                 const std::string& command_line, unsigned check_processes);

}  // namespace

int run_merge(const std::vector<std::string>& args) {
  const Command& command = command_named("merge");
  po::options_description options("Merge options");
  options.add_options()
    ("files", po::value<std::vector<std::string>>()->value_name("OUT.h5 SHARD.h5..."),
     "the results file to write, then the shard files of one motionkit run --shard K/N (all N of them)")
    ("allow-partial", po::bool_switch(), "merge the shards there are when some are missing (the file's /merge table "
                                         "says which; its summaries cover only their trials)")
    ("force", po::bool_switch(), "overwrite an existing output of motionkit merge");
  const auto parsed = parse(command, args, options, "files");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const auto files = vm.count("files") ? vm["files"].as<std::vector<std::string>>() : std::vector<std::string>();
  if (files.size() < 2) throw OptionError("give the output, then the shard files: motionkit merge OUT.h5 SHARD.h5...");
  const std::filesystem::path output = files[0];
  std::vector<std::filesystem::path> inputs(files.begin() + 1, files.end());
  claim_output(output, inputs, vm["force"].as<bool>(), command.name);
  return merge_shards(output, inputs, vm["allow-partial"].as<bool>(), command_line(command.name, args),
                      std::max(1u, std::thread::hardware_concurrency()));
}

namespace {

// Merges the shard files `inputs` into `output` (claimed by the caller); returns the exit code.
// `check_processes`: how many shards' untrusted-input checks (about half of the merge's CPU)
// run side by side in child processes (1: in this process).
int merge_shards(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs, bool allow_partial,
                 const std::string& command_line, unsigned check_processes) {
  // The shards: one run's, each index once, together every trial once.
  check_results_files(inputs, check_processes);
  std::vector<ShardFile> shards;
  for (const auto& path : inputs) shards.push_back(read_shard(path));
  std::sort(shards.begin(), shards.end(), [](const ShardFile& a, const ShardFile& b) { return a.index < b.index; });
  const ShardFile& first = shards.front();
  for (const ShardFile& f : shards) {
    if (f.run != first.run || f.count != first.count || f.run_trials != first.run_trials || f.part_size != first.part_size) {
      throw InputError(shard_label(f) + " is not of the run of " + shard_label(first) + " (run " + f.run + " of " +
                       std::to_string(f.count) + " shards, " + std::to_string(f.run_trials) + " trials, part size " +
                       std::to_string(f.part_size) + "; the other: run " + first.run + ", " + std::to_string(first.count) +
                       ", " + std::to_string(first.run_trials) + ", " + std::to_string(first.part_size) +
                       "): shards of one run share the inputs, the options and the software version");
    }
  }
  for (size_t i = 1; i < shards.size(); ++i) {
    if (shards[i].index == shards[i - 1].index) {
      throw InputError(shards[i - 1].path.string() + " and " + shards[i].path.string() + " are both shard " +
                       std::to_string(shards[i].index) + "/" + std::to_string(shards[i].count) + "; give each shard once");
    }
  }
  std::vector<size_t> missing;
  for (size_t k = 1, s = 0; k <= first.count; ++k) {
    if (s < shards.size() && shards[s].index == k) ++s;
    else missing.push_back(k);
  }
  std::string missing_text;
  for (const size_t k : missing) missing_text += (missing_text.empty() ? "" : ", ") + std::to_string(k);
  if (!missing.empty() && !allow_partial) {
    throw InputError("shard" + std::string(missing.size() == 1 ? " " : "s ") + missing_text + " of " + std::to_string(first.count) +
                     " of run " + first.run + " missing; give every shard, or --allow-partial to merge those there are");
  }
  std::vector<std::uint32_t> owner(first.run_trials, 0);
  for (const ShardFile& f : shards) {
    for (const int64_t q : f.sequences) {
      if (owner[static_cast<size_t>(q)]) {
        throw InputError(shard_label(f) + " and shard " + std::to_string(owner[static_cast<size_t>(q)]) + " both hold trial " +
                         std::to_string(q) + " of the run; the shards overlap");
      }
      owner[static_cast<size_t>(q)] = static_cast<std::uint32_t>(f.index);
    }
  }
  const size_t covered = static_cast<size_t>(std::count_if(owner.begin(), owner.end(), [](std::uint32_t o) { return o != 0; }));
  if (missing.empty() && covered != first.run_trials) {
    throw InputError("the shards of run " + first.run + " hold " + std::to_string(covered) + " of its " +
                     std::to_string(first.run_trials) + " trials; each trial belongs to one shard");
  }

  if (covered == 0) {
    // As one process writes nothing when no trial could be read.
    throw InputError("the shards of run " + first.run + " hold no trial" +
                     (first.messages.empty() ? std::string() : " (" + first.messages.front() + ")") + "; nothing to merge");
  }
  FittsSettings fitts_settings = fitts_settings_from(first.fitts);
  // The config of a single process writing OUT: the run's options, output OUT.
  JsonObject config;
  for (const auto& [key, json] : first.config) {
    if (key == "output") config.set(key, output.string());
    else config.set_json(key, json);
  }
  ResultsWriter w(output, {"motionkit", command_line, config.dump()});
  Progress progress;
  size_t copied = 0;
  for (const ShardFile& f : shards) {
    copied += w.copy_trials(f.path);
    progress.update(f.path, copied, covered);
  }
  progress.finish();

  // The parts of a single run (sequence / part size), each from the rows of the shards that
  // computed its trials, in sequence order.
  std::map<size_t, std::vector<size_t>> part_shards;  // part → shards (positions in `shards`)
  for (size_t s = 0; s < shards.size(); ++s) {
    for (const int64_t q : shards[s].sequences) {
      auto& list = part_shards[static_cast<size_t>(q) / first.part_size];
      if (list.empty() || list.back() != s) list.push_back(s);
    }
  }
  std::vector<size_t> indices;
  for (const auto& entry : part_shards) indices.push_back(entry.first);
  std::vector<ResultsReader> readers;
  for (const ShardFile& f : shards) readers.emplace_back(f.path);
  const auto tables_of = [&](size_t index) {
    std::vector<RowLog::Record> records;
    for (const size_t s : part_shards.at(index)) {
      const std::string name = shard_part_name(index);
      const auto bytes = readers[s].bytes(name);
      if (!bytes) throw InputError(shard_label(shards[s]) + ": no /" + name + ", though it holds trials of that part");
      auto more = RowLog::parse(*bytes, shards[s].path.string() + ": /" + name);
      records.insert(records.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
    }
    std::stable_sort(records.begin(), records.end(), [](const RowLog::Record& a, const RowLog::Record& b) { return a.sequence < b.sequence; });
    return replay(records);
  };
  // The failures of reading (even positions), which every shard met, from the first; those of
  // processing a trial (odd) from the shard that did; in the order one process meets them.
  std::vector<std::pair<int64_t, std::string>> failures;
  for (size_t s = 0; s < shards.size(); ++s) {
    for (size_t i = 0; i < shards[s].messages.size() && i < shards[s].positions.size(); ++i) {
      if (shards[s].positions[i] % 2 == 0 && s != 0) continue;
      failures.emplace_back(shards[s].positions[i], shards[s].messages[i]);
    }
  }
  std::stable_sort(failures.begin(), failures.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> messages;
  for (auto& f : failures) messages.push_back(std::move(f.second));
  const Assembled summary = assemble(w, nullptr, indices, tables_of, messages, fitts_settings);
  readers.clear();
  if (!missing.empty()) {
    Table merged;
    std::vector<int64_t> index;
    std::vector<std::string> file;
    for (const ShardFile& f : shards) {
      index.push_back(static_cast<int64_t>(f.index));
      file.push_back(f.path.string());
    }
    merged.add("shard", std::move(index));
    merged.add("file", std::move(file));
    w.write_table("merge/shards", merged,
                  {{"partial", 1.0}, {"missing_shards", missing_text}, {"missing_trials", static_cast<double>(first.run_trials - covered)},
                   {"run", first.run}, {"shards", static_cast<double>(first.count)}});
  }
  w.commit();
  std::cout << "wrote " << output.string() << ": " << shards.size() << " of " << first.count << " shards of run " << first.run << ", "
            << covered << " of " << first.run_trials << " trials; summary: " << summary.movements << " movements, "
            << summary.subjects << " subjects, " << summary.failures << " failures\n";
  if (!missing.empty()) {
    std::cerr << "warning: shard" << (missing.size() == 1 ? " " : "s ") << missing_text << " missing (--allow-partial): "
              << (first.run_trials - covered) << " trials are not in " << output.string() << " (its /merge/shards says so)\n";
  }
  return 0;
}

// mpirun -n N motionkit run ... -o OUT.h5: rank r computes shard r + 1 of N into
// OUT.h5.shard-<r+1>-of-<N>.h5 (beside OUT.h5); once every rank is done, rank 0 merges them
// into OUT.h5 and removes them. A rank that fails leaves the shards for --resume (or motionkit
// merge).
int run_mpi(const Command& command, const std::vector<std::string>& args, const po::variables_map& vm, const MpiLaunch& mpi) {
  const std::pair<size_t, size_t> spec{static_cast<size_t>(mpi.rank) + 1, static_cast<size_t>(mpi.size)};
  int code = 1;
  std::filesystem::path output;
  std::vector<std::filesystem::path> files;
  try {
    if (!vm.count("output")) throw OptionError("no output given; pass -o OUT.h5");
    output = vm["output"].as<std::string>();
    for (int k = 1; k <= mpi.size; ++k) {
      files.push_back(output);
      files.back() += ".shard-" + std::to_string(k) + "-of-" + std::to_string(mpi.size) + ".h5";
    }
    if (mpi.rank == 0) {
      std::vector<std::filesystem::path> inputs = expand_inputs(vm.count("input") ? vm["input"].as<std::vector<std::string>>() : std::vector<std::string>());
      if (vm.count("trials")) inputs.emplace_back(vm["trials"].as<std::string>());
      claim_output(output, inputs, vm["force"].as<bool>(), "run");
    }
    const std::filesystem::path& mine = files[static_cast<size_t>(mpi.rank)];
    std::filesystem::path parts = mine;
    parts += ".parts";
    if (vm["resume"].as<bool>() && std::filesystem::exists(mine) && !std::filesystem::exists(parts)) {
      std::cerr << "rank " << mpi.rank << ": " << mine.string() << " is complete\n";
      code = 0;
    } else {
      code = run_process(command, args, vm, spec, mine);
    }
  } catch (const Error& e) {
    std::cerr << "error: rank " << mpi.rank << ": " << e.what() << "\n";
    code = dynamic_cast<const InputError*>(&e) || dynamic_cast<const OptionError*>(&e) ? 2 : 1;
  } catch (const std::exception& e) {
    std::cerr << "error: rank " << mpi.rank << ": " << e.what() << "\n";
    code = 1;
  }
  // Exit 2 with some trials failed still wrote the shard: it merges.
  const bool written = code == 0 || (code == 2 && !files.empty() && std::filesystem::exists(files[static_cast<size_t>(mpi.rank)]));
  const bool all_written = mpi_all(written);
  const int worst = mpi_max(code);
  if (mpi.rank != 0) return written ? 0 : code;
  if (!all_written) {
    std::cerr << "error: a rank did not write its shard; the shards written (" << output.string()
              << ".shard-K-of-N.h5) and the parts of the others are kept: rerun the same command with --resume\n";
    return worst == 0 ? 1 : worst;
  }
  // After MPI_Init: the checks stay in this process (forking an MPI process is unsafe).
  const int merged = merge_shards(output, files, false, command_line(command.name, args), 1);
  if (merged != 0) return merged;
  std::error_code ec;
  for (const auto& f : files) std::filesystem::remove(f, ec);
  return worst;
}

}  // namespace

}  // namespace motionkit::cli
