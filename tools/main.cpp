// motionkit: the command line. Dispatches to one command; maps errors to exit codes:
// 0 success, 2 bad input or options (one line on stderr), 1 any other failure.

#include <glog/logging.h>
#include <malloc.h>

#include <algorithm>
#include <iostream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "console.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit::cli {
int run_import(const std::vector<std::string>& args);
int run_info(const std::vector<std::string>& args);
int run_generate(const std::vector<std::string>& args);
int run_denoise(const std::vector<std::string>& args);
int run_segment(const std::vector<std::string>& args);
int run_fit(const std::vector<std::string>& args);
int run_invariants(const std::vector<std::string>& args);
int run_fitts(const std::vector<std::string>& args);
int run_run(const std::vector<std::string>& args);
int run_merge(const std::vector<std::string>& args);
int run_export(const std::vector<std::string>& args);
int run_report(const std::vector<std::string>& args);
int run_regenerate(const std::vector<std::string>& args);
int run_benchmark_mg(const std::vector<std::string>& args);

const std::vector<Command>& commands() {
  static const std::vector<Command> list = {
      {"import", "motionkit import INPUT... -o OUT.h5 [reader options] [--trials META.csv] [--force]",
       "Read recordings (CSV/TSV, .mat, TRC, C3D, SVC, BIDS motion, motionkit HDF5) into a motionkit HDF5 results file.", run_import},
      {"info", "motionkit info FILE... [reader options] [--per-trial]",
       "Describe recordings or results files: trials, subjects, samples, duration, sample rate, gaps, unit, stages.",
       run_info},
      {"generate", "motionkit generate KIND -o FILE.csv [--seed N] [--rate HZ] [--noise-sd S] [--trials N] ...",
       "Write synthetic recordings with exact ground truth (FILE.truth.h5). KIND: reach, macc, via, sines, "
       "recording, fitts.",
       run_generate},
      {"denoise", "motionkit denoise INPUT... -o OUT.h5 [--lambda auto|gcv|ml|discrepancy|L] [--bands] [...]",
       "Smooth every trial with the jerk-accuracy model: position and derivatives 1-5 in smooth/.", run_denoise},
      {"segment", "motionkit segment INPUT... -o OUT.h5 [--segment-method speed|macc|trial|pen|events:START,END] [--threshold F] [...]",
       "Find movements (onset, offset, peak speed, amplitude) in every trial: the movements table.", run_segment},
      {"fit", "motionkit fit INPUT... -o OUT.h5 [--model minjerk,macc,submovements] [...]",
       "Fit minimum-jerk, MACC and submovement models to every movement: the fits/ tables.", run_fit},
      {"invariants", "motionkit invariants INPUT... -o OUT.h5 [--series] [...]",
       "Constants of motion, duration predictions, power law, SPARC and LDLJ per movement.", run_invariants},
      {"fitts",
       "motionkit fitts INPUT... --trials META.csv -o OUT.h5 [--mt fit|threshold|column:NAME] [...]\n"
       "       motionkit fitts --table TRIALS.csv -o OUT.h5 [--columns ROLE=NAME,...] [...]",
       "ISO 9241-9 effective width and throughput, Fitts'-law regressions and the Table 1 rules per subject.",
       run_fitts},
      {"run", "motionkit run INPUT... [--trials META.csv] [--config study.ini] -o results.h5 [...]",
       "The whole job: denoise, segment, fit, invariants, Fitts per subject, and the /summary tables.", run_run,
       {"import", "denoise", "segment", "fit", "invariants", "fitts"}},
      {"merge", "motionkit merge OUT.h5 SHARD.h5... [--allow-partial] [--force]",
       "Merge the shard files of motionkit run --shard K/N into the results file one process would write.", run_merge},
      {"export",
       "motionkit export results.h5 --table movements|subjects|trials|failures|fitts|fitts_conditions -o FILE.csv\n"
       "       motionkit export INPUT --bids DIR",
       "Write a /summary table of a results file as tidy CSV (pandas and R read it as is), or the trials as a BIDS "
       "motion dataset.", run_export},
      {"report", "motionkit report results.h5 -o report/ [options]",
       "Write a self-contained HTML report with figures (index.html and a page per subject).", run_report},
      {"regenerate", "motionkit regenerate TEMPLATE... -o OUT.h5 [--lambda L] [--start x,y] [--end x,y] [options]",
       "Regenerate templates under new boundary conditions (the JA boundary-value problem).", run_regenerate},
      {"benchmark-mg", "motionkit benchmark-mg DEMOS... -o OUT.h5 [--scenarios LIST] [--draws N] [--seed S]",
       "RTJAMG against replay and minimum-jerk re-planning under perturbations; the λ trade-off.", run_benchmark_mg},
  };
  return list;
}
}  // namespace motionkit::cli

namespace {

void print_overview() {
  std::cout << "motionkit " << MOTIONKIT_VERSION
            << ": movement recordings to trustworthy numbers.\n\n"
               "usage: motionkit <command> [options]\n"
               "       motionkit <command> --help\n"
               "       motionkit --version\n\n"
               "commands:\n";
  size_t width = 0;
  for (const auto& c : motionkit::cli::commands()) width = std::max(width, std::string(c.name).size());
  for (const auto& c : motionkit::cli::commands()) {
    std::string name = c.name;
    name.resize(width + 2, ' ');
    std::cout << "  " << name << c.summary << "\n";
  }
  std::cout << "\nExit codes: 0 success, 2 bad input or options, 1 other failures.\n";
}

// The message of a Boost.Program_options error. Boost builds it by replacing each placeholder
// (%value%, %canonical_option%, ...) until none is left, so a value that itself holds one —
// `--rate %value%` — would never finish (boost 1.74); the values' '%' are written as "\%" first.
struct Substitutions : boost::program_options::error_with_option_name {  // reaches the protected map, legally
  static constexpr auto member = &Substitutions::m_substitutions;
};

std::string program_options_message(const boost::program_options::error& e) {
  using boost::program_options::error_with_option_name;
  if (const auto* named = dynamic_cast<const error_with_option_name*>(&e)) {
    auto copy = *named;
    for (auto& [placeholder, value] : copy.*Substitutions::member) {
      std::string safe;
      for (char c : value) safe += c == '%' ? std::string("\\%") : std::string(1, c);
      value = safe;
    }
    return copy.what();
  }
  return e.what();
}

}  // namespace

int main(int argc, char** argv) {
  // glibc gives every new thread an arena of its own (up to 8 per core), and the threads of a
  // batch (workers, read-ahead, a long trial's fits) leave freed blocks in theirs: a 10⁷-sample
  // run peaked 200 MB higher with the default. Four arenas keep 2-core batches unlocked.
  mallopt(M_ARENA_MAX, 4);
  // Ceres logs through glog to stderr (e.g. "covariance matrix is near rank deficient"); the
  // fits report such cases in their own results, so only fatal messages are let through.
  google::InitGoogleLogging("motionkit");
  FLAGS_minloglevel = google::GLOG_FATAL;
  motionkit::cli::install_console_filter();
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    print_overview();
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << "motionkit " << MOTIONKIT_VERSION << "\n";
    return 0;
  }
  const std::string name = args[0];
  args.erase(args.begin());
  for (const auto& command : motionkit::cli::commands()) {
    if (name != command.name) continue;
    try {
      return command.run(args);
    } catch (const motionkit::InputError& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 2;
    } catch (const motionkit::OptionError& e) {
      std::cerr << "error: " << motionkit::cli::with_config_origin(e.what()) << "\n";
      return 2;
    } catch (const boost::program_options::error& e) {
      std::cerr << "error: " << program_options_message(e) << " (see motionkit " << name << " --help)\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "error: unknown command '" << name << "'; see motionkit --help\n";
  return 2;
}
