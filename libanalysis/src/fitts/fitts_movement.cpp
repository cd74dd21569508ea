#include "motionkit/fitts/fitts_movement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {
bool is_column(const std::string& s) { return s.rfind("column:", 0) == 0 && s.size() > 7; }

double metadata_number(const Trial& trial, const std::string& key) {
  const auto it = trial.metadata.find(key);
  if (it == trial.metadata.end()) throw InputError(trial.label() + ": no metadata '" + key + "' (see --trials)");
  if (const double* v = std::get_if<double>(&it->second)) return *v;
  throw InputError(trial.label() + ": metadata " + key + " = '" + std::get<std::string>(it->second) + "' is not a number");
}

// A metadata number, or NaN when the trial has no such key.
double metadata_or_nan(const Trial& trial, const std::string& key) {
  return trial.metadata.count(key) ? metadata_number(trial, key) : std::numeric_limits<double>::quiet_NaN();
}

// The metadata coordinates <what>_x[, _y[, _z]] (those present, in order; empty when no _x).
std::vector<double> metadata_point(const Trial& trial, const std::string& what) {
  std::vector<double> out;
  for (const char* axis : {"_x", "_y", "_z"}) {
    if (!trial.metadata.count(what + axis)) break;
    out.push_back(metadata_number(trial, what + axis));
  }
  return out;
}

// The first `dims` coordinates of the smoothed position nearest to time t.
std::vector<double> position_at(const Kinematics& k, double t, size_t dims) {
  const Eigen::VectorXd& times = k.t;
  const auto it = std::lower_bound(times.data(), times.data() + times.size(), t);
  Eigen::Index i = std::min<Eigen::Index>(it - times.data(), times.size() - 1);
  if (i > 0 && std::abs(times(i - 1) - t) < std::abs(times(i) - t)) --i;
  std::vector<double> out;
  for (size_t c = 0; c < dims && c < static_cast<size_t>(k.value[0].cols()); ++c) {
    out.push_back(k.value[0](i, static_cast<Eigen::Index>(c)));
  }
  return out;
}

std::vector<double> first_coordinates(const Eigen::VectorXd& v, size_t dims) {
  return std::vector<double>(v.data(), v.data() + std::min<Eigen::Index>(v.size(), static_cast<Eigen::Index>(dims)));
}

// The condition (metadata `condition`, else A<amplitude>_W<width>), the group (the `by` columns'
// values joined by ",") and the hit (metadata `hit`, 1 or 0) of `out`.
void fill_labels(FittsMovement& out, const Trial& trial, const FittsMovementOptions& options) {
  const auto condition = trial.metadata.find("condition");
  if (condition != trial.metadata.end() && std::holds_alternative<std::string>(condition->second)) {
    out.condition = std::get<std::string>(condition->second);
  } else if (std::isfinite(out.A_nominal)) {
    out.condition = std::string("A") + format_number(out.A_nominal) + "_W" + format_number(out.W);
  }
  for (size_t k = 0; k < options.by.size(); ++k) {
    const auto it = trial.metadata.find(options.by[k]);
    if (it == trial.metadata.end()) {
      throw InputError(trial.label() + ": no metadata '" + options.by[k] + "' (--by; see --trials)");
    }
    out.group += (k ? "," : "") + to_string(it->second);
  }
  if (trial.metadata.count("hit")) {
    const double hit = metadata_number(trial, "hit");
    if (hit != 0 && hit != 1) throw InputError(trial.label() + ": metadata hit = " + format_number(hit) + ": must be 1 or 0");
    out.hit = static_cast<int>(hit);
  }
}

// MT = metadata options.mt − its origin (`onset` for mt_from movement), s; InputError when ≤ 0.
double metadata_mt(const Trial& trial, const FittsMovementOptions& options, double onset) {
  const std::string& from = options.mt_from;
  const double origin = from == "movement" ? onset : from == "trial" ? 0.0 : metadata_number(trial, from.substr(7));
  const double mt = metadata_number(trial, options.mt.substr(7)) - origin;
  if (!(mt > 0)) {
    throw InputError(trial.label() + ": movement time " + format_number(mt) + " s (" + options.mt_definition() +
                     "): must be > 0");
  }
  return mt;
}
}  // namespace

void FittsMovementOptions::validate() const {
  if (mt != "fit" && mt != "threshold" && !is_column(mt)) {
    throw OptionError("mt = '" + mt + "': must be fit, threshold or column:NAME");
  }
  if (mt_from != "movement" && mt_from != "trial" && !is_column(mt_from)) {
    throw OptionError("mt-from = '" + mt_from + "': must be movement, trial or column:NAME");
  }
  if (mt_from != "movement" && !is_column(mt)) {
    throw OptionError("mt-from = '" + mt_from + "': applies to --mt column:NAME only (--mt " + mt +
                      " is a duration of the movement)");
  }
  for (const std::string& name : by) {
    if (name.empty()) throw OptionError("by: an empty column name");
  }
}

std::string FittsMovementOptions::mt_definition() const {
  if (mt == "fit") return "fit: minimum-jerk T";
  if (mt == "threshold") return "threshold: movement offset - onset";
  if (mt_from == "table") return "table: the MT column";
  const std::string from = mt_from == "movement" ? "movement onset" : mt_from == "trial" ? "trial start (t = 0)" : mt_from;
  return mt + " - " + from;
}

std::optional<FittsMovement> fitts_movement(const Trial& trial, const PipelineResult& analysed,
                                            const FittsMovementOptions& options) {
  options.validate();
  const double W = metadata_number(trial, "target_width");
  if (!std::isfinite(W) || !(W > 0)) {
    throw InputError(trial.label() + ": target_width = " + format_number(W) + ": must be a finite width > 0 (in " +
                     trial.unit + ")");
  }
  const auto& movements = analysed.movements;
  if (movements.empty()) {
    // Without a movement the trial still counts when the metadata give its MT (from the trial's
    // start or a metadata time) and its selection: the effective measures need no trajectory.
    if (!is_column(options.mt) || options.mt_from == "movement") return std::nullopt;
    FittsMovement out;
    out.trial = trial.label();
    out.W = W;
    out.A_nominal = metadata_or_nan(trial, "amplitude");
    out.target = metadata_point(trial, "target");
    out.start = metadata_point(trial, "start");
    out.end = metadata_point(trial, "end");
    if (out.target.empty() || out.start.size() != out.target.size() || out.end.size() != out.target.size()) {
      return std::nullopt;
    }
    out.endpoint = "selection";
    out.MT = metadata_mt(trial, options, 0.0);
    fill_labels(out, trial, options);
    return out;
  }
  size_t best = 0;
  for (size_t i = 1; i < movements.size(); ++i) {
    if (movements[i].amplitude > movements[best].amplitude) best = i;
  }
  const Movement& m = movements[best];
  const MinimumJerkFit* f = best < analysed.fits.minjerk.size() ? &analysed.fits.minjerk[best] : nullptr;
  const bool fitted = f && f->valid;
  FittsMovement out;
  out.trial = trial.label();
  out.W = W;
  out.A = fitted ? (f->end - f->start).norm() : m.amplitude;
  out.A_nominal = metadata_or_nan(trial, "amplitude");
  if (options.mt == "fit") {
    if (!fitted) {
      throw InputError(trial.label() + ": the minimum-jerk fit of the main movement is not valid: " +
                       (f ? f->reason : std::string("not fitted")));
    }
    out.MT = f->T;
  } else if (options.mt == "threshold") {
    out.MT = m.duration();
  } else {
    out.MT = metadata_mt(trial, options, m.onset_t);
  }
  fill_labels(out, trial, options);
  // The task space: the target's coordinates; start and endpoint from the metadata (the
  // selection, e.g. the click) or the movement's own start and end.
  out.target = metadata_point(trial, "target");
  if (!out.target.empty()) {
    const size_t d = out.target.size();
    const Kinematics& k = analysed.kinematics();
    out.start = metadata_point(trial, "start");
    if (out.start.empty()) out.start = fitted ? first_coordinates(f->start, d) : position_at(k, m.onset_t, d);
    out.end = metadata_point(trial, "end");
    out.endpoint = "selection";
    if (out.end.empty()) {
      out.end = fitted ? first_coordinates(f->end, d) : position_at(k, m.offset_t, d);
      out.endpoint = "movement end";
    }
    if (out.start.size() != d || out.end.size() != d) {
      throw InputError(trial.label() + ": target has " + std::to_string(d) + " coordinates but start or end has " +
                       std::to_string(std::min(out.start.size(), out.end.size())));
    }
  }
  if (best < analysed.invariants.size()) {
    out.A2 = analysed.invariants[best].A2;
    out.A3 = analysed.invariants[best].A3;
    out.D3 = analysed.invariants[best].D3_mean;
  }
  return out;
}

}  // namespace motionkit
