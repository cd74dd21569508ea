// The report's figure building (reports/src/figures.hpp) and derivative data
// (report_data.hpp's derivative_data) on hand-made trials and tables, without a results file:
// which figures are drawn, what they hold, and the reason given for each one that is not.

#include "figures.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <stdexcept>

#include "conditions.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/invariants/invariants.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/regeneration/benchmark.hpp"
#include "motionkit/report/html.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/lambda_tradeoff.hpp"
#include "report_data.hpp"
#include "support/test_support.hpp"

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
  // The invariants row as the pipeline computes it (analyse_movement, default options: the
  // movement's JA smooth with corrected ends, at the crackle λ 40 s⁻¹, capped).
  MovementInvariants inv = analyse_movement(trial.t, trial.positions, 0.5, 1.5, 40.0, Eigen::Vector2d(0, 0),
                                            Eigen::Vector2d(0.2, 0.05), *d.smooth, InvariantOptions{});
  inv.index = 0;
  d.invariants = invariants_table({inv});
  return d;
}

// The coefficient of variation SD / |mean| (SD with n − 1) of the finite values.
double cv(const std::vector<double>& values) {
  std::vector<double> v;
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  double mean = 0, ss = 0;
  for (double x : v) mean += x / static_cast<double>(v.size());
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / static_cast<double>(v.size() - 1)) / std::abs(mean);
}

std::vector<double> as_vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

// The series of a plot labelled `label` (the first), or a failure.
const Series& labelled(const Plot& p, const std::string& label) {
  for (const Series& s : p.series) {
    if (s.label == label) return s;
  }
  ADD_FAILURE() << p.title << ": no series " << label;
  static const Series none;
  return none;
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
  for (const Figure& fig : f) EXPECT_TRUE(fig.drawn()) << fig.id;
  // 2-D: per order the magnitude and the x and y components.
  ASSERT_EQ(f.size(), 17u);
  EXPECT_EQ(named(f, "order3").plot->series.size(), 4u);  // differences, FIR ends, FIR, JA
  EXPECT_TRUE(named(f, "order3-x").drawn());
  EXPECT_TRUE(named(f, "order3-y").drawn());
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
  EXPECT_EQ(named(f, "order1").text.find("FIR"), std::string::npos);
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

TEST(Units, OneNotationWithSuperscripts) {
  EXPECT_EQ(unit_per("m", 0), "m");
  EXPECT_EQ(unit_per("m", 1), "m/s");
  EXPECT_EQ(unit_per("m", 2), "m/s²");
  EXPECT_EQ(unit_per("mm", 3), "mm/s³");
  EXPECT_EQ(unit_per("m", 4), "m/s⁴");
  EXPECT_EQ(unit_per("m", 5), "m/s⁵");
  EXPECT_EQ(squared_unit_per("m", 6), "m²/s⁶");
  EXPECT_EQ(squared_unit_per("m", 5), "m²/s⁵");
  EXPECT_EQ(superscript(12), "¹²");
  EXPECT_EQ(superscript(-1), "⁻¹");
  // No axis of a trial's or the derivative figures spells a power with '^'.
  const TrialData trial = reach();
  std::vector<Figure> all = trial_figures(trial, "t0");
  for (const Figure& f : derivative_figures(derivative_data(trial, 3))) all.push_back(f);
  for (const Figure& f : all) {
    if (!f.drawn()) continue;
    EXPECT_EQ(f.plot->x.label.find('^'), std::string::npos) << f.id << ": " << f.plot->x.label;
    EXPECT_EQ(f.plot->y.label.find('^'), std::string::npos) << f.id << ": " << f.plot->y.label;
    EXPECT_EQ(f.text.find('^'), std::string::npos) << f.id;
  }
  EXPECT_EQ(named(all, "t0-d3").plot->y.label, "D3 (m²/s⁶)");
  EXPECT_EQ(named(all, "order2").plot->y.label, "|a| (m/s²)");
  EXPECT_EQ(named(all, "order5-y").plot->y.label, "y crackle (m/s⁵)");
  EXPECT_EQ(named(all, "lambda-jerk").plot->y.label, "∫|r'''|² dt (m²/s⁵)");
}

// The D3 figure plots, per movement, the values the invariants table's D3_cv is taken over:
// their CV is the table's, and they are the table's trajectory's D3 (movement_invariants).
TEST(TrialFigures, D3IsTheInvariantsTablesWindow) {
  const TrialData d = reach();
  const std::vector<Figure> figures = trial_figures(d, "t0");
  const Figure& f = named(figures, "t0-d3");
  ASSERT_TRUE(f.drawn()) << f.text;
  const Series& middle = labelled(*f.plot, "middle (D3_cv)");
  const double table_cv = d.invariants->numbers("D3_cv")[0];
  ASSERT_GT(middle.y.size(), 50u);
  EXPECT_NEAR(cv(middle.y), table_cv, 1e-9 * table_cv);
  // Inside the middle 80% of [start_t, start_t + T] only; the faint series covers the window.
  const double start = d.invariants->numbers("start_t")[0], T = d.invariants->numbers("T_measured")[0];
  EXPECT_GE(middle.x.front(), start + 0.1 * T);
  EXPECT_LE(middle.x.back(), start + 0.9 * T);
  const Series& ends = labelled(*f.plot, "window ends");
  EXPECT_FALSE(ends.sets_range);
  EXPECT_LT(ends.x.front(), start + 0.1 * T);
  // The caption gives the table's value; the y axis holds every middle value (and 0).
  EXPECT_NE(f.text.find("D3_cv by movement: 0: " + cell(table_cv) + "."), std::string::npos) << f.text;
  const PlotLimits lim = f.plot->limits();
  const auto [lo, hi] = std::minmax_element(middle.y.begin(), middle.y.end());
  EXPECT_LE(lim.y_lo, std::min(0.0, *lo));
  EXPECT_GE(lim.y_hi, *hi);
  EXPECT_LT(lim.y_hi, 1.2 * std::max(std::abs(*lo), std::abs(*hi)));

  // A row without λ (rest-to-rest ends) is named, not drawn from another trajectory.
  TrialData rest = d;
  Table& t = *rest.invariants;
  for (size_t c = 0; c < t.names.size(); ++c) {
    if (t.names[c] == "lambda") t.columns[c] = std::vector<double>{kNaN};
  }
  const std::vector<Figure> without_lambda = trial_figures(rest, "t1");
  const Figure& none = named(without_lambda, "t1-d3");
  EXPECT_FALSE(none.drawn());
  EXPECT_NE(none.text.find("rest-to-rest"), std::string::npos) << none.text;
}

// Invalid fits, and valid ones far off their movement, never set the axes of the fits figure.
TEST(TrialFigures, FitsNeverSetTheAxes) {
  TrialData d = reach();
  Table minjerk;
  minjerk.add("index", std::vector<int64_t>{0, 1});
  minjerk.add("valid", std::vector<int64_t>{0, 1});
  minjerk.add("reason", std::vector<std::string>{"T = 120 at or beyond its upper bound", ""});
  minjerk.add("t0", std::vector<double>{-120.0, 0.4});
  minjerk.add("T", std::vector<double>{120.0, 0.05});  // valid, and 8 m in 50 ms: 300 m/s
  minjerk.add("start_x", std::vector<double>{0.0, 0.0});
  minjerk.add("start_y", std::vector<double>{0.0, 0.0});
  minjerk.add("end_x", std::vector<double>{8.0, 8.0});
  minjerk.add("end_y", std::vector<double>{0.0, 0.0});
  d.minjerk = minjerk;
  d.macc.reset();
  const std::vector<Figure> figures = trial_figures(d, "t0");
  const Figure& f = named(figures, "t0-fits");
  ASSERT_TRUE(f.drawn());
  const PlotLimits lim = f.plot->limits();
  const Eigen::VectorXd speed = d.smooth->value[1].rowwise().norm();
  EXPECT_GE(lim.x_lo, -0.1);  // the trial's 0–2 s, padded
  EXPECT_LE(lim.x_hi, 2.1);
  EXPECT_LE(lim.y_hi, 1.1 * speed.maxCoeff());
  EXPECT_EQ(lim.y_lo, 0.0);
  EXPECT_NE(f.text.find("movement 0 minimum jerk: T = 120 at or beyond its upper bound"), std::string::npos);
  EXPECT_FALSE(labelled(*f.plot, "minimum jerk").sets_range);
}

// The FIR's first and last taps/2 samples are drawn but do not set the derivative axes, and
// the caption says so.
TEST(DerivativeFigures, FirEndsDoNotSetTheAxes) {
  const DerivativeData d = derivative_data(reach(), 3);
  ASSERT_TRUE(d.fir);
  const Eigen::Index half = d.fir_options.taps / 2, n = d.t.size();
  const std::vector<Figure> f = derivative_figures(d);
  for (const char* id : {"order3", "order5", "order5-x"}) {
    const Plot& p = *named(f, id).plot;
    // differences, FIR ends, FIR, JA; a coordinate panel has no legend (its magnitude's applies).
    ASSERT_EQ(p.series.size(), 4u);
    const Series& fir = p.series[2];
    EXPECT_EQ(fir.label, std::string(id).find('-') == std::string::npos
                             ? "FIR " + std::to_string(d.fir_options.taps) + " taps" : "");
    ASSERT_EQ(fir.y.size(), static_cast<size_t>(n));
    EXPECT_TRUE(std::isnan(fir.y[0]) && std::isnan(fir.y[static_cast<size_t>(half - 1)]));
    EXPECT_TRUE(std::isnan(fir.y[static_cast<size_t>(n - half)]));
    EXPECT_TRUE(std::isfinite(fir.y[static_cast<size_t>(half)]));
    // The dashed series before it holds the ends; without it the axes are the same.
    const Series& ends = p.series[1];
    EXPECT_FALSE(ends.sets_range);
    EXPECT_TRUE(std::isfinite(ends.y[0]));
    EXPECT_TRUE(std::isnan(ends.y[static_cast<size_t>(n / 2)]));
    Plot without = p;
    without.series.erase(without.series.begin() + 1);
    without.series.erase(without.series.begin());  // the finite differences: they set nothing either
    const PlotLimits a = p.limits(), b = without.limits();
    EXPECT_EQ(a.y_lo, b.y_lo);
    EXPECT_EQ(a.y_hi, b.y_hi);
  }
  EXPECT_NE(named(f, "order5").text.find("its first and last " + std::to_string(half) + " samples (half its taps"),
            std::string::npos);
  // The magnitude panel plots |JA crackle|, the component panels its coordinates.
  EXPECT_EQ(labelled(*named(f, "order5").plot, "JA").y, as_vector(d.ja.value[5].rowwise().norm()));
  EXPECT_EQ(named(f, "order5-y").plot->series[3].y, as_vector(d.ja.value[5].col(1)));
}

// A 1-D trial: position against time, and one signed panel per order (no magnitude).
TEST(DerivativeFigures, OneDimensionIsTheCoordinateItself) {
  TrialData d = reach();
  d.trial.positions = d.trial.positions.col(0).eval();
  JaOptions o;
  o.lambda = 40.0;
  d.smooth = ja_smooth(d.trial.t, d.trial.positions, o).kinematics;
  const std::vector<Figure> f = derivative_figures(derivative_data(d, 3));
  EXPECT_EQ(f.size(), 7u);  // order1 … order5, lambda-jerk, lambda-error
  EXPECT_EQ(named(f, "order2").plot->series[3].y, as_vector(d.smooth->value[2].col(0)));
  EXPECT_EQ(named(f, "order2").plot->y.label, "x acceleration (m/s²)");
  const std::vector<Figure> g = trial_figures(d, "t0");
  EXPECT_EQ(named(g, "t0-path").plot->x.label, "time (s)");
  EXPECT_FALSE(named(g, "t0-path").plot->equal_aspect);
}

// A 3-D trial: the path in x–y and x–z with equal scales, and a z panel per order.
TEST(TrialFigures, ThreeDimensionsInTwoProjections) {
  TrialData d = reach();
  Eigen::MatrixXd p3(d.trial.t.size(), 3);
  p3 << d.trial.positions, 0.5 * d.trial.positions.col(0);
  d.trial.positions = p3;
  JaOptions o;
  o.lambda = 40.0;
  d.smooth = ja_smooth(d.trial.t, d.trial.positions, o).kinematics;
  d.invariants.reset();
  const std::vector<Figure> f = trial_figures(d, "t0");
  const Plot& xz = *named(f, "t0-path-xz").plot;
  EXPECT_TRUE(xz.equal_aspect);
  EXPECT_TRUE(named(f, "t0-path").plot->equal_aspect);
  EXPECT_EQ(xz.y.label, "z (m)");
  EXPECT_EQ(xz.series[1].y, as_vector(d.smooth->value[0].col(2)));
  EXPECT_EQ(named(f, "t0-d3").text.rfind("No D3 figure: the trial has no invariants table", 0), 0u);
  const std::vector<Figure> g = derivative_figures(derivative_data(d, 3));
  EXPECT_EQ(named(g, "order1-z").plot->series[3].y, as_vector(d.smooth->value[1].col(2)));  // differences, FIR ×2, JA
  EXPECT_EQ(labelled(*named(g, "order1").plot, "JA").y, as_vector(d.smooth->value[1].rowwise().norm()));
}

// A generated study (motionkit generate writes recording.truth.h5 beside recording.csv) run
// and read back: every figure of a few kinds plots the file's values, the truth among them.
TEST(GeneratedStudy, FiguresPlotTheFilesValuesAndTheTruth) {
  test::TempDir dir;
  ASSERT_EQ(test::run_motionkit("generate recording -o rec.csv --subjects 1 --trials 2 --movements 3 --noise-sd 0.0005 "
                                "--seed 4",
                                dir.path())
                .exit_code,
            0);
  const auto run = test::run_motionkit("run rec.csv -o results.h5", dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const ResultsReader file(dir / "results.h5");
  const ResultsReader truth_file(dir / "rec.truth.h5");
  const StudyData study = read_study(file);
  TruthFiles truth(dir / "results.h5");
  for (const TrialRef& ref : study.trials_of.at("S01")) {
    const TrialData d = read_trial_data(file, ref, &truth);
    ASSERT_TRUE(d.truth) << d.truth_missing;
    EXPECT_EQ(std::filesystem::path(d.truth_file).filename(), "rec.truth.h5");
    const Kinematics expected = *truth_file.trial_kinematics(d.trial, "truth");
    const std::vector<Figure> f = trial_figures(d, "t");
    // Path: the raw samples, the smooth and the truth, x against y.
    const Plot& path = *named(f, "t-path").plot;
    EXPECT_EQ(path.series[0].x, as_vector(d.trial.positions.col(0)));
    EXPECT_EQ(path.series[1].y, as_vector(d.smooth->value[0].col(1)));
    EXPECT_EQ(labelled(path, "truth").y, as_vector(expected.value[0].col(1)));
    const double rms = std::sqrt((d.smooth->value[0] - expected.value[0]).rowwise().squaredNorm().mean());
    EXPECT_NE(named(f, "t-path").text.find("RMS distance smoothed − truth " + cell(rms) + " m"), std::string::npos)
        << named(f, "t-path").text;
    // Speed: |v| of the smooth and of the truth.
    const Plot& speed = *named(f, "t-speed").plot;
    EXPECT_EQ(labelled(speed, "smoothed").y, as_vector(d.smooth->value[1].rowwise().norm()));
    EXPECT_EQ(labelled(speed, "truth").y, as_vector(expected.value[1].rowwise().norm()));
    EXPECT_NE(named(f, "t-speed").text.find(" m/s."), std::string::npos);
    // Fits: the measured speed within the movements, and the first valid minimum-jerk fit's
    // speed profile from its row of fits/minjerk.
    const Plot& fits = *named(f, "t-fits").plot;
    const Series& measured = labelled(fits, "measured (smoothed)");
    const std::vector<double> onset = d.movements->numbers("onset_t"), offset = d.movements->numbers("offset_t");
    for (Eigen::Index i = 0; i < d.trial.t.size(); ++i) {
      bool inside = false;
      for (size_t m = 0; m < onset.size(); ++m) inside |= d.trial.t[i] >= onset[m] && d.trial.t[i] <= offset[m];
      if (inside) {
        EXPECT_EQ(measured.y[static_cast<size_t>(i)], d.smooth->value[1].row(i).norm());
      } else {
        EXPECT_TRUE(std::isnan(measured.y[static_cast<size_t>(i)]));
      }
    }
    const Table& mj = *d.minjerk;
    const std::vector<double> valid = mj.numbers("valid");
    const size_t row = static_cast<size_t>(std::find(valid.begin(), valid.end(), 1.0) - valid.begin());
    ASSERT_LT(row, mj.rows());
    MinimumJerkReach reach{Eigen::Vector2d(mj.numbers("start_x")[row], mj.numbers("start_y")[row]),
                           Eigen::Vector2d(mj.numbers("end_x")[row], mj.numbers("end_y")[row]), mj.numbers("t0")[row],
                           mj.numbers("T")[row]};
    const Eigen::VectorXd tt = Eigen::VectorXd::LinSpaced(120, reach.t0, reach.t0 + reach.T);
    const Eigen::VectorXd profile = evaluate(reach, tt, 1).rowwise().norm();
    const Series& line = labelled(fits, "minimum jerk");
    ASSERT_GE(line.y.size(), 120u);
    for (Eigen::Index i = 0; i < 120; ++i) EXPECT_EQ(line.y[static_cast<size_t>(i)], profile[i]);
    // D3: per movement, the CV of the plotted middle values is the invariants table's D3_cv.
    const Figure& d3 = named(f, "t-d3");
    ASSERT_TRUE(d3.drawn()) << d3.text;
    const std::vector<double> table_cv = d.invariants->numbers("D3_cv");
    std::vector<double> plotted;
    for (const Series& s : d3.plot->series) {
      if (s.sets_range && s.label != "truth") plotted.push_back(cv(s.y));
    }
    // … and the truth's D3 (invariant_series of the truth file's derivatives) over the same middles.
    const Series& true_d3 = labelled(*d3.plot, "truth");
    const Eigen::VectorXd expected_d3 = invariant_series(expected).D3;
    size_t compared = 0;
    for (size_t i = 0; i < true_d3.x.size(); ++i) {
      if (std::isnan(true_d3.x[i])) continue;
      const auto at = std::find(d.trial.t.data(), d.trial.t.data() + d.trial.t.size(), true_d3.x[i]) - d.trial.t.data();
      EXPECT_EQ(true_d3.y[i], expected_d3[at]);
      ++compared;
    }
    EXPECT_GT(compared, 50u);
    ASSERT_EQ(plotted.size(), table_cv.size());
    for (size_t m = 0; m < plotted.size(); ++m) EXPECT_NEAR(plotted[m], table_cv[m], 1e-6 * table_cv[m] + 1e-15) << m;
    // Derivatives: the JA acceleration's magnitude and x, and the truth's.
    const std::vector<Figure> g = derivative_figures(derivative_data(d, 3));
    EXPECT_EQ(labelled(*named(g, "order2").plot, "JA").y, as_vector(d.smooth->value[2].rowwise().norm()));
    EXPECT_EQ(named(g, "order2-x").plot->series[4].y, as_vector(expected.value[2].col(0)));  // differences, FIR ×2, JA, truth
    EXPECT_NE(named(g, "order2-x").text.find("x: RMS − truth JA "), std::string::npos) << named(g, "order2-x").text;
    EXPECT_NE(named(g, "order2").text.find("RMS |smoothed − truth|: JA "), std::string::npos) << named(g, "order2").text;
    EXPECT_NE(named(g, "order2").text.find(" m/s² (FIR ends left out)"), std::string::npos) << named(g, "order2").text;
  }
  // The x column alone (a 1-D trial) is not compared with the 2-D truth: named, not drawn.
  {
    std::ifstream in(dir / "rec.csv");
    std::ofstream out(dir / "one.csv");
    for (std::string line; std::getline(in, line);) out << line.substr(0, line.rfind(',')) << "\n";
  }
  std::filesystem::copy_file(dir / "rec.truth.h5", dir / "one.truth.h5");
  const auto one = test::run_motionkit("run one.csv -o one.h5", dir.path());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  {
    const ResultsReader one_file(dir / "one.h5");
    TruthFiles one_truth(dir / "one.h5");
    const TrialData d = read_trial_data(one_file, read_study(one_file).trials_of.at("S01").front(), &one_truth);
    EXPECT_FALSE(d.truth);
    EXPECT_NE(d.truth_missing.find("has 2 coordinates, the trial 1"), std::string::npos) << d.truth_missing;
    EXPECT_NO_THROW(trial_figures(d, "t"));
  }
  // Without the companion nothing changes: no truth series, no word of it.
  std::filesystem::remove(dir / "rec.truth.h5");
  TruthFiles none(dir / "results.h5");
  const TrialData d = read_trial_data(file, study.trials_of.at("S01").front(), &none);
  EXPECT_FALSE(d.truth);
  EXPECT_TRUE(d.truth_file.empty());
  for (const Figure& fig : trial_figures(d, "t")) {
    EXPECT_EQ(fig.text.find("truth"), std::string::npos) << fig.id;
    if (fig.drawn()) {
      for (const Series& s : fig.plot->series) EXPECT_NE(s.label, "truth");
    }
  }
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

// The row of `figures` whose first figure's id is `id` (or starts with `id` + "-").
const FigureRow& row_of(const std::vector<FigureRow>& rows, const std::string& id) {
  for (const auto& r : rows) {
    if (!r.figures.empty() && (r.figures[0].id == id || r.figures[0].id.rfind(id + "-", 0) == 0)) return r;
  }
  throw std::runtime_error("no row " + id);
}

// Independent binning: `bins` equal bins over [lo, hi], values outside in the end bins.
std::vector<double> binned(const std::vector<double>& values, double lo, double hi, size_t bins) {
  std::vector<double> counts(bins, 0.0);
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    long i = static_cast<long>(std::floor((v - lo) / (hi - lo) * static_cast<double>(bins)));
    counts[static_cast<size_t>(std::clamp<long>(i, 0, static_cast<long>(bins) - 1))] += 1;
  }
  return counts;
}

// The heights of the bins of a side-by-side series: y at the even places (the odd ones are
// the gaps to the next bin's bar).
std::vector<double> dodged_counts(const Series& s, size_t groups) {
  if (groups == 1) return s.y;
  std::vector<double> out;
  for (size_t i = 0; i < s.y.size(); i += 2) out.push_back(s.y[i]);
  return out;
}

TEST(DistributionFigures, CountsAreTheMovementsBinnedSideBySideUpToThreeSubjects) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  StudyData s;
  s.subject_order = {"A", "B", "C"};
  std::vector<std::string> subject;
  std::vector<double> speed, duration;
  for (size_t i = 0; i < 90; ++i) {
    subject.push_back(s.subject_order[i % 3]);
    speed.push_back(0.5 + 0.1 * static_cast<double>(i % 3) + 0.05 * normal(rng));
    duration.push_back(i == 7 ? kNaN : 0.6 + 0.1 * normal(rng));
  }
  speed[4] = 40.0;  // a wild value: counted in the last bin, not setting the bins
  s.movements.add("subject", subject);
  s.movements.add("peak_speed", speed);
  s.movements.add("duration", duration);
  s.unit = "m";
  const std::vector<FigureRow> rows = distribution_figures(s, s.subject_order, "all-");
  const FigureRow& row = row_of(rows, "all-peak-speed");
  ASSERT_EQ(row.figures.size(), 1u);
  ASSERT_TRUE(row.figures[0].drawn());
  const Plot& p = *row.figures[0].plot;
  EXPECT_EQ(p.x.label, "peak speed (m/s)");
  ASSERT_EQ(p.series.size(), 3u);
  const std::vector<double> edges = bin_edges({speed}, std::numeric_limits<double>::infinity());
  ASSERT_GE(edges.size(), 7u);
  EXPECT_LT(edges.back(), 40.0);
  EXPECT_EQ(*p.x.min, edges.front());
  EXPECT_EQ(*p.x.max, edges.back());
  std::set<std::string> colours;
  std::vector<std::pair<double, double>> spans;
  for (size_t g = 0; g < 3; ++g) {
    const Series& series = p.series[g];
    EXPECT_EQ(series.label, s.subject_order[g]);
    colours.insert(series.color);
    std::vector<double> own;
    for (size_t i = 0; i < speed.size(); ++i) {
      if (subject[i] == s.subject_order[g]) own.push_back(speed[i]);
    }
    EXPECT_EQ(dodged_counts(series, 3), binned(own, edges.front(), edges.back(), edges.size() - 1)) << g;
    for (size_t i = 0; i + 1 < series.x.size(); i += 2) spans.emplace_back(series.x[i], series.x[i + 1]);
  }
  EXPECT_EQ(colours.size(), 3u);
  // No bar overlaps another: the three groups sit side by side in each bin.
  std::sort(spans.begin(), spans.end());
  for (size_t i = 0; i + 1 < spans.size(); ++i) EXPECT_LE(spans[i].second, spans[i + 1].first + 1e-12);
  // Duration: the NaN is left out.
  const Plot& d = *row_of(rows, "all-duration").figures[0].plot;
  double counted = 0;
  for (const auto& series : d.series) {
    for (double c : dodged_counts(series, 3)) counted += c;
  }
  EXPECT_EQ(counted, 89.0);
  EXPECT_EQ(d.x.label, "duration (s)");
  // Metrics without values say so; the validity figure has no fits to show.
  EXPECT_FALSE(row_of(rows, "all-sparc").figures[0].drawn());
  EXPECT_EQ(row_of(rows, "all-sparc").figures[0].text,
            "No Smoothness: SPARC distribution: no movement has a value (inv_sparc of /summary/movements).");
  EXPECT_FALSE(row_of(rows, "all-validity").figures[0].drawn());
}

TEST(DistributionFigures, SmallMultiplesAboveThreeSubjectsPooledAboveTwelve) {
  StudyData s;
  std::vector<std::string> subject;
  std::vector<double> u;
  for (size_t k = 0; k < 5; ++k) s.subject_order.push_back("S" + std::to_string(k));
  for (size_t i = 0; i < 100; ++i) {
    subject.push_back(s.subject_order[i % 5]);
    // Off the bin edges (round numbers), which floating point could put either side.
    u.push_back(28 + static_cast<double>((i * 37) % 23) + 2.0 * static_cast<double>(i % 5) + 0.1 * std::sqrt(i + 2.0));
  }
  s.movements.add("subject", subject);
  s.movements.add("macc_u_norm", u);
  std::vector<FigureRow> rows = distribution_figures(s, s.subject_order, "all-");
  const FigureRow& row = row_of(rows, "all-u-norm");
  ASSERT_EQ(row.figures.size(), 5u);
  EXPECT_NE(row.caption.find("One panel per subject, on the same bins and axes."), std::string::npos);
  const std::vector<double> edges = bin_edges({u}, 100.0);
  double top = 0;
  std::vector<std::vector<double>> expected;
  for (size_t k = 0; k < 5; ++k) {
    std::vector<double> own;
    for (size_t i = 0; i < u.size(); ++i) {
      if (subject[i] == s.subject_order[k]) own.push_back(u[i]);
    }
    expected.push_back(binned(own, edges.front(), edges.back(), edges.size() - 1));
    for (double c : expected.back()) top = std::max(top, c);
  }
  for (size_t k = 0; k < 5; ++k) {
    const Figure& f = row.figures[k];
    EXPECT_EQ(f.id, k ? "all-u-norm-" + std::to_string(k) : "all-u-norm");
    ASSERT_TRUE(f.drawn());
    const Plot& p = *f.plot;
    EXPECT_EQ(p.title, s.subject_order[k]);
    ASSERT_EQ(p.series.size(), 1u);  // one panel, one histogram: nothing overlaps
    EXPECT_EQ(p.series[0].x, edges);
    EXPECT_EQ(p.series[0].y, expected[k]);
    EXPECT_EQ(*p.x.min, edges.front());  // the same axes in every panel
    EXPECT_EQ(*p.x.max, edges.back());
    EXPECT_EQ(*p.y.min, 0.0);
    EXPECT_NEAR(*p.y.max, 1.05 * top, 1e-12);
    EXPECT_EQ(f.text, s.subject_order[k] + ": 20 movements.");
  }
  // Thirteen subjects: pooled into one histogram.
  s = StudyData();
  subject.clear();
  for (size_t k = 0; k < 13; ++k) s.subject_order.push_back("S" + std::to_string(k));
  for (size_t i = 0; i < 100; ++i) subject.push_back(s.subject_order[i % 13]);
  s.movements.add("subject", subject);
  s.movements.add("macc_u_norm", u);
  rows = distribution_figures(s, s.subject_order, "all-");
  const FigureRow& pooled = row_of(rows, "all-u-norm");
  ASSERT_EQ(pooled.figures.size(), 1u);
  ASSERT_EQ(pooled.figures[0].plot->series.size(), 1u);
  EXPECT_EQ(pooled.figures[0].plot->series[0].y, binned(u, edges.front(), edges.back(), edges.size() - 1));
  EXPECT_NE(pooled.figures[0].text.find("All 13 subjects pooled"), std::string::npos);
}

TEST(DistributionFigures, ShareOfValidFitsPerModel) {
  StudyData s;
  s.subject_order = {"A", "B"};
  s.movements.add("subject", std::vector<std::string>{"A", "A", "A", "A", "B", "B"});
  s.movements.add("macc_u_norm", std::vector<double>{30, 31, kNaN, 33, 40, 41});
  s.movements.add("minjerk_valid", std::vector<double>{1, 1, 1, 0, 1, 1});
  s.movements.add("macc_valid", std::vector<double>{1, 1, 0, 1, 1, kNaN});
  const std::vector<FigureRow> rows = distribution_figures(s, s.subject_order, "subject-");
  const Figure& f = row_of(rows, "subject-validity").figures[0];
  ASSERT_TRUE(f.drawn());
  const Plot& p = *f.plot;
  EXPECT_EQ(p.x.categories, (std::vector<std::string>{"minimum jerk", "MACC"}));
  ASSERT_EQ(p.series.size(), 2u);
  EXPECT_EQ(dodged_counts(p.series[0], 2), (std::vector<double>{75, 75}));   // A: 3 of 4, 3 of 4
  EXPECT_EQ(dodged_counts(p.series[1], 2), (std::vector<double>{100, 100}));  // B: 2 of 2, 1 of 1
  EXPECT_NE(f.text.find(": 9 of 11 fits (minimum jerk, MACC) valid."), std::string::npos) << f.text;
}

TEST(DistributionFigures, MissingOneSaysWhichAndNoneIsEmpty) {
  StudyData s = study_with_movements({kNaN, kNaN}, {0.1, 0.2});
  std::vector<FigureRow> f = distribution_figures(s, s.subject_order, "subject-");
  EXPECT_FALSE(row_of(f, "subject-u-norm").figures[0].drawn());
  EXPECT_EQ(row_of(f, "subject-u-norm").figures[0].text,
            "No MACC normalised jerk limit u_norm distribution: no movement has a value (macc_u_norm of "
            "/summary/movements).");
  EXPECT_TRUE(row_of(f, "subject-d3-cv").figures[0].drawn());
  s = study_with_movements({kNaN, kNaN}, {kNaN, kNaN});
  EXPECT_TRUE(distribution_figures(s, s.subject_order, "all-").empty());
}

// The Fitts conditions of subject `name` in groups `groups` (3 IDs each), with Shannon fits.
void add_fitts(StudyData& s, const std::vector<std::string>& names, const std::vector<std::string>& groups) {
  std::vector<std::string> subject, group, f_subject, f_group, model, id;
  std::vector<double> IDe, MT, sd, n, a, b;
  for (const auto& name : names) {
    for (size_t g = 0; g < groups.size(); ++g) {
      for (int k = 0; k < 3; ++k) {
        subject.push_back(name);
        group.push_back(groups[g]);
        IDe.push_back(2 + k);
        MT.push_back(0.2 + 0.1 * (2 + k) + 0.05 * static_cast<double>(g));
        sd.push_back(0.04);
        n.push_back(4);
      }
      f_subject.push_back(name);
      f_group.push_back(groups.size() == 1 ? "all" : groups[g]);
      model.push_back("shannon");
      id.push_back("effective");
      a.push_back(0.2 + 0.05 * static_cast<double>(g));
      b.push_back(0.1);
    }
    if (groups.size() > 1) {  // the pooled fit
      f_subject.push_back(name);
      f_group.push_back("all");
      model.push_back("shannon");
      id.push_back("effective");
      a.push_back(0.225);
      b.push_back(0.1);
    }
  }
  s.fitts_conditions.add("subject", subject);
  s.fitts_conditions.add("group", group);
  s.fitts_conditions.add("IDe", IDe);
  s.fitts_conditions.add("MT", MT);
  s.fitts_conditions.add("MT_sd", sd);
  s.fitts_conditions.add("n", n);
  s.fitts.add("subject", f_subject);
  s.fitts.add("model", model);
  s.fitts.add("group", f_group);
  s.fitts.add("id", id);
  s.fitts.add("a", a);
  s.fitts.add("b", b);
  s.fitts.add("r2", std::vector<double>(a.size(), 0.95));
}

TEST(FittsFigures, ConditionsWithTheShannonLineOrTheReason) {
  StudyData s;
  s.subject_order = {"A"};
  FigureRow f = fitts_figures(s, {"A"}, false, "fitts");
  ASSERT_EQ(f.figures.size(), 1u);
  EXPECT_FALSE(f.figures[0].drawn());
  EXPECT_EQ(f.figures[0].text.rfind("No Fitts' law figure: the file has no Fitts conditions", 0), 0u);

  add_fitts(s, {"A"}, {""});
  f = fitts_figures(s, {"A"}, false, "fitts");
  ASSERT_EQ(f.figures.size(), 1u);
  ASSERT_TRUE(f.figures[0].drawn());
  const Plot& p = *f.figures[0].plot;
  EXPECT_GE(p.width, 600);  // wide enough for several subjects
  ASSERT_EQ(p.series.size(), 3u);  // points, SE bars with caps, Shannon line
  EXPECT_EQ(p.series[0].y, s.fitts_conditions.numbers("MT"));  // what the table holds
  // The bar of the first condition: ± SD/√n, then its two caps at the bar's ends.
  const Series& bars = p.series[1];
  ASSERT_EQ(bars.y.size(), 27u);
  EXPECT_NEAR(bars.y[0], 0.4 - 0.04 / 2, 1e-12);
  EXPECT_NEAR(bars.y[1], 0.4 + 0.04 / 2, 1e-12);
  EXPECT_EQ(bars.y[3], bars.y[0]);
  EXPECT_EQ(bars.y[6], bars.y[1]);
  EXPECT_LT(bars.x[3], 2.0);
  EXPECT_GT(bars.x[4], 2.0);
  ASSERT_EQ(p.series[2].y.size(), 2u);
  EXPECT_NEAR(p.series[2].y[0], 0.4, 1e-12);
  EXPECT_NEAR(p.series[2].y[1], 0.6, 1e-12);
  EXPECT_EQ(p.x.label, "effective IDe = log2(Ae/We + 1) (bits)");
  EXPECT_NE(f.figures[0].text.find("against the effective IDe = log2(Ae/We + 1) (ISO 9241-9) on the x-axis"),
            std::string::npos);
}

TEST(FittsFigures, PanelsOnTheSameAxesAndOneColourPerGroup) {
  StudyData s;
  add_fitts(s, {"A", "B"}, {"fast", "slow"});
  const FigureRow f = fitts_figures(s, {"A", "B"}, false, "fitts-all");
  ASSERT_EQ(f.figures.size(), 2u);  // several groups: a panel per subject
  EXPECT_EQ(f.figures[0].id, "fitts-all");
  EXPECT_EQ(f.figures[1].id, "fitts-all-1");
  EXPECT_NE(f.caption.find("One colour per --by group"), std::string::npos);
  EXPECT_EQ(f.figures[1].text, "B: MT = a + b·ID, a = 0.225 s, b = 0.1 s/bit, R² = 0.95 (all groups).");
  for (const Figure& panel : f.figures) {
    const Plot& p = *panel.plot;
    EXPECT_EQ(*p.x.min, *f.figures[0].plot->x.min);
    EXPECT_EQ(*p.y.max, *f.figures[0].plot->y.max);
    ASSERT_EQ(p.series.size(), 6u);  // per group: points, bars, fit
    EXPECT_EQ(p.series[0].label, "fast");
    EXPECT_EQ(p.series[3].label, "slow");
    EXPECT_NE(p.series[0].color, p.series[3].color);
    EXPECT_EQ(p.series[2].color, p.series[0].color);
    EXPECT_NEAR(p.series[5].y[0], 0.2 + 0.05 + 0.1 * 2, 1e-12);  // slow's own fit
  }
  // Every value of every panel inside the shared axes.
  for (const Figure& panel : f.figures) {
    for (const Series& series : panel.plot->series) {
      for (double y : series.y) {
        if (std::isfinite(y)) {
          EXPECT_GE(y, *panel.plot->y.min);
          EXPECT_LE(y, *panel.plot->y.max);
        }
      }
    }
  }
}

// Against scipy.stats.t.interval(0.95, n - 1, loc=mean, scale=sd/sqrt(n)) (scipy 1.10).
TEST(Conditions, MeanCiIsTheTInterval) {
  MeanCi m = mean_ci({0.41, 0.44, 0.39, 0.47, 0.45, kNaN});
  EXPECT_EQ(m.n, 5u);
  EXPECT_NEAR(m.mean, 0.432, 1e-12);
  EXPECT_NEAR(m.lo, 0.39234443199090363, 1e-9);
  EXPECT_NEAR(m.hi, 0.47165556800909647, 1e-9);
  m = mean_ci({1.0, 2.0});
  EXPECT_NEAR(m.lo, -4.853102368216048, 1e-9);
  EXPECT_NEAR(m.hi, 7.853102368216048, 1e-9);
  m = mean_ci({12.5, 13.1, 11.8, 12.9, 13.4, 12.2, 12.7, 13.0, 12.1, 12.6});
  EXPECT_NEAR(m.lo, 12.276237706633744, 1e-9);
  EXPECT_NEAR(m.hi, 12.983762293366254, 1e-9);
  m = mean_ci({3.0});
  EXPECT_EQ(m.mean, 3.0);
  EXPECT_TRUE(std::isnan(m.lo) && std::isnan(m.hi));
  EXPECT_TRUE(std::isnan(mean_ci({kNaN}).mean));
  EXPECT_EQ(cell_ci(0.432, 0.39234443199090363, 0.47165556800909647), "0.432 [0.392, 0.472]");
  EXPECT_EQ(cell_ci(1234.6, 1178.2, 1290.8), "1235 [1178, 1291]");
  EXPECT_EQ(cell_ci(3.0, kNaN, kNaN), "3");
}

// Two subjects, six trials, two movements each (the second larger: the main movement).
StudyData study_with_conditions() {
  StudyData s;
  s.subject_order = {"A", "B"};
  std::vector<std::string> subject, trial, condition, marker, note;
  std::vector<double> amplitude, duration, W, A, block;
  for (int t = 0; t < 6; ++t) {
    for (int m = 0; m < 2; ++m) {
      subject.push_back(t < 3 ? "A" : "B");
      trial.push_back("t" + std::to_string(t));
      condition.push_back(t == 5 ? "" : t % 2 ? "W100" : "W20");
      marker.push_back("hand");
      note.push_back("note" + std::to_string(t));
      amplitude.push_back(m ? 0.3 : 0.01);
      duration.push_back(m ? 0.5 + 0.1 * t : 9.0);  // the small movements' 9 s must not count
      W.push_back(t % 2 ? 0.02 : 0.01);
      A.push_back(0.3);
      block.push_back(t < 2 ? 1 : 2);
    }
  }
  s.movements.add("subject", subject);
  s.movements.add("trial", trial);
  s.movements.add("amplitude", amplitude);
  s.movements.add("duration", duration);
  s.movements.add("meta_condition", condition);
  s.movements.add("meta_marker", marker);
  s.movements.add("meta_note", note);
  s.movements.add("meta_target_width", W);
  s.movements.add("meta_amplitude", A);
  s.movements.add("meta_block", block);
  return s;
}

TEST(Conditions, ColumnsFromTheSheetAndByAndMainMovementsPerTrial) {
  StudyData s = study_with_conditions();
  std::vector<ConditionColumn> columns = condition_columns(s);
  // Text columns with repeated values; not the reader's marker, not a note per trial; numbers
  // only when --by names them; no A × W beside a text condition.
  ASSERT_EQ(columns.size(), 1u);
  EXPECT_EQ(columns[0].name, "condition");
  s.contents.command_line = "motionkit run rec.csv --trials sheet.csv --by block -o results.h5";
  columns = condition_columns(s);
  ASSERT_EQ(columns.size(), 2u);
  EXPECT_EQ(columns[1].name, "block");
  EXPECT_EQ(columns[1].values[0], "1");
  // The run's effective options win over its command line (a --by from a --config file).
  s.contents.command_line = "motionkit run --config study.ini";
  s.config = R"({"bands":false,"by":"block","force":true})";
  columns = condition_columns(s);
  ASSERT_EQ(columns.size(), 2u);
  EXPECT_EQ(columns[1].name, "block");
  s.config = R"({"bands":false,"force":true})";
  s.contents.command_line = "motionkit run rec.csv --by=block";
  EXPECT_EQ(condition_columns(s).size(), 2u);
  s.contents.command_line = "motionkit run rec.csv";
  EXPECT_EQ(condition_columns(s).size(), 1u);
  s.contents.command_line = "motionkit run rec.csv --trials sheet.csv --by block -o results.h5";
  s.config.clear();

  size_t without = 0;
  const std::vector<ConditionRow> rows = condition_summary(s, columns[0], "", &without);
  EXPECT_EQ(without, 1u);  // trial t5 has no condition
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].value, "W20");  // natural order: 20 before 100
  EXPECT_EQ(rows[1].value, "W100");
  EXPECT_EQ(rows[0].trials, 3u);  // t0, t2, t4
  EXPECT_EQ(rows[0].subjects, 2u);
  const size_t duration = 0;
  ASSERT_EQ(condition_measures()[duration].column, "duration");
  const MeanCi expected = mean_ci({0.5, 0.7, 0.9});
  EXPECT_NEAR(rows[0].measures[duration].mean, 0.7, 1e-12);
  EXPECT_EQ(rows[0].measures[duration].lo, expected.lo);
  EXPECT_EQ(rows[1].trials, 2u);  // t1, t3
  EXPECT_NEAR(rows[1].measures[duration].mean, 0.7, 1e-12);
  const std::vector<ConditionRow> a = condition_summary(s, columns[0], "A");
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0].trials, 2u);  // t0, t2
  EXPECT_NEAR(a[0].measures[duration].mean, 0.6, 1e-12);

  // Without a text condition: amplitude × width, named as the Fitts statistics name it.
  s = study_with_conditions();
  Table m;
  for (size_t c = 0; c < s.movements.names.size(); ++c) {
    if (s.movements.names[c] != "meta_condition") m.add(s.movements.names[c], s.movements.columns[c]);
  }
  s.movements = m;
  columns = condition_columns(s);
  ASSERT_EQ(columns.size(), 1u);
  EXPECT_EQ(columns[0].name, "A × W");
  const auto by_aw = condition_summary(s, columns[0], "");
  ASSERT_EQ(by_aw.size(), 2u);
  EXPECT_EQ(by_aw[0].value, "A0.3_W0.01");
  EXPECT_EQ(by_aw[1].value, "A0.3_W0.02");
}

TEST(Html, LongNumbersInMessagesAreShortened) {
  EXPECT_EQ(readable_numbers("differs from the mean step 0.016999408571428575 s (use ja)"),
            "differs from the mean step 0.017 s (use ja)");
  EXPECT_EQ(readable_numbers("T = 2.951 at 2.95; -123.45678912 and 1.234567891e-05."), "T = 2.951 at 2.95; -123.5 and 1.235e-05.");
  EXPECT_EQ(readable_numbers("S01 recording001 trial_0.123456789 sample 1234567890"),
            "S01 recording001 trial_0.123456789 sample 1234567890");
}

// Paper 000 Fig. 8: one column of points per method, named on the x-axis (no legend to cover
// them), with the summary's mean ± SE bar.
TEST(Figure8, MethodsAreNamedOnTheAxisAndTheBarsAreTheSummary) {
  StudyData study;
  Table runs;
  runs.add("method", std::vector<std::string>{"rtjamg", "rtjamg", "dmp", "dmp"});
  runs.add("shape", std::vector<std::string>{"s1", "s1", "s1", "s1"});
  runs.add("draw", std::vector<double>{0, 1, 0, 1});
  for (const auto& name : kBenchmarkMetrics) runs.add(name, std::vector<double>{1, 2, 10, 20});
  study.benchmark.emplace_back("push", runs);
  Table summary;
  std::vector<std::string> scenario, metric, method;
  std::vector<double> mean, se;
  for (const auto& name : kBenchmarkMetrics) {
    for (const char* m : {"rtjamg", "dmp"}) {
      scenario.push_back("all");
      metric.push_back(name);
      method.push_back(m);
      mean.push_back(std::string(m) == "rtjamg" ? 1.5 : 15.0);
      se.push_back(0.5);
    }
  }
  summary.add("scenario", scenario);
  summary.add("metric", metric);
  summary.add("method", method);
  summary.add("mean", mean);
  summary.add("se", se);
  study.benchmark_summary = summary;
  const std::vector<Figure> figures = figure8_figures(study, {"rtjamg", "dmp"}, "all");
  ASSERT_EQ(figures.size(), kBenchmarkMetrics.size());
  for (const Figure& f : figures) {
    ASSERT_TRUE(f.drawn()) << f.id;
    EXPECT_EQ(f.plot->x.categories, (std::vector<std::string>{"rtjamg", "dmp"}));
    for (const Series& s : f.plot->series) EXPECT_EQ(s.label, "") << f.id;
    const std::string svg = f.plot->svg(f.id);
    EXPECT_NE(svg.find(">rtjamg</text>"), std::string::npos);
    EXPECT_EQ(svg.find("class=\"legend\""), std::string::npos);
    // The bar of method 2 (x = 2): its mean and mean ± SE from the summary.
    bool bar = false;
    for (const Series& s : f.plot->series) {
      if (s.kind == Series::Kind::line && s.x.size() == 5 && s.x[3] == 2.0) {
        EXPECT_EQ(s.y[0], 15.0);
        EXPECT_EQ(s.y[3], 14.5);
        EXPECT_EQ(s.y[4], 15.5);
        bar = true;
      }
    }
    EXPECT_TRUE(bar) << f.id;
  }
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
