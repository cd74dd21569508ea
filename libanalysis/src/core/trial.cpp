#include "motionkit/core/trial.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "motionkit/core/error.hpp"

namespace motionkit {

Eigen::Index Trial::gap_samples() const {
  Eigen::Index gaps = 0;
  for (Eigen::Index i = 0; i < positions.rows(); ++i) {
    if (positions.row(i).array().isNaN().any()) ++gaps;
  }
  return gaps;
}

Eigen::Index Trial::invalid_samples() const {
  return static_cast<Eigen::Index>(std::count_if(invalid.begin(), invalid.end(), [](std::uint8_t v) { return v != 0; }));
}

double Trial::duration() const { return t.size() < 2 ? 0.0 : t(t.size() - 1) - t(0); }

std::string Trial::label() const { return subject + "/" + id; }

const Channel* Trial::channel(const std::string& name) const {
  for (const Channel& c : channels) {
    if (c.name == name) return &c;
  }
  return nullptr;
}

Trial Trial::description() const {
  Trial d;
  d.subject = subject;
  d.id = id;
  d.unit = unit;
  d.metadata = metadata;
  d.events = events;
  d.source_file = source_file;
  d.source_columns = source_columns;
  return d;
}

void Trial::validate() const {
  auto fail = [&](const std::string& rule) {
    std::string where = source_file.empty() ? std::string() : source_file + ": ";
    throw InputError(where + "trial '" + id + "' of subject '" + subject + "': " + rule);
  };
  if (subject.empty()) fail("subject id is empty");
  if (id.empty()) fail("trial id is empty");
  if (t.size() == 0) fail("no samples");
  if (positions.rows() != t.size()) {
    fail("has " + std::to_string(t.size()) + " times but " + std::to_string(positions.rows()) +
         " position rows");
  }
  if (!invalid.empty() && static_cast<Eigen::Index>(invalid.size()) != t.size()) {
    fail("has " + std::to_string(t.size()) + " times but " + std::to_string(invalid.size()) + " validity flags");
  }
  if (positions.cols() < 1 || positions.cols() > 3) {
    fail("positions have " + std::to_string(positions.cols()) + " coordinates; must be 1, 2 or 3");
  }
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const std::string broken = check_time(i, t(i), i > 0 ? t(i - 1) : 0.0);
    if (!broken.empty()) fail(broken);
  }
  for (Eigen::Index i = 0; i < positions.rows(); ++i) {
    for (Eigen::Index j = 0; j < positions.cols(); ++j) {
      if (std::isinf(positions(i, j))) {
        fail("position at sample " + std::to_string(i) + " is infinite; positions must be "
             "finite or NaN (gap)");
      }
    }
  }
  for (size_t c = 0; c < channels.size(); ++c) {
    const Channel& ch = channels[c];
    const std::string name = "channel '" + ch.name + "'";
    if (ch.name.empty()) fail("channel " + std::to_string(c) + " has an empty name");
    for (size_t o = 0; o < c; ++o) {
      if (channels[o].name == ch.name) fail(name + " appears twice; channel names must be unique");
    }
    for (size_t k = 0; k < ch.type.size(); ++k) {
      const unsigned char c = static_cast<unsigned char>(ch.type[k]);
      if (!(c < 128 && (std::isalnum(c) || c == '_'))) {
        fail(name + ": its type has character " + std::to_string(k + 1) + " other than an ASCII letter, digit or '_' (types are e.g. VEL, MISC)");
      }
    }
    const Eigen::Index times = ch.t.size() > 0 ? ch.t.size() : t.size();
    if (ch.values.size() != times) {
      fail(name + " has " + std::to_string(ch.values.size()) + " values for " + std::to_string(times) +
           (ch.t.size() > 0 ? " of its own times" : " sample times"));
    }
    for (Eigen::Index i = 0; i < ch.t.size(); ++i) {
      const std::string broken = check_time(i, ch.t(i), i > 0 ? ch.t(i - 1) : 0.0);
      if (!broken.empty()) fail(name + ": " + broken);
    }
    for (Eigen::Index i = 0; i < ch.values.size(); ++i) {
      if (std::isinf(ch.values(i))) fail(name + ": value at sample " + std::to_string(i) + " is infinite; values must be finite or NaN");
    }
  }
  for (size_t e = 0; e < events.size(); ++e) {
    const Event& ev = events[e];
    const std::string name = "event " + std::to_string(e) + " ('" + ev.label + "')";
    if (ev.label.empty()) fail("event " + std::to_string(e) + " has an empty label");
    if (!std::isfinite(ev.t) || std::abs(ev.t) > kMaxTime) fail(name + ": time " + format_number(ev.t) + " s is not a finite time within ±" + format_number(kMaxTime) + " s");
    if (!(ev.duration >= 0) || !std::isfinite(ev.duration)) fail(name + ": duration " + format_number(ev.duration) + " s; must be finite and ≥ 0");
  }
}

std::string check_time(Eigen::Index i, double t, double previous) {
  const std::string at = " at sample " + std::to_string(i);
  if (!std::isfinite(t)) return "time" + at + " is " + format_number(t) + "; times must be finite";
  if (std::abs(t) > kMaxTime) {
    return "time " + format_number(t) + " s" + at + " is beyond ±" + format_number(kMaxTime) +
           " s; times must be within it (is the time unit right?)";
  }
  if (i == 0) return {};
  if (!(t > previous)) {
    return "time " + format_number(t) + " s" + at + " does not increase (previous " + format_number(previous) +
           " s); times must be strictly increasing";
  }
  if (t - previous < kMinTimeStep) {
    return "time " + format_number(t) + " s" + at + " is " + format_number(t - previous) + " s after the previous (" +
           format_number(previous) + " s); time steps must be at least " + format_number(kMinTimeStep) +
           " s (a sample rate of at most 1 GHz; is the time unit right?)";
  }
  return {};
}

SamplingSummary sampling_summary(const Eigen::VectorXd& t) {
  SamplingSummary s;
  if (t.size() < 2) return s;
  std::vector<double> steps(static_cast<size_t>(t.size() - 1));
  for (Eigen::Index i = 1; i < t.size(); ++i) steps[static_cast<size_t>(i - 1)] = t(i) - t(i - 1);
  auto [lo, hi] = std::minmax_element(steps.begin(), steps.end());
  s.max_hz = 1.0 / *lo;
  s.min_hz = 1.0 / *hi;
  size_t n = steps.size();
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(n / 2), steps.end());
  double median_step = steps[n / 2];
  if (n % 2 == 0) {
    double below = *std::max_element(steps.begin(), steps.begin() + static_cast<long>(n / 2));
    median_step = 0.5 * (median_step + below);
  }
  s.median_hz = 1.0 / median_step;
  return s;
}

std::string to_string(const MetaValue& value) {
  if (const double* d = std::get_if<double>(&value)) return format_number(*d);
  return std::get<std::string>(value);
}

}  // namespace motionkit
