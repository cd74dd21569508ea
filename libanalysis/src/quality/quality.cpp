#include "motionkit/quality/quality.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"

namespace motionkit {

void QualityOptions::validate() const {
  if (!(max_acceleration > 0) || !std::isfinite(max_acceleration)) {
    throw OptionError("max-acceleration = " + format_number(max_acceleration) + ": must be a finite number > 0 (m/s²)");
  }
  if (!(noise_factor > 0) || !std::isfinite(noise_factor)) {
    throw OptionError("noise-factor = " + format_number(noise_factor) + ": must be a finite number > 0");
  }
  if (max_burst < 1 || max_burst > 10) {
    throw OptionError("max-burst = " + std::to_string(max_burst) + ": must be 1 … 10 samples");
  }
  if (sampling != "auto" && sampling != "regular" && sampling != "events") {
    throw OptionError("sampling = '" + sampling + "': must be auto, regular or events");
  }
  if (!(event_rate_hz >= 0) || !std::isfinite(event_rate_hz)) {
    throw OptionError("event-rate = " + format_number(event_rate_hz) + ": must be ≥ 0 Hz (0 = 1 / the median step)");
  }
}

namespace {

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto middle = v.begin() + static_cast<long>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}

double median_step(const Eigen::VectorXd& t) {
  std::vector<double> steps;
  steps.reserve(static_cast<size_t>(std::max<Eigen::Index>(t.size() - 1, 0)));
  for (Eigen::Index i = 1; i < t.size(); ++i) steps.push_back(t(i) - t(i - 1));
  return median_of(std::move(steps));
}

// The artefact search on one trial: positions with removed samples as NaN.
class ArtefactSearch {
 public:
  ArtefactSearch(const Eigen::VectorXd& t, Eigen::MatrixXd& x, std::vector<std::uint8_t>& flags, double max_acceleration,
                 const QualityOptions& o)
      : t_(t), x_(x), flags_(flags), max_acceleration_(max_acceleration), o_(o), n_(t.size()), d_(x.cols()) {}

  // Finds and removes artefacts; returns the breaks (ascending) and fills the counts.
  std::vector<Eigen::Index> run(QualityReport& report) {
    estimate_noise();
    report.noise_sd = std::sqrt(sigma_.squaredNorm() / static_cast<double>(d_));
    remove_held_values();
    std::vector<Eigen::Index> breaks;
    for (int pass = 0; pass < 4; ++pass) {
      const std::vector<Eigen::Index> suspects = suspect_samples();
      if (suspects.empty()) break;
      bool changed = false;
      for (size_t a = 0; a < suspects.size();) {
        size_t b = a;  // a cluster: suspects within 2 samples of each other
        while (b + 1 < suspects.size() && suspects[b + 1] - suspects[b] <= 2) ++b;
        changed |= explain(suspects[a], suspects[b], breaks);
        a = b + 1;
      }
      if (!changed) break;
    }
    std::sort(breaks.begin(), breaks.end());
    breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
    return breaks;
  }

 private:
  bool observed(Eigen::Index i) const { return i >= 0 && i < n_ && !std::isnan(x_(i, 0)); }
  Eigen::Index previous_observed(Eigen::Index i) const {
    for (--i; i >= 0; --i) {
      if (observed(i) && !is_break(i + 1)) return i;
      if (is_break(i + 1)) return -1;
    }
    return -1;
  }
  Eigen::Index next_observed(Eigen::Index i) const {
    for (++i; i < n_; ++i) {
      if (is_break(i)) return -1;
      if (observed(i)) return i;
    }
    return -1;
  }
  bool is_break(Eigen::Index b) const { return std::binary_search(breaks_.begin(), breaks_.end(), b); }

  // The second divided difference at observed sample i from its observed neighbours (a = 2
  // [(x₊ − x)/h₊ − (x − x₋)/h₋] / (h₊ + h₋), unit/s²) and its noise gain (the SD of a for
  // unit white noise): nullopt without two neighbours.
  struct Acceleration {
    Eigen::VectorXd a;
    double gain;
  };
  std::optional<Acceleration> acceleration(Eigen::Index i) const {
    const Eigen::Index p = previous_observed(i), q = next_observed(i);
    if (p < 0 || q < 0) return std::nullopt;
    const double h0 = t_(i) - t_(p), h1 = t_(q) - t_(i), c = 2.0 / (h0 + h1);
    Acceleration out;
    out.a = c * ((x_.row(q) - x_.row(i)).transpose() / h1 - (x_.row(i) - x_.row(p)).transpose() / h0);
    out.gain = c * std::sqrt(1 / (h1 * h1) + std::pow(1 / h1 + 1 / h0, 2) + 1 / (h0 * h0));
    return out;
  }

  // Robust per-coordinate noise SD: 1.4826 × the median |a| / gain (motion raises it, which
  // only makes the test more lenient). A floor of the data's resolution keeps quantised
  // recordings (many zero differences) from a zero scale.
  void estimate_noise() {
    sigma_ = Eigen::VectorXd::Zero(d_);
    for (Eigen::Index k = 0; k < d_; ++k) {
      std::vector<double> z;
      double resolution = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = 0; i < n_; ++i) {
        if (!observed(i)) continue;
        if (const auto acc = acceleration(i)) z.push_back(std::abs(acc->a(k)) / acc->gain);
        const Eigen::Index q = next_observed(i);
        if (q >= 0) {
          const double step = std::abs(x_(q, k) - x_(i, k));
          if (step > 0) resolution = std::min(resolution, step);
        }
      }
      sigma_(k) = 1.4826 * median_of(std::move(z));
      if (std::isfinite(resolution)) sigma_(k) = std::max(sigma_(k), resolution / std::sqrt(12.0));
    }
  }

  // The largest |a| over its limit among the coordinates of sample i (0 without an acceleration).
  double excess(Eigen::Index i) const {
    const auto acc = acceleration(i);
    if (!acc) return 0.0;
    double worst = 0.0;
    for (Eigen::Index k = 0; k < d_; ++k) {
      const double limit = std::max(max_acceleration_, o_.noise_factor * sigma_(k) * acc->gain);
      worst = std::max(worst, std::abs(acc->a(k)) / limit);
    }
    return worst;
  }
  bool suspect(Eigen::Index i) const { return excess(i) > 1.0; }

  std::vector<Eigen::Index> suspect_samples() const {
    std::vector<Eigen::Index> out;
    for (Eigen::Index i = 0; i < n_; ++i) {
      if (observed(i) && suspect(i)) out.push_back(i);
    }
    return out;
  }

  // The largest excess among the observed samples in [lo, hi] (≤ 1: none is suspect).
  double worst_excess(Eigen::Index lo, Eigen::Index hi) const {
    double worst = 0.0;
    for (Eigen::Index i = std::max<Eigen::Index>(lo, 0); i <= std::min(hi, n_ - 1); ++i) {
      if (observed(i)) worst = std::max(worst, excess(i));
    }
    return worst;
  }
  bool any_suspect(Eigen::Index lo, Eigen::Index hi) const { return worst_excess(lo, hi) > 1.0; }

  // Whether the samples on either side of [first, last] (up to 5 observed ones each, within
  // the stretch) lie on two curves offset by a step noise cannot make: a local cubic in time
  // with a step term fitted to both sides gives a step beyond noise_factor × √2 σ in some
  // coordinate. A spike or burst goes out and comes back (no step); a marker that jumps and
  // stays, with the samples around the jump removed, still steps.
  bool steps_across(Eigen::Index first, Eigen::Index last) const {
    std::vector<Eigen::Index> rows;
    for (Eigen::Index i = first, k = 0; k < 5 && (i = previous_observed(i)) >= 0; ++k) rows.push_back(i);
    const auto before = static_cast<Eigen::Index>(rows.size());
    for (Eigen::Index i = last, k = 0; k < 5 && (i = next_observed(i)) >= 0; ++k) rows.push_back(i);
    const Eigen::Index after = static_cast<Eigen::Index>(rows.size()) - before;
    if (before < 2 || after < 2) return false;  // at a stretch's end there is no other side
    const Eigen::Index m = before + after, degree = std::min<Eigen::Index>(3, m - 3);
    const double middle = 0.5 * (t_(first) + t_(last)), span = t_(rows.back()) - t_(rows[before - 1]);
    Eigen::MatrixXd design(m, degree + 2);
    Eigen::MatrixXd values(m, d_);
    for (Eigen::Index r = 0; r < m; ++r) {
      const double tau = (t_(rows[static_cast<size_t>(r)]) - middle) / span;
      double power = 1.0;
      for (Eigen::Index p = 0; p <= degree; ++p, power *= tau) design(r, p) = power;
      design(r, degree + 1) = r >= before ? 1.0 : 0.0;
      values.row(r) = x_.row(rows[static_cast<size_t>(r)]);
    }
    const Eigen::MatrixXd coefficients = design.colPivHouseholderQr().solve(values);
    for (Eigen::Index k = 0; k < d_; ++k) {
      if (std::abs(coefficients(degree + 1, k)) > o_.noise_factor * std::sqrt(2.0) * sigma_(k)) return true;
    }
    return false;
  }

  void remove(Eigen::Index first, Eigen::Index last, std::uint8_t flag) {
    for (Eigen::Index i = first; i <= last; ++i) {
      x_.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      flags_[static_cast<size_t>(i)] |= flag;
    }
  }
  void restore(Eigen::Index first, const Eigen::MatrixXd& saved) { x_.middleRows(first, saved.rows()) = saved; }

  // Held values: a run of exact repeats of a position (every coordinate) ended by a catch-up
  // step that noise cannot make (beyond noise_factor × its SD, √2 σ per coordinate) and that is
  // more than 1.5 × the step after it: the tracker held its last position while the marker
  // moved on. The repeats go; the first sample of the run is the last real one. A hand (or a
  // quantised device) at rest that starts to move repeats too, but its first step is not
  // larger than the next ones.
  void remove_held_values() {
    for (Eigen::Index i = 1; i < n_;) {
      if (!observed(i) || !observed(i - 1) || x_.row(i) != x_.row(i - 1)) {
        ++i;
        continue;
      }
      const Eigen::Index start = i - 1;
      Eigen::Index end = i;
      while (end + 1 < n_ && observed(end + 1) && x_.row(end + 1) == x_.row(start)) ++end;
      const Eigen::Index next = next_observed(end);
      const Eigen::Index after = next >= 0 ? next_observed(next) : -1;
      bool jump = false;
      for (Eigen::Index k = 0; next >= 0 && k < d_; ++k) {
        jump = jump || std::abs(x_(next, k) - x_(end, k)) > o_.noise_factor * std::sqrt(2.0) * sigma_(k);
      }
      if (jump && after >= 0) jump = (x_.row(next) - x_.row(end)).norm() > 1.5 * (x_.row(after) - x_.row(next)).norm();
      if (jump) {
        remove(start + 1, end, kHeld);
        held_ += end - start;
      }
      i = end + 1;
    }
  }

  // The samples [p, q] hold suspect accelerations: held values, a spike or burst, or a break.
  bool explain(Eigen::Index p, Eigen::Index q, std::vector<Eigen::Index>& breaks) {
    const Eigen::Index lo = p - 2 - o_.max_burst, hi = q + 2 + o_.max_burst;
    // Held values: a run of exact repeats of a position that ends (or starts) by the jump.
    for (Eigen::Index end = std::max<Eigen::Index>(p - 1, 1); end <= std::min(q + 1, n_ - 1); ++end) {
      Eigen::Index start = end;
      while (start > 0 && observed(start) && observed(start - 1) && x_.row(start) == x_.row(start - 1)) --start;
      if (start == end) continue;  // no repeat ends at `end`
      const Eigen::MatrixXd saved = x_.middleRows(start + 1, end - start);
      remove(start + 1, end, kHeld);
      if (!any_suspect(lo, hi)) {
        held_ += end - start;
        return true;
      }
      restore(start + 1, saved);
      for (Eigen::Index i = start + 1; i <= end; ++i) flags_[static_cast<size_t>(i)] &= static_cast<std::uint8_t>(~kHeld);
    }
    // A spike or burst: the shortest run of samples whose removal leaves the neighbourhood well
    // inside the limits (half of them: removing a sample beside a step that stays only spreads
    // the step over two intervals, which a break describes); of those, the one that leaves it
    // smoothest (at a stretch's first or last sample the outlier may be the end sample or its
    // neighbour: the fit of the rest decides).
    for (int length = 1; length <= o_.max_burst; ++length) {
      Eigen::Index best = -1;
      double best_excess = 0.5;
      for (Eigen::Index first = std::max<Eigen::Index>(p - length, 0); first <= std::min(q + 1, n_ - length); ++first) {
        bool all = true;
        for (Eigen::Index i = first; i < first + length; ++i) all = all && observed(i);
        if (!all || (!observed(first - 1) && !observed(first + length))) continue;  // one side must stay
        const Eigen::MatrixXd saved = x_.middleRows(first, length);
        remove(first, first + length - 1, 0);
        const double after = worst_excess(lo, hi);
        const bool step = after <= best_excess && steps_across(first, first + length - 1);
        restore(first, saved);
        if (after <= best_excess && !step) best_excess = after, best = first;
      }
      if (best >= 0) {
        remove(best, best + length - 1, kSpike);
        spikes_ += length;
        return true;
      }
    }
    // A jump neither explains: a break before the largest step in the cluster.
    Eigen::Index best = -1;
    double largest = -1;
    for (Eigen::Index i = std::max<Eigen::Index>(p - 1, 0); i <= std::min(q, n_ - 2); ++i) {
      const Eigen::Index j = next_observed(i);
      if (!observed(i) || j < 0) continue;
      const double step = (x_.row(j) - x_.row(i)).norm();
      if (step > largest) largest = step, best = j;
    }
    if (best < 0 || is_break(best)) return false;
    breaks_.insert(std::upper_bound(breaks_.begin(), breaks_.end(), best), best);
    breaks.push_back(best);
    return true;
  }

 public:
  Eigen::Index held_ = 0, spikes_ = 0;

 private:
  const Eigen::VectorXd& t_;
  Eigen::MatrixXd& x_;
  std::vector<std::uint8_t>& flags_;
  double max_acceleration_;
  const QualityOptions& o_;
  Eigen::Index n_, d_;
  Eigen::VectorXd sigma_;
  std::vector<Eigen::Index> breaks_;  // sorted, as found
};

}  // namespace

bool looks_event_driven(const Eigen::VectorXd& t, const Eigen::MatrixXd& x) {
  detail::check_rows("looks_event_driven", "t", t.size(), "x", x.rows());
  if (t.size() < 5) return false;
  const double step = median_step(t);
  if (!(step > 0)) return false;
  Eigen::Index off = 0;
  std::vector<Eigen::Index> pauses;
  std::vector<double> moves;  // displacement per step, pauses aside
  for (Eigen::Index i = 1; i < t.size(); ++i) {
    const double r = (t(i) - t(i - 1)) / step;
    if (r < 0.75 || std::abs(r - std::round(r)) > 0.25) ++off;
    if (r > 4) pauses.push_back(i);
    else if (x.row(i).allFinite() && x.row(i - 1).allFinite()) moves.push_back((x.row(i) - x.row(i - 1)).norm());
  }
  if (t.size() >= 11 && static_cast<double>(off) >= 0.1 * static_cast<double>(t.size() - 1)) return true;
  // Pauses the position did not change across (beyond a typical step): the device was silent
  // because nothing moved, as an event-driven one is; a regular device that drops samples
  // while the hand moves shows the motion across the gap.
  if (pauses.empty() || moves.empty()) return false;
  const double typical = median_of(moves);
  for (const Eigen::Index i : pauses) {
    if (!x.row(i).allFinite() || !x.row(i - 1).allFinite() || (x.row(i) - x.row(i - 1)).norm() > typical) return false;
  }
  return true;
}

bool looks_event_driven(const std::vector<Trial>& trials) {
  size_t events = 0;
  for (const Trial& trial : trials) events += looks_event_driven(trial.t, trial.positions);
  return !trials.empty() && 2 * events >= trials.size();
}

CheckedRecording check_recording(const Trial& trial, const QualityOptions& o) {
  o.validate();
  detail::check_trial_shape("check_recording", "trial", trial);
  CheckedRecording out;
  const Eigen::Index n = trial.samples();
  QualityReport& r = out.report;
  r.samples = n;
  out.flags.assign(static_cast<size_t>(n), 0);
  // The positions as the smoother will see them; copied into `cleaned` only when a sample changes.
  Eigen::MatrixXd x = trial.positions;
  bool changed = false;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (x.row(i).array().isNaN().any()) {
      out.flags[static_cast<size_t>(i)] |= kMissing;
      changed = changed || !x.row(i).array().isNaN().all();
      x.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      ++r.missing;
    } else if (!trial.invalid.empty() && trial.invalid[static_cast<size_t>(i)]) {
      out.flags[static_cast<size_t>(i)] |= kInvalid;
      x.row(i).setConstant(std::numeric_limits<double>::quiet_NaN());
      changed = true;
      ++r.invalid;
    }
  }
  // The trial's description without its samples (a long recording's are not copied twice).
  auto described = [&](std::optional<Trial>& slot) -> Trial& { return slot.emplace(trial.description()); };
  auto keep_cleaned = [&] {
    if (!changed && trial.invalid.empty()) return;
    Trial& cleaned = described(out.cleaned);
    cleaned.t = trial.t;
    cleaned.positions = std::move(x);
  };
  r.events = o.sampling == "events" || (o.sampling == "auto" && looks_event_driven(trial.t, trial.positions));
  if (r.events) {
    // The device reported a position only when it changed: it holds between reports.
    const double rate = o.event_rate_hz > 0 ? o.event_rate_hz : 1.0 / median_step(trial.t);
    r.event_rate_hz = rate;
    const auto m = static_cast<Eigen::Index>(std::floor((trial.t(n - 1) - trial.t(0)) * rate + 1e-9)) + 1;
    Trial& grid = described(out.grid);
    grid.t.resize(m);
    grid.positions.resize(m, trial.dims());
    Eigen::Index source = 0;
    for (Eigen::Index k = 0; k < m; ++k) {
      grid.t(k) = trial.t(0) + static_cast<double>(k) / rate;
      while (source + 1 < n && trial.t(source + 1) <= grid.t(k) + 1e-9 / rate) ++source;
      grid.positions.row(k) = x.row(source);
    }
    // Holds: from the first report (where the device is) to the first change it reports, and
    // every silence longer than 1.5 grid steps: nothing moved in them.
    for (Eigen::Index i = 1; i < n; ++i) {
      if (i == 1 || trial.t(i) - trial.t(i - 1) > 1.5 / rate) out.holds.emplace_back(trial.t(i - 1), trial.t(i));
    }
    keep_cleaned();
    return out;
  }
  const std::optional<double> metres = metres_per_unit(trial.unit);
  r.artefacts_checked = o.artefacts && metres.has_value() && n >= 5;
  if (r.artefacts_checked) {
    ArtefactSearch search(trial.t, x, out.flags, o.max_acceleration / *metres, o);
    out.breaks = search.run(r);
    r.held = search.held_;
    r.spikes = search.spikes_;
    r.jumps = static_cast<Eigen::Index>(out.breaks.size());
    changed = changed || r.held > 0 || r.spikes > 0;
  }
  keep_cleaned();
  return out;
}

}  // namespace motionkit
