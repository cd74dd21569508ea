#pragma once
// The report's figures, built from the plain structs of report_data.hpp into plots
// (plot.hpp): no file is read and no HTML written here. A figure that cannot be drawn comes
// back with the reason instead of a plot, for the page to show in its place.

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/report/plot.hpp"
#include "report_data.hpp"

namespace motionkit::report {

struct Figure {
  std::string id;           // data-figure, unique in its page
  std::optional<Plot> plot; // nullopt: not drawn, and `text` says why
  std::string text;         // the caption of a drawn figure; the reason of one not drawn ("No FIR comparison: …")
  bool drawn() const { return plot.has_value(); }
};
Figure drawn_figure(Plot plot, std::string id, std::string caption);
Figure missing_figure(std::string id, std::string reason);

// `n` in Unicode superscript digits: 6 → "⁶", −1 → "⁻¹".
std::string superscript(int n);
// `unit` per second to the `order` (0–9), in the report's one notation: ("m", 0) → "m",
// 1 → "m/s", 2 → "m/s²" … 5 → "m/s⁵".
std::string unit_per(const std::string& unit, int order);
// The squared `unit` per second to the `order`: ("m", 6) → "m²/s⁶" (D3), 5 → "m²/s⁵"
// (the integral of |r'''|²).
std::string squared_unit_per(const std::string& unit, int order);

// The column `name` of `table` as numbers, or NaN for every row when the table has no such
// column. Throws InputError naming the column when it holds text.
std::vector<double> numbers_or_nan(const Table& table, const std::string& name);
// The column as text, or "" for every row when absent. Throws InputError when it is numeric.
std::vector<std::string> strings_or_empty(const Table& table, const std::string& name);
// The q-quantile (linear interpolation) of the finite values; NaN when there are none.
double quantile(std::vector<double> values, double q);

// Figures shown side by side under one caption: small multiples, one panel per subject.
struct FigureRow {
  std::string caption;          // "" when the row has one figure (with its own caption)
  std::vector<Figure> figures;
};

// Subjects overlaid in one distribution figure at most; above, one panel per subject.
inline constexpr size_t kOverlaidSubjects = 3;
// One panel per subject up to this many subjects; above, every subject pooled in one figure.
inline constexpr size_t kPanelSubjects = 12;

// One value per movement of /summary/movements, its histogram and its caption.
struct DistributionMetric {
  std::string key;      // figure id after the prefix: "u-norm", "peak-speed", …
  std::string column;   // in /summary/movements
  std::string title, axis, caption;  // axis: with its unit
  double cap = std::numeric_limits<double>::infinity();  // bins end here at the latest
};
// u_norm, D3_cv, peak speed, duration, SPARC, LDLJ; `unit` is the trials' position unit.
std::vector<DistributionMetric> distribution_metrics(const std::string& unit);

// Shared bin edges over every group's finite values: about sqrt(n) bins, 6 to 30, over the
// 1st–99th percentile and no further than `cap`; empty without a finite value.
std::vector<double> bin_edges(const std::vector<std::vector<double>>& groups, double cap);
// Counts of the finite values per bin [edges[i], edges[i+1]) (the last bin closed); values
// outside the edges are counted in the end bins.
std::vector<double> histogram(const std::vector<double>& values, const std::vector<double>& edges);

// Per metric of distribution_metrics (ids `prefix` + key) the distribution of the movements of
// `subjects` on shared bins: one figure, up to kOverlaidSubjects subjects side by side in each
// bin (one colour each, no overlap); up to kPanelSubjects one panel per subject (ids
// `prefix` + key, then `prefix` + key + "-1", "-2", …) on shared bins and axes; above, all pooled. Then the share
// of valid fits per model (`prefix` + "validity"). A metric without a value is one missing
// figure; empty when no metric has a value (the page then says so once).
std::vector<FigureRow> distribution_figures(const StudyData& study, const std::vector<std::string>& subjects,
                                            const std::string& prefix);

// Fitts' law: per condition the mean MT ± 1 SE against the ID of the regressions, with the
// Shannon fit; one plot for all `subjects` (one colour each), or one panel per subject on the
// same axes (`panels`, and always for several subjects with more than one --by group: one
// colour per group of /summary/fitts_conditions, each with its group's fit). Ids: `id`, then
// `id`-1, `id`-2, …. One missing figure when no subject has Fitts conditions.
FigureRow fitts_figures(const StudyData& study, const std::vector<std::string>& subjects, bool panels,
                        const std::string& id);

// A trial's path (x–y, and x–z for 3-D: `id`-path-xz), speed, model fits and D3 (ids
// `id`-path, -speed, -fits, -d3); a missing figure for the smoothed path when the trial has no
// smooth, for fits without a fits table, for D3 without movements or invariants. The ground
// truth (TrialData::truth) is overlaid on the path and speed, with its RMS error in the
// captions. Only valid fits are drawn, and they never set the axes. D3 is drawn per movement
// on the trajectory of its invariants row (movement_d3), solid over the middle window whose
// values give D3_cv.
std::vector<Figure> trial_figures(const TrialData& data, const std::string& id);

// Velocity … crackle (paper 000 Fig. 5): per order n the magnitude (id order<n>; the x
// coordinate itself for 1-D) and for 2-D/3-D each coordinate (order<n>-x, -y, -z), each with
// the finite differences (not setting the axis), the FIR (its first and last taps/2 samples
// dashed, not setting the axis), the JA derivative and the ground truth when there is one
// (RMS errors in the captions); a missing figure "fir" when the FIR could not be computed,
// and the trade-off over λ ("lambda-jerk", "lambda-error"; Fig. 7) or the reason it is missing.
std::vector<Figure> derivative_figures(const DerivativeData& data);

// Paper 000 Fig. 8: per metric, every method's per-draw medians pooled over the perturbation
// scenarios with the means ± SE of /benchmark/summary ("figure8-<metric>"). `pooled` is the
// scenario of the summary rows drawn.
std::vector<Figure> figure8_figures(const StudyData& study, const std::vector<std::string>& methods,
                                    const std::string& pooled);

// The spatial error of every run of one scenario, per method ("benchmark-<scenario>"; above
// kOverlaidSubjects methods one panel per method, then "benchmark-<scenario>-1", …, as
// distribution_figures does for subjects).
FigureRow benchmark_spread_figure(const std::string& scenario,
                                  const std::vector<std::pair<std::string, std::vector<double>>>& spread);

// The benchmark's Fig. 7 trade-off from /benchmark/tradeoff ("tradeoff-jerk", "tradeoff-error").
std::vector<Figure> benchmark_tradeoff_figures(const Table& tradeoff);

}  // namespace motionkit::report
