// motionkit export: a /summary table of a results file as tidy CSV (RFC 4180: header row, one
// row per entry, comma-separated, "\n" line ends; NaN as an empty field; a field quoted when it
// holds a comma, quote or line break, its quotes doubled), written through an OutputFile
// (synced, marked, renamed into place). Text cells that a spreadsheet would take for a formula
// (beginning with =, +, -, @, tab or carriage return) get a leading ' unless --raw-text.

#include <cmath>
#include <iostream>

#include "cli.hpp"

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
}  // namespace

int run_export(const std::vector<std::string>& args) {
  const Command& command = command_named("export");
  po::options_description options("Export options");
  options.add_options()
    ("input", po::value<std::vector<std::string>>()->value_name("RESULTS.h5"), "a results file written by motionkit run or fitts")
    ("table", po::value<std::string>()->default_value("movements")->value_name("movements|subjects|trials|failures|fitts|fitts_conditions"),
     "which /summary table")
    ("output,o", po::value<std::string>()->value_name("FILE.csv"), "CSV file to write")
    ("raw-text", po::bool_switch(), "write text cells as they are (by default a cell beginning with =, +, -, @, tab "
                                    "or carriage return gets a leading ' so that a spreadsheet shows it as text)")
    ("force", po::bool_switch(), "overwrite an existing output");
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  if (!vm.count("input") || vm["input"].as<std::vector<std::string>>().size() != 1) {
    throw OptionError("give one results file; see motionkit export --help");
  }
  if (!vm.count("output")) throw OptionError("no output given; pass -o FILE.csv");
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
