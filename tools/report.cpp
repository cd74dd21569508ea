// motionkit report: a self-contained HTML report of a results file written by motionkit run
// (reports/, docs/report.md).

#include <iostream>

#include "cli.hpp"
#include "motionkit/report/report.hpp"

namespace motionkit::cli {

int run_report(const std::vector<std::string>& args) {
  const Command& command = command_named("report");
  report::ReportOptions defaults;
  po::options_description options("Report options");
  options.add_options()
    ("input", po::value<std::vector<std::string>>()->value_name("RESULTS.h5"), "a results file written by motionkit run")
    ("output,o", po::value<std::string>()->value_name("DIR"), "report directory to write (index.html and a page per subject)")
    ("max-trials", po::value<size_t>()->default_value(defaults.max_trials)->value_name("N"),
     "trials per subject page with their figures inline; the others' are drawn when opened")
    ("trial", po::value<std::string>()->value_name("SUBJECT/TRIAL"),
     "the trial of the derivative and λ panels (default: each subject's first trial with a movement)")
    ("lambda-points", po::value<int>()->default_value(defaults.lambda_points)->value_name("N"),
     "λ values of the jerk-vs-error trade-off panel")
    ("force", po::bool_switch(), "replace an existing report directory");
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  if (!vm.count("input") || vm["input"].as<std::vector<std::string>>().size() != 1) {
    throw OptionError("give one results file; see motionkit report --help");
  }
  if (!vm.count("output")) throw OptionError("no output given; pass -o DIR");
  report::ReportOptions o;
  o.max_trials = vm["max-trials"].as<size_t>();
  o.lambda_points = vm["lambda-points"].as<int>();
  if (vm.count("trial")) o.trial = vm["trial"].as<std::string>();
  o.force = vm["force"].as<bool>();
  const std::filesystem::path input = vm["input"].as<std::vector<std::string>>()[0];
  const std::filesystem::path output = vm["output"].as<std::string>();
  const report::ReportSummary summary = report::write_report(input, output, o);
  std::cout << "wrote " << summary.pages.front().string() << " (" << summary.pages.size() << " pages, "
            << summary.figures << " figures";
  if (summary.deferred_trials) {
    std::cout << "; " << summary.deferred_trials << " more trials' figures in " << summary.scripts.size()
              << " scripts, drawn when opened";
  }
  std::cout << ")\n";
  return 0;
}

}  // namespace motionkit::cli
