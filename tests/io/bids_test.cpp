#include "motionkit/io/bids.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>

#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "support/file_text.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// TempDir::write, creating the folders of `name`.
fs::path put(const TempDir& dir, const std::string& name, const std::string& content) {
  fs::create_directories((dir / name).parent_path());
  return dir.write(name, content);
}

// A small dataset: one subject, a 3-D marker and a 2-D one, an IMU channel, events.
void write_dataset(const TempDir& dir) {
  put(dir, "ds/dataset_description.json", R"({"Name": "t", "BIDSVersion": "1.9.0", "DatasetType": "raw"})");
  put(dir, "ds/participants.tsv", "participant_id\tage\tgroup\nsub-01\t31\tcontrol\nsub-02\tn/a\tpatient\n");
  const std::string stem = "ds/sub-01/motion/sub-01_task-reach_tracksys-omc_run-1";
  put(dir, stem + "_motion.tsv",
            "1\t2\t3\t10\t20\t0.5\n"
            "1.5\tn/a\t3.5\t11\t21\t0.25\n"
            "2\t3\t4\t12\t22\tn/a\n");
  put(dir, stem + "_channels.tsv",
            "name\tcomponent\ttype\ttracked_point\tunits\n"
            "hand_x\tx\tPOS\thand\tmm\n"
            "hand_y\ty\tPOS\thand\tmm\n"
            "hand_z\tz\tPOS\thand\tmm\n"
            "pen_x\tx\tPOS\tpen\tcm\n"
            "pen_y\ty\tPOS\tpen\tcm\n"
            "trigger\tn/a\tMISC\tn/a\tV\n");
  put(dir, stem + "_motion.json", R"({"TaskName": "reach", "SamplingFrequency": 100})");
  put(dir, stem + "_events.tsv", "onset\tduration\ttrial_type\n0.01\t0\tstart\n0.02\tn/a\tn/a\n");
}

TEST(Bids, ReadsOneTrialPerTrackedPoint) {
  TempDir dir;
  write_dataset(dir);
  const auto files = expand_inputs({(dir / "ds").string()});
  ASSERT_EQ(files.size(), 1u);
  EXPECT_EQ(detect_format(files[0]), InputFormat::bids);
  ReadResult r = read_input(files[0], {});
  ASSERT_TRUE(r.failures.empty()) << r.failures[0].message;
  ASSERT_EQ(r.trials.size(), 2u);
  const Trial& hand = r.trials[0];
  EXPECT_EQ(hand.subject, "01");
  EXPECT_EQ(hand.id, "task-reach_tracksys-omc_run-1_hand");
  EXPECT_EQ(hand.unit, "mm");
  ASSERT_EQ(hand.dims(), 3);
  EXPECT_EQ(hand.t(1), 1.0 / 100);
  EXPECT_EQ(hand.t(2), 2.0 / 100);
  EXPECT_TRUE(std::isnan(hand.positions(1, 1)));
  EXPECT_EQ(hand.positions(2, 2), 4.0);
  ASSERT_EQ(hand.channels.size(), 1u);  // trigger (n/a point); the pen's POS are another trial
  EXPECT_EQ(hand.channels[0].name, "trigger");
  EXPECT_EQ(hand.channels[0].unit, "V");
  EXPECT_EQ(hand.channels[0].type, "MISC");
  EXPECT_EQ(hand.channels[0].t.size(), 0);
  EXPECT_TRUE(std::isnan(hand.channels[0].values(2)));
  ASSERT_EQ(hand.events.size(), 2u);
  EXPECT_EQ(hand.events[0].label, "start");
  EXPECT_EQ(hand.events[1].label, "event");
  EXPECT_EQ(std::get<double>(hand.metadata.at("age")), 31.0);
  EXPECT_EQ(std::get<std::string>(hand.metadata.at("group")), "control");
  EXPECT_EQ(std::get<double>(hand.metadata.at("run")), 1.0);
  EXPECT_EQ(std::get<std::string>(hand.metadata.at("task")), "reach");
  const Trial& pen = r.trials[1];
  EXPECT_EQ(pen.id, "task-reach_tracksys-omc_run-1_pen");
  EXPECT_EQ(pen.unit, "cm");
  EXPECT_EQ(pen.dims(), 2);
  ReadOptions mm;
  mm.to_unit = "mm";
  EXPECT_EQ(read_input(files[0], mm).trials[1].positions(0, 0), 100.0);  // 10 cm
}

TEST(Bids, SubjectAndMotionFoldersExpand) {
  TempDir dir;
  write_dataset(dir);
  EXPECT_EQ(expand_inputs({(dir / "ds/sub-01").string()}).size(), 1u);
  EXPECT_EQ(expand_inputs({(dir / "ds/sub-01/motion").string()}).size(), 1u);
}

TEST(Bids, LatencyChannelGivesTheTimes) {
  TempDir dir;
  put(dir, "sub-a_task-x_tracksys-k_motion.tsv", "0.5\t1\n0.75\t2\n1.5\t3\n");
  put(dir, "sub-a_task-x_tracksys-k_channels.tsv",
            "name\tcomponent\ttype\ttracked_point\tunits\nt\tn/a\tLATENCY\tn/a\ts\np\tx\tPOS\tp\tm\n");
  put(dir, "sub-a_task-x_tracksys-k_motion.json", R"({"TaskName": "x", "SamplingFrequency": "n/a"})");
  ReadResult r = read_bids(dir / "sub-a_task-x_tracksys-k_motion.tsv", {});
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].t(0), 0.5);
  EXPECT_EQ(r.trials[0].t(2), 1.5);
  EXPECT_TRUE(r.trials[0].channels.empty());
}

TEST(Bids, InheritedSidecarsApply) {
  TempDir dir;
  put(dir, "ds/dataset_description.json", R"({"Name": "t", "BIDSVersion": "1.9.0"})");
  put(dir, "ds/task-x_tracksys-k_motion.json", R"({"TaskName": "x", "SamplingFrequency": 50})");
  put(dir, "ds/sub-a/motion/sub-a_task-x_tracksys-k_motion.json", R"({"SamplingFrequency": 200})");
  put(dir, "ds/sub-a/motion/sub-a_task-x_tracksys-k_motion.tsv", "1\n2\n");
  put(dir, "ds/sub-a/motion/sub-a_task-x_tracksys-k_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\np\tx\tPOS\tp\tm\n");
  ReadResult r = read_bids(dir / "ds/sub-a/motion/sub-a_task-x_tracksys-k_motion.tsv", {});
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].t(1), 1.0 / 200);
}

std::string error_of(const fs::path& path) {
  try {
    read_bids(path, {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Bids, AnotherTrackingSystemsRecordingGivesChannelsAtItsOwnTimes) {
  TempDir dir;
  write_dataset(dir);
  const std::string imu = "ds/sub-01/motion/sub-01_task-reach_tracksys-imu_run-1";
  put(dir, imu + "_motion.tsv", "0.5\t-1\n0.25\t-2\n0\t-3\n0.125\t-4\n0.0625\t-5\n");
  put(dir, imu + "_channels.tsv",
      "name\tcomponent\ttype\ttracked_point\tunits\nacc_x\tx\tACCEL\twrist\tm/s^2\ntrigger\tn/a\tmisc\tn/a\tV\n");
  put(dir, imu + "_motion.json", R"({"TaskName": "reach", "SamplingFrequency": 200})");
  // Another run's recording is not this acquisition's.
  put(dir, "ds/sub-01/motion/sub-01_task-reach_tracksys-imu_run-2_motion.tsv", "7\n");
  put(dir, "ds/sub-01/motion/sub-01_task-reach_tracksys-imu_run-2_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\ng\tx\tGYRO\twrist\trad/s\n");
  put(dir, "ds/sub-01/motion/sub-01_task-reach_tracksys-imu_run-2_motion.json", R"({"TaskName": "reach", "SamplingFrequency": 200})");
  const auto files = expand_inputs({(dir / "ds").string()});
  ASSERT_EQ(files.size(), 2u);  // omc run 1, and imu run 2 (no positions, no companion: its error is read_bids')
  EXPECT_NE(files[0].string().find("tracksys-imu_run-2"), std::string::npos);
  ReadResult r = read_input(files[1], {});
  ASSERT_EQ(r.trials.size(), 2u);
  for (const Trial& trial : r.trials) {
    ASSERT_EQ(trial.channels.size(), 3u) << trial.label();
    const Channel* acc = trial.channel("acc_x");
    ASSERT_NE(acc, nullptr);
    EXPECT_EQ(acc->type, "ACCEL");
    EXPECT_EQ(acc->unit, "m/s^2");
    ASSERT_EQ(acc->t.size(), 5);
    EXPECT_EQ(acc->t(4), 4.0 / 200);
    EXPECT_EQ(acc->values(4), 0.0625);
    const Channel* other = trial.channel("imu_trigger");  // named like the omc recording's trigger
    ASSERT_NE(other, nullptr);
    EXPECT_EQ(other->type, "MISC");
    EXPECT_EQ(other->values(0), -1.0);
  }
  const std::string alone = error_of(dir / (imu + "_motion.tsv"));
  EXPECT_NE(alone.find("no POS channel; its channels are read, at their own times, as channels of the trials of "
                       "sub-01_task-reach_tracksys-omc_run-1_motion.tsv"),
            std::string::npos)
      << alone;
  const std::string lonely = error_of(files[0]);
  EXPECT_NE(lonely.find("_channels.tsv: no POS channel; motionkit reads positions"), std::string::npos) << lonely;
}

TEST(Bids, InvalidFlagsAndChannelTypesAreChecked) {
  TempDir dir;
  const std::string stem = "sub-a_task-x_tracksys-k";
  const fs::path motion = put(dir, stem + "_motion.tsv", "1\t0\n2\t2\n");
  put(dir, stem + "_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\np_x\tx\tPOS\tp\tm\nmotionkit_invalid\tn/a\tMISC\tp\tn/a\n");
  put(dir, stem + "_motion.json", R"({"TaskName": "x", "SamplingFrequency": 10})");
  EXPECT_NE(error_of(motion).find(motion.string() + ":2: column 2 (motionkit_invalid): 2; the flags of motionkit_invalid are 0 or 1"),
            std::string::npos)
      << error_of(motion);
  put(dir, stem + "_motion.tsv", "1\t0\n2\t1\n");
  ReadResult r = read_bids(motion, {});
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].invalid, (std::vector<std::uint8_t>{0, 1}));
  EXPECT_TRUE(r.trials[0].channels.empty());
  put(dir, stem + "_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\np_x\tx\tPOS\tp\tm\nq\tn/a\tVEL X\tp\tn/a\n");
  EXPECT_NE(error_of(motion).find("_channels.tsv:3: channel 'q': type 'VEL X' is not a BIDS channel type"), std::string::npos)
      << error_of(motion);
}

TEST(Bids, BrokenFilesNameTheFileLineAndRule) {
  TempDir dir;
  const std::string stem = "sub-a_task-x_tracksys-k";
  const fs::path motion = put(dir, stem + "_motion.tsv", "1\t2\n3\n");
  EXPECT_NE(error_of(motion).find("no *_channels.tsv"), std::string::npos) << error_of(motion);
  put(dir, stem + "_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\np_x\tx\tPOS\tp\tm\np_y\ty\tPOS\tp\tm\n");
  EXPECT_NE(error_of(motion).find("no *_motion.json beside it"), std::string::npos) << error_of(motion);
  put(dir, stem + "_motion.json", R"({"TaskName": "x"})");
  EXPECT_NE(error_of(motion).find("_motion.json: no SamplingFrequency (REQUIRED"), std::string::npos) << error_of(motion);
  put(dir, stem + "_motion.json", R"({"TaskName": "x", "SamplingFrequency": 10})");
  const std::string rows = error_of(motion);
  EXPECT_NE(rows.find(motion.string() + ":2: has 1 tab-separated fields but"), std::string::npos) << rows;
  EXPECT_NE(rows.find("lists 2 channels"), std::string::npos) << rows;
  put(dir, stem + "_motion.tsv", "1\tabc\n");
  EXPECT_NE(error_of(motion).find(":1: column 2 (p_y): "), std::string::npos) << error_of(motion);
  put(dir, stem + "_motion.tsv", "1\t2\n");
  put(dir, stem + "_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\np_x\tx\tPOS\tp\tm\np_y\ty\tPOS\tp\n");
  EXPECT_NE(error_of(motion).find("_channels.tsv:3: has 4 tab-separated fields but the header has 5"), std::string::npos)
      << error_of(motion);
  put(dir, stem + "_channels.tsv", "name\tcomponent\ttype\ttracked_point\nq\tx\tPOS\tp\nr\ty\tPOS\tp\n");
  EXPECT_NE(error_of(motion).find("no column 'units'"), std::string::npos) << error_of(motion);
  put(dir, stem + "_channels.tsv", "name\tcomponent\ttype\ttracked_point\tunits\nq\tx\tPOS\tp\tm\nr\tx\tPOS\tp\tm\n");
  EXPECT_NE(error_of(motion).find("two POS channels of component x"), std::string::npos) << error_of(motion);
  put(dir, stem + "_motion.json", R"({"TaskName": "x", "SamplingFrequency": 10,})");
  EXPECT_NE(error_of(motion).find("_motion.json:1: not valid JSON"), std::string::npos) << error_of(motion);
}

TEST(Bids, LabelsAreAlphanumericAndUnique) {
  EXPECT_EQ(bids_label("subject_03"), "subject03");
  EXPECT_EQ(bids_label("P-1 (left)"), "P1left");
  EXPECT_EQ(bids_label("__").size(), 17u);
  EXPECT_EQ(bids_labels({"a-1", "a1", "a_1"}), (std::vector<std::string>{"a1", "a1n2", "a1n3"}));
}

void write_files(const BidsFiles& files, const fs::path& root) {
  for (const auto& f : files.files) {
    fs::create_directories((root / f.first).parent_path());
    std::ofstream(root / f.first, std::ios::binary) << f.second;
  }
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

// Every sample, channel, event and metadata value of `a` in `b`, bit for bit.
void expect_same(const Trial& a, const Trial& b) {
  SCOPED_TRACE(a.label());
  EXPECT_EQ(a.subject, b.subject);
  EXPECT_EQ(a.id, b.id);
  EXPECT_EQ(a.unit, b.unit);
  ASSERT_EQ(a.t.size(), b.t.size());
  ASSERT_EQ(a.dims(), b.dims());
  for (Eigen::Index i = 0; i < a.t.size(); ++i) {
    EXPECT_TRUE(same_bits(a.t(i), b.t(i))) << i;
    for (Eigen::Index k = 0; k < a.dims(); ++k) EXPECT_TRUE(same_bits(a.positions(i, k), b.positions(i, k))) << i << "," << k;
  }
  ASSERT_EQ(a.channels.size(), b.channels.size());
  EXPECT_EQ(a.invalid, b.invalid);
  for (size_t c = 0; c < a.channels.size(); ++c) {
    EXPECT_EQ(a.channels[c].name, b.channels[c].name);
    EXPECT_EQ(a.channels[c].unit, b.channels[c].unit);
    EXPECT_EQ(a.channels[c].type.empty() ? "MISC" : a.channels[c].type, b.channels[c].type);  // written as MISC when unspecified
    ASSERT_EQ(a.channels[c].t.size(), b.channels[c].t.size()) << a.channels[c].name;
    for (Eigen::Index i = 0; i < a.channels[c].t.size(); ++i) EXPECT_TRUE(same_bits(a.channels[c].t(i), b.channels[c].t(i)));
    ASSERT_EQ(a.channels[c].values.size(), b.channels[c].values.size());
    for (Eigen::Index i = 0; i < a.channels[c].values.size(); ++i) EXPECT_TRUE(same_bits(a.channels[c].values(i), b.channels[c].values(i)));
  }
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t e = 0; e < a.events.size(); ++e) {
    EXPECT_TRUE(same_bits(a.events[e].t, b.events[e].t));
    EXPECT_TRUE(same_bits(a.events[e].duration, b.events[e].duration));
    EXPECT_EQ(a.events[e].label, b.events[e].label);
  }
  EXPECT_EQ(a.metadata.size(), b.metadata.size());
  for (const auto& [key, value] : a.metadata) {
    ASSERT_TRUE(b.metadata.count(key)) << key;
    EXPECT_EQ(to_string(value), to_string(b.metadata.at(key))) << key;
  }
}

TEST(Bids, WrittenDatasetReadsBackBitForBit) {
  std::vector<BidsTrialData> trials;
  {
    Trial a;  // evenly sampled from 0: SamplingFrequency, no time column
    a.subject = "P_01";
    a.id = "reach 1";
    a.unit = "mm";
    a.t = Eigen::VectorXd(4);
    a.t << 0.0, 1.0 / 3, 2.0 / 3, 1.0;
    a.positions = Eigen::MatrixXd(4, 2);
    a.positions << 0.1, 1e-300, kNaN, kNaN, 1.0 / 7, -2.5e17, 3, 4;
    a.metadata["condition"] = std::string("left\thand");
    a.metadata["target_width"] = 0.02;
    Channel pressure{"pressure", "N", {}, Eigen::VectorXd(4)};
    pressure.values << 0.5, kNaN, 1.0 / 3, 2;
    a.channels.push_back(pressure);
    a.channels.push_back({"speed", "mm/s", {}, Eigen::Vector4d(0, 1, 2, 3), "VEL"});
    // Channels at their own times: two at 1 kHz from 0 (one recording, SamplingFrequency), one
    // at uneven times (another, LATENCY).
    a.channels.push_back({"Fz", "N", Eigen::VectorXd::LinSpaced(6, 0, 5) / 1000.0, Eigen::VectorXd::LinSpaced(6, 0.5, 3)});
    a.channels.push_back({"Fx", "N", a.channels.back().t, Eigen::VectorXd::LinSpaced(6, -1, 1)});
    a.channels.push_back({"emg", "mV", Eigen::Vector3d(0.0125, 0.5, 0.75), Eigen::Vector3d(1e-3, kNaN, 2e-3)});
    a.invalid = {0, 1, 1, 0};
    a.events = {{0.1, 0.0, "start"}, {1.0 / 3, 0.25, "Foot Strike"}};
    trials.push_back({a, std::nullopt});
  }
  {
    Trial b;  // irregular, starting late: a LATENCY channel
    b.subject = "P-01";
    b.id = "walk";
    b.t = Eigen::VectorXd(3);
    b.t << 10.1, 10.2000001, 10.35;
    b.positions = Eigen::MatrixXd(3, 3);
    b.positions << 1, 2, 3, 4, 5, 6, 7, 8, 9.000000000000002;
    trials.push_back({b, std::nullopt});
  }
  const BidsFiles files = bids_dataset(trials, {});
  EXPECT_TRUE(files.warnings.empty()) << files.warnings.front();
  TempDir dir;
  write_files(files, dir / "out");
  ASSERT_TRUE(fs::exists(dir / "out/sub-P01/motion/sub-P01_task-motion_tracksys-motionkit_run-1_motion.tsv"));
  const std::string analog = test::file_text(dir / "out/sub-P01/motion/sub-P01_task-motion_tracksys-motionkitanalog_run-1_channels.tsv");
  EXPECT_EQ(analog, "name\tcomponent\ttype\ttracked_point\tunits\nFz\tn/a\tMISC\tn/a\tN\nFx\tn/a\tMISC\tn/a\tN\n");
  EXPECT_NE(test::file_text(dir / "out/sub-P01/motion/sub-P01_task-motion_tracksys-motionkitanalog_run-1_motion.json")
                .find("\"SamplingFrequency\": 1000"),
            std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "out/sub-P01/motion/sub-P01_task-motion_tracksys-motionkitanalog2_run-1_motion.tsv"));
  const std::string main_channels = test::file_text(dir / "out/sub-P01/motion/sub-P01_task-motion_tracksys-motionkit_run-1_channels.tsv");
  EXPECT_NE(main_channels.find("speed\tn/a\tVEL\tpoint\tmm/s\tn/a\n"), std::string::npos) << main_channels;
  EXPECT_NE(main_channels.find("motionkit_invalid\tn/a\tMISC\tpoint\tn/a\tmotionkit's per-sample flags"), std::string::npos) << main_channels;
  ASSERT_TRUE(fs::exists(dir / "out/sub-P01n2/motion/sub-P01n2_task-motion_tracksys-motionkit_run-1_motion.tsv"));
  std::vector<Trial> back;
  for (const auto& f : expand_inputs({(dir / "out").string()})) {
    ReadResult r = read_input(f, {});
    ASSERT_TRUE(r.failures.empty()) << r.failures[0].message;
    for (auto& t : r.trials) back.push_back(std::move(t));
  }
  ASSERT_EQ(back.size(), 2u);  // the analog recordings are the first trial's channels, not trials
  expect_same(trials[0].trial, back[0]);
  expect_same(trials[1].trial, back[1]);
  const std::string channels = [&] {
    for (const auto& f : files.files) {
      if (f.first.find("sub-P01n2") != std::string::npos && f.first.find("_channels.tsv") != std::string::npos) return f.second;
    }
    return std::string();
  }();
  EXPECT_EQ(channels.substr(0, channels.find('\n', channels.find('\n') + 1)),
            "name\tcomponent\ttype\ttracked_point\tunits\nlatency\tn/a\tLATENCY\tn/a\ts");
}

TEST(Bids, SessionsGetTheirFolderAndReadBack) {
  Trial a;
  a.subject = "s1";
  a.id = "t";
  a.t = Eigen::VectorXd::LinSpaced(3, 0, 0.2);
  a.positions = Eigen::MatrixXd::Ones(3, 3);
  a.metadata["session"] = std::string("pre 1");
  a.metadata["task"] = std::string("finger tapping");
  a.metadata["tracked_point"] = std::string("index tip");
  const BidsFiles files = bids_dataset({{a, std::nullopt}}, {});
  TempDir dir;
  write_files(files, dir / "out");
  const fs::path stem = dir / "out/sub-s1/ses-pre1/motion/sub-s1_ses-pre1_task-fingertapping_tracksys-motionkit_run-1";
  ASSERT_TRUE(fs::exists(fs::path(stem.string() + "_motion.tsv")));
  EXPECT_TRUE(fs::exists(dir / "out/sub-s1/ses-pre1/sub-s1_ses-pre1_scans.tsv"));
  EXPECT_NE(test::last_line(test::file_text(fs::path(stem.string() + "_channels.tsv"))).find("index tip_z\tz\tPOS\tindex tip\tm"),
            std::string::npos);
  ReadResult r = read_input(fs::path(stem.string() + "_motion.tsv"), {});
  ASSERT_EQ(r.trials.size(), 1u);
  expect_same(a, r.trials[0]);
}

TEST(Bids, SmoothGoesToTheDerivativeDataset) {
  Trial a;
  a.id = "t1";
  a.t = Eigen::VectorXd::LinSpaced(5, 0, 0.04);
  a.positions = Eigen::MatrixXd::Zero(5, 1);
  Kinematics k;
  k.t = a.t;
  for (auto& v : k.value) v = Eigen::MatrixXd::Ones(5, 1);
  const BidsFiles files = bids_dataset({{a, k}}, {});
  bool description = false, smooth = false;
  for (const auto& f : files.files) {
    if (f.first == "derivatives/motionkit/dataset_description.json") {
      description = f.second.find("\"DatasetType\": \"derivative\"") != std::string::npos;
    }
    if (f.first == "derivatives/motionkit/sub-subject/motion/sub-subject_task-motion_tracksys-motionkit_run-1_channels.tsv") {
      smooth = f.second.find("point_vel_x\tx\tVEL\tpoint\tm/s\n") != std::string::npos &&
               f.second.find("point_acc_x\tx\tACCEL\tpoint\tm/s^2\n") != std::string::npos;
    }
  }
  EXPECT_TRUE(description);
  EXPECT_TRUE(smooth);
}

TEST(Bids, OptionsAreChecked) {
  BidsExportOptions o;
  o.task = "a-b";
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.tracksys = "";
  EXPECT_THROW(o.validate(), OptionError);
}

}  // namespace
}  // namespace motionkit
