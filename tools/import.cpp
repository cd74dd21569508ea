// motionkit import: recordings → HDF5 results file (format v1).

#include "cli.hpp"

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
  Batch batch(command, args, vm);
  batch.for_each_trial([&](const Trial& trial) { batch.writer().write_trial(trial); });
  return batch.finish("imported");
}

}  // namespace motionkit::cli
