#include "figures.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>

#include "motionkit/core/error.hpp"
#include "motionkit/invariants/invariants.hpp"
#include "motionkit/models/macc.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/regeneration/benchmark.hpp"
#include "motionkit/report/html.hpp"
#include "motionkit/smoothing/filtering.hpp"

namespace motionkit::report {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* kGrey = "#a0a0a0";
// Width (px) of a figure whose legend stands beside its plot area: the default 440 plus the
// legend of the speed and fits figures ("measured (smoothed)", "raw (differences)").
constexpr int kWideWithLegend = 600;

const std::vector<std::string>& colours() { return palette(); }

Series make_series(Series::Kind kind, const std::string& label, const std::string& colour, double width = 1.5,
                   bool dashed = false) {
  Series s;
  s.kind = kind;
  s.label = label;
  s.color = colour;
  s.width = width;
  s.dashed = dashed;
  return s;
}

std::vector<double> to_vector(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

Eigen::VectorXd row_norms(const Eigen::MatrixXd& m) { return m.rowwise().norm(); }

std::vector<double> finite(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v) {
    if (std::isfinite(x)) out.push_back(x);
  }
  return out;
}

// Rows of /summary/movements of `subject` ("" = all) for column `name`.
std::vector<double> movement_column(const StudyData& study, const std::string& subject, const std::string& name) {
  const auto values = numbers_or_nan(study.movements, name);
  if (subject.empty()) return values;
  const auto subjects = strings_or_empty(study.movements, "subject");
  std::vector<double> out;
  for (size_t i = 0; i < values.size(); ++i) {
    if (subjects[i] == subject) out.push_back(values[i]);
  }
  return out;
}

// The ID of the file's Shannon regressions (the `id` column of /summary/fitts).
std::string fitts_id(const StudyData& study) {
  const auto model = strings_or_empty(study.fitts, "model"), id = strings_or_empty(study.fitts, "id");
  for (size_t r = 0; r < model.size(); ++r) {
    if (model[r] == "shannon" && !id[r].empty()) return id[r];
  }
  return "effective";
}

std::string fitts_caption(const StudyData& study, bool panels) {
  const bool nominal = fitts_id(study) == "nominal";
  std::string on = "condition means";
  const auto model = strings_or_empty(study.fitts, "model"), fit_on = strings_or_empty(study.fitts, "on");
  for (size_t r = 0; r < model.size(); ++r) {
    if (model[r] == "shannon" && fit_on[r] == "trials") on = "trials";
  }
  return std::string("Mean movement time per condition ± 1 SE over its trials (capped bars) against the ") +
         (nominal ? "nominal ID = log2(A/W + 1) on the x-axis" : "effective IDe = log2(Ae/We + 1) (ISO 9241-9) on the x-axis") +
         ", the ID of the regressions, with the Shannon fit MT = a + b·ID over the " + on +
         (panels ? "; one panel per subject, on the same axes." : ".");
}

// Speed and its posterior SD (delta method: sd|v| = sqrt(Σ (v_c / |v|)² sd_c²)).
std::pair<Eigen::VectorXd, Eigen::VectorXd> speed_with_sd(const Kinematics& k) {
  const Eigen::MatrixXd& v = k.value[1];
  Eigen::VectorXd speed = row_norms(v), sd;
  if (k.has_bands() && k.sd[1].size() == v.size()) {
    sd.resize(speed.size());
    for (Eigen::Index i = 0; i < v.rows(); ++i) {
      double s2 = 0;
      for (Eigen::Index c = 0; c < v.cols(); ++c) {
        const double share = speed[i] > 0 ? v(i, c) / speed[i] : 1.0 / std::sqrt(static_cast<double>(v.cols()));
        s2 += share * share * k.sd[1](i, c) * k.sd[1](i, c);
      }
      sd[i] = std::sqrt(s2);
    }
  }
  return {speed, sd};
}

// `values` at `t`, NaN outside the movements [onset, offset].
std::vector<double> within(const Eigen::VectorXd& t, const Eigen::VectorXd& values, const std::vector<double>& onsets,
                           const std::vector<double>& offsets) {
  std::vector<double> out(static_cast<size_t>(t.size()), kNaN);
  for (size_t m = 0; m < onsets.size(); ++m) {
    for (Eigen::Index i = 0; i < t.size(); ++i) {
      if (t[i] >= onsets[m] && t[i] <= offsets[m]) out[static_cast<size_t>(i)] = values[i];
    }
  }
  return out;
}

// sqrt(mean |a_i − b_i|²) over the rows [first, last) where both are finite (rows: vectors);
// NaN without such a row.
double rms_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index first = 0,
                      Eigen::Index last = -1) {
  if (last < 0) last = std::min(a.rows(), b.rows());
  double sum = 0;
  Eigen::Index n = 0;
  for (Eigen::Index i = std::max<Eigen::Index>(first, 0); i < last; ++i) {
    if (!a.row(i).allFinite() || !b.row(i).allFinite()) continue;
    sum += (a.row(i) - b.row(i)).squaredNorm();
    ++n;
  }
  return n ? std::sqrt(sum / static_cast<double>(n)) : kNaN;
}

// The ground truth's line in every panel that has one: black, dashed, drawn on top.
Series truth_series(const Eigen::VectorXd& x, const Eigen::VectorXd& y) {
  Series s = make_series(Series::Kind::line, "truth", "#000000", 1.1, true);
  s.x = to_vector(x);
  s.y = to_vector(y);
  return s;
}

// "FILE.truth.h5" for a caption (the name; the folder is the input's).
std::string truth_name(const std::string& file) { return std::filesystem::path(file).filename().string(); }

// What a caption says about the ground truth: where it came from and the error, or why a
// companion was not used; "" without one.
std::string truth_note(const std::string& file, const std::string& missing, const std::string& error) {
  if (file.empty()) return "";
  if (!missing.empty()) return " Ground truth not shown: " + missing + ".";
  return " Ground truth (black, dashed) from " + truth_name(file) + (error.empty() ? "" : ": " + error) + ".";
}

// The minimum-jerk and MACC fits over the measured speed (paper 001 Fig. 6), or why not.
Figure fits_figure(const TrialData& data, const Kinematics& k, const Eigen::VectorXd& speed,
                   const std::vector<double>& onsets, const std::vector<double>& offsets, const std::string& unit,
                   const std::string& id) {
  if (!data.minjerk || data.minjerk->rows() == 0) {
    return missing_figure(id, data.minjerk ? "No model fits: the trial's fits/minjerk table has no rows."
                                           : "No model fits: the trial has no fits/minjerk table (the fit stage did "
                                             "not run or failed; see the failures table).");
  }
  const Table& minjerk = *data.minjerk;
  const std::optional<Table>& macc = data.macc;
  Plot fits;
  fits.title = "Model fits over the speed";
  // Speed peaks fill every corner: the legend goes beside the plot area, which keeps its width.
  fits.legend_outside = true;
  fits.width = kWideWithLegend;
  fits.x.label = "time (s)";
  fits.y.label = "speed (" + unit_per(unit, 1) + ")";
  fits.y.min = 0.0;
  Series measured = make_series(Series::Kind::line, "measured (smoothed)", kGrey, 2.0);
  measured.x = to_vector(k.t);
  measured.y = within(k.t, speed, onsets, offsets);
  fits.series.push_back(measured);
  // The fits never set the axes: the measured speed does (a fit marked valid can still run
  // far outside its movement), and they are clipped to it.
  Series mj = make_series(Series::Kind::line, "minimum jerk", colours()[0], 1.5);
  Series mc = make_series(Series::Kind::line, "MACC", colours()[1], 1.5, true);
  mj.sets_range = mc.sets_range = false;
  const Eigen::Index d = data.trial.dims();
  const char* names[3] = {"x", "y", "z"};
  // Only valid fits are drawn; the others are listed under the figure with the reason.
  std::vector<std::string> not_fitted;
  auto valid_rows = [&](const Table& table, const char* model) {
    const auto valid = numbers_or_nan(table, "valid");
    const auto reason = strings_or_empty(table, "reason");
    const auto index = numbers_or_nan(table, "index");
    std::vector<bool> out(table.rows());
    for (size_t m = 0; m < table.rows(); ++m) {
      out[m] = !table.has("valid") || valid[m] == 1.0;
      if (!out[m]) {
        not_fitted.push_back("movement " + format_number(index[m]) + " " + model + ": " +
                             (reason[m].empty() ? std::string("not valid") : reason[m]));
      }
    }
    return out;
  };
  const std::vector<bool> mj_valid = valid_rows(minjerk, "minimum jerk");
  const std::vector<bool> mc_valid = macc ? valid_rows(*macc, "MACC") : std::vector<bool>();
  const auto t0 = numbers_or_nan(minjerk, "t0"), T = numbers_or_nan(minjerk, "T");
  for (size_t m = 0; m < minjerk.rows(); ++m) {
    if (!mj_valid[m] || !(T[m] > 0) || !std::isfinite(t0[m])) continue;
    MinimumJerkReach reach{Eigen::VectorXd(d), Eigen::VectorXd(d), t0[m], T[m]};
    for (Eigen::Index c = 0; c < d; ++c) {
      reach.start[c] = numbers_or_nan(minjerk, std::string("start_") + names[std::min<Eigen::Index>(c, 2)])[m];
      reach.end[c] = numbers_or_nan(minjerk, std::string("end_") + names[std::min<Eigen::Index>(c, 2)])[m];
    }
    Eigen::VectorXd tt = Eigen::VectorXd::LinSpaced(120, t0[m], t0[m] + T[m]);
    const Eigen::VectorXd v = row_norms(evaluate(reach, tt, 1));
    mj.x.insert(mj.x.end(), tt.data(), tt.data() + tt.size());
    mj.y.insert(mj.y.end(), v.data(), v.data() + v.size());
    mj.x.push_back(kNaN);
    mj.y.push_back(kNaN);
  }
  if (macc) {
    const auto L = numbers_or_nan(*macc, "L"), TM = numbers_or_nan(*macc, "T"), t0M = numbers_or_nan(*macc, "t0"),
               u = numbers_or_nan(*macc, "u_max"), index = numbers_or_nan(*macc, "index");
    for (size_t m = 0; m < macc->rows(); ++m) {
      if (!mc_valid[m]) continue;
      MaccProfile profile;
      try {
        profile = macc_profile(L[m], TM[m], u[m]);
      } catch (const Error& e) {
        // A valid row without a feasible profile: listed with the others not drawn.
        not_fitted.push_back("movement " + format_number(index[m]) + " MACC: " + e.what());
        continue;
      }
      Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(120, 0.0, TM[m]);
      const Eigen::VectorXd v = evaluate(profile, tau, 1);
      for (Eigen::Index i = 0; i < tau.size(); ++i) {
        mc.x.push_back(t0M[m] + tau[i]);
        mc.y.push_back(v[i]);
      }
      mc.x.push_back(kNaN);
      mc.y.push_back(kNaN);
    }
  }
  fits.series.push_back(mj);
  if (!mc.x.empty()) fits.series.push_back(mc);
  std::string caption = "Speed of each movement's minimum-jerk fit and MACC fit (paper 001 Fig. 6) "
                        "over the smoothed speed within the movements; only valid fits are drawn, and the axes "
                        "follow the measured speed (fits are clipped to them).";
  if (!not_fitted.empty()) {
    constexpr size_t kListed = 10;  // a long trial can have thousands
    caption += " Not fitted: ";
    for (size_t i = 0; i < std::min(kListed, not_fitted.size()); ++i) caption += (i ? "; " : "") + not_fitted[i];
    if (not_fitted.size() > kListed) caption += "; and " + std::to_string(not_fitted.size() - kListed) + " more";
    caption += ".";
  }
  return drawn_figure(fits, id, caption);
}

// D3 of each movement on the trajectory of its invariants row (movement_d3): solid over the
// middle of the window (the values of D3_cv), faint over its ends, which do not set the axis.
Figure d3_figure(const TrialData& data, const std::string& unit, const std::string& id) {
  if (!data.invariants) {
    return missing_figure(id, "No D3 figure: the trial has no invariants table (the invariants stage did not run).");
  }
  const std::vector<MovementD3> rows = movement_d3(data);
  Plot d3;
  d3.title = "D3 over the middle of each movement";
  d3.x.label = "time (s)";
  d3.y.label = "D3 (" + squared_unit_per(unit, 6) + ")";
  double lo = 0, hi = 0, first = kNaN, last = kNaN;  // the axis includes 0: D3_cv is relative to the mean
  std::vector<std::string> listed, not_drawn;
  bool labelled = false;
  // The truth's D3 over the same middles (constant for a minimum-jerk reach).
  const bool truth = data.truth && data.truth->t.size() == data.trial.t.size();
  Series truth_d3 = make_series(Series::Kind::line, "truth", "#000000", 1.1, true);
  const Eigen::VectorXd truth_values = truth ? invariant_series(*data.truth).D3 : Eigen::VectorXd();
  for (const MovementD3& r : rows) {
    if (!r.missing.empty()) {
      not_drawn.push_back("movement " + format_number(r.index) + ": " + r.missing);
      continue;
    }
    Series ends = make_series(Series::Kind::line, labelled ? "" : "window ends", colours()[3], 1.1, true);
    ends.opacity = 0.55;
    ends.sets_range = false;
    Series middle = make_series(Series::Kind::line, labelled ? "" : "middle (D3_cv)", colours()[3], 1.8);
    for (Eigen::Index i = 0; i < r.t.size(); ++i) {
      ends.x.push_back(r.t[i]);
      ends.y.push_back(r.D3[i]);
      if (r.t[i] < r.from || r.t[i] > r.to) continue;
      middle.x.push_back(r.t[i]);
      middle.y.push_back(r.D3[i]);
      if (std::isfinite(r.D3[i])) {
        lo = std::min(lo, r.D3[i]);
        hi = std::max(hi, r.D3[i]);
      }
    }
    if (middle.x.empty()) {
      not_drawn.push_back("movement " + format_number(r.index) + ": no sample in the middle of its window");
      continue;
    }
    first = std::isfinite(first) ? std::min(first, r.start_t) : r.start_t;
    last = std::isfinite(last) ? std::max(last, r.stop_t) : r.stop_t;
    d3.series.push_back(ends);
    d3.series.push_back(middle);
    labelled = true;
    for (Eigen::Index i = 0; truth && i < data.trial.t.size(); ++i) {
      if (data.trial.t[i] < r.from || data.trial.t[i] > r.to) continue;
      truth_d3.x.push_back(data.trial.t[i]);
      truth_d3.y.push_back(truth_values[i]);
      if (std::isfinite(truth_values[i])) {
        lo = std::min(lo, truth_values[i]);
        hi = std::max(hi, truth_values[i]);
      }
    }
    if (truth) {
      truth_d3.x.push_back(kNaN);
      truth_d3.y.push_back(kNaN);
    }
    listed.push_back(format_number(r.index) + ": " + cell(r.table_cv));
  }
  if (listed.empty()) {
    std::string reason = "No D3 figure: no movement's D3 could be drawn";
    if (!not_drawn.empty()) reason += " (" + not_drawn.front() + (not_drawn.size() > 1 ? "; …" : "") + ")";
    return missing_figure(id, reason + ".");
  }
  if (!truth_d3.x.empty()) d3.series.push_back(truth_d3);
  if (hi > lo) {
    d3.y.min = lo - 0.08 * (hi - lo);
    d3.y.max = hi + 0.08 * (hi - lo);
  }
  const double pad = 0.02 * std::max(last - first, 1e-3);
  d3.x.min = first - pad;
  d3.x.max = last + pad;
  constexpr size_t kListed = 12;
  std::string caption = "D3 = 2 G1 (paper 000) on the trajectory the invariants table uses for each movement (the JA "
                        "smooth of its samples, corrected free ends, the table's λ), over its window: solid over the "
                        "middle " + cell(100 * data.middle_fraction) + "%, the values of D3_cv = SD/|mean|; dashed and "
                        "faint over the ends, where speed and jerk vanish (they do not set the axis). Flat (D3_cv near "
                        "0) for a noise-free minimum-jerk movement; noise in the samples raises it. D3_cv by movement: ";
  for (size_t i = 0; i < std::min(kListed, listed.size()); ++i) caption += (i ? "; " : "") + listed[i];
  if (listed.size() > kListed) caption += "; and " + std::to_string(listed.size() - kListed) + " more";
  caption += ".";
  if (!truth_d3.x.empty()) caption += " Black, dashed: the ground truth's D3 over the same middles (" + truth_name(data.truth_file) + ").";
  if (!not_drawn.empty()) {
    caption += " Not drawn: ";
    for (size_t i = 0; i < std::min<size_t>(3, not_drawn.size()); ++i) caption += (i ? "; " : "") + not_drawn[i];
    if (not_drawn.size() > 3) caption += "; and " + std::to_string(not_drawn.size() - 3) + " more";
    caption += ".";
  }
  return drawn_figure(d3, id, caption);
}
}  // namespace

Figure drawn_figure(Plot plot, std::string id, std::string caption) {
  Figure f;
  f.id = std::move(id);
  f.plot = std::move(plot);
  f.text = std::move(caption);
  return f;
}

Figure missing_figure(std::string id, std::string reason) {
  Figure f;
  f.id = std::move(id);
  f.text = std::move(reason);
  return f;
}

std::vector<double> numbers_or_nan(const Table& table, const std::string& name) {
  if (!table.has(name)) return std::vector<double>(table.rows(), kNaN);
  return table.numbers(name);
}

std::vector<std::string> strings_or_empty(const Table& table, const std::string& name) {
  if (!table.has(name)) return std::vector<std::string>(table.rows());
  return table.strings(name);
}

double quantile(std::vector<double> v, double q) {
  v = finite(v);
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(at);
  return i + 1 < v.size() ? v[i] + (at - static_cast<double>(i)) * (v[i + 1] - v[i]) : v[i];
}

std::vector<DistributionMetric> distribution_metrics(const std::string& unit) {
  const std::string speed = unit_per(unit, 1);
  return {
      {"u-norm", "macc_u_norm", "MACC normalised jerk limit u_norm", "u_norm = u T³ / L (1)",
       "u_norm of every movement's MACC fit (paper 001): at least 24 (the feasibility limit, u = 24 L/T³); the fit flags "
       "values below 27 or above 65 as outliers. Bins span the 1st–99th percentile, up to 100; values outside fall in "
       "the end bins.",
       100.0},
      {"d3-cv", "inv_D3_cv", "Coefficient of variation of D3", "D3_cv (1)",
       "D3_cv over the middle 80% of each movement (paper 000): near 0 when D3 is constant, as for minimum-jerk "
       "movements. Bins span the 1st–99th percentile; values outside fall in the end bins."},
      {"peak-speed", "peak_speed", "Peak speed", "peak speed (" + speed + ")",
       "Peak speed of every movement (the smoothed speed's maximum between onset and offset). Bins span the 1st–99th "
       "percentile; values outside fall in the end bins."},
      {"duration", "duration", "Movement duration", "duration (s)",
       "Duration of every movement, offset − onset of the speed threshold segmentation. Bins span the 1st–99th "
       "percentile; values outside fall in the end bins."},
      {"sparc", "inv_sparc", "Smoothness: SPARC", "SPARC (1)",
       "Spectral arc length of every movement's speed (Balasubramanian et al.): closer to 0 is smoother. Bins span the "
       "1st–99th percentile; values outside fall in the end bins."},
      {"ldlj", "inv_ldlj", "Smoothness: LDLJ", "LDLJ (1)",
       "Log dimensionless jerk of every movement (speed-based, Balasubramanian et al.): closer to 0 is smoother. Bins "
       "span the 1st–99th percentile; values outside fall in the end bins."},
  };
}

std::vector<double> bin_edges(const std::vector<std::vector<double>>& groups, double cap) {
  std::vector<double> all;
  for (const auto& g : groups) {
    for (double v : finite(g)) all.push_back(v);
  }
  if (all.empty()) return {};
  // The 1st–99th percentile, so that a few wild values do not squeeze the rest into one bin;
  // no further than `cap`.
  double lo = quantile(all, 0.01), hi = std::min(quantile(all, 0.99), cap);
  lo = std::min(lo, hi);
  if (!(hi > lo)) {
    const double half = lo != 0 ? 0.05 * std::abs(lo) : 0.5;
    lo -= half;
    hi += half;
  }
  const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(all.size()))), 6, 30);
  std::vector<double> edges;
  for (int i = 0; i <= bins; ++i) edges.push_back(lo + (hi - lo) * i / bins);
  return edges;
}

std::vector<double> histogram(const std::vector<double>& values, const std::vector<double>& edges) {
  if (edges.size() < 2) return {};
  std::vector<double> counts(edges.size() - 1, 0.0);
  for (double v : finite(values)) {
    const double clamped = std::clamp(v, edges.front(), edges.back());
    size_t i = static_cast<size_t>(std::upper_bound(edges.begin(), edges.end(), clamped) - edges.begin());
    i = std::clamp<size_t>(i, 1, counts.size()) - 1;
    counts[i] += 1;
  }
  return counts;
}

namespace {

// Bars of `counts` on `edges`, the bin split into `of` equal parts and these bars in part
// `part` (side-by-side groups): x holds each bar's left and right edge, y the count and a 0
// for the gap to the next bar (Series::Kind::bars draws no bar of height 0).
Series dodged_bars(const std::string& label, const std::string& colour, const std::vector<double>& edges,
                   const std::vector<double>& counts, size_t part, size_t of) {
  Series s = make_series(Series::Kind::bars, label, colour);
  s.opacity = 0.85;
  if (of <= 1) {
    s.x = edges;
    s.y = counts;
    return s;
  }
  for (size_t i = 0; i < counts.size(); ++i) {
    const double w = (edges[i + 1] - edges[i]) / static_cast<double>(of);
    s.x.push_back(edges[i] + w * static_cast<double>(part));
    s.x.push_back(edges[i] + w * static_cast<double>(part + 1));
    s.y.push_back(counts[i]);
    if (i + 1 < counts.size()) s.y.push_back(0.0);
  }
  return s;
}

// The distribution of one metric over `groups` (subject, its values) as a row of figures: one
// figure for up to kOverlaidSubjects groups (side by side in each bin), else one panel per
// group on the same bins and axes, or (above kPanelSubjects) one figure of all pooled.
FigureRow distribution(const DistributionMetric& metric, const std::vector<std::pair<std::string, std::vector<double>>>& groups,
                       const std::string& id, const std::string& what) {
  std::vector<std::vector<double>> values;
  for (const auto& g : groups) values.push_back(g.second);
  const auto edges = bin_edges(values, metric.cap);
  FigureRow row;
  if (edges.empty()) {
    row.figures.push_back(missing_figure(id, "No " + metric.title + " distribution: no movement has a value (" +
                                                 metric.column + " of /summary/movements)."));
    return row;
  }
  auto base = [&](const std::string& title) {
    Plot p;
    p.title = title;
    p.x.label = metric.axis;
    p.y.label = what;
    p.x.min = edges.front();
    p.x.max = edges.back();
    return p;
  };
  if (groups.size() <= kOverlaidSubjects) {
    Plot p = base(metric.title);
    for (size_t i = 0; i < groups.size(); ++i) {
      p.series.push_back(dodged_bars(groups[i].first, colours()[i], edges, histogram(groups[i].second, edges), i, groups.size()));
    }
    if (groups.size() == 1) p.series[0].label = "";  // the page names its subject
    if (groups.size() > 1) {  // bars fill the corners: the legend beside them
      p.legend_outside = true;
      p.width = 448;
    }
    std::string caption = metric.caption;
    if (groups.size() > 1) caption += " Side by side in each bin, one colour each.";
    row.figures.push_back(drawn_figure(p, id, caption));
    return row;
  }
  if (groups.size() > kPanelSubjects) {
    std::vector<double> all;
    for (const auto& g : groups) all.insert(all.end(), g.second.begin(), g.second.end());
    Plot p = base(metric.title);
    p.series.push_back(dodged_bars("", colours()[0], edges, histogram(all, edges), 0, 1));
    row.figures.push_back(drawn_figure(p, id, metric.caption + " All " + std::to_string(groups.size()) +
                                                  " subjects pooled (one panel each up to " +
                                                  std::to_string(kPanelSubjects) + ")."));
    return row;
  }
  // Small multiples: the same bins and the same count axis in every panel.
  std::vector<std::vector<double>> counts;
  double top = 0;
  for (const auto& g : groups) {
    counts.push_back(histogram(g.second, edges));
    for (double c : counts.back()) top = std::max(top, c);
  }
  row.caption = metric.caption + " One panel per subject, on the same bins and axes.";
  // Up to six panels in one row of the page (1,360 px), the rows evenly filled.
  const size_t rows = (groups.size() + 5) / 6, per_row = (groups.size() + rows - 1) / rows;
  const int panel_width = std::min(330, static_cast<int>((1360 - 12 * (per_row - 1)) / per_row));
  for (size_t i = 0; i < groups.size(); ++i) {
    const std::string panel_id = i ? id + "-" + std::to_string(i) : id;
    const auto n = finite(groups[i].second).size();
    if (n == 0) {
      row.figures.push_back(missing_figure(panel_id, groups[i].first + ": no value."));
      continue;
    }
    Plot p = base(groups[i].first);
    p.width = panel_width;
    p.height = 200;
    p.y.min = 0;
    p.y.max = top * 1.05;
    p.series.push_back(dodged_bars("", colours()[0], edges, counts[i], 0, 1));
    row.figures.push_back(drawn_figure(p, panel_id, groups[i].first + ": " + std::to_string(n) + " " + what + "."));
  }
  return row;
}

// The share of valid fits per model (minimum jerk, MACC, submovements) of each group's
// movements, as bars per model (side by side per subject), or nullopt when no movement has a
// fit.
std::optional<Figure> validity_figure(const StudyData& study, const std::vector<std::string>& subjects,
                                      const std::string& id) {
  const std::vector<std::pair<std::string, std::string>> models = {
      {"minjerk_valid", "minimum jerk"}, {"macc_valid", "MACC"}, {"submovements_valid", "submovements"}};
  std::vector<std::pair<std::string, std::string>> present;
  for (const auto& m : models) {
    if (!finite(numbers_or_nan(study.movements, m.first)).empty()) present.push_back(m);
  }
  if (present.empty()) return std::nullopt;
  const bool pooled = subjects.size() > colours().size();
  const std::vector<std::string> groups = pooled ? std::vector<std::string>{""} : subjects;
  Plot p;
  p.title = "Valid fits";
  p.y.label = "valid fits (% of movements)";
  p.y.min = 0;
  p.y.max = 105;
  p.x.min = 0.5;
  p.x.max = static_cast<double>(present.size()) + 0.5;
  for (const auto& m : present) p.x.categories.push_back(m.second);
  p.x.label = "model";
  if (groups.size() > 1) {  // the bars reach the top: the legend beside them
    p.legend_outside = true;
    p.width = 448;
  }
  std::string counts;
  double valid_all = 0, fitted_all = 0;
  for (size_t g = 0; g < groups.size(); ++g) {
    Series s = make_series(Series::Kind::bars, groups.size() > 1 ? groups[g] : "", colours()[g % colours().size()]);
    s.opacity = 0.85;
    const double width = 0.8 / static_cast<double>(groups.size());
    for (size_t k = 0; k < present.size(); ++k) {
      const auto flags = movement_column(study, groups[g], present[k].first);
      double valid = 0, fitted = 0;
      for (double f : flags) {
        if (!std::isfinite(f)) continue;
        ++fitted;
        valid += f == 1.0;
      }
      const double left = static_cast<double>(k + 1) - 0.4 + width * static_cast<double>(g);
      s.x.push_back(left);
      s.x.push_back(left + width);
      s.y.push_back(fitted > 0 ? 100 * valid / fitted : kNaN);
      if (k + 1 < present.size()) s.y.push_back(0.0);
      if (g == 0) counts += std::string(k ? ", " : "") + present[k].second;
      valid_all += valid;
      fitted_all += fitted;
    }
    p.series.push_back(s);
  }
  std::string caption = "Share of each model's fits that are valid (converged, no parameter at its bound, r² ≥ 0.9; "
                        "MACC also u_norm inside its limits; docs/fitting.md) of the movements fitted";
  caption += pooled ? ", all " + std::to_string(subjects.size()) + " subjects pooled: " : ": ";
  caption += cell(valid_all) + " of " + cell(fitted_all) + " fits (" + counts + ") valid.";
  return drawn_figure(p, id, caption);
}

}  // namespace

std::vector<FigureRow> distribution_figures(const StudyData& study, const std::vector<std::string>& subjects,
                                            const std::string& prefix) {
  std::vector<FigureRow> out;
  bool any = false;
  for (const auto& metric : distribution_metrics(study.unit.empty() ? "unit" : study.unit)) {
    std::vector<std::pair<std::string, std::vector<double>>> groups;
    for (const auto& s : subjects) groups.emplace_back(s, movement_column(study, s, metric.column));
    out.push_back(distribution(metric, groups, prefix + metric.key, "movements"));
    for (const auto& f : out.back().figures) any |= f.drawn();
  }
  if (!any) return {};
  if (auto validity = validity_figure(study, subjects, prefix + "validity")) {
    out.push_back({"", {*validity}});
  } else {
    out.push_back({"", {missing_figure(prefix + "validity", "No fit validity figure: no movement has a fit.")}});
  }
  return out;
}

FigureRow fitts_figures(const StudyData& study, const std::vector<std::string>& subjects, bool panels,
                        const std::string& id) {
  const Table& conditions = study.fitts_conditions;
  const auto c_subject = strings_or_empty(conditions, "subject"), c_group = strings_or_empty(conditions, "group");
  const auto ID = numbers_or_nan(conditions, "ID"), IDe = numbers_or_nan(conditions, "IDe"),
             MT = numbers_or_nan(conditions, "MT"), MT_sd = numbers_or_nan(conditions, "MT_sd"),
             n = numbers_or_nan(conditions, "n");
  const auto f_subject = strings_or_empty(study.fitts, "subject"), f_model = strings_or_empty(study.fitts, "model"),
             f_group = strings_or_empty(study.fitts, "group");
  const auto a = numbers_or_nan(study.fitts, "a"), b = numbers_or_nan(study.fitts, "b");
  const std::string id_kind = fitts_id(study);
  const bool effective = id_kind != "nominal";
  // The --by groups of the selection: with more than one, every subject gets its own plot
  // (a panel on the study page) with one colour per group.
  std::vector<std::string> all_groups;
  for (size_t r = 0; r < c_subject.size(); ++r) {
    if (std::find(subjects.begin(), subjects.end(), c_subject[r]) != subjects.end() &&
        std::find(all_groups.begin(), all_groups.end(), c_group[r]) == all_groups.end()) {
      all_groups.push_back(c_group[r]);
    }
  }
  const bool grouped = all_groups.size() > 1;
  panels = panels || (grouped && subjects.size() > 1);
  // The x half-width of an error bar's caps: 1% of the ID range of the selection.
  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo;
  for (size_t r = 0; r < c_subject.size(); ++r) {
    const double x = effective ? IDe[r] : ID[r];
    if (std::isfinite(x) && std::find(subjects.begin(), subjects.end(), c_subject[r]) != subjects.end()) {
      x_lo = std::min(x_lo, x);
      x_hi = std::max(x_hi, x);
    }
  }
  const double cap = x_hi > x_lo ? 0.01 * (x_hi - x_lo) : 0.02;
  auto new_plot = [&](const std::string& title) {
    Plot p;
    p.title = title;
    p.x.label = effective ? "effective IDe = log2(Ae/We + 1) (bits)" : "nominal ID = log2(A/W + 1) (bits)";
    p.y.label = "movement time (s)";
    p.width = panels ? 440 : 660;
    p.height = panels ? 300 : 400;
    return p;
  };
  // "; MT = a + b·ID: a = … s, b = … s/bit, R² = …" of the subject's pooled Shannon fit.
  const auto r2 = numbers_or_nan(study.fitts, "r2");
  auto fitted = [&](const std::string& subject) {
    for (size_t r = 0; r < f_model.size(); ++r) {
      if (f_subject[r] == subject && f_model[r] == "shannon" && f_group[r] == "all") {
        return ": MT = a + b·ID, a = " + cell(a[r]) + " s, b = " + cell(b[r]) + " s/bit, R² = " + cell(r2[r]) +
               (grouped ? " (all groups)" : "");
      }
    }
    return std::string();
  };
  std::vector<Plot> plots;
  std::vector<std::string> plot_subject;  // each panel's caption
  Plot shared = new_plot("Fitts' law (Shannon form, " + id_kind + " ID)");
  for (size_t i = 0; i < subjects.size(); ++i) {
    Plot own = new_plot(subjects[i] + ": Fitts' law (" + id_kind + " ID)");
    Plot& p = panels ? own : shared;
    std::vector<std::string> groups;
    for (size_t r = 0; r < c_subject.size(); ++r) {
      if (c_subject[r] == subjects[i] && std::find(groups.begin(), groups.end(), c_group[r]) == groups.end()) {
        groups.push_back(c_group[r]);
      }
    }
    for (size_t g = 0; g < groups.size(); ++g) {
      const bool by_group = panels || subjects.size() == 1;
      // One colour per group on a subject's own plot (the same group the same colour in every
      // panel), else one per subject.
      const size_t group_index =
          static_cast<size_t>(std::find(all_groups.begin(), all_groups.end(), groups[g]) - all_groups.begin());
      const std::string colour = colours()[(by_group ? group_index : i) % colours().size()];
      // A subject's plot without groups needs no legend: the caption says what is drawn.
      const std::string label = by_group ? (grouped ? groups[g] : std::string()) : subjects[i];
      Series points = make_series(Series::Kind::points, label, colour, 2.0);
      Series bars = make_series(Series::Kind::line, "", colour, 1.5);
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (size_t r = 0; r < c_subject.size(); ++r) {
        if (c_subject[r] != subjects[i] || c_group[r] != groups[g]) continue;
        const double x = effective ? IDe[r] : ID[r];
        if (!std::isfinite(x) || !std::isfinite(MT[r])) continue;
        points.x.push_back(x);
        points.y.push_back(MT[r]);
        const double se = n[r] > 1 ? MT_sd[r] / std::sqrt(n[r]) : 0.0;
        if (std::isfinite(se) && se > 0) {  // the bar and its caps
          bars.x.insert(bars.x.end(), {x, x, kNaN, x - cap, x + cap, kNaN, x - cap, x + cap, kNaN});
          bars.y.insert(bars.y.end(), {MT[r] - se, MT[r] + se, kNaN, MT[r] - se, MT[r] - se, kNaN, MT[r] + se, MT[r] + se, kNaN});
        }
        lo = std::min(lo, x);
        hi = std::max(hi, x);
      }
      if (points.x.empty()) continue;
      p.series.push_back(points);
      p.series.push_back(bars);
      // The group's Shannon fit (its own group; "all" without groups).
      const std::string fit_group = groups.size() == 1 && !grouped ? "all" : groups[g];
      for (size_t r = 0; r < f_model.size(); ++r) {
        if (f_subject[r] != subjects[i] || f_model[r] != "shannon" || f_group[r] != fit_group || !(hi > lo)) continue;
        Series line = make_series(Series::Kind::line, "", colour, 1.5);
        line.x = {lo, hi};
        line.y = {a[r] + b[r] * lo, a[r] + b[r] * hi};
        p.series.push_back(line);
      }
    }
    own.legend_outside = grouped;
    if (panels && !own.series.empty()) {
      plots.push_back(own);
      plot_subject.push_back(subjects[i] + fitted(subjects[i]));
    }
  }
  shared.legend_outside = subjects.size() > 1 || grouped;
  if (!panels && !shared.series.empty()) plots.push_back(shared);
  FigureRow out;
  if (plots.empty()) {
    out.figures.push_back(missing_figure(id, conditions.rows() ? "No Fitts' law figure: no condition of /summary/fitts_conditions "
                                                                 "has a finite ID and movement time for this selection."
                                                               : "No Fitts' law figure: the file has no Fitts conditions "
                                                                 "(/summary/fitts_conditions, written by motionkit fitts, or "
                                                                 "run with a trial sheet giving target_width)."));
    return out;
  }
  if (plots.size() > 1) {
    // Panels on the same axes: the range of every panel's data, padded 4%.
    double xl = std::numeric_limits<double>::infinity(), xh = -xl, yl = xl, yh = -xl;
    for (const Plot& p : plots) {
      for (const Series& s : p.series) {
        for (size_t k = 0; k < s.x.size() && k < s.y.size(); ++k) {
          if (!std::isfinite(s.x[k]) || !std::isfinite(s.y[k])) continue;
          xl = std::min(xl, s.x[k]);
          xh = std::max(xh, s.x[k]);
          yl = std::min(yl, s.y[k]);
          yh = std::max(yh, s.y[k]);
        }
      }
    }
    const double px = xh > xl ? 0.04 * (xh - xl) : 0.5, py = yh > yl ? 0.04 * (yh - yl) : 0.05;
    for (Plot& p : plots) {
      p.x.min = xl - px;
      p.x.max = xh + px;
      p.y.min = yl - py;
      p.y.max = yh + py;
    }
  }
  std::string caption = fitts_caption(study, plots.size() > 1);
  if (grouped) caption += " One colour per --by group, each with its own Shannon fit.";
  if (plots.size() == 1) {
    if (subjects.size() == 1) {
      const std::string fit = fitted(subjects[0]);
      if (!fit.empty()) caption += " " + subjects[0] + fit + ".";
    }
    out.figures.push_back(drawn_figure(plots[0], id, caption));
    return out;
  }
  out.caption = caption;
  for (size_t k = 0; k < plots.size(); ++k) {
    out.figures.push_back(drawn_figure(plots[k], id + (k ? "-" + std::to_string(k) : std::string()), plot_subject[k] + "."));
  }
  return out;
}

std::string unit_per(const std::string& unit, int order) {
  if (order == 0) return unit;
  return unit + "/s" + (order > 1 ? superscript(order) : "");
}

std::string squared_unit_per(const std::string& unit, int order) {
  return unit + "²" + (order == 0 ? "" : "/s" + (order > 1 ? superscript(order) : ""));
}

std::string superscript(int n) {
  static const char* digits[10] = {"⁰", "¹", "²", "³", "⁴", "⁵", "⁶", "⁷", "⁸", "⁹"};
  if (n < 0) return "⁻" + superscript(-n);
  if (n < 10) return digits[n];
  return superscript(n / 10) + digits[n % 10];
}

std::vector<Figure> trial_figures(const TrialData& data, const std::string& id) {
  std::vector<Figure> out;
  const Trial& trial = data.trial;
  if (!data.smooth) {
    out.push_back(missing_figure(id + "-path", "No smoothed trajectory (the trial failed before the denoise stage "
                                               "finished; see the failures table)."));
    return out;
  }
  const Kinematics& k = *data.smooth;
  std::vector<double> onsets, offsets;
  if (data.movements) {
    onsets = numbers_or_nan(*data.movements, "onset_t");
    offsets = numbers_or_nan(*data.movements, "offset_t");
  }
  const std::string unit = trial.unit.empty() ? "unit" : trial.unit;
  // The truth is compared sample by sample: only a smooth at the trial's samples.
  const Kinematics* truth = data.truth && data.truth->t.size() == k.t.size() ? &*data.truth : nullptr;
  const std::string truth_missing =
      data.truth && !truth ? "the trial was smoothed onto a resampling grid" : data.truth_missing;

  // Path: raw samples and the smoothed trajectory, x–y (and x–z for 3-D) with equal scales;
  // position against time for 1-D.
  const std::string path_error =
      truth ? "RMS distance smoothed − truth " + cell(rms_difference(k.value[0], truth->value[0])) + " " + unit : "";
  auto path_figure = [&](Eigen::Index c, const std::string& suffix, const std::string& what) {
    const char* names[3] = {"x", "y", "z"};
    Plot path;
    path.title = trial.dims() > 2 ? "Path, " + what : "Path";
    Series raw = make_series(Series::Kind::line, "raw", kGrey, 1.0);
    Series smooth = make_series(Series::Kind::line, "smoothed", colours()[0], 1.5);
    if (trial.dims() >= 2) {
      path.equal_aspect = true;
      path.x.label = "x (" + unit + ")";
      path.y.label = std::string(names[c]) + " (" + unit + ")";
      raw.x = to_vector(trial.positions.col(0));
      raw.y = to_vector(trial.positions.col(c));
      smooth.x = to_vector(k.value[0].col(0));
      smooth.y = to_vector(k.value[0].col(c));
      path.series = {raw, smooth};
      if (truth) path.series.push_back(truth_series(truth->value[0].col(0), truth->value[0].col(c)));
    } else {
      path.x.label = "time (s)";
      path.y.label = "position (" + unit + ")";
      raw.x = to_vector(trial.t);
      raw.y = to_vector(trial.positions.col(0));
      smooth.x = to_vector(k.t);
      smooth.y = to_vector(k.value[0].col(0));
      path.series = {raw, smooth};
      if (truth) path.series.push_back(truth_series(truth->t, truth->value[0].col(0)));
    }
    out.push_back(drawn_figure(path, id + suffix,
                               "Raw and smoothed path" + (trial.dims() > 2 ? ", " + what + " projection" : std::string()) +
                                   (trial.dims() >= 2 ? ", equal scales." : ".") + truth_note(data.truth_file, truth_missing, path_error)));
  };
  path_figure(trial.dims() >= 2 ? 1 : 0, "-path", "x–y");
  if (trial.dims() > 2) path_figure(2, "-path-xz", "x–z");

  // Speed: finite differences of the raw samples, the smoothed speed (± 2 SD when the file
  // has bands), movement onsets and offsets.
  const auto [speed, speed_sd] = speed_with_sd(k);
  Plot sp;
  sp.title = "Speed";
  sp.legend_outside = true;
  sp.width = kWideWithLegend;
  sp.x.label = "time (s)";
  sp.y.label = "speed (" + unit_per(unit, 1) + ")";
  Series raw_speed = make_series(Series::Kind::line, "raw (differences)", kGrey, 1.0);
  raw_speed.sets_range = false;
  raw_speed.x = to_vector(trial.t);
  raw_speed.y = to_vector(row_norms(gradient(trial.positions, trial.t)));
  sp.series.push_back(raw_speed);
  if (speed_sd.size() == speed.size()) {
    Series band = make_series(Series::Kind::band, "± 2 SD", colours()[0]);
    band.opacity = 0.25;
    band.sets_range = false;  // the SD grows at the ends of the data; the speed sets the axis
    band.x = to_vector(k.t);
    band.y = to_vector((speed - 2 * speed_sd).cwiseMax(0.0));
    band.y2 = to_vector(speed + 2 * speed_sd);
    sp.series.push_back(band);
  }
  // Stretches the data do not support (a long gap, before the first or after the last
  // observed sample): shaded, and the smoothed speed is not drawn through them.
  const double top = speed.array().isFinite().any() ? speed.array().isFinite().select(speed.array(), 0.0).maxCoeff() : 0.0;
  if (!speed.array().isFinite().all() && top > 0) {
    Series none = make_series(Series::Kind::band, "no data support", kGrey);
    none.opacity = 0.2;
    none.sets_range = false;
    none.x = to_vector(k.t);
    for (Eigen::Index i = 0; i < speed.size(); ++i) {
      const bool unsupported = !std::isfinite(speed(i));
      none.y.push_back(unsupported ? 0.0 : kNaN);
      none.y2.push_back(unsupported ? top : kNaN);
    }
    sp.series.push_back(none);
  }
  Series smooth_speed = make_series(Series::Kind::line, "smoothed", colours()[0], 1.5);
  smooth_speed.x = to_vector(k.t);
  smooth_speed.y = to_vector(speed);
  sp.series.push_back(smooth_speed);
  if (truth) sp.series.push_back(truth_series(truth->t, row_norms(truth->value[1])));
  Series on = make_series(Series::Kind::vlines, "onset", colours()[2], 1.2);
  on.x = onsets;
  Series off = make_series(Series::Kind::vlines, "offset", colours()[1], 1.2, true);
  off.x = offsets;
  if (!onsets.empty()) sp.series.push_back(on);
  if (!offsets.empty()) sp.series.push_back(off);
  const std::string speed_error =
      truth ? "RMS |v − v_truth| " + cell(rms_difference(k.value[1], truth->value[1])) + " " + unit_per(unit, 1) : "";
  out.push_back(drawn_figure(sp, id + "-speed",
                             std::to_string(onsets.size()) + " movement" + (onsets.size() == 1 ? "" : "s") +
                                 " segmented; the raw speed is the central difference of the samples (clipped)." +
                                 truth_note(data.truth_file, truth_missing, speed_error)));

  out.push_back(fits_figure(data, k, speed, onsets, offsets, unit, id + "-fits"));

  // D3 over each movement: constant for a minimum-jerk movement (paper 000 §IV).
  if (onsets.empty()) {
    out.push_back(missing_figure(id + "-d3", "No D3 figure: no movement was segmented in this trial."));
    return out;
  }
  out.push_back(d3_figure(data, unit, id + "-d3"));
  return out;
}

std::vector<Figure> derivative_figures(const DerivativeData& data) {
  std::vector<Figure> out;
  const std::string& unit = data.unit;
  const bool fir = data.fir.has_value();
  const Eigen::Index d = data.differences.empty() ? 1 : data.differences[0].cols();
  const Kinematics* truth = data.truth && data.truth->t.size() == data.t.size() ? &*data.truth : nullptr;
  // The FIR's first and last half-window: the filter reaches past the recording there, and
  // its derivatives spike; drawn, but not setting the axis, and left out of its error.
  const Eigen::Index n = data.t.size();
  const Eigen::Index half = fir ? std::min<Eigen::Index>(data.fir_options.taps / 2, n / 2) : 0;
  const char* symbols[6] = {"r", "v", "a", "j", "s", "c"};
  const char* names[3] = {"x", "y", "z"};
  const std::string truth_file = truth || !data.truth_missing.empty() ? data.truth_file : std::string();
  for (int order = 1; order <= 5; ++order) {
    const auto o = static_cast<size_t>(order);
    const std::string name = kDerivativeNames[o], u = unit_per(unit, order);
    // One panel: the magnitude (c < 0) or coordinate c of each method.
    auto panel = [&](Eigen::Index c) {
      // What the panel plots of a method's N × d values, and what its error is taken over
      // (the vectors for the magnitude, the coordinate for a component).
      auto of = [&](const Eigen::MatrixXd& m) -> Eigen::VectorXd {
        if (c < 0) return row_norms(m);
        return m.col(c);
      };
      auto compared = [&](const Eigen::MatrixXd& m) -> Eigen::MatrixXd {
        if (c < 0) return m;
        return m.col(c);
      };
      Plot p;
      const std::string what = c < 0 ? "|" + std::string(symbols[o]) + "|" : std::string(names[c]) + " " + name;
      p.title = c < 0 ? name + " magnitude " + what : name + " (" + names[c] + ")";
      p.x.label = "time (s)";
      p.y.label = (c < 0 ? what : std::string(names[c]) + " " + name) + " (" + u + ")";
      // A coordinate beside its magnitude: narrower (the magnitude and three coordinates fill
      // the page's 1,400 px), and without a legend (the magnitude panel's applies).
      const bool beside = c >= 0 && d > 1;
      if (beside) p.width = 280;
      Series f = make_series(Series::Kind::line, "finite differences", kGrey, 0.8);
      f.opacity = 0.6;
      f.sets_range = false;
      f.x = to_vector(data.t);
      f.y = to_vector(of(data.differences[o]));
      p.series.push_back(f);
      std::string errors;
      if (fir) {
        const Eigen::VectorXd v = of(data.fir->value[o]);
        Series middle = make_series(Series::Kind::line, "FIR " + std::to_string(data.fir_options.taps) + " taps",
                                    colours()[1], 1.2);
        Series ends = make_series(Series::Kind::line, "", colours()[1], 1.0, true);
        ends.opacity = 0.5;
        ends.sets_range = false;
        middle.x = ends.x = to_vector(data.fir->t);
        for (Eigen::Index i = 0; i < v.size(); ++i) {
          const bool end = i < half || i >= v.size() - half;
          const bool edge = i == half - 1 || i == half || i == v.size() - half - 1 || i == v.size() - half;
          middle.y.push_back(end ? kNaN : v[i]);
          ends.y.push_back(end || edge ? v[i] : kNaN);  // joined to the middle at its first and last sample
        }
        p.series.push_back(ends);
        p.series.push_back(middle);
        if (truth) errors = "FIR " + cell(rms_difference(compared(data.fir->value[o]), compared(truth->value[o]), half, n - half));
      }
      Series ja = make_series(Series::Kind::line, "JA", colours()[0], 1.5);
      ja.x = to_vector(data.ja.t);
      ja.y = to_vector(of(data.ja.value[o]));
      p.series.push_back(ja);
      if (truth) p.series.push_back(truth_series(truth->t, of(truth->value[o])));
      if (beside) {
        for (Series& series : p.series) series.label.clear();
      }
      if (truth) {
        errors = "JA " + cell(rms_difference(compared(data.ja.value[o]), compared(truth->value[o]))) +
                 (errors.empty() ? "" : ", " + errors) + " " + u;
      }
      return std::make_pair(p, errors);
    };
    const std::string fir_text =
        fir ? "windowed-sinc FIR (" + std::to_string(data.fir_options.taps) + " taps, " + cell(data.fir_options.cutoff_hz) +
                  " Hz, zero phase) with central differences, its first and last " + std::to_string(half) +
                  " samples (half its taps, where it runs past the recording) dashed and not setting the axis, "
            : std::string();
    const auto [magnitude, magnitude_error] = panel(d > 1 ? -1 : 0);
    const std::string error_text =
        magnitude_error.empty() ? "" : "RMS " + std::string(d > 1 ? "|smoothed − truth|" : "smoothed − truth") + ": " +
                                           magnitude_error + (fir ? " (FIR ends left out)" : "");
    out.push_back(drawn_figure(
        magnitude, "order" + std::to_string(order),
        (d > 1 ? "Magnitude of the " + name : name + " of x") + ": finite differences of the raw samples (clipped), " +
            fir_text + "and the JA spline's analytic derivative (as paper 000 Fig. 5)." +
            truth_note(truth_file, truth ? "" : data.truth_missing, error_text)));
    for (Eigen::Index c = 0; d > 1 && c < d; ++c) {
      const auto [component, error] = panel(c);
      // A caption no wider than the panel: the magnitude's beside it says what is drawn.
      out.push_back(drawn_figure(component, "order" + std::to_string(order) + "-" + names[c],
                                 std::string(names[c]) + (error.empty() ? " component (legend: the magnitude panel)."
                                                                        : ": RMS − truth " + error + ".")));
    }
  }
  if (!fir) out.push_back(missing_figure("fir", "No FIR comparison: " + data.fir_missing + "."));
  if (!data.tradeoff_missing.empty()) {
    out.push_back(missing_figure("lambda-tradeoff", "No λ trade-off: " + data.tradeoff_missing + "."));
    return out;
  }
  Plot jerk, error;
  jerk.title = "Total jerk against λ";
  jerk.x.label = "λ (1/s)";
  jerk.x.log = jerk.y.log = true;
  jerk.y.label = "∫|r'''|² dt (" + squared_unit_per(unit, 5) + ")";
  error.title = "Error against λ";
  error.x.label = "λ (1/s)";
  error.x.log = error.y.log = true;
  error.y.label = "RMS distance to the samples (" + unit + ")";
  Series js = make_series(Series::Kind::line, "JA", colours()[0], 1.5);
  Series es = make_series(Series::Kind::line, "JA", colours()[1], 1.5);
  js.x = es.x = data.tradeoff.lambda;
  js.y = data.tradeoff.total_jerk;
  es.y = data.tradeoff.rms_error;
  Series mark = make_series(Series::Kind::vlines, "GCV λ", kGrey, 1.0, true);
  mark.x = {data.gcv_lambda};
  jerk.series = {js, mark};
  error.series = {es, mark};
  out.push_back(drawn_figure(jerk, "lambda-jerk",
                             "Total squared jerk of the JA fit over λ (paper 000 Fig. 7): it rises with λ from the "
                             "smoothest fit towards the jerk of the noisy samples."));
  out.push_back(drawn_figure(error, "lambda-error",
                             "RMS distance of the JA fit to the samples over λ: it falls as λ grows. The dashed line is "
                             "the GCV λ = " + cell(data.gcv_lambda) + " 1/s."));
  return out;
}
std::vector<Figure> figure8_figures(const StudyData& study, const std::vector<std::string>& methods,
                                    const std::string& pooled) {
  std::vector<BenchmarkRun> runs;
  for (const auto& [scenario, t] : study.benchmark) {
    if (scenario == "none") continue;
    const auto method = strings_or_empty(t, "method"), shape = strings_or_empty(t, "shape");
    const auto draw = numbers_or_nan(t, "draw");
    std::vector<std::vector<double>> metric;
    for (const auto& name : kBenchmarkMetrics) metric.push_back(numbers_or_nan(t, name));
    for (size_t i = 0; i < t.rows(); ++i) {
      BenchmarkRun r;
      r.scenario = scenario;
      r.method = method[i];
      r.shape = shape[i];
      r.draw = std::isfinite(draw[i]) ? static_cast<int>(draw[i]) : 0;
      r.spatial_error = metric[0][i];
      r.speed_error = metric[1][i];
      r.mean_jerk = metric[2][i];
      r.max_jerk = metric[3][i];
      runs.push_back(r);
    }
  }
  const auto units = benchmark_units(runs);
  const Table& st = *study.benchmark_summary;
  const auto scenario = strings_or_empty(st, "scenario"), metric = strings_or_empty(st, "metric"),
             method = strings_or_empty(st, "method");
  const auto mean = numbers_or_nan(st, "mean"), se = numbers_or_nan(st, "se");
  const std::vector<std::string> titles = {"Spatial error", "Speed error", "Mean jerk", "Max jerk"};
  const std::vector<std::string> units_of = {"unit", "unit/s", "unit/s³", "unit/s³"};
  std::vector<Figure> out;
  for (size_t k = 0; k < kBenchmarkMetrics.size(); ++k) {
    Plot p;
    p.title = titles[k];
    p.x.label = "method";
    p.x.categories = methods;  // named ticks: no legend over the points
    size_t longest = 0;
    for (const auto& m : methods) longest = std::max(longest, m.size());
    // Room for each name under its column (≈ 6.2 px a character at the tick font).
    p.width = std::max(p.width, static_cast<int>(80 + methods.size() * (12 + 6.2 * static_cast<double>(longest))));
    p.y.label = titles[k] + " (" + units_of[k] + ")";
    p.y.log = true;
    p.x.min = 0.3;
    p.x.max = static_cast<double>(methods.size()) + 0.7;
    for (size_t m = 0; m < methods.size(); ++m) {
      const std::string& colour = colours()[m % colours().size()];
      Series dots = make_series(Series::Kind::points, "", colour, 1.0);
      dots.opacity = 0.35;
      std::vector<double> v;
      for (const auto& u : units) {
        if (u.method == methods[m] && u.scenario != "none") v.push_back(u.metrics[k]);
      }
      const size_t stride = std::max<size_t>(1, v.size() / 300);  // at most about 300 dots per method
      for (size_t i = 0; i < v.size(); i += stride) {
        dots.x.push_back(static_cast<double>(m + 1) + 0.3 * (static_cast<double>((i * 7919) % 101) / 100.0 - 0.5));
        dots.y.push_back(v[i]);
      }
      p.series.push_back(dots);
      for (size_t i = 0; i < st.rows(); ++i) {
        if (scenario[i] != pooled || metric[i] != kBenchmarkMetrics[k] || method[i] != methods[m]) continue;
        Series bar = make_series(Series::Kind::line, "", "#000000", 2.0);
        const double x = static_cast<double>(m + 1);
        bar.x = {x - 0.25, x + 0.25, kNaN, x, x};
        bar.y = {mean[i], mean[i], kNaN, mean[i] - se[i], mean[i] + se[i]};
        p.series.push_back(bar);
      }
    }
    out.push_back(drawn_figure(p, "figure8-" + kBenchmarkMetrics[k], titles[k] + " per method: per-draw medians and mean ± SE."));
  }
  return out;
}

FigureRow benchmark_spread_figure(const std::string& scenario,
                                  const std::vector<std::pair<std::string, std::vector<double>>>& spread) {
  const std::string id = "benchmark-" + scenario;
  bool any = false;
  for (const auto& [method, values] : spread) any |= !finite(values).empty();
  if (!any) {
    return {"", {missing_figure(id, "No spatial error distribution: no run of scenario " + scenario +
                                        " has a finite spatial error.")}};
  }
  DistributionMetric metric;
  metric.title = "Spatial error: " + scenario;
  metric.axis = "spatial error (% of extent)";
  metric.caption = "Spatial error (mean distance to the demonstration, % of its extent) of every run (paper 000 "
                   "§V-C), per method. Bins span the 1st–99th percentile; values outside fall in the end bins.";
  FigureRow row = distribution(metric, spread, id, "runs");
  if (!row.caption.empty()) row.caption = metric.caption + " One panel per method, on the same bins and axes.";
  return row;
}

std::vector<Figure> benchmark_tradeoff_figures(const Table& t) {
  const auto subject = strings_or_empty(t, "subject"), trial = strings_or_empty(t, "trial");
  const auto lambda = numbers_or_nan(t, "lambda"), jerk = numbers_or_nan(t, "total_jerk"), error = numbers_or_nan(t, "error"),
             own = numbers_or_nan(t, "demonstration_jerk"), minimum = numbers_or_nan(t, "minimum_jerk");
  Plot j, e;
  j.title = "Total jerk against λ";
  j.x.label = e.x.label = "λ (1/s)";
  j.x.log = e.x.log = e.y.log = true;
  j.y.label = "total jerk / the demonstration's (1)";
  e.title = "Error against λ";
  e.y.label = "RMS distance to the demonstration (unit)";
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < t.rows(); ++i) {
    const std::string key = subject[i] + "/" + trial[i];
    if (!index.count(key)) {
      if (index.size() >= 24) continue;  // 24 demonstrations are enough to see the shape
      index[key] = index.size();
      j.series.push_back(make_series(Series::Kind::line, "", colours()[index[key] % colours().size()], 1.0));
      e.series.push_back(make_series(Series::Kind::line, "", colours()[index[key] % colours().size()], 1.0));
      Series floor = make_series(Series::Kind::points, "", colours()[index[key] % colours().size()], 1.0);
      j.series.push_back(floor);
    }
    const size_t k = index[key];
    j.series[2 * k].x.push_back(lambda[i]);
    j.series[2 * k].y.push_back(jerk[i] / own[i]);
    if (j.series[2 * k + 1].x.empty() || lambda[i] < j.series[2 * k + 1].x[0]) {
      j.series[2 * k + 1].x = {lambda[i]};  // the minimum-jerk limit, drawn at the smallest λ
      j.series[2 * k + 1].y = {minimum[i] / own[i]};
    }
    e.series[k].x.push_back(lambda[i]);
    e.series[k].y.push_back(error[i]);
  }
  return {drawn_figure(j, "tradeoff-jerk",
                       "Each demonstration regenerated with its own endpoint kinematics over λ: total jerk relative to "
                       "the demonstration's own, rising from the point-to-point minimum-jerk value (dots, drawn at the "
                       "smallest λ) towards 1."),
          drawn_figure(e, "tradeoff-error", "RMS distance between the regeneration and the demonstration over λ: it falls "
                                            "towards 0.")};
}

}  // namespace motionkit::report
