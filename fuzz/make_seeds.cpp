// motionkit_fuzz_seeds OUTDIR: writes the seed corpora OUTDIR/<target>/ of the harnesses,
// small files made like the shared data sets (/work/shared/datasets: the kinesis
// reach-to-grasp TSV, the BTK TRC and C3D samples, the mouse pointing logs as
// datasets/convert_aif_pointing.py converts them, the pen-tablet .svc) with the library's own
// writers where it has one (write_csv, write_trial_sheet, write_lasa_mat, ResultsWriter,
// tests/support/c3d_writer.cpp), and hand-written text where it has none. Every seed reads
// without error except where its name says "bad". scripts/fuzz runs it; nothing here is
// committed.

#include <matio.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "cli.hpp"
#include "motionkit/datasets/handwriting.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/io/csv.hpp"
#include "motionkit/io/results.hpp"
#include "stages.hpp"
#include "support/c3d_writer.hpp"

namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;
using namespace motionkit;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw IoError(path.string() + ": cannot write");
}

std::vector<GeneratedTrial> tiny_trials(const std::string& kind, int trials, int dims) {
  GenerateOptions g;
  g.kind = kind;
  g.trials = trials;
  g.dims = dims;
  g.rate_hz = 40.0;
  g.duration = 0.4;
  g.rest = 0.1;
  g.noise_sd = 1e-4;
  if (kind == "fitts") {
    g.widths = {0.02};
    g.amplitudes = {0.1};
  }
  return generate(g);
}

std::vector<Trial> trials_of(const std::vector<GeneratedTrial>& generated) {
  std::vector<Trial> trials;
  for (const auto& g : generated) trials.push_back(g.trial);
  return trials;
}

void csv_seeds(const fs::path& dir) {
  write_csv(dir / "tidy_2d.csv", trials_of(tiny_trials("reach", 2, 2)));
  write_csv(dir / "tidy_3d.csv", trials_of(tiny_trials("reach", 1, 3)));
  // The kinesis reach-to-grasp layout (rtgData.txt): tab-separated, mm, time in ms, occlusion flags.
  std::ostringstream k;
  k << "subjName\tIOD\ttrialN\ttime\tglobalTime\tframeN\tindexXraw\tindexYraw\tindexZraw\tthumbXraw\tthumbYraw\t"
       "thumbZraw\tfingersOccluded\tframesOccluded\n";
  for (int trial = 0; trial < 2; ++trial) {
    for (int i = 0; i < 6; ++i) {
      k << "cc25\t61\t" << trial << "\t" << 14.7 + 8.3 * i << "\t" << 1000.0 * trial + 14.7 + 8.3 * i << "\t" << i + 1
        << "\t" << 193.18 + 1.4 * i << "\t" << -402.3 - 0.9 * i << "\t" << -168.0 + 0.1 * i << "\t" << 201.4 + i
        << "\t" << -400.4 << "\t" << -159.0 << "\t" << (i == 3 ? 1 : 0) << "\t" << (i == 3 ? 1 : 0) << "\n";
    }
  }
  write_text(dir / "kinesis.tsv", k.str());
  // The mouse pointing logs as datasets/convert_aif_pointing.py writes them: px, event-driven times.
  write_text(dir / "pointing_px.csv",
             "subject,trial,t,x,y\nP1,1,0,1400,488\nP1,1,0.034,1399,488\nP1,1,0.0499,1398,488\nP1,1,0.1,1390,"
             "487\nP1,2,0,900,400\nP1,2,0.016,905,401\nP1,2,0.05,930,410\n");
  // The pen tablet (.svc) columns under a header, blank-separated.
  write_text(dir / "tablet_blanks.txt",
             "x y t button azimuth altitude pressure\n52.81 81.31 0.000 1 510 520 0.0\n52.83 81.31 0.007 1 510 520 "
             "0.0117\n52.855 81.31 0.015 1 510 520 0.0225\n52.87 81.31 0.022 1 510 520 0.0352\n");
  // Semicolons, CRLF, quoted cells, gaps written as nan / NA / empty.
  write_text(dir / "semicolon_crlf.csv",
             "\"subject\";\"trial\";t;x;y\r\ns1;\"a\";0;0.1;0.2\r\ns1;\"a\";0.01;nan;0.21\r\ns1;\"a\";0.02;NA;\r\n"
             "s1;\"a\";0.03;0.13;0.23\r\n");
  write_text(dir / "no_time_column.csv", "x,y,z\n1,2,3\n1.5,2.5,3.5\n2,3,4\n");
  write_text(dir / "exponents.csv", "t,x\n0,1e-300\n1e-3,-2.5E+2\n2e-3,inf\n3e-3,0x1p-3\n");
  write_text(dir / "bad_binary.csv", std::string("t,x\n0,\0\x01\x02", 8));
}

void sheet_seeds(const fs::path& dir) {
  std::ofstream out(dir / "fitts_sheet.csv");
  write_trial_sheet(out, tiny_trials("fitts", 1, 2));
  out.close();
  write_text(dir / "hand.csv",
             "subject,trial,target_width,target_x,target_y,condition\ns1,1,0.02,0.1,0,mouse\ns1,2,0.04,0.2,0,\"pen, "
             "tilted\"\n,3,0.01,0.1,0.1,touch\n");
  write_text(dir / "tabs.tsv", "trial\tstart_t\tstop_t\n1\t0.1\t0.5\n2\t0\t1e3\n");
}

// fuzz/bids_fuzz.cpp's layout: motion.tsv, channels.tsv, motion.json, events.tsv, scans.tsv
// separated by "====" lines; as motionkit export --bids writes them and as BIDS 1.9 examples do.
void bids_seeds(const fs::path& dir) {
  const std::string channels = "name\tcomponent\ttype\ttracked_point\tunits\n";
  write_text(dir / "exported.bids",
             "0\t0.1\t0.2\t0.5\n0.0071\tn/a\tn/a\t0.25\n0.0153\t0.30000000000000004\t1e-7\t0\n"
             "====\n" + channels + "latency\tn/a\tLATENCY\tn/a\ts\nhand_x\tx\tPOS\thand\tmm\nhand_y\ty\tPOS\thand\tmm\n"
             "pressure\tn/a\tMISC\thand\tn/a\n"
             "====\n{\n  \"TaskName\": \"x\",\n  \"SamplingFrequency\": 133,\n  \"SamplingFrequencyEffective\": 130.7\n}\n"
             "====\nonset\tduration\ttrial_type\n0.0071\t0.008\tpen down\n"
             "====\nfilename\tmotionkit_subject\tmotionkit_trial\tmotionkit_metadata\n"
             "sub-a_task-x_tracksys-k_motion.tsv\tP 1\treach 1\t{\"age\": 31, \"group\": \"a\\tb\", \"w\": null}\n");
  write_text(dir / "imu.bids",
             "1\t2\t3\t0.1\t0.2\t0.3\t1\t0\t0\t0\n2\t3\t4\t0.1\tn/a\t0.3\t0.5\t0.5\t0.5\t0.5\n"
             "====\n" + channels + "p_x\tx\tPOS\tLeftFoot\tm\np_y\ty\tPOS\tLeftFoot\tm\np_z\tz\tPOS\tLeftFoot\tm\n"
             "a_x\tx\tACCEL\tLeftFoot\tm/s^2\na_y\ty\tACCEL\tLeftFoot\tm/s^2\na_z\tz\tACCEL\tLeftFoot\tm/s^2\n"
             "q_w\tquat_w\tORNT\tRightWrist\tn/a\nq_x\tquat_x\tORNT\tRightWrist\tn/a\nq_y\tquat_y\tORNT\tRightWrist\tn/a\n"
             "q_z\tquat_z\tORNT\tRightWrist\tn/a\n"
             "====\n{\"TaskName\": \"walk\", \"SamplingFrequency\": 60, \"TrackingSystemName\": \"IMU \\u00e9\"}\n");
}

void trc_seeds(const fs::path& dir) {
  // The Knee.trc / Gait.trc header: tab-separated, 5 lines, frame and time columns.
  write_text(dir / "knee_like.trc",
             "PathFileType\t4\t(X/Y/Z)\tKnee.trc\t\n"
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\t\n"
             "200.00\t200.00\t3\t2\tmm\t200.00\t1\t3\t\n"
             "Frame#\tTime\tgenou1_NewMarker1\t\t\tRFHD\t\t\t\n"
             "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\t\n\n"
             "1\t0.000\t256.84422\t113.24970\t121.77992\t301.70786\t84.35296\t132.98645\n"
             "2\t0.005\t256.9\t113.3\t121.8\t\t\t\n"
             "3\t0.010\t257.0\t113.4\t121.9\t301.8\t84.4\t133.0\n");
  // The MOTEK layout: blank cells for missing markers, metres, one marker.
  write_text(dir / "motek_like.trc",
             "PathFileType\t4\t(X/Y/Z)\tballet_reduced.trc\n"
             "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
             "120\t120\t4\t1\tm\t120\t1\t4\n"
             "Frame#\tTime\tLASI\n"
             "\t\tX1\tY1\tZ1\n"
             "1\t0\t0.1\t0.2\t0.3\n2\t0.00833\t\t\t\n3\t0.01667\t0.11\t0.21\t0.31\n4\t0.025\t0.12\t0.22\t0.32\n");
}

void svc_seeds(const fs::path& dir) {
  // The two BDALab layouts: raw (device units, ms; a count one short of the rows) and converted
  // (mm, s, CRLF), each with a pen lift.
  write_text(dir / "raw.svc",
             "3\n4034 7509 354642400 1 1190 720 10852\n4034 7510 354642408 0 1180 700 0\n"
             "4150 7582 354642416 1 1170 690 11061\n4241 7639 354642423 1 1150 670 11077\n");
  write_text(dir / "converted.svc",
             "3\r\n52.810000 81.310000 0.000000 1 510.000000 520.000000 0.000000\r\n"
             "52.830000 81.310000 0.007000 0 510.000000 520.000000 0.011730\r\n"
             "52.855000\t81.310000 0.015000 1 510.000000 520.000000 0.022483\r\n");
}

void c3d_seeds(const fs::path& dir) {
  test::C3dSpec spec;
  spec.labels = {"M1", "RFHD"};
  Eigen::MatrixXd a(3, 3), b(3, 3);
  a << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  b << 10, 20, 30, std::numeric_limits<double>::quiet_NaN(), 0, 0, 12, 22, 32;
  spec.coordinates = {a, b};
  const struct {
    const char* name;
    C3dProcessor processor;
    bool float_storage;
  } kinds[] = {{"intel_int.c3d", C3dProcessor::intel, false},
               {"intel_float.c3d", C3dProcessor::intel, true},
               {"dec_int.c3d", C3dProcessor::dec, false},
               {"mips_float.c3d", C3dProcessor::mips, true}};
  for (const auto& kind : kinds) {
    spec.processor = kind.processor;
    spec.float_storage = kind.float_storage;
    write_text(dir / kind.name, test::make_c3d(spec));
  }
  spec.processor = C3dProcessor::intel;
  spec.analog_labels = {"FZ1", "EMG"};
  spec.analog_units = {"N", "V"};
  spec.analog_scale = {0.5, 2};
  spec.analog_offset = {2048, 0};
  spec.analog_ratio = 2;
  spec.analog_raw = Eigen::MatrixXd::Constant(6, 2, 2050);
  spec.events = {{0.01, "Left", "Foot Strike", "heel"}, {0.02, "Left", "Foot Off", ""}};
  spec.header_events = {{0.01, "LHS"}};
  write_text(dir / "events_analog.c3d", test::make_c3d(spec));
  test::C3dSpec empty;
  empty.frames = 2;
  empty.analog_per_frame = 0;
  write_text(dir / "no_points.c3d", test::make_c3d(empty));
}

void mat_matrix(const fs::path& path, mat_ft version, const char* name, int rows, int cols) {
  std::vector<double> values(static_cast<size_t>(rows) * cols);
  for (int c = 0; c < cols; ++c) {
    for (int r = 0; r < rows; ++r) values[static_cast<size_t>(c) * rows + r] = c == 0 ? 0.01 * r : r * 0.5 + c;
  }
  mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, version);
  if (!mat) throw IoError(path.string() + ": matio cannot create it");
  size_t dims[2] = {static_cast<size_t>(rows), static_cast<size_t>(cols)};
  matvar_t* var = Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, values.data(), MAT_F_DONT_COPY_DATA);
  Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE);
  Mat_VarFree(var);
  Mat_Close(mat);
}

void mat_seeds(const fs::path& dir) {
  HandwritingOptions h;
  h.demos = 2;
  h.samples = 12;
  h.via_points = 2;
  write_lasa_mat(dir / "lasa_like.mat", generate_handwriting(h));
  mat_matrix(dir / "matrix_v5.mat", MAT_FT_MAT5, "data", 6, 3);
  mat_matrix(dir / "matrix_v4.mat", MAT_FT_MAT4, "data", 5, 2);
  mat_matrix(dir / "matrix_v73.mat", MAT_FT_MAT73, "data", 4, 4);
}

// The trials as `motionkit import` writes them, and a ground-truth companion (`motionkit
// generate`). scripts/fuzz adds what `motionkit denoise` and `segment` write (smooth/, quality/,
// movements) with the Release tree's command line when it is built (the stages are slow in
// the sanitized tree, and `run`'s output, 0.8 MB, is over the harness's input bound).
void results_seeds(const fs::path& dir) {
  const std::vector<GeneratedTrial> generated = tiny_trials("reach", 2, 2);
  {
    ResultsWriter writer(dir / "import.h5", ResultsHeader{"motionkit", "motionkit import in.csv -o out.h5", "{}"});
    for (const auto& g : generated) writer.write_trial(g.trial);
    writer.commit();
  }
  write_truth(dir / "truth.h5", generated, "motionkit generate reach", "{}");
}

void ini_seeds(const fs::path& dir, const po::options_description& run_options) {
  write_text(dir / "study.ini",
             "# the settings of a study\nunit = mm\ntime-unit = ms\ncolumns = t=globalTime,x=indexXraw,y=indexYraw\n"
             "\n[denoise]\nlambda = auto\n\n[segment]\nsegment-method = speed\nthreshold = 0.05\n\n[fit]\n"
             "model = minjerk,macc\n");
  write_text(dir / "run_section.ini", "[run]\nsubject = p01\nrate = 120\npart-size = 8\ninvalid-when = fingersOccluded=1\n");
  write_text(dir / "import_section.ini", "[import]\nmarker = RFHD\nmarker = LFHD\nto-unit = m\n");
  // One key per option of `motionkit run` that has a default, set to it.
  std::ostringstream all;
  for (const auto& option : run_options.options()) {
    const std::string name = option->long_name();
    if (name == "input" || name == "output" || name == "trials") continue;
    boost::any value;
    if (!option->semantic()->apply_default(value)) continue;
    if (const auto* s = boost::any_cast<std::string>(&value)) all << name << " = " << *s << "\n";
    else if (const auto* d = boost::any_cast<double>(&value)) all << name << " = " << *d << "\n";
    else if (const auto* u = boost::any_cast<unsigned>(&value)) all << name << " = " << *u << "\n";
    else if (const auto* z = boost::any_cast<size_t>(&value)) all << name << " = " << *z << "\n";
    else if (const auto* i = boost::any_cast<int>(&value)) all << name << " = " << *i << "\n";
    else if (const auto* b = boost::any_cast<bool>(&value)) all << name << " = " << (*b ? "true" : "false") << "\n";
  }
  write_text(dir / "every_option.ini", all.str());
}

// The ini harness's dictionary: every long option name of `motionkit run`, and the section names.
void ini_dictionary(const fs::path& path, const po::options_description& run_options) {
  std::ostringstream dict;
  dict << "# Generated by motionkit_fuzz_seeds --ini-dict: the option names of `motionkit run`, the\n"
          "# sections a config file may hold, and INI syntax.\n";
  for (const auto& c : cli::commands()) dict << "\"[" << c.name << "]\"\n";
  for (const auto& option : run_options.options()) dict << "\"" << option->long_name() << " = \"\n";
  dict << "\"=\"\n\"#\"\n\"\\x0a\"\n\"[\"\n\"]\"\n\"-1\"\n\"true\"\n\"false\"\n\"nan\"\n\"inf\"\n\"1e308\"\n"
          "\"18446744073709551615\"\n\"4294967296\"\n";
  write_text(path, dict.str());
}

po::options_description run_options() {
  po::options_description own = cli::fitts_flags();
  own.add(cli::fit_flags());
  own.add(cli::invariant_flags());
  po::options_description resumable("Resuming");
  resumable.add_options()("resume", po::bool_switch(), "")("part-size", po::value<size_t>()->default_value(64), "");
  own.add(resumable);
  return cli::analysis_options("Run options", "trial sheet", false, own);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--ini-dict") {
    ini_dictionary(argv[2], run_options());
    return 0;
  }
  if (argc != 2) {
    std::cerr << "usage: motionkit_fuzz_seeds OUTDIR | --ini-dict FILE\n";
    return 2;
  }
  try {
    const fs::path out = argv[1];
    const po::options_description options = run_options();
    const struct {
      const char* target;
      std::function<void(const fs::path&)> write;
    } targets[] = {{"csv", csv_seeds},
                   {"sheet", sheet_seeds},
                   {"trc", trc_seeds},
                   {"svc", svc_seeds},
                   {"c3d", c3d_seeds},
                   {"mat", mat_seeds},
                   {"results", results_seeds},
                   {"ini", [&](const fs::path& d) { ini_seeds(d, options); }},
                   {"bids", bids_seeds}};
    for (const auto& t : targets) {
      fs::create_directories(out / t.target);
      t.write(out / t.target);
      size_t files = 0;
      for ([[maybe_unused]] const auto& f : fs::directory_iterator(out / t.target)) ++files;
      std::cout << t.target << ": " << files << " seeds in " << (out / t.target).string() << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "motionkit_fuzz_seeds: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
