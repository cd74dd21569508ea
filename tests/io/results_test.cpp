#include "motionkit/io/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

Trial make_trial(std::mt19937& rng, const std::string& subject, const std::string& id, int dims) {
  std::uniform_real_distribution<double> v(-1, 1);
  Trial t;
  t.subject = subject;
  t.id = id;
  t.t = Eigen::VectorXd::LinSpaced(25, 0.0, 0.24);
  t.positions = Eigen::MatrixXd::NullaryExpr(25, dims, [&] { return v(rng); });
  t.positions(4, dims - 1) = std::numeric_limits<double>::quiet_NaN();
  t.unit = "mm";
  t.source_file = "in.csv";
  t.source_columns = "t=time,x=X";
  t.metadata["target_width"] = 0.02;
  t.metadata["condition"] = std::string("hard");
  return t;
}

TEST(Results, RoundTripKeepsSamplesNamesUnitsAndMetadata) {
  std::mt19937 rng(9);
  TempDir dir;
  const auto path = dir / "out.h5";
  std::vector<Trial> trials = {make_trial(rng, "S1", "t1", 2), make_trial(rng, "S1", "left/right", 3),
                               make_trial(rng, "50% group", ".", 1)};
  {
    ResultsWriter w(path, {"motionkit", "motionkit import in.csv -o out.h5", "{\"unit\":\"mm\"}"});
    for (const auto& t : trials) w.write_trial(t);
    w.commit();
  }
  ReadResult back = read_results(path, {});
  ASSERT_TRUE(back.failures.empty()) << back.failures.front().message;
  ASSERT_EQ(back.trials.size(), trials.size());
  for (const Trial& want : trials) {
    auto it = std::find_if(back.trials.begin(), back.trials.end(),
                           [&](const Trial& t) { return t.subject == want.subject && t.id == want.id; });
    ASSERT_NE(it, back.trials.end()) << want.label();
    EXPECT_EQ((it->t - want.t).cwiseAbs().maxCoeff(), 0.0);
    ASSERT_EQ(it->positions.cols(), want.positions.cols());
    EXPECT_TRUE(it->positions.array().isNaN().matrix() == want.positions.array().isNaN().matrix());
    EXPECT_EQ((it->positions.array().isNaN().select(0, it->positions.array() - want.positions.array())).abs().maxCoeff(),
              0.0);
    EXPECT_EQ(it->unit, "mm");
    EXPECT_EQ(it->source_columns, want.source_columns);
    EXPECT_EQ(it->source_file, "in.csv");
    EXPECT_EQ(it->metadata, want.metadata);
  }
  const ResultsContents contents = inspect_results(path);
  EXPECT_EQ(contents.format, "motionkit");
  EXPECT_EQ(contents.format_version, kResultsFormatVersion);
  EXPECT_EQ(contents.software_version, MOTIONKIT_VERSION);
  EXPECT_EQ(contents.command_line, "motionkit import in.csv -o out.h5");
  EXPECT_EQ(contents.created.size(), 20u);
  EXPECT_EQ(contents.created.back(), 'Z');
  EXPECT_EQ(contents.trials.size(), 3u);
}

TEST(Results, ChannelsAndEventsRoundTripAndAreNotStages) {
  std::mt19937 rng(11);
  TempDir dir;
  const auto path = dir / "out.h5";
  Trial trial = make_trial(rng, "S1", "t1", 2);
  Channel pressure{"pressure", "device", {}, Eigen::VectorXd::LinSpaced(25, 0, 1023)};
  pressure.values(3) = std::numeric_limits<double>::quiet_NaN();
  Channel force{"Force/Fz", "N", Eigen::VectorXd::LinSpaced(97, 0.0, 0.24), Eigen::VectorXd::Random(97), "MISC"};
  trial.channels = {pressure, force};
  trial.events = {{0.05, 0.0, "Foot Strike"}, {0.1, 0.04, "start, left"}};
  {
    ResultsWriter w(path, {"motionkit", "motionkit import in.c3d -o out.h5", "{}"});
    w.write_trial(trial);
    w.commit();
  }
  const ReadResult back = read_results(path, {});
  ASSERT_TRUE(back.failures.empty()) << back.failures.front().message;
  ASSERT_EQ(back.trials.size(), 1u);
  const Trial& got = back.trials.front();
  ASSERT_EQ(got.channels.size(), 2u);
  for (const Channel& want : trial.channels) {
    const Channel* c = got.channel(want.name);
    ASSERT_NE(c, nullptr) << want.name;
    EXPECT_EQ(c->unit, want.unit);
    EXPECT_EQ(c->type, want.type);
    EXPECT_EQ(c->t, want.t);
    ASSERT_EQ(c->values.size(), want.values.size());
    EXPECT_TRUE((c->values.array() == want.values.array() || (c->values.array().isNaN() && want.values.array().isNaN())).all());
  }
  ASSERT_EQ(got.events.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(got.events[i].t, trial.events[i].t);
    EXPECT_EQ(got.events[i].duration, trial.events[i].duration);
    EXPECT_EQ(got.events[i].label, trial.events[i].label);
  }
  EXPECT_TRUE(inspect_results(path).trials.front().stages.empty());
}

TEST(Results, ChannelAndEventRulesAreNamed) {
  std::mt19937 rng(12);
  const Trial base = make_trial(rng, "S1", "t1", 2);
  auto message = [](const Trial& t) {
    try {
      t.validate();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Trial t = base;
  t.channels = {{"p", "", {}, Eigen::VectorXd::Zero(24)}};
  EXPECT_NE(message(t).find("channel 'p' has 24 values for 25 sample times"), std::string::npos) << message(t);
  t.channels = {{"p", "", {}, Eigen::VectorXd::Zero(25)}, {"p", "", {}, Eigen::VectorXd::Zero(25)}};
  EXPECT_NE(message(t).find("channel 'p' appears twice"), std::string::npos) << message(t);
  t.channels = {{"a", "V", Eigen::Vector3d(0, 0.1, 0.1), Eigen::Vector3d::Zero()}};
  EXPECT_NE(message(t).find("channel 'a': time 0.1 s at sample 2 does not increase"), std::string::npos) << message(t);
  t.channels = {{"a", "V", {}, Eigen::VectorXd::Constant(25, std::numeric_limits<double>::infinity())}};
  EXPECT_NE(message(t).find("channel 'a': value at sample 0 is infinite"), std::string::npos) << message(t);
  t.channels = {{"a", "V", {}, Eigen::VectorXd::Zero(25), "VEL x"}};
  EXPECT_NE(message(t).find("channel 'a': its type has character 4 other than an ASCII letter, digit or '_'"), std::string::npos) << message(t);
  t.channels.clear();
  t.events = {{0.1, -1, "x"}};
  EXPECT_NE(message(t).find("event 0 ('x'): duration -1 s"), std::string::npos) << message(t);
  t.events = {{std::nan(""), 0, "x"}};
  EXPECT_NE(message(t).find("event 0 ('x'): time nan s"), std::string::npos) << message(t);
  t.events = {{0.1, 0, ""}};
  EXPECT_NE(message(t).find("event 0 has an empty label"), std::string::npos) << message(t);
}

TEST(Results, NothingStandsUnderTheFinalNameWithoutCommit) {
  std::mt19937 rng(2);
  TempDir dir;
  const auto path = dir / "partial.h5";
  {
    ResultsWriter w(path, {});
    w.write_trial(make_trial(rng, "S", "t", 2));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "the temporary file is removed";
}

TEST(Results, DuplicateTrialIsRefused) {
  std::mt19937 rng(2);
  TempDir dir;
  ResultsWriter w(dir / "dup.h5", {});
  w.write_trial(make_trial(rng, "S", "t", 2));
  try {
    w.write_trial(make_trial(rng, "S", "t", 2));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial 't' of subject 'S' was already read"), std::string::npos) << e.what();
  }
}

TEST(Results, StagesAndExtraDatasetsAreListed) {
  std::mt19937 rng(4);
  TempDir dir;
  const auto path = dir / "stages.h5";
  const Trial t = make_trial(rng, "S", "t", 2);
  {
    ResultsWriter w(path, {});
    w.write_trial(t);
    w.write_trial_dataset(t, "smooth/position", t.positions);
    w.write_trial_attribute(t, "smooth", "lambda", 25.0);
    w.commit();
  }
  const ResultsContents contents = inspect_results(path);
  ASSERT_EQ(contents.trials.size(), 1u);
  EXPECT_EQ(contents.trials[0].stages, std::vector<std::string>{"smooth"});
}

TEST(Results, ForeignHdf5AndNonHdf5AreRefused) {
  TempDir dir;
  EXPECT_THROW(read_results(dir.write("x.h5", "not hdf5 at all"), {}), InputError);
  EXPECT_FALSE(is_hdf5_file(dir / "x.h5"));
}

TEST(Results, TablesRoundTripWithEveryColumnKindAndAttributes) {
  TempDir dir;
  std::mt19937 rng(3);
  const Trial trial = make_trial(rng, "S1", "t1", 2);
  Table table;
  table.add("index", std::vector<int64_t>{0, 1, 2});
  table.add("onset_t", std::vector<double>{0.25, 1.5, std::nan("")});
  table.add("method", std::vector<std::string>{"speed", "macc", ""});
  Table empty;
  empty.add("index", std::vector<int64_t>{});
  empty.add("name", std::vector<std::string>{});
  {
    ResultsWriter w(dir / "r.h5", {});
    w.write_trial(trial);
    w.write_trial_table(trial, "movements", table, {{"merged", MetaValue(2.0)}});
    w.write_trial_table(trial, "fits/minjerk", empty);
    w.commit();
  }
  const auto back = read_trial_table(dir / "r.h5", trial, "movements");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->names, table.names);
  EXPECT_EQ(back->numbers("index"), (std::vector<double>{0, 1, 2}));
  EXPECT_EQ(back->numbers("onset_t")[1], 1.5);
  EXPECT_TRUE(std::isnan(back->numbers("onset_t")[2]));
  EXPECT_EQ(back->strings("method"), table.strings("method"));
  const auto none = read_trial_table(dir / "r.h5", trial, "fits/minjerk");
  ASSERT_TRUE(none.has_value());
  EXPECT_EQ(none->rows(), 0u);
  EXPECT_FALSE(read_trial_table(dir / "r.h5", trial, "fits/macc").has_value());
  EXPECT_THROW(back->strings("index"), InputError);
  EXPECT_THROW(back->numbers("missing"), InputError);
}

TEST(Results, TableColumnsMustHaveOneLength) {
  Table table;
  table.add("a", std::vector<double>{1, 2});
  EXPECT_THROW(table.add("b", std::vector<double>{1}), Error);
  EXPECT_THROW(table.add("a", std::vector<double>{1, 2}), Error);
}

TEST(Results, CopiedStageKeepsDatasetsAndAttributes) {
  TempDir dir;
  std::mt19937 rng(4);
  const Trial trial = make_trial(rng, "S1", "t1", 2);
  {
    ResultsWriter w(dir / "a.h5", {});
    w.write_trial(trial);
    w.write_trial_dataset(trial, "smooth/position", trial.positions);
    for (int k = 1; k < 6; ++k) w.write_trial_dataset(trial, std::string("smooth/") + kDerivativeNames[static_cast<size_t>(k)], trial.positions * k);
    w.write_trial_attribute(trial, "smooth", "method", MetaValue(std::string("ja")));
    w.commit();
  }
  {
    ResultsWriter w(dir / "b.h5", {});
    w.write_trial(trial);
    w.copy_trial_object(dir / "a.h5", trial, "smooth");
    EXPECT_THROW(w.copy_trial_object(dir / "a.h5", trial, "movements"), InputError);
    w.commit();
  }
  const auto k = read_trial_kinematics(dir / "b.h5", trial);
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->t, trial.t);
  EXPECT_TRUE(k->value[3].cwiseEqual(trial.positions * 3).count() >= k->value[3].size() - 2);  // NaN ≠ NaN
  EXPECT_FALSE(read_trial_kinematics(dir / "b.h5", trial, "smooth_fir").has_value());
}


// A results file with something at every place a reader looks: trials (one with invalid
// samples), a stage, flags, tables of a trial, of a subject and of the file.
struct StockedFile {
  std::filesystem::path path;
  std::vector<Trial> trials;
  Table movements, summary;
};

StockedFile stocked_file(const TempDir& dir) {
  std::mt19937 rng(11);
  StockedFile f;
  f.path = dir / "stocked.h5";
  f.trials = {make_trial(rng, "S1", "t1", 2), make_trial(rng, "S1", "t2", 3), make_trial(rng, "S2", "t1", 1)};
  f.trials[1].invalid.assign(static_cast<size_t>(f.trials[1].t.size()), 0);
  f.trials[1].invalid[3] = 1;
  f.movements.add("index", std::vector<int64_t>{0, 1});
  f.movements.add("MT", std::vector<double>{0.4, 0.55});
  f.summary.add("subject", std::vector<std::string>{"S1", "S1", "S2"});
  f.summary.add("MT", std::vector<double>{0.4, 0.55, 0.6});
  f.summary.add("method", std::vector<std::string>{"speed", "speed", "macc"});
  Table fitts;
  fitts.add("a", std::vector<double>{0.1});
  ResultsWriter w(f.path, {"motionkit", "motionkit run in.h5 -o stocked.h5", "{}"});
  for (const Trial& t : f.trials) w.write_trial(t);
  const Trial& t = f.trials[0];
  for (size_t k = 0; k < 6; ++k) w.write_trial_dataset(t, std::string("smooth/") + kDerivativeNames[k], t.positions * double(k));
  w.write_trial_flags(t, "smooth/support", std::vector<std::uint8_t>(static_cast<size_t>(t.t.size()), 1));
  w.write_trial_table(t, "movements", f.movements);
  w.write_subject_table("S1", "fitts", fitts);
  w.write_table("summary/movements", f.summary);
  w.commit();
  return f;
}

TEST(ResultsReader, OpensTheFileOnceForEveryRead) {
  TempDir dir;
  const StockedFile f = stocked_file(dir);
  const ResultsReader reader(f.path);
  // Once open, the file's name is no longer needed: every read below goes through the one
  // open file.
  std::filesystem::remove(f.path);
  EXPECT_EQ(reader.label(), f.path.string());
  EXPECT_EQ(reader.trial_count(), 3u);
  const ReadResult all = reader.trials({});
  ASSERT_TRUE(all.failures.empty()) << all.failures.front().message;
  ASSERT_EQ(all.trials.size(), 3u);
  EXPECT_EQ(all.trials[1].invalid, f.trials[1].invalid);
  const ReadResult part = reader.trials({}, 1, 5);
  ASSERT_EQ(part.trials.size(), 2u);
  EXPECT_EQ(part.trials[0].label(), all.trials[1].label());
  EXPECT_TRUE(reader.trials({}, 7, 2).trials.empty());

  const Trial& t = f.trials[0];
  const auto movements = reader.trial_table(t, "movements");
  ASSERT_TRUE(movements.has_value());
  EXPECT_EQ(movements->numbers("MT"), f.movements.numbers("MT"));
  EXPECT_FALSE(reader.trial_table(t, "fits/macc").has_value());
  EXPECT_FALSE(reader.trial_table(f.trials[2], "movements").has_value());
  const auto support = reader.trial_flags(t, "smooth/support");
  ASSERT_TRUE(support.has_value());
  EXPECT_EQ(support->size(), static_cast<size_t>(t.t.size()));
  EXPECT_FALSE(reader.trial_flags(t, "quality/flags").has_value());
  const auto k = reader.trial_kinematics(t);
  ASSERT_TRUE(k.has_value());
  EXPECT_EQ(k->t, t.t);
  EXPECT_EQ(k->value[2].cols(), t.positions.cols());
  EXPECT_FALSE(reader.trial_kinematics(f.trials[1]).has_value());
  EXPECT_TRUE(reader.subject_table("S1", "fitts").has_value());
  EXPECT_FALSE(reader.subject_table("S2", "fitts").has_value());
  EXPECT_FALSE(reader.subject_table("nobody", "fitts").has_value());
  const auto summary = reader.table("summary/movements");
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(summary->names, f.summary.names);
  const auto two = reader.table("summary/movements", {"method", "subject"});
  ASSERT_TRUE(two.has_value());
  EXPECT_EQ(two->names, (std::vector<std::string>{"subject", "method"}));
  EXPECT_EQ(two->strings("method"), f.summary.strings("method"));
  EXPECT_FALSE(reader.table("summary/subjects").has_value());
  EXPECT_FALSE(reader.table("summary/subjects", {"subject"}).has_value());
  const ResultsContents contents = reader.contents();
  EXPECT_TRUE(contents.has_summary);
  ASSERT_EQ(contents.trials.size(), 3u);
  EXPECT_EQ(contents.trials[0].stages, (std::vector<std::string>{"movements", "smooth"}));
  EXPECT_TRUE(reader.has_stage("smooth"));
  EXPECT_FALSE(reader.has_stage("quality"));
  EXPECT_EQ(reader.command_line(), "motionkit run in.h5 -o stocked.h5");
}

TEST(ResultsReader, FreeFunctionsReadWhatTheReaderReads) {
  TempDir dir;
  const StockedFile f = stocked_file(dir);
  const ResultsReader reader(f.path);
  const ResultsReader small(f.path, ResultsReader::Cache::small);
  const Trial& t = f.trials[0];
  EXPECT_EQ(results_trial_count(f.path), reader.trial_count());
  EXPECT_EQ(read_results(f.path, {}).trials.size(), reader.trials({}).trials.size());
  EXPECT_EQ(read_results(f.path, {}, 2, 1).trials.front().label(), reader.trials({}, 2, 1).trials.front().label());
  EXPECT_EQ(read_trial_table(f.path, t, "movements")->names, reader.trial_table(t, "movements")->names);
  EXPECT_EQ(*read_trial_flags(f.path, t, "smooth/support"), *reader.trial_flags(t, "smooth/support"));
  const Eigen::ArrayXXd a = read_trial_kinematics(f.path, t)->value[1].array(), b = reader.trial_kinematics(t)->value[1].array();
  ASSERT_EQ(a.rows(), b.rows());
  ASSERT_EQ(a.cols(), b.cols());
  EXPECT_TRUE((a == b || (a.isNaN() && b.isNaN())).all());
  EXPECT_EQ(read_subject_table(f.path, "S1", "fitts")->numbers("a"), reader.subject_table("S1", "fitts")->numbers("a"));
  EXPECT_EQ(read_table(f.path, "summary/movements")->strings("subject"),
            reader.table("summary/movements")->strings("subject"));
  EXPECT_EQ(inspect_results(f.path).trials.size(), reader.contents().trials.size());
  EXPECT_EQ(results_have_stage(f.path, "movements"), small.has_stage("movements"));
  EXPECT_TRUE(small.has_stage("movements"));
  EXPECT_EQ(results_command_line(f.path), reader.command_line());
}

// The start of the message of the InputError `read` throws, or "" when it throws none.
template <class Read>
std::string input_error(Read&& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ResultsReader, ErrorsNameTheFile) {
  TempDir dir;
  const auto missing = dir / "missing.h5";
  EXPECT_EQ(input_error([&] { ResultsReader r(missing); }), missing.string() + ": not a readable HDF5 file");
  const auto text = dir.write("text.h5", "not hdf5");
  EXPECT_EQ(input_error([&] { ResultsReader r(text, ResultsReader::Cache::small); }),
            text.string() + ": not a readable HDF5 file");
  const auto foreign = dir / "foreign.h5";
  {
    ResultsWriter w(foreign, {"other", "", "{}"});
    w.commit();
  }
  EXPECT_EQ(input_error([&] { ResultsReader r(foreign); }),
            foreign.string() + ": HDF5 file without format = \"motionkit\"; not a motionkit results file");

  std::mt19937 rng(5);
  const Trial t = make_trial(rng, "S", "t", 2);
  const auto odd = dir / "odd.h5";
  {
    ResultsWriter w(odd, {});
    w.write_trial(t);
    w.write_trial_dataset(t, "movements", t.positions);  // a matrix where a table belongs
    w.write_trial_dataset(t, "smooth/position", t.positions.topRows(3));
    w.write_table("summary/movements", [] {
      Table table;
      table.add("a", std::vector<double>{1});
      return table;
    }());
    w.write_trial_flags(t, "quality/flags", {1, 0});
    w.commit();
  }
  const ResultsReader reader(odd);
  EXPECT_EQ(input_error([&] { reader.trial_table(t, "movements"); }),
            odd.string() + ": " + t.label() + "/movements: not a compound table");
  EXPECT_EQ(input_error([&] { reader.trial_kinematics(t); }).rfind(odd.string() + ": " + t.label() + "/smooth", 0), 0u);
  EXPECT_EQ(input_error([&] { reader.table("subjects/S/trials/t/raw"); }),
            odd.string() + "/subjects/S/trials/t/raw: not a compound table");
}

TEST(ResultsReader, WritersReaderSeesWhatWasAppended) {
  TempDir dir;
  Table piece;
  piece.add("subject", std::vector<std::string>{"S1", "S2"});
  piece.add("MT", std::vector<double>{0.5, 0.7});
  TableLayout layout;
  layout.add(piece);
  ResultsWriter w(dir / "out.h5", {});
  w.append_table("summary/movements", layout, piece);
  {
    const ResultsReader written = w.reader();
    EXPECT_EQ(written.label(), (dir / "out.h5").string());
    w.append_table("summary/movements", layout, piece);
    const auto back = written.table("summary/movements", {"MT"});
    ASSERT_TRUE(back.has_value());
    EXPECT_EQ(back->numbers("MT"), (std::vector<double>{0.5, 0.7, 0.5, 0.7}));
    EXPECT_THROW(w.close(), Error);
  }
  w.commit();
  EXPECT_EQ(read_table(dir / "out.h5", "summary/movements")->rows(), 4u);
}

}  // namespace
}  // namespace motionkit
