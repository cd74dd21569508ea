// motionkit fitts: per subject, ISO 9241-9 effective measures, Fitts'-law regressions (Shannon,
// Fitts, square root; per --by group and pooled), throughput and the Table 1 rules of paper 000,
// from each trial's main movement or from a trial-level table (--table, no trajectories).

#include <iostream>
#include <map>
#include <sstream>

#include "cli.hpp"
#include "motionkit/fitts/fitts.hpp"
#include "motionkit/io/fitts_table.hpp"
#include "motionkit/io/output.hpp"
#include "stages.hpp"
#include "summary.hpp"

namespace motionkit::cli {

namespace {

struct FittsTrial {
  Analysed analysed;
  std::optional<FittsMovement> movement;  // absent when the trial has no movement
};

// Per subject the statistics: written, gathered for /summary, a subject without them a failure.
// Returns the subjects without statistics' messages.
std::vector<std::string> write_subjects(ResultsWriter& writer, const std::map<std::string, std::vector<FittsMovement>>& subjects,
                                        const FittsSettings& settings) {
  Table fitts, conditions;
  std::vector<std::string> failed;
  RowSet subjects_table;
  for (const auto& [subject, movements] : subjects) {
    try {
      const FittsResult r = fitts_statistics(movements, settings.statistics);
      write_fitts(writer, subject, r, settings, fitts, conditions);
      RowSet::Row row{{"subject", subject}, {"movements", static_cast<double>(movements.size())}};
      std::vector<std::string> order = {"subject", "movements"};
      add_fitts_columns(row, order, r);
      subjects_table.add(row, order);
    } catch (const InputError& e) {
      failed.push_back("subject " + subject + ": no Fitts statistics: " + e.what());
    }
  }
  write_fitts_summary(writer, fitts, conditions);
  writer.write_table("summary/subjects", subjects_table.table({"subject", "movements"}, {"subject"}));
  return failed;
}

}  // namespace

int run_fitts(const std::vector<std::string>& args) {
  const Command& command = command_named("fitts");
  po::options_description own = fitts_flags();
  own.add_options()
    ("table", po::value<std::string>()->value_name("FILE"),
     "a trial-level table (CSV/TSV: subject, A, W, MT, optional start/target/end coordinates, hit, condition "
     "and --by columns; names mapped with --columns ROLE=NAME,...) instead of trajectories");
  own.add(invariant_flags());
  const po::options_description options = analysis_options(
      "Fitts options", "trial sheet with target_width (and amplitude, condition, click times) per trial", true, own);
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const FittsSettings settings = fitts_settings_from(vm);

  if (vm.count("table")) {
    if (vm.count("input")) throw OptionError("--table reads trials from FILE: give no INPUT as well");
    if (vm.count("trials")) throw OptionError("--table reads trials from FILE: --trials does not apply");
    if (settings.mt != "fit" || settings.mt_from != "movement") {
      throw OptionError("mt = '" + settings.mt + "': with --table MT is the table's MT column (map it with --columns MT=NAME)");
    }
    if (!vm.count("output")) throw OptionError("no output given; pass -o OUT.h5");
    const std::filesystem::path table = vm["table"].as<std::string>(), output = vm["output"].as<std::string>();
    claim_output(output, {table}, vm["force"].as<bool>(), command.name);
    FittsTableOptions o;
    if (vm.count("columns")) {
      std::stringstream list(vm["columns"].as<std::string>());
      for (std::string entry; std::getline(list, entry, ',');) {
        const size_t eq = entry.find('=');
        if (eq == std::string::npos || eq == 0) {
          throw OptionError("columns = '" + vm["columns"].as<std::string>() + "': entry '" + entry +
                            "' must be ROLE=NAME");
        }
        o.columns[entry.substr(0, eq)] = entry.substr(eq + 1);
      }
    }
    o.by = settings.by;
    std::map<std::string, std::vector<FittsMovement>> subjects;
    const auto trials = read_fitts_table(table, o);
    for (const auto& t : trials) subjects[t.subject.empty() ? "all" : t.subject].push_back(t.movement);
    FittsSettings table_settings = settings;
    table_settings.mt = "column:MT";
    table_settings.mt_from = "table";
    ResultsWriter writer(output, {"motionkit", command_line(command.name, args), config_json(vm).dump()});
    for (const auto& [subject, movements] : subjects) writer.add_subject(subject);
    const auto failed = write_subjects(writer, subjects, table_settings);
    for (const auto& f : failed) std::cerr << "error: " << f << "\n";
    if (failed.size() == subjects.size()) {
      std::cerr << "error: no subject has Fitts statistics; " << output.string() << " not written\n";
      return 2;
    }
    writer.commit();
    std::cout << "wrote " << output.string() << ": " << trials.size() << " trials of " << subjects.size()
              << " subject" << (subjects.size() == 1 ? "" : "s") << " from " << table.string() << "\n";
    return failed.empty() ? 0 : 2;
  }

  const PipelineOptions pipeline =
      pipeline_options(analysis_smoothing(vm), minimum_jerk_only(), invariant_options_from(vm));
  Batch batch(command, args, vm);
  std::map<std::string, std::vector<FittsMovement>> subjects;
  std::vector<std::string> without_movement;
  batch.for_each_trial<FittsTrial>(
      vm["threads"].as<unsigned>(),
      [&](const Trial& trial, const std::filesystem::path& input) {
        FittsTrial f;
        f.analysed = analyse(trial, input, pipeline, vm);
        f.movement = fitts_movement(trial, f.analysed.result, settings);
        return f;
      },
      [&](const Trial& trial, FittsTrial& f) {
        batch.writer().write_trial(trial);
        write_analysed(batch.writer(), trial, f.analysed, vm["series"].as<bool>());
        if (f.movement) subjects[trial.subject].push_back(*f.movement);
        else without_movement.push_back(trial.label());
      });
  if (!without_movement.empty()) {
    std::cerr << "warning: " << without_movement.size() << " trial" << (without_movement.size() == 1 ? "" : "s")
              << " without a movement left out of the Fitts statistics (";
    for (size_t i = 0; i < without_movement.size() && i < 5; ++i) std::cerr << (i ? ", " : "") << without_movement[i];
    std::cerr << (without_movement.size() > 5 ? ", ...)\n" : ")\n");
  }
  for (const auto& f : write_subjects(batch.writer(), subjects, settings)) batch.fail_other(f);
  return batch.finish("analysed");
}

}  // namespace motionkit::cli
