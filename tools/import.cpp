// motionkit import: recordings → HDF5 results file (format v1).

#include <iostream>
#include <set>

#include "cli.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"

namespace motionkit::cli {

int run_import(const std::vector<std::string>& args) {
  const Command& command = command_named("import");
  po::options_description options("Import options");
  options.add_options()
    ("input", po::value<std::vector<std::string>>()->value_name("INPUT"), "input files or directories")
    ("output,o", po::value<std::string>()->value_name("OUT.h5"), "results file to write")
    ("trials", po::value<std::string>()->value_name("META.csv"),
     "trial sheet: columns subject, trial and any of target_width, target_x/y/z, condition, ...")
    ("force", po::bool_switch(), "overwrite an existing output");
  options.add(reader_options());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  if (!vm.count("input")) throw OptionError("no INPUT given; see motionkit import --help");
  if (!vm.count("output")) throw OptionError("no output given; pass -o OUT.h5");
  const ReadOptions read_options = read_options_from(vm);
  const std::filesystem::path output = vm["output"].as<std::string>();
  const auto inputs = expand_inputs(vm["input"].as<std::vector<std::string>>());
  std::vector<std::filesystem::path> all_inputs = inputs;

  if (vm.count("trials")) all_inputs.emplace_back(vm["trials"].as<std::string>());
  check_output_path(output, all_inputs, vm["force"].as<bool>());
  TrialSheetLoader sheet(vm);

  ResultsWriter writer(output, {"motionkit", command_line(command.name, args), config_json(vm).dump()});
  Tally tally;
  std::set<std::string> subjects;
  for_each_input(inputs, read_options, tally, [&](std::vector<Trial>& trials) {
    sheet.apply(trials);
    for (const Trial& trial : trials) {
      try {
        writer.write_trial(trial);
        subjects.insert(trial.subject);
        ++tally.total;
      } catch (const InputError& e) {
        tally.fail(e.what());
      }
    }
  });
  sheet.report();
  const size_t written = tally.total - tally.failed;
  if (written == 0) {
    std::cout << output.string() << " not written: no trial could be read\n";
    return tally.finish();
  }
  writer.commit();
  std::cout << "wrote " << output.string() << ": " << written << " trials of " << subjects.size() << " subject"
            << (subjects.size() == 1 ? "" : "s") << "\n";
  return tally.finish();
}

}  // namespace motionkit::cli
