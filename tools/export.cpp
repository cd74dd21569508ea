// motionkit export: a /summary table of a results file as tidy CSV (RFC 4180: header row, one
// row per entry, comma-separated, "\n" line ends; NaN as an empty field; a field quoted when it
// holds a comma, quote or line break, its quotes doubled), written through an OutputFile
// (synced, marked, renamed into place). Text cells that a spreadsheet would take for a formula
// (beginning with =, +, -, @, tab or carriage return) get a leading ' unless --raw-text.
// With --bids DIR: the trials (raw samples, channels, events; the smoothed trajectory as a
// derivative dataset) as a BIDS motion dataset (io/bids.hpp), written through an
// OutputDirectory (built under a temporary name, synced, put in place whole).

#include <cmath>
#include <iostream>

#include "cli.hpp"
#include "motionkit/io/bids.hpp"
#include "motionkit/io/reader.hpp"

namespace motionkit::cli {

namespace {
std::string csv_field(const std::string& text, bool raw) {
  const bool formula = !raw && !text.empty() && std::string_view("=+-@\t\r").find(text[0]) != std::string_view::npos;
  const std::string s = formula ? "'" + text : text;
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

int export_bids(const Command& command, const std::filesystem::path& input, const std::filesystem::path& output, bool force) {
  claim_output(output, {input}, force, command.name, OutputKind::directory);
  const BidsExportOptions options;
  options.validate();
  ReadResult read = read_input(input, ReadOptions{});
  for (const auto& failure : read.failures) std::cerr << "warning: " << failure.message << " (not exported)\n";
  if (read.trials.empty()) throw InputError(input.string() + ": holds no trials to export");
  const bool smoothed = detect_format(input) == InputFormat::results && results_have_stage(input, "smooth");
  std::vector<BidsTrialData> trials;
  size_t with_smooth = 0;
  for (auto& trial : read.trials) {
    BidsTrialData d;
    if (smoothed) d.smooth = read_trial_kinematics(input, trial);
    with_smooth += d.smooth.has_value();
    d.trial = std::move(trial);
    trials.push_back(std::move(d));
  }
  const BidsFiles files = bids_dataset(trials, options);
  for (const auto& warning : files.warnings) std::cerr << "warning: " << warning << "\n";
  OutputDirectory dir(output, command.name);
  for (const auto& file : files.files) dir.write_file(file.first, file.second);
  dir.commit();
  std::cout << "wrote " << output.string() << ": BIDS motion dataset of " << trials.size() << " trial"
            << (trials.size() == 1 ? "" : "s") << " (" << files.files.size() << " files)";
  if (with_smooth) std::cout << ", " << with_smooth << " smoothed in derivatives/motionkit/";
  std::cout << "\n";
  return 0;
}
}  // namespace

int run_export(const std::vector<std::string>& args) {
  const Command& command = command_named("export");
  po::options_description options("Export options");
  options.add_options()
    ("input", po::value<std::vector<std::string>>()->value_name("RESULTS.h5"),
     "a results file written by motionkit run or fitts (with --bids: any input a reader takes)")
    ("table", po::value<std::string>()->default_value("movements")->value_name("movements|subjects|trials|failures|fitts|fitts_conditions"),
     "which /summary table")
    ("output,o", po::value<std::string>()->value_name("FILE.csv"), "CSV file to write")
    ("bids", po::value<std::string>()->value_name("DIR"),
     "instead of a table: write the trials as a BIDS motion dataset (BIDS 1.9.0) in the new directory DIR, with "
     "their smoothed data (when the file has smooth/) under DIR/derivatives/motionkit/ (docs/formats.md)")
    ("raw-text", po::bool_switch(), "write text cells as they are (by default a cell beginning with =, +, -, @, tab "
                                    "or carriage return gets a leading ' so that a spreadsheet shows it as text)")
    ("force", po::bool_switch(), "overwrite an existing output");
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  if (!vm.count("input") || vm["input"].as<std::vector<std::string>>().size() != 1) {
    throw OptionError("give one results file; see motionkit export --help");
  }
  if (vm.count("bids")) {
    if (vm.count("output")) throw OptionError("--bids writes a directory; give either --bids DIR or -o FILE.csv");
    if (!vm["table"].defaulted() || vm["raw-text"].as<bool>()) {
      throw OptionError("--table and --raw-text are for -o FILE.csv; --bids writes every trial, not a table");
    }
    return export_bids(command, vm["input"].as<std::vector<std::string>>()[0], vm["bids"].as<std::string>(), vm["force"].as<bool>());
  }
  if (!vm.count("output")) throw OptionError("no output given; pass -o FILE.csv (or --bids DIR)");
  const std::string name = vm["table"].as<std::string>();
  if (name != "movements" && name != "subjects" && name != "trials" && name != "failures" && name != "fitts" &&
      name != "fitts_conditions") {
    throw OptionError("table = '" + name + "': must be movements, subjects, trials, failures, fitts or fitts_conditions");
  }
  const std::filesystem::path input = vm["input"].as<std::vector<std::string>>()[0];
  const std::filesystem::path output = vm["output"].as<std::string>();
  claim_output(output, {input}, vm["force"].as<bool>(), command.name);
  const bool raw = vm["raw-text"].as<bool>();
  const auto table = read_table(input, "summary/" + name);
  if (!table) throw InputError(input.string() + ": no /summary/" + name + " (written by motionkit run" +
                                (name.rfind("fitts", 0) == 0 ? std::string(" and motionkit fitts)") : std::string(")")));
  OutputFile file(output, command.name);
  {
    std::ostream& out = file.stream();
    for (size_t c = 0; c < table->names.size(); ++c) out << (c ? "," : "") << csv_field(table->names[c], raw);
    out << "\n";
    for (size_t r = 0; r < table->rows(); ++r) {
      for (size_t c = 0; c < table->columns.size(); ++c) {
        if (c) out << ",";
        std::visit(
            [&](const auto& values) {
              using V = std::decay_t<decltype(values)>;
              if constexpr (std::is_same_v<V, std::vector<std::string>>) out << csv_field(values[r], raw);
              else if constexpr (std::is_same_v<V, std::vector<double>>) {
                if (std::isfinite(values[r])) out << format_number(values[r]);
                else if (!std::isnan(values[r])) out << (values[r] > 0 ? "inf" : "-inf");
              } else {
                out << values[r];
              }
            },
            table->columns[c]);
      }
      out << "\n";
    }
  }
  file.commit();
  std::cout << "wrote " << output.string() << ": " << table->rows() << " rows × " << table->names.size()
            << " columns of /summary/" << name << "\n";
  return 0;
}

}  // namespace motionkit::cli
