// motionkit import: recordings → HDF5 results file (format v1).

#include "cli.hpp"

namespace motionkit::cli {

int run_import(const std::vector<std::string>& args) {
  const Command& command = command_named("import");
  po::options_description options = batch_options(
      "Import options", "input files or directories",
      "trial sheet: columns subject, trial and any of target_width, target_x/y/z, condition, ...", false);
  options.add(reader_options());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  Batch batch(command, args, vm);
  batch.for_each_trial([&](const Trial& trial) { batch.writer().write_trial(trial); });
  return batch.finish("imported");
}

}  // namespace motionkit::cli
