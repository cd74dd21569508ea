#include "motionkit/segmentation/segmentation.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <numeric>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"

namespace motionkit {

void SegmentOptions::set_method(const std::string& spelling) {
  method = spelling;
  if (spelling.rfind("events:", 0) != 0) return;
  method = "events";
  const std::string labels = spelling.substr(7);
  const size_t comma = labels.find(',');
  auto trim = [](std::string s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.erase(0, 1);
    return s;
  };
  event_start = trim(labels.substr(0, comma));
  event_end = comma == std::string::npos ? "" : trim(labels.substr(comma + 1));
  if (event_start.empty() || event_end.empty() || event_end.find(',') != std::string::npos) {
    throw OptionError("method = '" + spelling + "': events takes two event labels, events:START,END");
  }
}

std::string SegmentOptions::method_spelling() const {
  return method == "events" ? "events:" + event_start + "," + event_end : method;
}

void SegmentOptions::validate() const {
  if (method != "speed" && method != "macc" && method != "trial" && method != "windows" && method != "pen" &&
      method != "events") {
    throw OptionError("method = '" + method + "': must be speed, macc, trial, windows, pen or events:START,END");
  }
  if (method == "events" && (event_start.empty() || event_end.empty())) {
    throw OptionError("method events: needs a start and an end event label (events:START,END)");
  }
  if (!(threshold > 0 && threshold < 1)) throw OptionError("threshold = " + format_number(threshold) + ": must be in (0, 1)");
  if (!(hysteresis >= 0 && hysteresis < 1)) {
    throw OptionError("hysteresis = " + format_number(hysteresis) + ": must be in [0, 1)");
  }
  if (!(min_duration >= 0) || !std::isfinite(min_duration)) {
    throw OptionError("min-duration = " + format_number(min_duration) + ": must be ≥ 0 s");
  }
  if (!(min_rest >= 0) || !std::isfinite(min_rest)) throw OptionError("min-rest = " + format_number(min_rest) + ": must be ≥ 0 s");
  if (!(min_peak_speed >= 0) || !std::isfinite(min_peak_speed)) {
    throw OptionError("min-peak-speed = " + format_number(min_peak_speed) + ": must be ≥ 0");
  }
  if (!(min_amplitude >= 0) || !std::isfinite(min_amplitude)) {
    throw OptionError("min-amplitude = " + format_number(min_amplitude) + ": must be ≥ 0");
  }
  if (!(max_deviation > 0 && max_deviation < M_PI)) {
    throw OptionError("max-deviation = " + format_number(max_deviation) + ": must be in (0, π) rad");
  }
  for (size_t i = 0; i < windows.size(); ++i) {
    const auto [a, b] = windows[i];
    if (!std::isfinite(a) || !std::isfinite(b) || !(a < b)) {
      throw OptionError("windows[" + std::to_string(i) + "] = [" + format_number(a) + ", " + format_number(b) +
                        "] s: onset and offset must be finite with onset < offset");
    }
  }
  if (single_sample_strokes < 0) {
    throw OptionError("single_sample_strokes = " + std::to_string(single_sample_strokes) + ": must be ≥ 0");
  }
  if (method != "windows" && !windows.empty()) {
    throw OptionError("windows: " + std::to_string(windows.size()) + " given with method '" + method +
                      "'; they are used by method windows only");
  }
  if (!std::isnan(window_start) && !std::isnan(window_stop) && !(window_start < window_stop)) {
    throw OptionError("trial window [" + format_number(window_start) + ", " + format_number(window_stop) +
                      "] s: start must be before stop");
  }
}

Eigen::VectorXd interpolate_row(const Eigen::VectorXd& times, const Eigen::MatrixXd& values, double t) {
  detail::check_rows("interpolate_row", "times", times.size(), "values", values.rows());
  detail::check_at_least("interpolate_row", "times", times.size(), 1);
  const Eigen::Index n = times.size();
  if (t <= times(0)) return values.row(0).transpose();
  if (t >= times(n - 1)) return values.row(n - 1).transpose();
  const auto i = static_cast<Eigen::Index>(std::upper_bound(times.data(), times.data() + n, t) - times.data());
  const double w = (t - times(i - 1)) / (times(i) - times(i - 1));
  // At a sample, that sample: its neighbour may be NaN (the end of a supported stretch).
  if (w == 0.0) return values.row(i - 1).transpose();
  return ((1 - w) * values.row(i - 1) + w * values.row(i)).transpose();
}

namespace {

// A movement while it is being found: sample range [lo, hi] above its threshold.
struct Candidate {
  Eigen::Index lo, hi, peak;
  double peak_speed, onset_t, offset_t;
  bool truncated;
};

// The time where `s` crosses `level` between samples a and b (s(a) < level ≤ s(b) or reverse).
double crossing(const Eigen::VectorXd& t, const Eigen::VectorXd& s, Eigen::Index a, Eigen::Index b, double level) {
  const double den = s(b) - s(a);
  const double w = den != 0 ? std::clamp((level - s(a)) / den, 0.0, 1.0) : 0.5;
  return t(a) + w * (t(b) - t(a));
}

Movement describe(const Kinematics& k, const Eigen::VectorXd& speed, double onset, double offset, bool truncated,
                  const std::string& method) {
  Movement m;
  m.onset_t = onset;
  m.offset_t = offset;
  m.method = method;
  m.truncated = truncated;
  const Eigen::VectorXd& t = k.t;
  const Eigen::MatrixXd& x = k.value[0];
  const Eigen::VectorXd start = interpolate_row(t, x, onset), end = interpolate_row(t, x, offset);
  m.amplitude = (end - start).norm();
  // Path length: the polyline through the interpolated ends and the samples between them.
  Eigen::VectorXd previous = start;
  m.peak_speed = -1;
  const auto first = static_cast<Eigen::Index>(std::upper_bound(t.data(), t.data() + t.size(), onset) - t.data());
  const auto stop = static_cast<Eigen::Index>(std::lower_bound(t.data(), t.data() + t.size(), offset) - t.data());
  for (Eigen::Index i = first; i < stop; ++i) {
    m.path_length += (x.row(i).transpose() - previous).norm();
    previous = x.row(i).transpose();
    if (speed(i) > m.peak_speed) {
      m.peak_speed = speed(i);
      m.peak_speed_t = t(i);
    }
  }
  m.path_length += (end - previous).norm();
  if (m.peak_speed < 0) {  // no sample strictly inside: the window is shorter than a sample step
    const Eigen::VectorXd v = interpolate_row(t, k.value[1], 0.5 * (onset + offset));
    m.peak_speed = v.norm();
    m.peak_speed_t = 0.5 * (onset + offset);
  }
  return m;
}

// The candidates of the supported run [first, last] (samples with a finite speed); ends of
// the run are ends of the recording to them.
std::vector<Candidate> speed_candidates(const Kinematics& k, const Eigen::VectorXd& s, const SegmentOptions& o,
                                        Eigen::Index first, Eigen::Index last, int& merged) {
  const Eigen::VectorXd& t = k.t;
  const Eigen::Index n = last + 1;
  std::vector<Eigen::Index> peaks;
  for (Eigen::Index i = first; i < n; ++i) {
    const bool left = i == first || s(i) >= s(i - 1);
    const bool right = i == n - 1 || s(i) > s(i + 1);
    if (left && right && s(i) >= o.min_peak_speed && s(i) > 0) peaks.push_back(i);
  }
  std::stable_sort(peaks.begin(), peaks.end(), [&](Eigen::Index a, Eigen::Index b) { return s(a) > s(b); });
  std::vector<int> owner(static_cast<size_t>(n - first), -1);
  auto owner_of = [&](Eigen::Index i) -> int& { return owner[static_cast<size_t>(i - first)]; };
  std::vector<Candidate> found;
  std::vector<bool> alive;
  for (Eigen::Index p : peaks) {
    if (owner_of(p) >= 0) continue;
    const double level = o.threshold * s(p);
    Eigen::Index lo = p, hi = p;
    while (lo > first && s(lo - 1) >= level && owner_of(lo - 1) < 0) --lo;
    while (hi < n - 1 && s(hi + 1) >= level && owner_of(hi + 1) < 0) ++hi;
    Candidate c{lo, hi, p, s(p), 0, 0, false};
    c.onset_t = lo == first ? t(first) : crossing(t, s, lo - 1, lo, level);
    c.offset_t = hi == n - 1 ? t(n - 1) : crossing(t, s, hi + 1, hi, level);
    c.truncated = (lo == first && s(first) >= level) || (hi == n - 1 && s(n - 1) >= level);
    // Ran into a movement already found: the speed never fell below this (smaller) peak's
    // threshold in between, so the peak is a wobble of that movement's tail. It is absorbed
    // without moving the movement's onset or offset (a low threshold would otherwise bridge
    // a slow hold between two movements).
    int neighbour = -1;
    if (lo > first && s(lo - 1) >= level) neighbour = owner_of(lo - 1);
    if (hi < n - 1 && s(hi + 1) >= level && neighbour < 0) neighbour = owner_of(hi + 1);
    int id = static_cast<int>(found.size());
    if (neighbour >= 0) {
      id = neighbour;
      ++merged;
    } else {
      found.push_back(c);
    }
    for (Eigen::Index i = lo; i <= hi; ++i) owner_of(i) = id;
  }
  std::sort(found.begin(), found.end(), [](const Candidate& a, const Candidate& b) { return a.lo < b.lo; });
  // Split only at real rests: long enough, and deep enough below the threshold (hysteresis).
  std::vector<Candidate> out;
  for (const Candidate& c : found) {
    if (!out.empty()) {
      Candidate& last = out.back();
      const double rest = c.onset_t - last.offset_t;
      double dip = std::numeric_limits<double>::infinity();
      for (Eigen::Index i = last.hi; i <= c.lo; ++i) dip = std::min(dip, s(i));
      const double deep = (1 - o.hysteresis) * o.threshold * std::max(last.peak_speed, c.peak_speed);
      if (rest < o.min_rest || dip > deep) {
        last.hi = c.hi;
        last.offset_t = c.offset_t;
        last.truncated = last.truncated || c.truncated;
        if (c.peak_speed > last.peak_speed) {
          last.peak_speed = c.peak_speed;
          last.peak = c.peak;
        }
        ++merged;
        continue;
      }
    }
    out.push_back(c);
  }
  return out;
}

}  // namespace

double macc_onset(const Kinematics& k, Eigen::Index peak, double max_deviation) {
  detail::check_kinematics("macc_onset", "k", k, 1);
  if (peak < 0 || peak >= k.t.size()) {
    throw InputError("macc_onset: peak_index = " + std::to_string(peak) + " is outside the " +
                     std::to_string(k.t.size()) + " samples of k");
  }
  const Eigen::VectorXd& t = k.t;
  const Eigen::VectorXd v_peak = k.value[1].row(peak).transpose();
  const double norm = v_peak.norm();
  if (!(norm > 0)) return t(peak);
  const Eigen::VectorXd u = v_peak / norm;
  const double cos_bound = std::cos(max_deviation);
  auto along = [&](Eigen::Index i) { return k.value[2].row(i).dot(u); };
  // "No longer negative" with a tolerance of 2% of the largest acceleration on the way up
  // (from the peak back to 5% of its speed): near the peak the acceleration passes through
  // zero and the smoother's noise may flip its sign for a sample.
  double largest = 0;
  for (Eigen::Index i = peak; i > 0 && k.value[1].row(i).norm() >= 0.05 * norm; --i) largest = std::max(largest, along(i));
  const double tolerance = 0.02 * largest;
  Eigen::Index i = peak;
  while (i > 0) {
    const auto v = k.value[1].row(i - 1);
    const double speed = v.norm();
    const bool direction_ok = speed > 0 && v.dot(u.transpose()) > cos_bound * speed;
    if (!direction_ok || along(i - 1) < -tolerance) break;
    --i;
  }
  if (i > 0 && along(i - 1) < -tolerance && along(i) >= 0) {
    // Zero crossing of the acceleration along the movement between samples i−1 and i.
    const double a0 = along(i - 1), a1 = along(i);
    return t(i - 1) + (a1 > a0 ? -a0 / (a1 - a0) : 1.0) * (t(i) - t(i - 1));
  }
  return t(i);
}

SegmentationResult segment(const Kinematics& k, const SegmentOptions& o,
                           const std::vector<std::pair<double, double>>& holds) {
  o.validate();
  if (o.method == "pen") {
    throw OptionError("method = 'pen': segmentation_for_trial() turns it into the trial's pen-down windows; segment() "
                      "takes them as method windows");
  }
  if (o.method == "events") throw OptionError("method events: segmentation_for_trial turns the trial's events into windows");
  detail::check_kinematics("segment", "k", k, 1);
  const Eigen::Index n = k.t.size();
  if (n < 2) throw InputError("segmentation needs at least 2 samples, got " + std::to_string(n));
  const Eigen::VectorXd speed = k.value[1].rowwise().norm();
  // Runs of samples with a trajectory (the smoother leaves NaN where the data support none):
  // no movement spans the stretch between two runs.
  std::vector<std::pair<Eigen::Index, Eigen::Index>> runs;
  for (Eigen::Index i = 0; i < n; ++i) {
    const bool supported = std::isfinite(speed(i)) && k.value[0].row(i).allFinite();
    if (!supported) continue;
    if (runs.empty() || runs.back().second != i - 1) runs.emplace_back(i, i);
    runs.back().second = i;
  }
  SegmentationResult result;
  result.rejected_unsupported = o.unpaired_events;
  if (runs.empty()) return result;
  if (o.method == "trial") {
    const double start = std::isnan(o.window_start) ? k.t(0) : o.window_start;
    const double stop = std::isnan(o.window_stop) ? k.t(n - 1) : o.window_stop;
    if (!(start < k.t(n - 1) && stop > k.t(0) && start < stop)) {
      throw InputError("trial window [" + format_number(start) + ", " + format_number(stop) +
                       "] s lies outside the recording [" + format_number(k.t(0)) + ", " + format_number(k.t(n - 1)) +
                       "] s");
    }
    // The window within the run it overlaps most.
    double best = -1, a = 0, b = 0;
    for (const auto& [first, last] : runs) {
      const double lo = std::max(start, k.t(first)), hi = std::min(stop, k.t(last));
      if (hi - lo > best) best = hi - lo, a = lo, b = hi;
    }
    if (!(best > 0)) {
      throw InputError("trial window [" + format_number(start) + ", " + format_number(stop) +
                       "] s holds no stretch the data support");
    }
    result.movements.push_back(describe(k, speed, a, b, a > start || b < stop, "trial"));
    return result;
  }
  if (o.method == "windows") {
    result.rejected_short = o.single_sample_strokes;
    std::vector<std::pair<double, double>> windows = o.windows;
    std::sort(windows.begin(), windows.end());
    for (const auto& [start, stop] : windows) {
      double best = 0, a = 0, b = 0;
      for (const auto& [first, last] : runs) {
        const double lo = std::max(start, k.t(first)), hi = std::min(stop, k.t(last));
        if (hi - lo > best) best = hi - lo, a = lo, b = hi;
      }
      if (!(best > 0)) {
        ++result.rejected_unsupported;
        continue;
      }
      Movement m = describe(k, speed, a, b, a > start || b < stop, o.windows_label);
      m.index = static_cast<int>(result.movements.size());
      result.movements.push_back(std::move(m));
    }
    return result;
  }
  for (const auto& [first, last] : runs) {
    if (last == first) continue;
    const std::vector<Candidate> candidates = speed_candidates(k, speed, o, first, last, result.merged);
    double previous_offset = k.t(first);
    for (const Candidate& c : candidates) {
      Movement m;
      if (o.method == "macc") {
        // The rule's onset may precede the threshold crossing, but not the previous movement
        // (nor the run's start).
        const double onset = std::max(macc_onset(k, c.peak, o.max_deviation), previous_offset);
        const double peak_t = k.t(c.peak);
        double offset = onset + 2 * (peak_t - onset);  // paper 001 §4.2: T = 2 (t_peak − onset)
        bool truncated = c.truncated && c.lo == first;
        if (offset > k.t(last)) {
          offset = k.t(last);
          truncated = true;
        }
        m = describe(k, speed, onset, offset, truncated, "macc");
      } else {
        m = describe(k, speed, c.onset_t, c.offset_t, c.truncated, "speed");
      }
      // An event-driven device reported no change during a hold: the movement starts at its
      // end, and one that ends inside it is the smoother's spread of a later change.
      bool held = false;
      for (const auto& [from, to] : holds) {
        if (!(m.onset_t >= from && m.onset_t < to)) continue;
        if (to < m.offset_t) m = describe(k, speed, to, m.offset_t, m.truncated && m.onset_t > from, m.method);
        else held = true;
      }
      if (held) {
        ++result.rejected_held;
        continue;
      }
      previous_offset = std::max(previous_offset, m.offset_t);
      if (m.duration() < o.min_duration) {
        ++result.rejected_short;
        continue;
      }
      if (m.path_length < o.min_amplitude) {
        ++result.rejected_small;
        continue;
      }
      m.index = static_cast<int>(result.movements.size());
      result.movements.push_back(m);
    }
  }
  return result;
}

Table movements_table(const std::vector<Movement>& movements) {
  using M = Movement;
  Table t;
  t.add_column("index", movements, [](const M& m) { return m.index; });
  t.add_column("onset_t", movements, [](const M& m) { return m.onset_t; });
  t.add_column("offset_t", movements, [](const M& m) { return m.offset_t; });
  t.add_column("peak_speed_t", movements, [](const M& m) { return m.peak_speed_t; });
  t.add_column("peak_speed", movements, [](const M& m) { return m.peak_speed; });
  t.add_column("amplitude", movements, [](const M& m) { return m.amplitude; });
  t.add_column("path_length", movements, [](const M& m) { return m.path_length; });
  t.add_column("duration", movements, [](const M& m) { return m.duration(); });
  t.add_column("method", movements, [](const M& m) { return m.method; });
  t.add_column("truncated", movements, [](const M& m) { return m.truncated; });
  return t;
}

namespace {

// Method events → windows. In time order (stable), an event_start opens a window and the next
// event_end after it closes it; a start while one is open replaces it, and that start, an end
// with none open and a start left open are unpaired. With event_start = event_end (foot strike
// to foot strike), each event closes the open window and opens the next.
void event_windows(SegmentOptions& o, const Trial& trial) {
  std::vector<Event> events = trial.events;
  std::stable_sort(events.begin(), events.end(), [](const Event& a, const Event& b) { return a.t < b.t; });
  const bool same = o.event_start == o.event_end;
  bool is_open = false;
  double open = 0.0;  // s, the open window's start
  int unpaired = 0;
  for (const Event& e : events) {
    const bool is_start = e.label == o.event_start, is_end = e.label == o.event_end;
    if (is_end && is_open && e.t > open) {
      o.windows.emplace_back(open, e.t);
      is_open = false;
    } else if (is_end && !same) {
      ++unpaired;
    }
    if (is_start) {
      if (is_open) ++unpaired;
      is_open = true;
      open = e.t;
    }
  }
  if (is_open && !same) ++unpaired;
  if (o.windows.empty()) {
    std::vector<std::string> labels;
    for (const Event& e : events) {
      if (std::find(labels.begin(), labels.end(), e.label) == labels.end()) labels.push_back(e.label);
    }
    std::string have;
    for (const auto& l : labels) have += (have.empty() ? "'" : ", '") + l + "'";
    throw InputError(trial.label() + ": no event '" + o.event_start + "' followed by an event '" + o.event_end +
                     "'; its events are " + (have.empty() ? std::string("none") : have));
  }
  o.method = "windows";
  o.windows_label = "events";
  o.unpaired_events = unpaired;
}

}  // namespace

SegmentOptions segmentation_for_trial(SegmentOptions o, const Trial& trial) {
  if (const auto metres = metres_per_unit(trial.unit)) {
    o.min_peak_speed /= *metres;
    o.min_amplitude /= *metres;
  }
  auto window = [&](const char* key) {
    const auto it = trial.metadata.find(key);
    if (it == trial.metadata.end()) return std::numeric_limits<double>::quiet_NaN();
    if (const double* v = std::get_if<double>(&it->second)) return *v;
    throw InputError(trial.label() + ": metadata " + key + " = '" + std::get<std::string>(it->second) +
                     "' is not a number of seconds");
  };
  if (o.method == "trial") {
    o.window_start = window("start_t");
    o.window_stop = window("stop_t");
  }
  if (o.method == "pen") {
    o.validate();  // names the other fields' rules before the trial's
    const Channel* pen = trial.channel("pen_status");
    if (!pen) {
      std::string names;
      for (const Channel& c : trial.channels) names += (names.empty() ? "" : ", ") + c.name;
      throw InputError(trial.label() + ": segment method pen needs a pen_status channel (an SVC recording); the trial has " +
                       (names.empty() ? std::string("no channels") : "channels " + names));
    }
    const Eigen::VectorXd& t = pen->t.size() > 0 ? pen->t : trial.t;
    if (t.size() != pen->values.size()) {
      throw InputError(trial.label() + ": channel pen_status has " + std::to_string(pen->values.size()) + " values for " +
                       std::to_string(t.size()) + " times");
    }
    o.windows.clear();
    o.single_sample_strokes = 0;
    for (Eigen::Index i = 0; i < t.size();) {
      if (!(pen->values(i) > 0)) {
        ++i;
        continue;
      }
      Eigen::Index last = i;
      while (last + 1 < t.size() && pen->values(last + 1) > 0) ++last;
      if (last > i) o.windows.emplace_back(t(i), t(last));
      else ++o.single_sample_strokes;
      i = last + 1;
    }
    o.method = "windows";
    o.windows_label = "pen";
  }
  if (o.method == "events") event_windows(o, trial);
  o.validate();
  return o;
}

std::string default_segment_method(const Trial& trial) { return trial.channel("pen_status") ? "pen" : "speed"; }

std::vector<Movement> movements_from_table(const Table& table) {
  const auto index = table.numbers("index"), onset = table.numbers("onset_t"), offset = table.numbers("offset_t"),
             peak_t = table.numbers("peak_speed_t"), peak = table.numbers("peak_speed"),
             amplitude = table.numbers("amplitude"), path = table.numbers("path_length");
  const auto& method = table.strings("method");
  const std::vector<double> truncated = table.has("truncated") ? table.numbers("truncated") : std::vector<double>(index.size());
  std::vector<Movement> out;
  for (size_t i = 0; i < index.size(); ++i) {
    out.push_back({static_cast<int>(index[i]), onset[i], offset[i], peak_t[i], peak[i], amplitude[i], path[i], method[i],
                   truncated[i] != 0});
  }
  return out;
}

}  // namespace motionkit
