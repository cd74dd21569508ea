#pragma once
// What every motionkit command shares: option parsing with --help and --config, the reader
// flags, loading inputs with per-file error reports, and the closing count line.

#include <boost/program_options.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "motionkit/core/error.hpp"
#include "motionkit/core/json.hpp"
#include "motionkit/core/parallel.hpp"
#include "motionkit/io/metadata.hpp"
#include "motionkit/io/output.hpp"
#include "motionkit/io/read_options.hpp"
#include "motionkit/io/results.hpp"

namespace motionkit::cli {

namespace po = boost::program_options;

struct Command {
  const char* name;
  const char* usage;    // e.g. "motionkit import INPUT... -o OUT.h5 [options]"
  const char* summary;  // one line for `motionkit --help`
  int (*run)(const std::vector<std::string>& args);
  // Other commands' [sections] a --config file may give this command (run: every stage's).
  std::vector<std::string> config_sections = {};
};
const std::vector<Command>& commands();
const Command& command_named(const std::string& name);

// Parses `args` (without the command name) against `options` (+ --help, --config) with
// `positional` naming the option that takes positional arguments (or nullptr). Values from
// --config FILE (INI: top-level keys, or keys in a [<command>] section) apply where the
// command line gave none. With --help, prints the usage and options and returns nullopt.
// Throws OptionError for an unknown key in the config file.
std::optional<po::variables_map> parse(const Command& command, const std::vector<std::string>& args,
                                       const po::options_description& options, const char* positional);

// `message` (an OptionError's, thrown after parse() by a command checking its options) with
// "FILE:LINE: " in front when it begins with "NAME = " or "--NAME = " for an option the last
// parse() took from its --config file (NAME with '_' read as '-'; the command line's values
// are not the file's); otherwise `message` unchanged.
std::string with_config_origin(const std::string& message);

// The reader flags (--columns, --time-unit, --unit, --to-unit, --subject, --marker,
// --mat-variable, --mat-orientation, --rate), and the ReadOptions they give.
po::options_description reader_options();
ReadOptions read_options_from(const po::variables_map& vm);

// Every option with a value, as JSON (the `config` root attribute).
JsonObject config_json(const po::variables_map& vm, const std::vector<std::string>& except = {});

// The command line as one string, for the `command_line` root attribute.
std::string command_line(const std::string& command, const std::vector<std::string>& args);

// check_output_path after claiming `output` for this process: an OutputLock held until the
// process exits, so a second command writing the same output is refused before it computes or
// removes anything.
void claim_output(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs, bool force,
                  const std::string& command, OutputKind kind = OutputKind::file);
// The claim of claim_output alone (held until the process exits; a path claimed twice is one
// claim).
void lock_output(const std::filesystem::path& output);

// Counts trials through a command and prints the closing line.
struct Tally {
  size_t total = 0;
  size_t failed = 0;
  size_t other_failures = 0;              // results missing that belong to no one trial (a subject's Fitts statistics)
  std::vector<std::string> messages;      // the messages of fail(), in order (reading and processing)
  // Per message, where in the run it arose: 2 × s for a file or trial not read, s the number
  // of trials read before it; 2 × s + 1 for trial number s not processed or written. (A shard
  // records them so that a merge orders the failures as one process would.)
  std::vector<size_t> positions;
  size_t position = 0;                    // the position of the next fail()
  bool quiet = false;                     // fail() and fail_other() print nothing
  void fail(const std::string& message);  // prints "error: <message>" to stderr, counts one
  void fail_other(const std::string& message);  // prints "error: <message>", counts one other failure
  // Prints "processed K of M trials; F failed" (and "; N other failures") and returns the exit
  // code (0, or 2 with failures of either kind).
  int finish() const;
};

// Reads each input (directories expanded) and hands its trials to `consume` with the input's
// path, the index of the first trial handed and the input's trial count; a results file is
// read in parts of kReadPart trials, so memory holds one part, other formats whole. A file
// or trial that cannot be read, and a file that holds no trials, is reported through `tally`
// and skipped. (Batch shows the progress.)
inline constexpr size_t kReadPart = 256;
using Consumer = std::function<void(std::vector<Trial>&, const std::filesystem::path&, size_t first, size_t total)>;
void for_each_input(const std::vector<std::filesystem::path>& inputs, const ReadOptions& options, Tally& tally,
                    const Consumer& consume);

// Whether an input file's trials look event-driven (looks_event_driven over all of them),
// recorded by for_each_input as it reads each file: --sampling auto decides per file.
void record_input_sampling(const std::filesystem::path& input, const std::vector<Trial>& trials);
std::optional<bool> input_event_driven(const std::filesystem::path& input);

// The --trials sheet of a command: loaded once, applied to each input's trials, and at the
// end a warning for trials without a row and for rows that matched no trial.
class TrialSheetLoader {
 public:
  explicit TrialSheetLoader(const po::variables_map& vm);  // throws InputError for a bad sheet
  void apply(std::vector<Trial>& trials);
  void report() const;

 private:
  bool active_ = false;
  TrialSheet sheet_;
  std::set<size_t> used_rows_;
  std::vector<std::string> without_row_;
};

// The flags of every Batch command: INPUT... (`input_help`), -o OUT.h5, --trials META.csv
// (`trials_help`), --force, and with `threads` also --threads N (0 = all cores).
po::options_description batch_options(const std::string& title, const std::string& input_help,
                                      const std::string& trials_help, bool threads);

// Progress of a long batch on stderr, once it has run for a second: on a terminal one
// updating line (trials done / total of the current input, rate, ETA), else a plain line
// every 10 s.
class Progress {
 public:
  Progress();
  void update(const std::filesystem::path& input, size_t done, size_t total);
  void finish();

 private:
  std::chrono::steady_clock::time_point start_, last_;
  bool terminal_ = false, shown_ = false;
  size_t done_before_ = 0;  // trials of earlier inputs
  std::filesystem::path input_;
  size_t last_done_ = 0;
};

// Progress of one long trial's stages on stderr (PipelineOptions::progress; denoise's
// SmoothingOptions::progress): once the trial has run for 2 s, a line per stage change and then every 2 s on a
// terminal (updating) or every 10 s otherwise: "<trial>: <stage> <done>/<total> (<%>)".
// Thread-safe. Trials shorter than kLongTrial samples report nothing (Progress counts them).
inline constexpr Eigen::Index kLongTrial = Eigen::Index{1} << 20;
class StageProgress {
 public:
  explicit StageProgress(std::string label);
  ~StageProgress();
  void operator()(const std::string& stage, Eigen::Index done, Eigen::Index total);

 private:
  std::mutex mutex_;
  std::string label_, stage_;
  std::chrono::steady_clock::time_point start_, last_;
  bool terminal_ = false, shown_ = false;
};

// A command that reads INPUT... (reader options, --trials) and writes one results file (-o,
// --force): inputs expanded, the output checked against them, the sheet loaded and the writer
// opened, in that order, so that bad options fail before anything is written. With
// `defer_output` the writer is opened at the first writer() call instead (run writes its
// trials to part files first and assembles the output at the end).
class Batch {
 public:
  // `output`: the file to write instead of the options' -o (an MPI rank's shard).
  Batch(const Command& command, const std::vector<std::string>& args, const po::variables_map& vm,
        bool defer_output = false, const std::filesystem::path& output = {});
  // Calls `process` on every trial of every input (the sheet applied). A trial whose
  // processing throws InputError is reported and counted as failed; the others as done.
  void for_each_trial(const std::function<void(const Trial&)>& process);
  // The parallel form: `compute` runs on up to `threads` threads (0 = all cores) over the
  // trials of each input (it is given the input's path), then `write` runs on this thread in
  // input order, so the output is identical whatever the thread count. An InputError from
  // either counts as that trial's failure.
  template <class Result>
  void for_each_trial(unsigned threads,
                      const std::function<Result(const Trial&, const std::filesystem::path&)>& compute,
                      const std::function<void(const Trial&, Result&)>& write);
  // The same with each trial's sequence number (its 0-based position among all trials read,
  // in input order) passed to both. `write` counts nothing: call count_done() for each trial
  // it completes.
  template <class Result>
  void for_each_numbered_trial(
      unsigned threads,
      const std::function<Result(const Trial&, const std::filesystem::path&, size_t sequence)>& compute,
      const std::function<void(const Trial&, Result&, size_t sequence)>& write);
  // The trials the inputs give (the sheet applied) in sequence order, read but not processed;
  // nothing is counted or printed (the processing pass reports what cannot be read).
  struct Listed {
    std::string subject, id;
    size_t samples = 0;
  };
  std::vector<Listed> list_trials() const;
  // The root `config` attribute of the output (config_json of the options by default).
  void set_config(const std::string& json) { header_.config = json; }
  // Reads the inputs in path order (a run's shards: the same trial numbers in every shard,
  // whatever order each was given its inputs in).
  void sort_inputs() { std::sort(inputs_.begin(), inputs_.end()); }
  ResultsWriter& writer();
  const std::filesystem::path& output() const { return output_; }
  const std::vector<std::filesystem::path>& inputs() const { return inputs_; }
  void count_done() {
    ++tally_.total;
    ++done_;
  }
  // A trial that was written but failed a later stage: prints the message and counts the
  // trial as failed (it stays in the file with the stages that completed). Not added to
  // tally().messages, which the caller has recorded itself.
  void mark_failed(const std::string& message);
  // A result of the batch that is missing though no trial failed (Tally::fail_other).
  void fail_other(const std::string& message) { tally_.fail_other(message); }
  const Tally& tally() const { return tally_; }
  // Commits the file when a trial was done or `even_empty` (else says it was not written),
  // prints the closing line and returns the exit code. `what`: "imported", "smoothed", ...
  int finish(const std::string& what, bool even_empty = false);

 private:
  ReadOptions read_options_;
  std::filesystem::path output_;
  std::vector<std::filesystem::path> inputs_;
  TrialSheetLoader sheet_;
  ResultsHeader header_;
  std::optional<ResultsWriter> writer_;
  Tally tally_;
  Progress progress_;
  size_t done_ = 0;
};

template <class Result>
void Batch::for_each_trial(unsigned threads,
                           const std::function<Result(const Trial&, const std::filesystem::path&)>& compute,
                           const std::function<void(const Trial&, Result&)>& write) {
  for_each_numbered_trial<Result>(
      threads, [&](const Trial& trial, const std::filesystem::path& input, size_t) { return compute(trial, input); },
      [&](const Trial& trial, Result& result, size_t) {
        write(trial, result);
        count_done();
      });
}

template <class Result>
void Batch::for_each_numbered_trial(
    unsigned threads,
    const std::function<Result(const Trial&, const std::filesystem::path&, size_t sequence)>& compute,
    const std::function<void(const Trial&, Result&, size_t sequence)>& write) {
  // Trials computed in parallel and written in order as each is done (ordered_for), at most
  // 16 per thread in flight, so memory holds one input's samples and that many results,
  // whatever the number of trials.
  const size_t window = 16 * static_cast<size_t>(resolve_threads(threads));
  size_t sequence = 0;
  tally_.position = 0;
  for_each_input(inputs_, read_options_, tally_, [&](std::vector<Trial>& trials, const std::filesystem::path& input,
                                                    size_t first, size_t total) {
    sheet_.apply(trials);
    std::vector<std::optional<Result>> results(std::min(window, trials.size()));
    std::vector<std::string> errors(results.size());
    ordered_for(
        trials.size(), threads, window,
        [&](size_t j) {
          const Trial& trial = trials[j];
          const size_t slot = j % window;
          try {
            results[slot] = compute(trial, input, sequence + j);
          } catch (const InputError& e) {
            const std::string what = e.what();
            errors[slot] = what.find(trial.label()) == std::string::npos ? trial.label() + ": " + what : what;
          }
        },
        [&](size_t j) {
          const size_t slot = j % window;
          try {
            if (!errors[slot].empty()) throw InputError(errors[slot]);
            write(trials[j], *results[slot], sequence + j);
          } catch (const InputError& e) {
            tally_.position = 2 * (sequence + j) + 1;
            tally_.fail(e.what());
          }
          results[slot].reset();
          errors[slot].clear();
          progress_.update(input, first + j + 1, std::max(total, first + trials.size()));
        });
    sequence += trials.size();
    tally_.position = 2 * sequence;
  });
  progress_.finish();
  sheet_.report();
}

// The value of every --threads option: 0 (all cores) … kMaxThreads, refused beyond.
inline constexpr unsigned kMaxThreads = 1024;
po::typed_value<unsigned>* threads_value();

// Parses "0.01,0.02" into numbers. Throws OptionError naming `field`.
std::vector<double> parse_number_list(const std::string& field, const std::string& text);

}  // namespace motionkit::cli
