// motionkit info: what a recording or results file holds.

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>

#include "cli.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/smoothing/smoother.hpp"
#include "stages.hpp"

namespace motionkit::cli {
namespace {

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// What the data quality step and the smoother's segments make of one trial.
struct TrialQuality {
  QualityReport report;
  Eigen::Index bridged = 0, unsupported = 0, segments = 0;
};

TrialQuality check(const Trial& trial, const QualityOptions& quality, double max_gap) {
  TrialQuality q;
  const CheckedRecording checked = check_recording(trial, quality);
  q.report = checked.report;
  const Trial& input = checked.smoother_input(trial);
  const auto segments = data_segments(input.t, input.positions, max_gap, checked.breaks);
  q.segments = static_cast<Eigen::Index>(segments.size());
  Eigen::Index covered = 0;
  for (const auto& g : segments) {
    covered += g.last - g.first + 1;
    q.bridged += g.last - g.first + 1 - g.observed;
  }
  q.unsupported = input.samples() - covered;
  return q;
}

void describe(const std::vector<Trial>& trials, bool per_trial, const QualityOptions& quality, double max_gap) {
  std::set<std::string> subjects, units;
  size_t samples = 0, gap_samples = 0, gap_trials = 0;
  std::vector<double> durations, rates, min_rates, max_rates;
  std::set<Eigen::Index> dims;
  std::vector<TrialQuality> checks;
  TrialQuality total;
  size_t event_trials = 0, marked_events = 0;
  std::map<std::string, std::string> channels;  // name → unit, over every trial
  for (const Trial& t : trials) {
    for (const Channel& c : t.channels) channels.emplace(c.name, c.unit);
    marked_events += t.events.size();
    subjects.insert(t.subject);
    units.insert(t.unit);
    dims.insert(t.dims());
    samples += static_cast<size_t>(t.samples());
    const auto gaps = static_cast<size_t>(t.gap_samples());
    gap_samples += gaps;
    gap_trials += gaps > 0;
    durations.push_back(t.duration());
    const SamplingSummary s = sampling_summary(t.t);
    if (t.samples() > 1) {
      rates.push_back(s.median_hz);
      min_rates.push_back(s.min_hz);
      max_rates.push_back(s.max_hz);
    }
    checks.push_back(check(t, quality, max_gap));
    const TrialQuality& q = checks.back();
    total.report.invalid += q.report.invalid;
    total.report.held += q.report.held;
    total.report.spikes += q.report.spikes;
    total.report.jumps += q.report.jumps;
    total.bridged += q.bridged;
    total.unsupported += q.unsupported;
    total.segments += q.segments;
    event_trials += q.report.events;
  }
  auto joined = [](const auto& set) {
    std::string out;
    for (const auto& v : set) {
      if (!out.empty()) out += ",";
      if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) out += v;
      else out += std::to_string(v);
    }
    return out;
  };
  std::cout << "  trials: " << trials.size() << "\n"
            << "  subjects: " << subjects.size() << " (" << joined(subjects) << ")\n"
            << "  samples: " << samples << "\n"
            << "  dimensions: " << joined(dims) << "\n"
            << "  unit: " << joined(units) << "\n";
  if (!durations.empty()) {
    std::cout << "  duration per trial (s): median " << fixed(median(durations), 3) << ", min "
              << fixed(*std::min_element(durations.begin(), durations.end()), 3) << ", max "
              << fixed(*std::max_element(durations.begin(), durations.end()), 3) << "\n";
  }
  if (!rates.empty()) {
    std::cout << "  sample rate (Hz): median " << fixed(median(rates), 2) << ", min "
              << fixed(*std::min_element(min_rates.begin(), min_rates.end()), 2) << ", max "
              << fixed(*std::max_element(max_rates.begin(), max_rates.end()), 2) << "\n";
  }
  std::cout << "  gaps: " << gap_samples << " samples with NaN in " << gap_trials << " trials\n"
            << "  data quality (--max-gap " << format_number(max_gap) << " s): " << total.report.invalid
            << " invalid, " << total.report.held << " held values, " << total.report.spikes << " spike samples, "
            << total.report.jumps << " jumps; " << total.bridged << " samples bridged, " << total.unsupported
            << " without support; " << total.segments << " segments; " << event_trials << " event-driven trials\n";
  if (!channels.empty()) {
    std::cout << "  channels:";
    for (const auto& [name, unit] : channels) std::cout << " " << name << (unit.empty() ? "" : " (" + unit + ")");
    std::cout << "\n";
  }
  if (marked_events > 0) std::cout << "  events: " << marked_events << " (the trials' events tables)\n";
  if (per_trial) {
    std::cout << "  subject\ttrial\tsamples\tduration_s\trate_hz\tgaps\tinvalid\theld\tspikes\tjumps\tbridged\t"
                 "unsupported\tsegments\tevents\tunit\n";
    for (size_t i = 0; i < trials.size(); ++i) {
      const Trial& t = trials[i];
      const TrialQuality& q = checks[i];
      std::cout << "  " << t.subject << "\t" << t.id << "\t" << t.samples() << "\t" << fixed(t.duration(), 4) << "\t"
                << fixed(sampling_summary(t.t).median_hz, 3) << "\t" << t.gap_samples() << "\t" << q.report.invalid
                << "\t" << q.report.held << "\t" << q.report.spikes << "\t" << q.report.jumps << "\t" << q.bridged
                << "\t" << q.unsupported << "\t" << q.segments << "\t" << (q.report.events ? 1 : 0) << "\t" << t.unit
                << "\n";
    }
  }
}

}  // namespace

int run_info(const std::vector<std::string>& args) {
  const Command& command = command_named("info");
  po::options_description options("Info options");
  options.add_options()
    ("input", po::value<std::vector<std::string>>()->value_name("FILE"), "files or directories to describe")
    ("per-trial", po::bool_switch(),
     "also list every trial: samples, duration, rate, gaps, invalid, held, spikes, jumps, bridged, unsupported, "
     "segments, events, unit");
  options.add(quality_flags());
  options.add(reader_options());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  if (!vm.count("input")) throw OptionError("no FILE given; see motionkit info --help");
  const ReadOptions read_options = read_options_from(vm);
  const bool per_trial = vm["per-trial"].as<bool>();
  const QualityOptions quality = quality_from(vm);
  const double max_gap = vm["max-gap"].as<double>();
  Tally tally;
  for (const auto& path : expand_inputs(vm["input"].as<std::vector<std::string>>())) {
    try {
      const InputFormat format = detect_format(path);
      ReadResult result = read_input(path, read_options);
      std::cout << path.string() << " (" << format_name(format) << ")\n";
      for (const auto& warning : result.warnings) std::cerr << "warning: " << warning << "\n";
      if (format == InputFormat::results) {
        const ResultsContents contents = inspect_results(path);
        std::cout << "  format: " << contents.format << " version " << contents.format_version << ", written by motionkit "
                  << contents.software_version << " at " << contents.created << "\n";
        std::map<std::string, size_t> stages;
        for (const auto& t : contents.trials) {
          for (const auto& s : t.stages) ++stages[s];
        }
        std::cout << "  stages:";
        if (stages.empty()) std::cout << " raw only";
        for (const auto& [stage, count] : stages) std::cout << " " << stage << " (" << count << " trials)";
        if (contents.has_summary) std::cout << " summary";
        std::cout << "\n";
        const ResultsReader reader(path);
        const auto shard = reader.attribute("shard/trials", "shard"), shards = reader.attribute("shard/trials", "shards");
        const auto run = reader.attribute("shard/trials", "run"), total = reader.attribute("shard/trials", "run_trials");
        if (shard && shards && run && total) {
          std::cout << "  shard: " << to_string(*shard) << " of " << to_string(*shards) << " of run " << to_string(*run) << " ("
                    << contents.trials.size() << " of its " << to_string(*total) << " trials; motionkit merge puts the shards together)\n";
        }
        if (const auto missing = reader.attribute("merge/shards", "missing_shards")) {
          std::cout << "  merged without shards " << to_string(*missing) << " (--allow-partial; /merge/shards)\n";
        }
      }
      QualityOptions file_quality = quality;
      if (file_quality.sampling == "auto") file_quality.sampling = looks_event_driven(result.trials) ? "events" : "regular";
      describe(result.trials, per_trial, file_quality, max_gap);
      tally.total += result.trials.size();
      for (const auto& f : result.failures) tally.fail(f.message);
    } catch (const InputError& e) {
      tally.fail(e.what());
    }
  }
  return tally.failed ? tally.finish() : 0;
}

}  // namespace motionkit::cli
