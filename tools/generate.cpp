// motionkit generate: synthetic recordings with exact ground truth.

#include <iostream>
#include <optional>

#include "cli.hpp"
#include "motionkit/datasets/handwriting.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/io/csv.hpp"
#include "motionkit/io/results.hpp"

namespace motionkit::cli {

int run_generate(const std::vector<std::string>& args) {
  const Command& command = command_named("generate");
  const GenerateOptions defaults;
  po::options_description options("Generate options");
  options.add_options()
    ("kind", po::value<std::string>()->value_name("KIND"), "reach, macc, via, sines, recording, fitts, submovements or lasa")
    ("output,o", po::value<std::string>()->value_name("FILE.csv"),
     "tidy CSV to write; ground truth goes to FILE.truth.h5 (and the trial sheet of fitts to FILE.trials.csv)")
    ("seed", po::value<uint64_t>()->default_value(defaults.seed), "random seed")
    ("rate", po::value<double>()->default_value(defaults.rate_hz, format_number(defaults.rate_hz))->value_name("HZ"), "sample rate, Hz")
    ("noise-sd", po::value<double>()->default_value(defaults.noise_sd, format_number(defaults.noise_sd))->value_name("M"), "position noise SD, m")
    ("subjects", po::value<int>()->default_value(defaults.subjects), "number of subjects")
    ("trials", po::value<int>()->default_value(defaults.trials)->value_name("N"),
     "trials per subject (fitts: repetitions per amplitude × width condition)")
    ("dims", po::value<int>()->default_value(defaults.dims), "coordinates: 1, 2 or 3")
    ("amplitude", po::value<double>()->default_value(defaults.amplitude, format_number(defaults.amplitude))->value_name("M"), "movement extent, m")
    ("duration", po::value<double>()->default_value(defaults.duration, format_number(defaults.duration))->value_name("S"),
     "movement duration, s (0 = the kind's default: 0.8; via 2.0; sines 4.0)")
    ("rest", po::value<double>()->default_value(defaults.rest, format_number(defaults.rest))->value_name("S"), "rest before and after movements, s")
    ("jerk-limit", po::value<double>()->default_value(defaults.jerk_limit, format_number(defaults.jerk_limit))->value_name("U"),
     "macc: jerk limit u_m2 in units of L/T^3 (≥ 24)")
    ("via-points", po::value<int>()->default_value(defaults.via_points), "via: interior via points")
    ("movements", po::value<int>()->default_value(defaults.movements), "recording: reaches per trial")
    ("movements-max", po::value<int>()->default_value(0)->value_name("N"),
     "recording: reaches per trial drawn from [--movements, N]; 0 = exactly --movements")
    ("duration-max", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("S"),
     "recording, submovements: durations uniform in [--duration, S]; 0 = --duration × 0.8–1.2")
    ("amplitude-max", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("M"),
     "recording, submovements: extents uniform in [--amplitude, M]; 0 = --amplitude × 0.7–1.3 (submovements: × 0.8–1.2)")
    ("rest-max", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("S"),
     "recording: rests between reaches uniform in [--rest, S]; 0 = --rest × 1–2")
    ("jerk-limit-max", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("U"),
     "recording: MACC jerk limits uniform in [--jerk-limit, U] L/T^3; 0 = exactly --jerk-limit")
    ("models", po::value<std::string>()->default_value("minjerk")->value_name("minjerk|macc|mixed"),
     "recording: the reaches' model (mixed = half each, in random order)")
    ("submovements", po::value<int>()->default_value(defaults.submovements)->value_name("K"),
     "submovements: overlapping minimum-jerk submovements per trial (1–8)")
    ("submovement-fraction", po::value<double>()->default_value(defaults.submovement_fraction,
                                                                format_number(defaults.submovement_fraction))->value_name("F"),
     "submovements: each one's share of the amplitude ≥ min(F, 0.8/K)")
    ("frequencies", po::value<std::string>()->default_value("0.3,0.7,1.1,1.4")->value_name("LIST"), "sines: frequencies, Hz")
    ("widths", po::value<std::string>()->default_value("0.01,0.02,0.04")->value_name("LIST"), "fitts: target widths, m")
    ("amplitudes", po::value<std::string>()->default_value("0.1,0.2")->value_name("LIST"), "fitts: target distances, m")
    ("law", po::value<std::string>()->default_value(defaults.law), "fitts: shannon, fitts or sqrt")
    ("fitts-a", po::value<double>()->default_value(defaults.fitts_a, format_number(defaults.fitts_a))->value_name("S"), "fitts: intercept a of MT = a + b ID, s")
    ("fitts-b", po::value<double>()->default_value(defaults.fitts_b, format_number(defaults.fitts_b))->value_name("S"), "fitts: slope b, s")
    ("mt-noise", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("F"),
     "fitts: each reach's MT multiplied by 1 + F · N(0, 1) (e.g. 0.03)")
    ("force", po::bool_switch(), "overwrite existing outputs");
  const auto parsed = parse(command, args, options, "kind");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  if (!vm.count("kind")) throw OptionError("no KIND given; one of reach, macc, via, sines, recording, fitts, submovements, lasa");
  if (!vm.count("output")) throw OptionError("no output given; pass -o FILE.csv");
  if (vm["kind"].as<std::string>() == "lasa") {
    // Handwriting demonstrations of one shape in the LASA .mat layout (no ground-truth file:
    // the .mat holds the exact velocity and acceleration).
    HandwritingOptions h;
    h.demos = vm["trials"].defaulted() ? 7 : vm["trials"].as<int>();
    h.duration = vm["duration"].defaulted() ? 0.0 : vm["duration"].as<double>();
    h.via_points = vm["via-points"].defaulted() ? 6 : vm["via-points"].as<int>();
    h.seed = vm["seed"].as<uint64_t>();
    h.validate();
    const std::filesystem::path mat = vm["output"].as<std::string>();
    claim_output(mat, {}, vm["force"].as<bool>(), command.name);
    const auto demos = generate_handwriting(h);
    write_lasa_mat(mat, demos, command.name);
    std::cout << "wrote " << mat.string() << ": " << demos.size() << " demonstrations of one shape (LASA layout, mm)\n";
    return 0;
  }
  GenerateOptions o;
  o.kind = vm["kind"].as<std::string>();
  o.seed = vm["seed"].as<uint64_t>();
  o.rate_hz = vm["rate"].as<double>();
  o.noise_sd = vm["noise-sd"].as<double>();
  o.subjects = vm["subjects"].as<int>();
  o.trials = vm["trials"].as<int>();
  o.dims = vm["dims"].as<int>();
  o.amplitude = vm["amplitude"].as<double>();
  o.duration = vm["duration"].as<double>();
  o.rest = vm["rest"].as<double>();
  o.jerk_limit = vm["jerk-limit"].as<double>();
  o.via_points = vm["via-points"].as<int>();
  o.movements = vm["movements"].as<int>();
  o.movements_max = vm["movements-max"].as<int>();
  o.duration_max = vm["duration-max"].as<double>();
  o.amplitude_max = vm["amplitude-max"].as<double>();
  o.rest_max = vm["rest-max"].as<double>();
  o.jerk_limit_max = vm["jerk-limit-max"].as<double>();
  o.models = vm["models"].as<std::string>();
  o.submovements = vm["submovements"].as<int>();
  o.submovement_fraction = vm["submovement-fraction"].as<double>();
  o.frequencies = parse_number_list("frequencies", vm["frequencies"].as<std::string>());
  o.widths = parse_number_list("widths", vm["widths"].as<std::string>());
  o.amplitudes = parse_number_list("amplitudes", vm["amplitudes"].as<std::string>());
  o.law = vm["law"].as<std::string>();
  o.fitts_a = vm["fitts-a"].as<double>();
  o.fitts_b = vm["fitts-b"].as<double>();
  o.mt_noise = vm["mt-noise"].as<double>();
  o.validate();

  const std::filesystem::path csv = vm["output"].as<std::string>();
  const std::filesystem::path truth = truth_path_for(csv);
  const std::filesystem::path sheet = sheet_path_for(csv);
  const bool force = vm["force"].as<bool>();
  for (const auto& p : {csv, truth, sheet}) claim_output(p, {}, force, command.name);

  const std::vector<GeneratedTrial> generated = generate(o);
  std::vector<Trial> trials;
  for (const auto& g : generated) trials.push_back(g.trial);
  // The three files are finished under temporary names first and placed together, so that a
  // failure while writing any of them leaves none (and an earlier set whole).
  ResultsWriter truth_writer(truth, {"motionkit-truth", command_line(command.name, args), config_json(vm).dump()});
  write_truth(truth_writer, generated);
  truth_writer.close();
  OutputFile csv_file(csv, command.name);
  write_csv(csv_file.stream(), trials);
  std::optional<OutputFile> sheet_file;
  if (!trial_sheet_columns(generated).empty()) {
    sheet_file.emplace(sheet, command.name);
    write_trial_sheet(sheet_file->stream(), generated);
  }
  truth_writer.commit();
  csv_file.commit();
  if (sheet_file) sheet_file->commit();
  std::cout << "wrote " << csv.string() << ": " << trials.size() << " trials (" << o.kind << ", "
            << o.subjects << " subject" << (o.subjects == 1 ? "" : "s") << ")\n"
            << "wrote " << truth.string() << ": ground truth (position … crackle, movements, parameters)\n";
  if (sheet_file) std::cout << "wrote " << sheet.string() << ": trial sheet\n";
  return 0;
}

}  // namespace motionkit::cli
