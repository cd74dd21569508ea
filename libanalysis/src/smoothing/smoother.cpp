#include "motionkit/smoothing/smoother.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <tuple>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"
#include "ja_system.hpp"

namespace motionkit {
namespace {

Eigen::VectorXd resampling_grid(const Eigen::VectorXd& t, double rate_hz) {
  const double span = t(t.size() - 1) - t(0);
  const auto m = static_cast<Eigen::Index>(std::floor(span * rate_hz + 1e-9)) + 1;
  return Eigen::VectorXd::LinSpaced(m, t(0), t(0) + static_cast<double>(m - 1) / rate_hz);
}

// What smooth() keeps on its thread from one call to the next: the last system (whose buffers
// the next system takes over) and the per-λ results the pieces are copied from. A fresh 4 KB
// page costs a fault on its first write (microseconds on a VM, under the process's address-space
// lock, so concurrent calls wait for each other's faults): without reuse a 250,000 × 2 smooth with
// automatic λ touched ≈ 125 MB of fresh buffers besides its output (bench/RESULTS.md, "Per-thread
// workspace"). Held until the thread ends; a system over kKeptKnots knots is not kept, so a thread
// keeps at most ≈ 60 MB (d = 3).
struct Workspace {
  std::unique_ptr<detail::JaSystem> spare;
  JaResult fit;    // ja_result of a piece at one λ
  Kinematics at;   // kinematics_at_knots of a piece at a further λ
  JaSpline spline; // with resampling: the piece's spline at that λ
};

constexpr Eigen::Index kKeptKnots = (Eigen::Index{1} << 18) + (Eigen::Index{1} << 16);

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

// Gives `system` back to the thread's workspace (or frees it when too large to keep).
void keep_spare(std::unique_ptr<detail::JaSystem> system) {
  Workspace& w = workspace();
  if (system && system->knots() <= kKeptKnots) {
    w.spare = std::move(system);
  } else {
    w.spare.reset();
  }
}

// Frees the workspace's per-λ results when they are larger than a kept system's.
void trim_workspace() {
  Workspace& w = workspace();
  if (w.fit.kinematics.t.size() > kKeptKnots) w.fit = JaResult();
  if (w.at.t.size() > kKeptKnots) w.at = Kinematics();
  if (w.spline.knots.size() > kKeptKnots) w.spline = JaSpline();
}

}  // namespace

SmoothingMethod parse_smoothing_method(const std::string& text) {
  if (text == "ja") return SmoothingMethod::ja;
  if (text == "fir") return SmoothingMethod::fir;
  if (text == "butterworth") return SmoothingMethod::butterworth;
  if (text == "savgol") return SmoothingMethod::savgol;
  throw OptionError("method = '" + text + "': must be ja, fir, butterworth or savgol");
}

const char* smoothing_method_name(SmoothingMethod method) {
  switch (method) {
    case SmoothingMethod::ja: return "ja";
    case SmoothingMethod::fir: return "fir";
    case SmoothingMethod::butterworth: return "butterworth";
    case SmoothingMethod::savgol: return "savgol";
  }
  return "unknown";
}

JaBoundary parse_boundary(const std::string& text) {
  if (text == "corrected") return JaBoundary::corrected;
  if (text == "free") return JaBoundary::free;
  if (text == "rest") return JaBoundary::rest;
  throw OptionError("boundary = '" + text + "': must be corrected, free or rest");
}

const char* boundary_name(JaBoundary boundary) {
  switch (boundary) {
    case JaBoundary::corrected: return "corrected";
    case JaBoundary::free: return "free";
    case JaBoundary::rest: return "rest";
    case JaBoundary::given: return "given";
  }
  return "unknown";
}

void SmoothingOptions::validate() const {
  lambda.validate();
  if (lambda.mode == LambdaMode::discrepancy && !(noise_sd > 0)) throw OptionError("lambda = discrepancy needs --noise-sd > 0");
  if (!(noise_sd >= 0) || !std::isfinite(noise_sd)) throw OptionError("noise-sd = " + format_number(noise_sd) + ": must be ≥ 0");
  if (boundary != JaBoundary::corrected && boundary != JaBoundary::free && boundary != JaBoundary::rest) {
    throw OptionError(std::string("boundary = ") + boundary_name(boundary) + ": must be corrected, free or rest");
  }
  if (!(resample_hz >= 0) || !std::isfinite(resample_hz)) {
    throw OptionError("resample = " + format_number(resample_hz) + ": must be ≥ 0 Hz (0 = the sample times)");
  }
  if (selection_samples < 64) {
    throw OptionError("selection_samples = " + std::to_string(selection_samples) + ": must be at least 64");
  }
  if (piece_samples < 16 || piece_samples > selection_samples) {
    throw OptionError("piece_samples = " + std::to_string(piece_samples) + ": must be 16 … selection_samples (" +
                      std::to_string(selection_samples) + ")");
  }
  if (!(max_gap >= 0) || std::isnan(max_gap)) {
    throw OptionError("max-gap = " + format_number(max_gap) + ": must be ≥ 0 s (gaps up to it are bridged; inf = all)");
  }
}

namespace {

SmoothingResult smooth_baseline(const Trial& trial, const SmoothingOptions& options) {
  SmoothingResult result;
  SmoothingSummary& s = result.summary;
  s.method = smoothing_method_name(options.method);
  auto& p = s.parameters;
  p["method"] = s.method;
  if (options.method == SmoothingMethod::fir) {
    result.kinematics = fir_smooth(trial.t, trial.positions, options.fir);
    s.cutoff_hz.fill(options.fir.cutoff_hz);
    p["taps"] = static_cast<double>(options.fir.taps);
    p["cutoff_hz"] = options.fir.cutoff_hz;
    p["window"] = options.fir.window;
    p["derivatives"] = std::string("central differences");
  } else if (options.method == SmoothingMethod::butterworth) {
    result.kinematics = butterworth_smooth(trial.t, trial.positions, options.butterworth);
    s.cutoff_hz.fill(options.butterworth.cutoff_hz);
    p["order"] = static_cast<double>(options.butterworth.order);
    p["cutoff_hz"] = options.butterworth.cutoff_hz;
    p["dual_pass_correction"] = options.butterworth.dual_pass_correction ? 1.0 : 0.0;
    p["derivatives"] = std::string("central differences");
  } else {
    result.kinematics = savitzky_golay(trial.t, trial.positions, options.savgol);
    const double rate = 1.0 / ((trial.t(trial.samples() - 1) - trial.t(0)) / static_cast<double>(trial.samples() - 1));
    p["window_samples"] = static_cast<double>(options.savgol.samples(rate));
    p["window_s"] = static_cast<double>(options.savgol.samples(rate)) / rate;
    p["poly"] = static_cast<double>(options.savgol.poly);
    p["derivatives"] = std::string("analytic");
  }
  const Eigen::MatrixXd residual = result.kinematics.value[0] - trial.positions;
  s.noise_sd = std::sqrt(residual.squaredNorm() / static_cast<double>(residual.size()));
  s.parameters["noise_sd_is"] = std::string("rms residual");
  return result;
}

}  // namespace

namespace {

using Segment = SmoothedSegment;

// What the per-order fits of one piece add to the trial's summary.
struct PieceTotals {
  double dof = 0.0, rss = 0.0;
  Eigen::Index observed = 0;
};

// Fits one piece (t, y) at the per-order λ on `system` (built for it; possibly already solved at
// λ[0]) and writes the kinematics of its samples [keep_first, keep_last] into `out` from row
// `out_row` — or, when `grid` is given, of the grid points grid_first … grid_last (resampled).
// Returns the piece's share of dof, RSS and observed samples (scaled to the kept samples).
PieceTotals fit_piece(detail::JaSystem& system, const Eigen::VectorXd& t, const std::array<double, 6>& lambda,
                      JaOptions ja, bool bands, Eigen::Index keep_first, Eigen::Index keep_last, Eigen::Index out_row,
                      const Eigen::VectorXd* grid, Eigen::Index grid_first, Eigen::Index grid_last, Kinematics& out) {
  PieceTotals totals;
  const bool resample = grid != nullptr;
  const Eigen::Index keep = keep_last - keep_first + 1;
  // One fit per distinct λ; order k comes from the fit with λ_k.
  for (int k = 0; k < 6; ++k) {
    const auto order = static_cast<size_t>(k);
    if (k > 0 && lambda[order] == lambda[order - 1]) continue;
    ja.lambda = lambda[order];
    int last = k;  // the orders sharing this λ: k … last
    while (last + 1 < 6 && lambda[static_cast<size_t>(last + 1)] == lambda[order]) ++last;
    system.solve(ja.lambda);
    Workspace& w = workspace();
    const Kinematics* at = &w.at;
    const JaSpline* spline = &w.spline;
    if (k == 0 || bands) {
      system.compute_marginals(bands);
      detail::ja_result(system, t, ja, resample, w.fit);
      if (k == 0) {
        const double share = static_cast<double>(keep) / static_cast<double>(t.size());
        totals.dof = w.fit.summary.dof * share;
        totals.rss = w.fit.summary.rss * share;
        totals.observed = static_cast<Eigen::Index>(std::llround(static_cast<double>(w.fit.summary.samples) * share));
      }
      at = &w.fit.kinematics;
      spline = &w.fit.spline;
    } else {
      detail::kinematics_at_knots(system, t, w.at, resample ? &w.spline : nullptr, resample ? 2 : last, nullptr,
                                  detail::EndPrecision::full);
    }
    if (resample) {
      const Kinematics on_grid = evaluate(*spline, grid->segment(grid_first, grid_last - grid_first + 1));
      for (int j = k; j <= last; ++j) {
        out.value[static_cast<size_t>(j)].middleRows(grid_first, on_grid.t.size()) = on_grid.value[static_cast<size_t>(j)];
      }
      continue;
    }
    for (int j = k; j <= last; ++j) {
      const auto o = static_cast<size_t>(j);
      out.value[o].middleRows(out_row, keep) = at->value[o].middleRows(keep_first, keep);
      if (bands) out.sd[o].middleRows(out_row, keep) = at->sd[o].middleRows(keep_first, keep);
    }
  }
  return totals;
}

// The grid points within [a, b] (indices into `grid`, first > last when none).
std::pair<Eigen::Index, Eigen::Index> grid_range(const Eigen::VectorXd& grid, double a, double b, bool right_open) {
  const double* begin = grid.data();
  const double* end = begin + grid.size();
  const auto first = static_cast<Eigen::Index>(std::lower_bound(begin, end, a) - begin);
  const auto stop = static_cast<Eigen::Index>((right_open ? std::lower_bound(begin, end, b) : std::upper_bound(begin, end, b)) - begin);
  return {first, stop - 1};
}

}  // namespace

std::vector<SmoothedSegment> data_segments(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double max_gap,
                                           const std::vector<Eigen::Index>& breaks, Eigen::Index min_observed) {
  std::vector<SmoothedSegment> segments;
  Eigen::Index previous = -1;
  size_t next_break = 0;
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    if (y.row(i).array().isNaN().any()) continue;
    bool split = previous < 0;
    while (next_break < breaks.size() && breaks[next_break] <= i) {
      split = split || breaks[next_break] > previous;
      ++next_break;
    }
    if (!split && i - previous > 1 && t(i) - t(previous) > max_gap) split = true;
    if (split) segments.push_back({i, i, t(i), t(i), 0});
    segments.back().last = i;
    segments.back().stop_t = t(i);
    ++segments.back().observed;
    previous = i;
  }
  segments.erase(std::remove_if(segments.begin(), segments.end(),
                                [&](const SmoothedSegment& g) { return g.observed < min_observed; }),
                 segments.end());
  return segments;
}

SmoothingResult smooth(const Trial& trial, const SmoothingOptions& options, const std::vector<Eigen::Index>& breaks) {
  options.validate();
  detail::check_trial_shape("smooth", "trial", trial);
  if (options.method != SmoothingMethod::ja) {
    try {
      SmoothingResult result = smooth_baseline(trial, options);
      result.support.assign(static_cast<size_t>(result.kinematics.t.size()), kSupportObserved);
      result.summary.segments = 1;
      return result;
    } catch (const InputError& e) {
      throw InputError(trial.source_file + ": trial '" + trial.id + "' of subject '" + trial.subject + "': " + e.what());
    }
  }
  JaOptions ja;
  ja.boundary = options.boundary;
  ja.bands = options.bands;
  ja.noise_sd = options.noise_sd;
  SmoothingResult result;
  SmoothingSummary& s = result.summary;
  s.method = "ja";
  try {
    ja.validate(trial.positions.cols());
    const Eigen::VectorXd& t = trial.t;
    const Eigen::MatrixXd& y = trial.positions;
    // A segment with fewer observed samples than the fit needs is left without support.
    constexpr Eigen::Index needed = 3;
    const std::vector<Segment> segments = data_segments(t, y, options.max_gap, breaks, 1);
    std::vector<Segment> fitted;
    Eigen::Index most = 0, observed = 0;
    for (const Segment& g : segments) {
      if (g.observed >= needed) fitted.push_back(g);
      most = std::max(most, g.observed);
      observed += g.observed;
    }
    if (fitted.empty()) {
      if (t.size() < needed) {
        throw InputError("JA smoothing needs at least 3 samples; the trial has " + std::to_string(t.size()));
      }
      if (observed < needed) {
        throw InputError("JA smoothing needs at least 3 observed samples; the trial has " + std::to_string(observed));
      }
      throw InputError("JA smoothing needs at least 3 observed samples in a stretch without a gap longer than " +
                       format_number(options.max_gap) + " s (--max-gap); the longest of the trial's " +
                       std::to_string(segments.size()) + " stretches has " + std::to_string(most));
    }
    // λ from the longest segment (its middle selection_samples samples when longer).
    const Segment& longest = *std::max_element(fitted.begin(), fitted.end(), [](const Segment& a, const Segment& b) {
      return a.last - a.first < b.last - b.first;
    });
    const Eigen::Index longest_n = longest.last - longest.first + 1;
    const Eigen::Index selection_n = std::min(longest_n, options.selection_samples);
    const Eigen::Index selection_first = longest.first + (longest_n - selection_n) / 2;
    const bool one_piece = fitted.size() == 1 && longest_n <= options.selection_samples;
    const bool whole = one_piece && longest.first == 0 && longest.last == t.size() - 1;
    // The selection's system, kept to fit the segment when the selection covers all of it.
    std::unique_ptr<detail::JaSystem> selection;
    {
      const Eigen::VectorXd ts = whole ? Eigen::VectorXd() : Eigen::VectorXd(t.segment(selection_first, selection_n));
      const Eigen::MatrixXd ys = whole ? Eigen::MatrixXd() : Eigen::MatrixXd(y.middleRows(selection_first, selection_n));
      const Eigen::VectorXd& tsel = whole ? t : ts;
      const Eigen::MatrixXd& ysel = whole ? y : ys;
      selection = std::make_unique<detail::JaSystem>(tsel, ysel, ja.boundary, ja.start, ja.end, workspace().spare.get());
      if (options.lambda.is_fixed()) {
        s.lambda.fill(options.lambda.value);
        s.lambda_mode = "fixed";
      } else {
        LambdaSearch search;
        search.noise_sd = options.noise_sd;
        search.max_cutoff_hz = options.max_cutoff_hz;
        search.validate();
        const LambdaChoice choice =
            detail::select_lambda(*selection, tsel, ysel, options.lambda.mode, search, 0.0);
        s.lambda = choice.lambda;
        s.lambda_mode = lambda_mode_name(choice.mode);
        if (!one_piece && options.bands && !(ja.noise_sd > 0)) ja.noise_sd = choice.noise_sd;
      }
      if (!one_piece) keep_spare(std::move(selection));
    }
    const bool resample = options.resample_hz > 0;
    Kinematics& out = result.kinematics;
    out.t = resample ? resampling_grid(t, options.resample_hz) : t;
    const Eigen::VectorXd& grid = out.t;
    const Eigen::Index rows = out.t.size(), d = y.cols();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (size_t k = 0; k < 6; ++k) {
      out.value[k].setConstant(rows, d, nan);
      if (options.bands && !resample) out.sd[k].setConstant(rows, d, nan);
    }
    double smallest_lambda = *std::min_element(s.lambda.begin(), s.lambda.end());
    PieceTotals total;
    for (const Segment& g : fitted) {
      const Eigen::Index n = g.last - g.first + 1;
      // Pieces: cores of piece_samples (one piece for a segment up to selection_samples),
      // each fitted with margins of 80/λ s: the fit's influence decays as e^{−λ|t|/2} (the
      // slowest pole of λ⁶/(λ⁶ + ω⁶)), so a piece's own ends change what it keeps by < e^{−40}.
      const Eigen::Index step = n <= options.selection_samples ? n : options.piece_samples;
      const double spacing = (t(g.last) - t(g.first)) / static_cast<double>(n - 1);
      const auto margin = n <= options.selection_samples ? Eigen::Index{0}
                                                 : static_cast<Eigen::Index>(std::ceil(80.0 / (smallest_lambda * spacing)));
      for (Eigen::Index core = 0; core < n; core += step) {
        const Eigen::Index core_last = std::min(n, core + step) - 1;
        const Eigen::Index fit_first = std::max<Eigen::Index>(0, core - margin);
        const Eigen::Index fit_last = std::min(n - 1, core_last + margin);
        const Eigen::Index m = fit_last - fit_first + 1;
        const Eigen::Index first = g.first + fit_first;
        std::unique_ptr<detail::JaSystem> own;
        const Eigen::VectorXd tp = whole ? Eigen::VectorXd() : Eigen::VectorXd(t.segment(first, m));
        const Eigen::MatrixXd yp = whole ? Eigen::MatrixXd() : Eigen::MatrixXd(y.middleRows(first, m));
        const Eigen::VectorXd& tpiece = whole ? t : tp;
        detail::JaSystem* system = selection.get();
        if (!one_piece) {
          own = std::make_unique<detail::JaSystem>(tpiece, whole ? y : yp, ja.boundary, ja.start, ja.end,
                                                   workspace().spare.get());
          system = own.get();
        }
        // The samples this piece keeps, and in a resampled output the grid points between them
        // (up to the next piece's first sample).
        const Eigen::Index keep_first = core - fit_first, keep_last = core_last - fit_first;
        Eigen::Index grid_first = 0, grid_last = -1;
        if (resample) {
          const bool end = core_last == n - 1;
          std::tie(grid_first, grid_last) =
              grid_range(grid, tpiece(keep_first), end ? tpiece(keep_last) : t(g.first + core_last + 1), !end);
        }
        const PieceTotals p = fit_piece(*system, tpiece, s.lambda, ja, options.bands, keep_first, keep_last,
                                        g.first + core, resample ? &grid : nullptr, grid_first, grid_last, out);
        if (own) keep_spare(std::move(own));
        total.dof += p.dof;
        total.rss += p.rss;
        total.observed += p.observed;
        if (options.progress && n > options.selection_samples) options.progress("smoothing", g.first + core_last + 1, t.size());
      }
    }
    if (selection) keep_spare(std::move(selection));
    trim_workspace();
    s.dof = total.dof;
    const double dof_left = std::max(1.0, static_cast<double>(total.observed) - total.dof);
    s.noise_sd = options.noise_sd > 0 ? options.noise_sd : std::sqrt(total.rss / (static_cast<double>(d) * dof_left));
    // Support, per output sample: observed, bridged (inside a segment, no sample) or none.
    result.support.assign(static_cast<size_t>(rows), kSupportNone);
    for (const Segment& g : fitted) {
      for (Eigen::Index i = g.first; i <= g.last; ++i) {
        if (y.row(i).array().isNaN().any()) ++s.gaps;
      }
      if (!resample) {
        for (Eigen::Index i = g.first; i <= g.last; ++i) {
          result.support[static_cast<size_t>(i)] = y.row(i).array().isNaN().any() ? kSupportBridged : kSupportObserved;
        }
        continue;
      }
      const auto [a, b] = grid_range(grid, t(g.first), t(g.last), false);
      for (Eigen::Index j = a; j <= b; ++j) {
        // The sample interval [i, i + 1] holding the grid point: observed when both ends are.
        const auto i = static_cast<Eigen::Index>(std::upper_bound(t.data() + g.first, t.data() + g.last + 1, grid(j)) -
                                                 t.data()) - 1;
        const bool observed = !y.row(i).array().isNaN().any() &&
                              (grid(j) == t(i) || (i + 1 <= g.last && !y.row(i + 1).array().isNaN().any()));
        result.support[static_cast<size_t>(j)] = observed ? kSupportObserved : kSupportBridged;
      }
    }
    s.segments = static_cast<Eigen::Index>(fitted.size());
    s.unsupported = static_cast<Eigen::Index>(std::count(result.support.begin(), result.support.end(), kSupportNone));
    result.segments = fitted;
  } catch (const InputError& e) {
    throw InputError(trial.source_file + ": trial '" + trial.id + "' of subject '" + trial.subject + "': " + e.what());
  }
  for (int k = 0; k < 6; ++k) s.cutoff_hz[static_cast<size_t>(k)] = s.lambda[static_cast<size_t>(k)] / (2 * M_PI);
  s.parameters["method"] = std::string("ja");
  s.parameters["lambda_mode"] = s.lambda_mode;
  s.parameters["boundary"] = std::string(boundary_name(options.boundary));
  s.parameters["bands"] = options.bands ? 1.0 : 0.0;
  s.parameters["resample_hz"] = options.resample_hz;
  s.parameters["max_gap"] = options.max_gap;
  if (options.noise_sd > 0) s.parameters["noise_sd_given"] = options.noise_sd;
  return result;
}

}  // namespace motionkit
