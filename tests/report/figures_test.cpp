// The report's figure building (reports/src/figures.hpp) and derivative data
// (report_data.hpp's derivative_data) on hand-made trials and tables, without a results file:
// which figures are drawn, what they hold, and the reason given for each one that is not.

#include "figures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/report/html.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/lambda_tradeoff.hpp"
#include "report_data.hpp"

namespace motionkit::report {
namespace {

const double kNaN = std::nan("");

// A 2-D minimum-jerk reach of 0.2 m from t = 0.5 to 1.5 s inside 2 s at 100 Hz, with
// N(0, 0.5 mm) noise, smoothed by JA at λ = 40.
TrialData reach(bool with_tables = true) {
  TrialData d;
  d.ref = {"S01", "T1", 0};
  Trial& trial = d.trial;
  trial.subject = "S01";
  trial.id = "T1";
  trial.t = Eigen::VectorXd::LinSpaced(201, 0.0, 2.0);
  trial.positions.resize(201, 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 5e-4);
  for (Eigen::Index i = 0; i < 201; ++i) {
    const double s = std::clamp(trial.t[i] - 0.5, 0.0, 1.0), p = s * s * s * (10 - 15 * s + 6 * s * s);
    trial.positions(i, 0) = 0.2 * p + noise(rng);
    trial.positions(i, 1) = 0.05 * p + noise(rng);
  }
  JaOptions o;
  o.lambda = 40.0;
  d.smooth = ja_smooth(trial.t, trial.positions, o).kinematics;
  if (!with_tables) return d;
  Table movements;
  movements.add("onset_t", std::vector<double>{0.5});
  movements.add("offset_t", std::vector<double>{1.5});
  d.movements = movements;
  Table minjerk;
  minjerk.add("index", std::vector<int64_t>{1, 2});
  minjerk.add("valid", std::vector<int64_t>{1, 0});
  minjerk.add("reason", std::vector<std::string>{"", "drifted off its movement"});
  minjerk.add("t0", std::vector<double>{0.5, 0.5});
  minjerk.add("T", std::vector<double>{1.0, 1.0});
  minjerk.add("start_x", std::vector<double>{0.0, 0.0});
  minjerk.add("start_y", std::vector<double>{0.0, 0.0});
  minjerk.add("end_x", std::vector<double>{0.2, 0.2});
  minjerk.add("end_y", std::vector<double>{0.05, 0.05});
  d.minjerk = minjerk;
  Table macc;  // a valid row whose jerk limit is below the feasibility limit 24 L/T³: no profile
  macc.add("index", std::vector<int64_t>{1});
  macc.add("valid", std::vector<int64_t>{1});
  macc.add("L", std::vector<double>{0.206});
  macc.add("T", std::vector<double>{1.0});
  macc.add("t0", std::vector<double>{0.5});
  macc.add("u_max", std::vector<double>{1.0});
  d.macc = macc;
  return d;
}

const Figure& named(const std::vector<Figure>& figures, const std::string& id) {
  for (const Figure& f : figures) {
    if (f.id == id) return f;
  }
  ADD_FAILURE() << "no figure " << id;
  static const Figure none;
  return none;
}

TEST(TrialFigures, PathSpeedFitsAndD3) {
  const std::vector<Figure> f = trial_figures(reach(), "t0");
  ASSERT_EQ(f.size(), 4u);
  for (const Figure& fig : f) EXPECT_TRUE(fig.drawn()) << fig.id << ": " << fig.text;
  const Plot& speed = *named(f, "t0-speed").plot;
  ASSERT_EQ(speed.series.size(), 4u);  // raw, smoothed, onset, offset
  EXPECT_EQ(speed.series[2].x, std::vector<double>{0.5});
  // The smoothed speed peaks near the minimum-jerk peak 1.875 × 0.206 m / 1 s.
  const auto& v = speed.series[1].y;
  EXPECT_NEAR(*std::max_element(v.begin(), v.end()), 1.875 * std::hypot(0.2, 0.05), 0.02);
  // Only the valid minimum-jerk fit is drawn (120 points and a break); the invalid one and the
  // MACC row without a feasible profile are listed with their reasons.
  const Figure& fits = named(f, "t0-fits");
  ASSERT_EQ(fits.plot->series.size(), 2u);  // measured, minimum jerk; no MACC line
  EXPECT_EQ(fits.plot->series[1].x.size(), 121u);
  EXPECT_NE(fits.text.find("Not fitted: movement 2 minimum jerk: drifted off its movement; movement 1 MACC: "),
            std::string::npos)
      << fits.text;
}

TEST(TrialFigures, SaysWhyAFigureIsMissing) {
  TrialData bare = reach(false);
  std::vector<Figure> f = trial_figures(bare, "t3");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_TRUE(named(f, "t3-path").drawn());
  EXPECT_FALSE(named(f, "t3-fits").drawn());
  EXPECT_EQ(named(f, "t3-fits").text.rfind("No model fits: the trial has no fits/minjerk table", 0), 0u);
  EXPECT_FALSE(named(f, "t3-d3").drawn());
  EXPECT_EQ(named(f, "t3-d3").text, "No D3 figure: no movement was segmented in this trial.");

  bare.smooth.reset();
  f = trial_figures(bare, "t3");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_FALSE(f[0].drawn());
  EXPECT_EQ(f[0].text.rfind("No smoothed trajectory", 0), 0u);
  // On the page the reason stands where the figure would be.
  const std::string html = html_missing_figure(f[0].id, "No FIR comparison: a <b> & c");
  EXPECT_EQ(html, "<p class=\"note missing\" data-figure-missing=\"t3-path\">No FIR comparison: a &lt;b&gt; &amp; c</p>\n");
}

TEST(DerivativeData, TradeoffFromTheLibraryAndFirAtTheGcvCutoff) {
  const TrialData trial = reach();
  const DerivativeData d = derivative_data(trial, 5);
  ASSERT_TRUE(d.gcv_missing.empty()) << d.gcv_missing;
  ASSERT_TRUE(d.fir_missing.empty()) << d.fir_missing;
  ASSERT_TRUE(d.tradeoff_missing.empty()) << d.tradeoff_missing;
  EXPECT_GT(d.gcv_lambda, 0.0);
  EXPECT_NEAR(d.fir_options.cutoff_hz, d.gcv_lambda / (2 * M_PI), 1e-12);
  JaOptions natural;
  natural.boundary = JaBoundary::free;
  const LambdaTradeoff direct = lambda_tradeoff(trial.trial.t, trial.trial.positions, lambda_grid(d.gcv_lambda, 5), natural);
  EXPECT_EQ(d.tradeoff.total_jerk, direct.total_jerk);
  EXPECT_EQ(d.tradeoff.rms_error, direct.rms_error);

  const std::vector<Figure> f = derivative_figures(d);
  ASSERT_EQ(f.size(), 7u);  // order1 … order5, lambda-jerk, lambda-error
  for (const Figure& fig : f) EXPECT_TRUE(fig.drawn()) << fig.id;
  EXPECT_EQ(named(f, "order3").plot->series.size(), 3u);  // differences, FIR, JA
  const Plot& jerk = *named(f, "lambda-jerk").plot;
  EXPECT_EQ(jerk.series[0].x, d.tradeoff.lambda);
  EXPECT_EQ(jerk.series[0].y, d.tradeoff.total_jerk);
  EXPECT_EQ(jerk.series[1].x, std::vector<double>{d.gcv_lambda});
}

TEST(DerivativeData, UnevenSamplingHasNoFirAndSaysSo) {
  TrialData trial = reach();
  trial.trial.t[1] = 0.006;  // one step of 6 ms among steps of 5 ms
  JaOptions o;
  o.lambda = 40.0;
  trial.smooth = ja_smooth(trial.trial.t, trial.trial.positions, o).kinematics;
  const DerivativeData d = derivative_data(trial, 3);
  EXPECT_FALSE(d.fir);
  EXPECT_NE(d.fir_missing.find("even sampling"), std::string::npos) << d.fir_missing;
  const std::vector<Figure> f = derivative_figures(d);
  const Figure& fir = named(f, "fir");
  EXPECT_FALSE(fir.drawn());
  EXPECT_EQ(fir.text.rfind("No FIR comparison: fir needs even sampling; step 0.006 s at sample 1", 0), 0u) << fir.text;
  EXPECT_EQ(named(f, "order1").plot->series.size(), 2u);  // differences, JA
  EXPECT_TRUE(named(f, "lambda-error").drawn());
}

TEST(DerivativeData, ATradeoffThatCannotBeComputedIsNamed) {
  DerivativeData d = derivative_data(reach(), 3);
  d.tradeoff_missing = "JA smoothing needs at least 3 observed samples";
  const std::vector<Figure> f = derivative_figures(d);
  EXPECT_FALSE(named(f, "lambda-tradeoff").drawn());
  EXPECT_EQ(named(f, "lambda-tradeoff").text, "No λ trade-off: JA smoothing needs at least 3 observed samples.");
  for (const Figure& fig : f) EXPECT_NE(fig.id, "lambda-jerk");
}

TEST(DerivativeData, NeedsASmoothAtTheSamples) {
  TrialData trial = reach();
  trial.smooth->t = Eigen::VectorXd::LinSpaced(50, 0.0, 2.0);
  EXPECT_THROW(derivative_data(trial, 3), InputError);
  trial.smooth.reset();
  EXPECT_THROW(derivative_data(trial, 3), InputError);
}

StudyData study_with_movements(std::vector<double> u_norm, std::vector<double> d3_cv) {
  StudyData s;
  s.subject_order = {"A", "B"};
  std::vector<std::string> subject;
  for (size_t i = 0; i < u_norm.size(); ++i) subject.push_back(i % 2 ? "B" : "A");
  s.movements.add("subject", subject);
  s.movements.add("macc_u_norm", std::move(u_norm));
  s.movements.add("inv_D3_cv", std::move(d3_cv));
  return s;
}

TEST(DistributionFigures, OneColourPerSubjectOnSharedBins) {
  const StudyData s = study_with_movements({30, 31, 32, 40, 41, 45, 50, 200}, {0.1, 0.2, 0.1, 0.3, 0.2, 0.4, 0.1, 0.2});
  const std::vector<Figure> f = distribution_figures(s, s.subject_order, "all-");
  ASSERT_EQ(f.size(), 2u);
  const Plot& u = *named(f, "all-u-norm").plot;
  ASSERT_EQ(u.series.size(), 2u);
  EXPECT_EQ(u.series[0].label, "A");
  EXPECT_EQ(u.series[0].x, u.series[1].x);  // shared edges
  EXPECT_LE(u.series[0].x.back(), 100.0);   // capped
  double counted = 0;
  for (const auto& s2 : u.series) {
    for (double c : s2.y) counted += c;
  }
  EXPECT_EQ(counted, 8.0);  // the value above the cap is in the last bin
}

TEST(DistributionFigures, MissingOneSaysWhichAndNoneIsEmpty) {
  StudyData s = study_with_movements({kNaN, kNaN}, {0.1, 0.2});
  std::vector<Figure> f = distribution_figures(s, s.subject_order, "subject-");
  ASSERT_EQ(f.size(), 2u);
  EXPECT_FALSE(named(f, "subject-u-norm").drawn());
  EXPECT_EQ(named(f, "subject-u-norm").text, "No u_norm distribution: no movement has a MACC fit.");
  EXPECT_TRUE(named(f, "subject-d3-cv").drawn());
  s = study_with_movements({kNaN, kNaN}, {kNaN, kNaN});
  EXPECT_TRUE(distribution_figures(s, s.subject_order, "all-").empty());
}

TEST(FittsFigures, ConditionsWithTheShannonLineOrTheReason) {
  StudyData s;
  s.subject_order = {"A"};
  std::vector<Figure> f = fitts_figures(s, {"A"}, false, "fitts");
  ASSERT_EQ(f.size(), 1u);
  EXPECT_FALSE(f[0].drawn());
  EXPECT_EQ(f[0].text.rfind("No Fitts' law figure: the file has no Fitts conditions", 0), 0u);

  s.fitts_conditions.add("subject", std::vector<std::string>{"A", "A", "A"});
  s.fitts_conditions.add("group", std::vector<std::string>{"", "", ""});
  s.fitts_conditions.add("IDe", std::vector<double>{2, 3, 4});
  s.fitts_conditions.add("MT", std::vector<double>{0.4, 0.5, 0.6});
  s.fitts_conditions.add("MT_sd", std::vector<double>{0.04, 0.04, 0.04});
  s.fitts_conditions.add("n", std::vector<double>{4, 4, 4});
  s.fitts.add("subject", std::vector<std::string>{"A"});
  s.fitts.add("model", std::vector<std::string>{"shannon"});
  s.fitts.add("group", std::vector<std::string>{"all"});
  s.fitts.add("id", std::vector<std::string>{"effective"});
  s.fitts.add("a", std::vector<double>{0.2});
  s.fitts.add("b", std::vector<double>{0.1});
  f = fitts_figures(s, {"A"}, false, "fitts");
  ASSERT_EQ(f.size(), 1u);
  ASSERT_TRUE(f[0].drawn());
  const Plot& p = *f[0].plot;
  ASSERT_EQ(p.series.size(), 3u);  // points, SE bars, Shannon line
  EXPECT_EQ(p.series[0].y, (std::vector<double>{0.4, 0.5, 0.6}));
  EXPECT_NEAR(p.series[1].y[1] - p.series[1].y[0], 2 * 0.04 / 2, 1e-12);  // ± SD/sqrt(n)
  ASSERT_EQ(p.series[2].y.size(), 2u);
  EXPECT_NEAR(p.series[2].y[0], 0.4, 1e-12);
  EXPECT_NEAR(p.series[2].y[1], 0.6, 1e-12);
  EXPECT_EQ(p.x.label, "effective IDe = log2(Ae/We + 1) (bits)");
}

TEST(Columns, AbsentIsNaNTextIsAnError) {
  Table t;
  t.add("name", std::vector<std::string>{"a", "b"});
  const auto absent = numbers_or_nan(t, "value");
  ASSERT_EQ(absent.size(), 2u);
  EXPECT_TRUE(std::isnan(absent[0]));
  EXPECT_THROW(numbers_or_nan(t, "name"), InputError);
  EXPECT_EQ(strings_or_empty(t, "other"), (std::vector<std::string>{"", ""}));
}

}  // namespace
}  // namespace motionkit::report
