#include "cli.hpp"
#include "console.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <future>
#include <iostream>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <mutex>

#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/quality/quality.hpp"

namespace motionkit::cli {

const Command& command_named(const std::string& name) {
  for (const auto& c : commands()) {
    if (name == c.name) return c;
  }
  throw Error("internal: no command " + name);
}

namespace {

void print_help(const Command& command, const po::options_description& options) {
  std::cout << "usage: " << command.usage << "\n\n" << command.summary << "\n\n" << options << "\n"
            << "Common options:\n"
            << "  -h [ --help ]         show this help and exit\n"
            << "  --config FILE         INI file of options (long flag names as keys, top level or in a\n"
            << "                        [" << command.name << "] section";
  for (const auto& section : command.config_sections) std::cout << ", [" << section << "]";
  std::cout << "); flags on the command line win\n";
}

// Boost reads "-1" into an unsigned option as its largest value; unsigned options take digits
// only. `where` prefixes the message ("" or "FILE:LINE: ").
void check_unsigned(const po::options_description& all, const po::option& o, const std::string& where) {
  const po::option_description* d = all.find_nothrow(o.string_key, false);
  const auto* typed = d ? dynamic_cast<const po::typed_value_base*>(d->semantic().get()) : nullptr;
  if (!typed) return;
  const std::type_info& type = typed->value_type();
  if (type != typeid(unsigned) && type != typeid(unsigned long) && type != typeid(unsigned long long)) return;
  for (const std::string& value : o.value) {
    const size_t first = value.find_first_not_of(" \t"), last = value.find_last_not_of(" \t");
    const std::string digits = first == std::string::npos ? "" : value.substr(first, last - first + 1);
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) {
      throw OptionError(where + (where.empty() ? "--" : "") + d->long_name() + " = '" + value +
                        "': must be a whole number ≥ 0");
    }
  }
}

// What a value of `type` must be, for messages: "a number", "a whole number in [0, 4294967295]".
std::string value_rule(const std::type_info& type) {
  auto whole = [](auto lo, auto hi) {
    return "a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  };
  if (type == typeid(double)) return "a number";
  if (type == typeid(int)) return whole(std::numeric_limits<int>::min(), std::numeric_limits<int>::max());
  if (type == typeid(unsigned)) return whole(0u, std::numeric_limits<unsigned>::max());
  if (type == typeid(unsigned long)) return whole(0ul, std::numeric_limits<unsigned long>::max());
  if (type == typeid(unsigned long long)) return whole(0ull, std::numeric_limits<unsigned long long>::max());
  if (type == typeid(bool)) return "true or false";
  return "a valid value";
}

// One `key = value` line of a config file; key is "section.name" inside a [section].
struct ConfigEntry {
  std::string key;
  std::string value;
  size_t line = 0;  // 1-based
};

// The entries of an INI config file. Grammar: `key = value` lines, `[section]` lines, blank
// lines; '#' starts a comment anywhere on a line; blanks around keys and values are dropped;
// LF or CRLF line ends; a UTF-8 byte-order mark is dropped. Throws InputError naming the file
// and the line for anything else (a line without '=', an unclosed or empty section name, an
// empty key, a NUL byte or other control character).
std::vector<ConfigEntry> read_config_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file + ": cannot open the config file");
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(file + ": cannot read the config file");
  if (bytes.rfind("\xEF\xBB\xBF", 0) == 0) bytes.erase(0, 3);
  const auto trim = [](std::string_view s) {
    const size_t b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
    return b == std::string_view::npos ? std::string_view() : s.substr(b, e - b + 1);
  };
  std::vector<ConfigEntry> entries;
  std::string section;
  size_t start = 0, line = 0;
  while (start < bytes.size()) {
    size_t end = bytes.find('\n', start);
    if (end == std::string::npos) end = bytes.size();
    std::string_view text(bytes.data() + start, end - start);
    start = end + 1;
    ++line;
    const std::string where = file + ":" + std::to_string(line) + ": ";
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    for (char c : text) {
      if (static_cast<unsigned char>(c) < 0x20 && c != '\t') {
        throw InputError(where + (c == 0 ? "NUL byte" : "control character") + "; a config file is text");
      }
    }
    text = trim(text.substr(0, text.find('#')));
    if (text.empty()) continue;
    if (text.front() == '[') {
      const std::string_view name = text.back() == ']' ? trim(text.substr(1, text.size() - 2)) : std::string_view();
      if (text.back() != ']' || name.empty()) {
        throw InputError(where + "'" + std::string(text) + "' is not a section header '[name]'");
      }
      section = name;
      continue;
    }
    const size_t equals = text.find('=');
    if (equals == std::string_view::npos) {
      throw InputError(where + "'" + std::string(text.substr(0, 60)) + (text.size() > 60 ? "...'" : "'") +
                       " is not 'key = value', '[section]' or a # comment");
    }
    const std::string_view key = trim(text.substr(0, equals));
    if (key.empty()) throw InputError(where + "no key before '='");
    entries.push_back({(section.empty() ? "" : section + ".") + std::string(key), std::string(trim(text.substr(equals + 1))), line});
  }
  return entries;
}

// Option → "FILE:LINE" of the config file line that set it, for the last parse().
std::map<std::string, std::string>& config_origins() {
  static std::map<std::string, std::string> origins;
  return origins;
}

}  // namespace

std::string with_config_origin(const std::string& message) {
  const size_t equals = message.find(" = ");
  if (equals == std::string::npos || equals == 0) return message;
  const size_t dashes = message.rfind("--", 0) == 0 ? 2 : 0;
  std::string name = message.substr(dashes, equals - dashes);
  std::replace(name.begin(), name.end(), '_', '-');
  const auto& origins = config_origins();
  const auto found = origins.find(name);
  if (found == origins.end() || message.rfind(found->second + ":", 0) == 0) return message;
  return found->second + ": " + message;
}

po::typed_value<unsigned>* threads_value() {
  return po::value<unsigned>()->default_value(0)->value_name("N")->notifier([](unsigned n) {
    if (n > kMaxThreads) {
      throw OptionError("--threads = " + std::to_string(n) + ": must be at most " + std::to_string(kMaxThreads) +
                        " (0 = all cores)");
    }
  });
}

std::optional<po::variables_map> parse(const Command& command, const std::vector<std::string>& args,
                                       const po::options_description& options, const char* positional) {
  po::options_description all;
  po::options_description common("Common options");
  common.add_options()("help,h", "show this help and exit")(
      "config", po::value<std::string>()->value_name("FILE"),
      "INI file of options: keys are the long flag names, top level or in a [command] section; flags win");
  all.add(options).add(common);
  po::positional_options_description pos;
  if (positional) pos.add(positional, -1);

  config_origins().clear();
  po::variables_map vm;
  const po::parsed_options from_command_line = po::command_line_parser(args).options(all).positional(pos).run();
  for (const po::option& o : from_command_line.options) check_unsigned(all, o, "");
  po::store(from_command_line, vm);
  if (vm.count("help")) {
    print_help(command, options);
    return std::nullopt;
  }
  if (vm.count("config")) {
    const std::string file = vm["config"].as<std::string>();
    po::parsed_options from_file(&all);
    std::map<std::string, size_t> first_line;  // option → the line that set it first
    std::map<std::string, boost::any> parsed;  // each value parsed as po::store will, to name its line
    for (const ConfigEntry& entry : read_config_file(file)) {
      const std::string where = file + ":" + std::to_string(entry.line) + ": ";
      std::string key = entry.key;
      const size_t dot = key.find('.');
      if (dot != std::string::npos) {
        const std::string section = key.substr(0, dot);
        bool known_section = false;
        for (const auto& c : commands()) known_section |= section == c.name;
        if (!known_section) throw OptionError(where + "unknown section [" + section + "]");
        const auto& also = command.config_sections;
        if (section != command.name && std::find(also.begin(), also.end(), section) == also.end()) {
          continue;  // another command's settings
        }
        key = key.substr(dot + 1);
        if (!all.find_nothrow(key, false)) {
          throw OptionError(where + "[" + section + "] " + key + ": not an option of 'motionkit " + command.name + "'");
        }
      } else if (!all.find_nothrow(key, false)) {
        throw OptionError(where + key + ": not an option of 'motionkit " + command.name + "'");
      }
      if (key == "config" || key == "help") throw OptionError(where + key + " cannot be set in a config file");
      po::option o(key, {entry.value});
      o.original_tokens = {key, entry.value};
      check_unsigned(all, o, where);
      const po::option_description& d = *all.find_nothrow(key, false);
      const auto first = first_line.try_emplace(key, entry.line).first;
      try {
        d.semantic()->parse(parsed[key], o.value, false);  // the bytes as they are: no UTF-8 conversion
      } catch (const po::multiple_occurrences&) {
        throw OptionError(where + key + " is set twice (first on line " + std::to_string(first->second) + ")");
      } catch (const po::error& e) {
        const auto* typed = dynamic_cast<const po::typed_value_base*>(d.semantic().get());
        throw OptionError(where + key + " = '" + entry.value + "': must be " +
                          (typed ? value_rule(typed->value_type()) : std::string(e.what())));
      }
      from_file.options.push_back(std::move(o));
    }
    po::store(from_file, vm);
    // The notifiers of the options the file set (the command line's win) run here first, so
    // that a value they refuse is named with its line; po::notify runs them again, to no effect.
    for (const auto& [key, line] : first_line) {
      const bool on_command_line = std::any_of(from_command_line.options.begin(), from_command_line.options.end(),
                                               [&, &key = key](const po::option& o) { return o.string_key == key; });
      if (on_command_line) continue;
      config_origins()[key] = file + ":" + std::to_string(line);
      try {
        all.find(key, false).semantic()->notify(vm[key].value());
      } catch (const Error& e) {
        throw OptionError(file + ":" + std::to_string(line) + ": " + e.what());
      }
    }
  }
  po::notify(vm);
  return vm;
}

po::options_description reader_options() {
  po::options_description o("Reader options");
  o.add_options()
    ("columns", po::value<std::string>()->value_name("MAP"),
     "CSV/TSV column roles, e.g. t=globalTime,x=indexXraw,y=indexYraw,z=indexZraw,trial=trialN,subject=subjName "
     "(roles t, x, y, z, trial, subject; default: columns named so)")
    ("time-unit", po::value<std::string>()->value_name("s|ms"),
     "unit of CSV/TSV, .mat and SVC time values (default s; SVC: ms when the median time step is ≥ 0.1, else s)")
    ("unit", po::value<std::string>()->value_name("m|cm|mm|px|device"),
     "position unit of CSV/TSV and .mat inputs (default m); overrides the unit stated by TRC/C3D files and the one "
     "SVC files imply (device with times in ms, mm with times in s)")
    ("scale", po::value<double>()->value_name("UNITS_PER_MM"),
     "SVC positions in device units: device units per mm (> 0); positions are divided by it and read in mm")
    ("to-unit", po::value<std::string>()->value_name("m|cm|mm"), "convert lengths to this unit")
    ("subject", po::value<std::string>()->default_value("subject")->value_name("ID"),
     "subject id for inputs without a subject column")
    ("marker", po::value<std::vector<std::string>>()->value_name("NAME"),
     "TRC/C3D marker to import (repeatable; default: every marker, one trial each)")
    ("analog", po::value<std::string>()->value_name("NAME[,NAME...]|all"),
     "C3D analog channels (ANALOG:LABELS) to read as channels beside the positions, at their own rate; "
     "all: every one")
    ("mat-variable", po::value<std::string>()->value_name("NAME"),
     ".mat variable (default: demos when present, else the only numeric matrix)")
    ("mat-orientation", po::value<std::string>()->default_value("auto")->value_name("auto|rows|columns"),
     ".mat matrix: one sample per row or per column")
    ("rate", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("HZ"),
     "CSV/TSV without a time column, .mat matrix without a time row/column: sample rate in Hz (0 = the file "
     "holds the times)")
    ("start-time", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("S"),
     "with --rate: the time of each trial's first sample, s")
    ("invalid-when", po::value<std::vector<std::string>>()->value_name("COLUMN[=VALUE]"),
     "CSV/TSV: samples whose COLUMN equals VALUE (without one: is nonzero/true) are invalid and treated as gaps, "
     "e.g. fingersOccluded=1 (repeatable)")
    ("derive", po::value<std::vector<std::string>>()->value_name("NAME=OP(A,B,...)"),
     "a trial derived from markers of each recording: NAME=distance(A,B) (1-D |A - B|), NAME=relative(A,B) "
     "(A - B), NAME=centroid(A,B,...) (mean position), e.g. aperture=distance(index,thumb) (repeatable; "
     "trial id <recording>_NAME)")
    ("derive-only", po::bool_switch(), "keep only the derived trials, not the markers they come from");
  return o;
}

ReadOptions read_options_from(const po::variables_map& vm) {
  ReadOptions r;
  if (vm.count("columns")) r.columns = parse_column_map(vm["columns"].as<std::string>());
  if (vm.count("time-unit")) r.time_unit = vm["time-unit"].as<std::string>();
  if (vm.count("scale")) {
    r.scale = vm["scale"].as<double>();
    if (!(r.scale > 0)) throw OptionError("--scale = " + format_number(r.scale) + ": must be > 0 (device units per mm)");
  }
  if (vm.count("unit")) r.unit = vm["unit"].as<std::string>();
  if (vm.count("to-unit")) r.to_unit = vm["to-unit"].as<std::string>();
  r.subject = vm["subject"].as<std::string>();
  if (vm.count("marker")) r.markers = vm["marker"].as<std::vector<std::string>>();
  if (vm.count("analog")) {
    const std::string list = vm["analog"].as<std::string>();
    for (size_t from = 0; from <= list.size();) {
      const size_t comma = std::min(list.find(',', from), list.size());
      std::string name = list.substr(from, comma - from);
      name.erase(0, name.find_first_not_of(" \t"));
      name.erase(name.find_last_not_of(" \t") + 1);
      if (name.empty()) throw OptionError("--analog '" + list + "': an empty channel name; give NAME[,NAME...] or all");
      r.analog.push_back(name);
      from = comma + 1;
    }
  }
  if (vm.count("mat-variable")) r.mat_variable = vm["mat-variable"].as<std::string>();
  r.mat_orientation = vm["mat-orientation"].as<std::string>();
  r.rate_hz = vm["rate"].as<double>();
  r.start_time = vm["start-time"].as<double>();
  if (vm.count("invalid-when")) {
    for (const auto& rule : vm["invalid-when"].as<std::vector<std::string>>()) r.invalid_when.push_back(parse_validity(rule));
  }
  if (vm.count("derive")) {
    for (const auto& spec : vm["derive"].as<std::vector<std::string>>()) r.derive.push_back(parse_derive(spec));
  }
  r.derive_only = vm.count("derive-only") && vm["derive-only"].as<bool>();
  r.validate();
  return r;
}

JsonObject config_json(const po::variables_map& vm, const std::vector<std::string>& except) {
  JsonObject json;
  for (const auto& [key, entry] : vm) {
    if (key == "help" || key == "config" || key == "resume") continue;  // how a run was invoked, not what it did
    if (std::find(except.begin(), except.end(), key) != except.end()) continue;
    const boost::any& v = entry.value();
    if (const auto* s = boost::any_cast<std::string>(&v)) json.set(key, *s);
    else if (const auto* d = boost::any_cast<double>(&v)) json.set(key, *d);
    else if (const auto* i = boost::any_cast<int>(&v)) json.set(key, static_cast<double>(*i));
    else if (const auto* u = boost::any_cast<uint64_t>(&v)) json.set(key, static_cast<double>(*u));
    else if (const auto* b = boost::any_cast<bool>(&v)) json.set(key, *b);
    else if (const auto* list = boost::any_cast<std::vector<std::string>>(&v)) json.set(key, *list);
  }
  return json;
}

std::string command_line(const std::string& command, const std::vector<std::string>& args) {
  std::string line = "motionkit " + command;
  for (const auto& a : args) {
    bool plain = !a.empty() && a.find_first_of(" \t\"'\\$") == std::string::npos;
    line += " " + (plain ? a : json_quote(a));
  }
  return line;
}

void Tally::fail(const std::string& message) {
  if (!quiet) std::cerr << "error: " << message << "\n";
  messages.push_back(message);
  positions.push_back(position);
  ++failed;
  ++total;
}

void Tally::fail_other(const std::string& message) {
  if (!quiet) std::cerr << "error: " << message << "\n";
  ++other_failures;
}

int Tally::finish() const {
  std::cerr << "processed " << (total - failed) << " of " << total << " trials; " << failed << " failed";
  if (other_failures) std::cerr << "; " << other_failures << " other failure" << (other_failures == 1 ? "" : "s");
  std::cerr << "\n";
  return failed || other_failures ? 2 : 0;
}

namespace {
std::mutex sampling_mutex;
std::map<std::filesystem::path, bool> sampling_of;  // input → event-driven
}  // namespace

void record_input_sampling(const std::filesystem::path& input, const std::vector<Trial>& trials) {
  std::lock_guard<std::mutex> lock(sampling_mutex);
  if (!sampling_of.count(input)) sampling_of[input] = looks_event_driven(trials);
}

std::optional<bool> input_event_driven(const std::filesystem::path& input) {
  std::lock_guard<std::mutex> lock(sampling_mutex);
  const auto it = sampling_of.find(input);
  if (it == sampling_of.end()) return std::nullopt;
  return it->second;
}

void for_each_input(const std::vector<std::filesystem::path>& inputs, const ReadOptions& options, Tally& tally,
                    const Consumer& consume) {
  for (const auto& input : inputs) {
    try {
      if (detect_format(input) == InputFormat::results) {
        // The next part is read while this one is processed (HDF5 serialises the reads with
        // the writes, but the computing threads need not wait for either).
        const size_t total = results_trial_count(input);
        if (total == 0) throw InputError(input.string() + ": holds no trials (no group under /subjects/*/trials)");
        auto read_part = [&input, &options](size_t first) {
          return std::async(std::launch::async, [&input, &options, first] { return read_results(input, options, first, kReadPart); });
        };
        std::future<ReadResult> next;
        if (total > 0) next = read_part(0);
        for (size_t first = 0; first < total; first += kReadPart) {
          ReadResult part = next.get();
          if (first + kReadPart < total) next = read_part(first + kReadPart);
          for (const auto& failure : part.failures) tally.fail(failure.message);
          record_input_sampling(input, part.trials);
          consume(part.trials, input, first, total);
        }
      } else {
        ReadResult result = read_input(input, options);
        if (result.trials.empty() && result.failures.empty()) throw InputError(input.string() + ": holds no trials");
        for (const auto& warning : result.warnings) std::cerr << "warning: " << warning << "\n";
        for (const auto& failure : result.failures) tally.fail(failure.message);
        record_input_sampling(input, result.trials);
        consume(result.trials, input, 0, result.trials.size());
      }
    } catch (const InputError& e) {
      tally.fail(e.what());
    }
  }
}

TrialSheetLoader::TrialSheetLoader(const po::variables_map& vm) {
  if (!vm.count("trials")) return;
  sheet_ = read_trial_sheet(vm["trials"].as<std::string>());
  active_ = true;
}

void TrialSheetLoader::apply(std::vector<Trial>& trials) {
  if (!active_) return;
  const SheetMatch match = apply_trial_sheet(sheet_, trials);
  const std::set<size_t> unused(match.unused_rows.begin(), match.unused_rows.end());
  for (const auto& row : sheet_.rows) {
    if (!unused.count(row.line)) used_rows_.insert(row.line);
  }
  without_row_.insert(without_row_.end(), match.trials_without_row.begin(), match.trials_without_row.end());
}

void TrialSheetLoader::report() const {
  if (!active_) return;
  if (!without_row_.empty()) {
    std::cerr << "warning: " << sheet_.source_file << ": no row for " << without_row_.size() << " trial"
              << (without_row_.size() == 1 ? "" : "s") << " (";
    for (size_t i = 0; i < without_row_.size() && i < 3; ++i) std::cerr << (i ? ", " : "") << without_row_[i];
    std::cerr << (without_row_.size() > 3 ? ", ...)" : ")") << "; they have no sheet metadata\n";
  }
  std::vector<size_t> unused;
  for (const auto& row : sheet_.rows) {
    if (!used_rows_.count(row.line)) unused.push_back(row.line);
  }
  if (!unused.empty()) {
    std::cerr << "warning: " << sheet_.source_file << ": " << unused.size() << " row" << (unused.size() == 1 ? "" : "s")
              << " match no imported trial (line";
    for (size_t i = 0; i < unused.size() && i < 5; ++i) std::cerr << (i ? ", " : " ") << unused[i];
    std::cerr << (unused.size() > 5 ? ", ...)" : ")") << "\n";
  }
}

namespace {

std::vector<std::filesystem::path> checked_inputs(const po::variables_map& vm, const std::string& command,
                                                  const std::filesystem::path& output) {
  if (!vm.count("input")) throw OptionError("no INPUT given; see motionkit " + command + " --help");
  if (!vm.count("output")) throw OptionError("no output given; pass -o OUT.h5");
  const auto inputs = expand_inputs(vm["input"].as<std::vector<std::string>>());
  std::vector<std::filesystem::path> all = inputs;
  if (vm.count("trials")) all.emplace_back(vm["trials"].as<std::string>());
  claim_output(output.empty() ? std::filesystem::path(vm["output"].as<std::string>()) : output, all, vm["force"].as<bool>(), command);
  return inputs;
}

}  // namespace

void lock_output(const std::filesystem::path& output) {
  static std::map<std::filesystem::path, std::unique_ptr<OutputLock>> held;  // released when the process exits
  const std::filesystem::path key = std::filesystem::absolute(output).lexically_normal();
  if (!held.count(key)) held[key] = std::make_unique<OutputLock>(output);
}

void claim_output(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs, bool force,
                  const std::string& command, OutputKind kind) {
  lock_output(output);
  check_output_path(output, inputs, force, command, kind);
}

po::options_description batch_options(const std::string& title, const std::string& input_help,
                                      const std::string& trials_help, bool threads) {
  po::options_description options(title);
  options.add_options()
    ("input", po::value<std::vector<std::string>>()->value_name("INPUT"), input_help.c_str())
    ("output,o", po::value<std::string>()->value_name("OUT.h5"), "results file to write")
    ("trials", po::value<std::string>()->value_name("META.csv"), trials_help.c_str())
    ("force", po::bool_switch(), "overwrite an existing output");
  if (threads) {
    options.add_options()("threads", threads_value(), "threads; 0 = all cores (the output does not depend on it)");
  }
  return options;
}

Batch::Batch(const Command& command, const std::vector<std::string>& args, const po::variables_map& vm,
             bool defer_output, const std::filesystem::path& output)
    : read_options_(read_options_from(vm)),
      output_(!output.empty() ? output : vm.count("output") ? std::filesystem::path(vm["output"].as<std::string>()) : std::filesystem::path()),
      inputs_(checked_inputs(vm, command.name, output)),
      sheet_(vm),
      header_{"motionkit", command_line(command.name, args), config_json(vm).dump()} {
  if (!defer_output) writer_.emplace(output_, header_);
}

std::vector<Batch::Listed> Batch::list_trials() const {
  std::vector<Listed> out;
  Tally quiet;
  quiet.quiet = true;
  TrialSheetLoader sheet = sheet_;
  for_each_input(inputs_, read_options_, quiet, [&](std::vector<Trial>& trials, const std::filesystem::path&, size_t, size_t) {
    sheet.apply(trials);
    for (const Trial& t : trials) out.push_back({t.subject, t.id, static_cast<size_t>(t.samples())});
  });
  return out;
}

ResultsWriter& Batch::writer() {
  if (!writer_) writer_.emplace(output_, header_);
  return *writer_;
}

void Batch::for_each_trial(const std::function<void(const Trial&)>& process) {
  for_each_trial<char>(
      1, [](const Trial&, const std::filesystem::path&) { return char{}; },
      [&](const Trial& trial, char&) { process(trial); });
}

Progress::Progress()
    : start_(std::chrono::steady_clock::now()), last_(start_), terminal_(::isatty(STDERR_FILENO)) {}

void Progress::update(const std::filesystem::path& input, size_t done, size_t total) {
  if (input != input_) {
    done_before_ += last_done_;
    input_ = input;
  }
  last_done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (elapsed < 1.0 || (!terminal_ && since < 10.0) || (terminal_ && since < 0.2)) return;
  last_ = now;
  const double rate = static_cast<double>(done_before_ + done) / elapsed;
  const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
  char line[256];
  std::snprintf(line, sizeof line, "%s: %zu/%zu trials, %.1f trials/s, ETA %.0f s", input.filename().string().c_str(),
                done, total, rate, eta);
  if (terminal_) {
    const int width = 24;
    const int filled = total ? static_cast<int>(static_cast<double>(width) * static_cast<double>(done) / static_cast<double>(total)) : width;
    raw_stderr() << "\r";
    std::cerr << "[" << std::string(static_cast<size_t>(filled), '#') << std::string(static_cast<size_t>(width - filled), ' ')
              << "] " << line << "   " << std::flush;
  } else {
    std::cerr << "progress: " << line << "\n";
  }
  shown_ = true;
}

StageProgress::StageProgress(std::string label)
    : label_(std::move(label)), start_(std::chrono::steady_clock::now()), last_(start_),
      terminal_(::isatty(STDERR_FILENO)) {}

StageProgress::~StageProgress() {
  if (shown_ && terminal_) std::cerr << "\n";
}

void StageProgress::operator()(const std::string& stage, Eigen::Index done, Eigen::Index total) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double since = std::chrono::duration<double>(now - last_).count();
  const bool changed = stage != stage_;
  if (elapsed < 2.0 || (!changed && since < (terminal_ ? 2.0 : 10.0) && done < total)) return;
  stage_ = stage;
  last_ = now;
  char line[512];
  std::snprintf(line, sizeof line, "%s: %s %lld/%lld (%.0f%%), %.0f s", label_.c_str(), stage.c_str(),
                static_cast<long long>(done), static_cast<long long>(total),
                total > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total) : 100.0, elapsed);
  if (terminal_) {
    raw_stderr() << "\r";
    std::cerr << line << "   " << std::flush;
  }
  else std::cerr << "progress: " << line << "\n";
  shown_ = true;
}

void Progress::finish() {
  if (shown_ && terminal_) std::cerr << "\n";
  shown_ = false;
}

void Batch::mark_failed(const std::string& message) {
  std::cerr << "error: " << message << "\n";
  ++tally_.failed;
}

int Batch::finish(const std::string& what, bool even_empty) {
  const size_t written = done_;
  if (written == 0 && !even_empty) {
    std::cout << output_.string() << " not written: no trial could be " << what << "\n";
    return tally_.finish();
  }
  writer().commit();
  std::cout << "wrote " << output_.string() << ": " << written << " " << what << " trials\n";
  return tally_.finish();
}

std::vector<double> parse_number_list(const std::string& field, const std::string& text) {
  std::vector<double> values;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    try {
      size_t used = 0;
      double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      values.push_back(v);
    } catch (const std::exception&) {
      throw OptionError(field + " = '" + text + "': '" + item + "' is not a number");
    }
    start = end + 1;
  }
  return values;
}

}  // namespace motionkit::cli
