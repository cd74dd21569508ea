// motionkit export --bids: the dataset passes the official BIDS validator (legacy 1.x CLI,
// installed by scripts/lib.sh ensure_bids_validator) with zero errors, and import → export →
// import keeps every sample, channel and event bit for bit.
//
// The validator is found at $MOTIONKIT_BIDS_VALIDATOR, else
// /opt/bids-validator/node_modules/.bin/bids-validator, else `bids-validator` on PATH. Without
// it the validation test fails, naming what is missing; MOTIONKIT_SKIP_BIDS_VALIDATOR=1 skips
// it instead, with a message.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "motionkit/io/bids.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"
#include "support/file_text.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

namespace fs = std::filesystem;
using test::run_motionkit;
using test::TempDir;

// The validator's command, or "" when none is installed.
std::string validator() {
  if (const char* env = std::getenv("MOTIONKIT_BIDS_VALIDATOR"); env && *env) return env;
  const fs::path installed = "/opt/bids-validator/node_modules/.bin/bids-validator";
  if (fs::exists(installed)) return installed.string();
  if (std::system("command -v bids-validator >/dev/null 2>&1") == 0) return "bids-validator";
  return "";
}

// Runs the validator on `dir` and returns "<errors> <warnings>" then one line per issue, from
// its --json report (summarised with python3, which the test packages have).
std::string validate(const std::string& command, const fs::path& dir, const fs::path& scratch) {
  const fs::path report = scratch / "validator.json";
  const std::string run = "'" + command + "' '" + dir.string() + "' --json > '" + report.string() + "' 2> '" +
                          (scratch / "validator.err").string() + "'";
  std::system(run.c_str());
  const fs::path summary = scratch / "summary.txt";
  const std::string py =
      "/usr/bin/python3 -c \"import json,sys\n"
      "r=json.load(open(sys.argv[1]))['issues']\n"
      "print(len(r['errors']), len(r['warnings']))\n"
      "for kind in ('errors','warnings'):\n"
      "  for i in r[kind]:\n"
      "    files=[f['file']['relativePath'] for f in i.get('files',[]) if f.get('file')][:3]\n"
      "    print(kind[:-1]+':', i.get('key'), '-', i.get('reason'), files)\n"
      "\" '" + report.string() + "' > '" + summary.string() + "' 2>&1";
  if (std::system(py.c_str()) != 0) {
    return "unreadable report: " + test::file_text(summary) + "\nvalidator stdout: " + test::file_text(report).substr(0, 2000) +
           "\nvalidator stderr: " + test::file_text(scratch / "validator.err").substr(0, 2000);
  }
  return test::file_text(summary);
}

// A BIDS dataset of our own with what generated data lack: a gap, channels (MISC, VEL),
// per-sample flags, events, a LATENCY, and a force plate's recording at its own rate.
void write_input_dataset(const TempDir& dir) {
  fs::create_directories(dir / "in/sub-07/motion");
  dir.write("in/dataset_description.json", R"({"Name": "in", "BIDSVersion": "1.9.0", "DatasetType": "raw"})");
  dir.write("in/participants.tsv", "participant_id\tage\nsub-07\t44\n");
  const std::string stem = "in/sub-07/motion/sub-07_task-draw_tracksys-tablet_run-2";
  dir.write(stem + "_motion.tsv",
            "0\t0.1\t0.2\t0.5\t0\t0\n0.0071\tn/a\tn/a\t0.25\t1.5\t1\n0.0153\t0.30000000000000004\t1e-7\t0\t-2\t0\n");
  dir.write(stem + "_channels.tsv",
            "name\tcomponent\ttype\ttracked_point\tunits\nt\tn/a\tLATENCY\tn/a\ts\npen_x\tx\tPOS\tpen\tmm\n"
            "pen_y\ty\tPOS\tpen\tmm\npressure\tn/a\tMISC\tpen\tn/a\npen_vx\tx\tVEL\tpen\tmm/s\n"
            "motionkit_invalid\tn/a\tMISC\tpen\tn/a\n");
  dir.write(stem + "_motion.json", R"({"TaskName": "draw", "SamplingFrequency": 133})");
  dir.write(stem + "_events.tsv", "onset\tduration\ttrial_type\n0.0071\t0.008\tpen down\n");
  const std::string plate = "in/sub-07/motion/sub-07_task-draw_tracksys-forceplate_run-2";
  dir.write(plate + "_motion.tsv", "1.25\t0.5\n1.5\t0.25\nn/a\t0.125\n2\t0\n2.5\t-0.125\n");
  dir.write(plate + "_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\nFz\tz\tMISC\tplate\tN\nMx\tx\tMISC\tplate\tN*m\n");
  dir.write(plate + "_motion.json", R"({"TaskName": "draw", "SamplingFrequency": 1000})");
}

TEST(BidsCli, ExportPassesTheOfficialValidator) {
  const std::string command = validator();
  if (command.empty()) {
    const char* skip = std::getenv("MOTIONKIT_SKIP_BIDS_VALIDATOR");
    if (skip && std::strcmp(skip, "1") == 0) GTEST_SKIP() << "bids-validator not installed; skipped as MOTIONKIT_SKIP_BIDS_VALIDATOR=1 asks";
    FAIL() << "bids-validator is not installed (looked at $MOTIONKIT_BIDS_VALIDATOR, "
              "/opt/bids-validator/node_modules/.bin/bids-validator and PATH): run scripts/lib.sh's ensure_bids_validator "
              "(scripts/test does), or set MOTIONKIT_SKIP_BIDS_VALIDATOR=1 to skip this test";
  }
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach --subjects 2 --trials 2 --noise-sd 0.0003 --seed 3 -o r.csv", dir.path()).exit_code, 0);
  const auto run = run_motionkit("run r.csv -o r.h5", dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto exported = run_motionkit("export --bids bids r.h5", dir.path());
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_NE(exported.out.find("smoothed in derivatives/motionkit/"), std::string::npos) << exported.out;
  ASSERT_TRUE(fs::exists(dir / "bids/derivatives/motionkit/dataset_description.json"));
  const std::string summary = validate(command, dir / "bids", dir.path());
  std::cout << "bids-validator on motionkit export --bids:\n" << summary;
  int errors = -1, warnings = -1;
  std::istringstream(summary) >> errors >> warnings;
  EXPECT_EQ(errors, 0) << summary;
  EXPECT_GE(warnings, 0) << summary;
  // The derivative dataset alone (the raw dataset's validation skips derivatives/).
  const std::string derivative = validate(command, dir / "bids/derivatives/motionkit", dir.path());
  std::cout << "bids-validator on derivatives/motionkit:\n" << derivative;
  errors = warnings = -1;
  std::istringstream(derivative) >> errors >> warnings;
  EXPECT_EQ(errors, 0) << derivative;
  EXPECT_GE(warnings, 0) << derivative;

  // Channels (MISC, VEL, at their own times), flags, events, a gap and uneven times (LATENCY).
  write_input_dataset(dir);
  ASSERT_EQ(run_motionkit("import in -o in.h5", dir.path()).exit_code, 0);
  const auto events = run_motionkit("export --bids bids2 in.h5", dir.path());
  ASSERT_EQ(events.exit_code, 0) << events.err;
  ASSERT_TRUE(fs::exists(dir / "bids2/sub-07/motion/sub-07_task-draw_tracksys-tablet_run-1_events.tsv"));
  ASSERT_TRUE(fs::exists(dir / "bids2/sub-07/motion/sub-07_task-draw_tracksys-tabletanalog_run-1_motion.tsv"));
  const std::string summary2 = validate(command, dir / "bids2", dir.path());
  std::cout << "bids-validator on the export of a dataset with events, channels (MISC, VEL, own times), flags and a LATENCY channel:\n" << summary2;
  errors = warnings = -1;
  std::istringstream(summary2) >> errors >> warnings;
  EXPECT_EQ(errors, 0) << summary2;
  EXPECT_GE(warnings, 0) << summary2;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

std::vector<Trial> trials_of(const fs::path& file) {
  ReadResult r = read_results(file, {});
  EXPECT_TRUE(r.failures.empty());
  return r.trials;
}

TEST(BidsCli, ImportExportImportKeepsEverySample) {
  TempDir dir;
  write_input_dataset(dir);
  // And generated data through the whole CLI path.
  ASSERT_EQ(run_motionkit("generate reach --trials 2 --noise-sd 0.0003 --seed 4 -o r.csv", dir.path()).exit_code, 0);
  const auto a = run_motionkit("import in r.csv -o a.h5", dir.path());
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto b = run_motionkit("export --bids b a.h5", dir.path());
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto c = run_motionkit("import b -o c.h5", dir.path());
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const auto before = trials_of(dir / "a.h5");
  const auto after = trials_of(dir / "c.h5");
  ASSERT_EQ(before.size(), 3u);
  ASSERT_EQ(after.size(), before.size());
  size_t samples = 0, channels = 0, events = 0;
  for (const Trial& x : before) {
    const Trial* y = nullptr;
    for (const Trial& candidate : after) {
      if (candidate.subject == x.subject && candidate.id == x.id) y = &candidate;
    }
    ASSERT_NE(y, nullptr) << x.label() << " missing after the round trip";
    SCOPED_TRACE(x.label());
    EXPECT_EQ(x.unit, y->unit);
    ASSERT_EQ(x.t.size(), y->t.size());
    ASSERT_EQ(x.dims(), y->dims());
    for (Eigen::Index i = 0; i < x.t.size(); ++i) {
      EXPECT_TRUE(same_bits(x.t(i), y->t(i)));
      for (Eigen::Index k = 0; k < x.dims(); ++k) EXPECT_TRUE(same_bits(x.positions(i, k), y->positions(i, k)));
      ++samples;
    }
    EXPECT_EQ(x.invalid, y->invalid);
    ASSERT_EQ(x.channels.size(), y->channels.size());
    for (size_t k = 0; k < x.channels.size(); ++k) {
      EXPECT_EQ(x.channels[k].name, y->channels[k].name);
      EXPECT_EQ(x.channels[k].unit, y->channels[k].unit);
      EXPECT_EQ(x.channels[k].type, y->channels[k].type);
      ASSERT_EQ(x.channels[k].t.size(), y->channels[k].t.size());
      for (Eigen::Index i = 0; i < x.channels[k].t.size(); ++i) EXPECT_TRUE(same_bits(x.channels[k].t(i), y->channels[k].t(i)));
      ASSERT_EQ(x.channels[k].values.size(), y->channels[k].values.size());
      for (Eigen::Index i = 0; i < x.channels[k].values.size(); ++i) EXPECT_TRUE(same_bits(x.channels[k].values(i), y->channels[k].values(i)));
      ++channels;
    }
    ASSERT_EQ(x.events.size(), y->events.size());
    for (size_t e = 0; e < x.events.size(); ++e) {
      EXPECT_TRUE(same_bits(x.events[e].t, y->events[e].t));
      EXPECT_TRUE(same_bits(x.events[e].duration, y->events[e].duration));
      EXPECT_EQ(x.events[e].label, y->events[e].label);
      ++events;
    }
    EXPECT_EQ(x.metadata, y->metadata);
  }
  EXPECT_EQ(channels, 4u);  // pressure, pen_vx, and the force plate's Fz and Mx
  EXPECT_EQ(events, 1u);
  const Trial& pen = before.front().subject == "07" ? before.front() : before.back();
  ASSERT_EQ(pen.subject, "07");
  EXPECT_EQ(pen.invalid, (std::vector<std::uint8_t>{0, 1, 0}));
  ASSERT_NE(pen.channel("Mx"), nullptr);
  EXPECT_EQ(pen.channel("Mx")->t.size(), 5);
  EXPECT_EQ(pen.channel("pen_vx")->type, "VEL");
  EXPECT_GT(samples, 100u);
}

TEST(BidsCli, ExportRefusesToOverwriteAndReplacesItsOwnWithForce) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach --trials 1 --seed 5 -o r.csv", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("import r.csv -o r.h5", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("export --bids out r.h5", dir.path()).exit_code, 0);
  const auto again = run_motionkit("export --bids out r.h5", dir.path());
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("exists; pass --force"), std::string::npos) << again.err;
  dir.write("out/sub-S01/motion/notes.txt", "mine");
  const auto foreign = run_motionkit("export --bids out r.h5 --force", dir.path());
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_NE(foreign.err.find("sub-S01/motion/notes.txt"), std::string::npos) << foreign.err;
  EXPECT_TRUE(fs::exists(dir / "out/sub-S01/motion/notes.txt"));
  fs::remove(dir / "out/sub-S01/motion/notes.txt");
  const auto forced = run_motionkit("export --bids out r.h5 --force", dir.path());
  EXPECT_EQ(forced.exit_code, 0) << forced.err;
  EXPECT_TRUE(fs::exists(dir / "out/dataset_description.json"));
  const auto into_input = run_motionkit("export --bids . r.h5 --force", dir.path());
  EXPECT_EQ(into_input.exit_code, 2);
  EXPECT_NE(into_input.err.find("holds the input"), std::string::npos) << into_input.err;
  EXPECT_EQ(run_motionkit("export --bids other r.h5 -o x.csv", dir.path()).exit_code, 2);
  EXPECT_EQ(run_motionkit("export --bids other r.h5 --table trials", dir.path()).exit_code, 2);
  EXPECT_FALSE(fs::exists(dir / "other"));
}

}  // namespace
}  // namespace motionkit
