#include "motionkit/regeneration/benchmark.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {

const std::vector<std::string> kScenarios = {"none", "push", "target", "generalization", "continuous"};
const std::vector<std::string> kMethods = {"rtjamg", "replay", "minjerk-replan"};

// splitmix64: portable, so draws are the same on every platform.
struct Draws {
  uint64_t state;
  uint64_t next() {
    uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(next() >> 11) * 0x1.0p-53; }
  Eigen::VectorXd direction(Eigen::Index d) {
    Eigen::VectorXd v(d);
    do {
      for (Eigen::Index i = 0; i < d; ++i) {
        const double u1 = uniform(1e-300, 1.0), u2 = uniform(0.0, 1.0);
        v[i] = std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
      }
    } while (v.norm() < 1e-6);
    return v.normalized();
  }
};

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

struct Perturbation {
  double magnitude = 0.0;             // unit
  Eigen::VectorXd push, start_offset, target, disturbance;
  double push_t = std::numeric_limits<double>::infinity();
  double ramp_t0 = 0.0, ramp_T = 1.0;  // target ramp
  double w_t0 = 0.0, w_t1 = 0.0;       // disturbance window
  double ramp(double t) const {       // minimum-jerk 0 → 1
    const double s = std::clamp((t - ramp_t0) / ramp_T, 0.0, 1.0);
    return s * s * s * (10 - 15 * s + 6 * s * s);
  }
  double ramp_rate(double t) const {
    const double s = (t - ramp_t0) / ramp_T;
    if (s <= 0 || s >= 1) return 0.0;
    return 30 * s * s * (1 - s) * (1 - s) / ramp_T;
  }
};

Perturbation draw(const std::string& scenario, Draws& rng, Eigen::Index d, double extent, double T, double fraction) {
  Perturbation p;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d);
  p.push = p.start_offset = p.target = p.disturbance = zero;
  if (scenario == "none") return p;
  p.magnitude = fraction * extent;
  const Eigen::VectorXd dir = rng.direction(d);
  if (scenario == "push") {
    p.push_t = rng.uniform(0.2, 0.6) * T;
    p.push = p.magnitude * dir;
  } else if (scenario == "target") {
    p.ramp_t0 = rng.uniform(0.2, 0.5) * T;
    p.ramp_T = 0.3 * T;
    p.target = p.magnitude * dir;
  } else if (scenario == "generalization") {
    p.start_offset = p.magnitude * dir;
  } else {  // continuous
    p.w_t0 = rng.uniform(0.2, 0.5) * T;
    p.w_t1 = p.w_t0 + 0.2 * T;
    p.disturbance = p.magnitude / (p.w_t1 - p.w_t0) * dir;
  }
  return p;
}

Eigen::VectorXd interpolate(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double at) {
  if (at <= t[0]) return y.row(0).transpose();
  if (at >= t[t.size() - 1]) return y.row(y.rows() - 1).transpose();
  const Eigen::Index i = std::upper_bound(t.data(), t.data() + t.size(), at) - t.data() - 1;
  const double f = (at - t[i]) / (t[i + 1] - t[i]);
  return ((1 - f) * y.row(i) + f * y.row(i + 1)).transpose();
}

BenchmarkRun simulate(const std::string& method, const Perturbation& p, Rtjamg& rt, const Eigen::VectorXd& t,
                      const Eigen::MatrixXd& demo, double extent) {
  const RtjamgOptions& o = rt.options();
  const double dt = 1.0 / o.rate_hz, T = rt.duration(), W = o.window;
  const Eigen::Index d = demo.cols();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d);
  const long steps = static_cast<long>(std::ceil((T + W) / dt));
  const Eigen::VectorXd end = rt.template_state(T).position;
  Eigen::VectorXd x = demo.row(0).transpose() + p.start_offset, v = zero;
  Eigen::VectorXd plan_velocity = zero, plan_acceleration = zero;  // minjerk-replan's own state
  bool pushed = false;
  std::vector<Eigen::VectorXd> commands;
  double spatial = 0, speed = 0;
  long counted = 0;
  for (long k = 0; k <= steps; ++k) {
    const double now = static_cast<double>(k) * dt;
    if (!pushed && now >= p.push_t) {
      x += p.push;
      pushed = true;
    }
    const Eigen::VectorXd shift = p.target * p.ramp(now);
    Eigen::VectorXd u;
    if (method == "rtjamg") {
      u = rt.command(now, x, v, shift);
    } else if (method == "replay") {
      u = rt.template_state(now).velocity;
    } else {
      const double left = std::max(T - now, 2 * dt);
      const EndState from{x, plan_velocity, plan_acceleration}, to{end + shift, zero, zero};
      const EndState next = quintic_between(from, to, left).state(dt);
      u = (next.position - x) / dt;
      plan_velocity = next.velocity;
      plan_acceleration = next.acceleration;
    }
    const Eigen::VectorXd w = now >= p.w_t0 && now < p.w_t1 ? p.disturbance : zero;
    if (now <= T + 1e-12) {
      const Eigen::VectorXd want = interpolate(t, demo, t[0] + now) + shift;
      const Eigen::VectorXd want_v = rt.template_state(now).velocity + p.target * p.ramp_rate(now);
      spatial += (x - want).norm();
      speed += std::abs((u + w).norm() - want_v.norm());
      ++counted;
    }
    commands.push_back(u);
    v = u;  // the integrator's own velocity is the command; w moves the position only
    if (k < steps) x += dt * (u + w);
  }
  BenchmarkRun r;
  r.method = method;
  r.extent = extent;
  r.perturbation = p.magnitude;
  r.spatial_error = spatial / static_cast<double>(counted);
  r.speed_error = speed / static_cast<double>(counted);
  double sum = 0, peak = 0;
  for (size_t k = 1; k + 1 < commands.size(); ++k) {
    const double j = (commands[k + 1] - 2 * commands[k] + commands[k - 1]).norm() / (dt * dt);
    sum += j;
    peak = std::max(peak, j);
  }
  r.mean_jerk = commands.size() > 2 ? sum / static_cast<double>(commands.size() - 2) : 0.0;
  r.max_jerk = peak;
  r.final_error = (x - (demo.row(demo.rows() - 1).transpose() + p.target)).norm();
  return r;
}

}  // namespace

void BenchmarkOptions::validate() const {
  if (scenarios.empty()) throw OptionError("scenarios: give at least one of none, push, target, generalization, continuous");
  for (const auto& s : scenarios) {
    if (std::find(kScenarios.begin(), kScenarios.end(), s) == kScenarios.end()) {
      throw OptionError("scenarios = '" + s + "': must be none, push, target, generalization or continuous");
    }
  }
  if (draws < 1) throw OptionError("draws = " + std::to_string(draws) + ": must be at least 1");
  if (!(magnitude > 0) || !std::isfinite(magnitude)) {
    throw OptionError("magnitude = " + format_number(magnitude) + ": must be > 0");
  }
  rtjamg.validate();
}

std::vector<BenchmarkRun> benchmark_demonstration(const Eigen::VectorXd& t, const Eigen::MatrixXd& demonstration,
                                                  size_t demonstration_index, const BenchmarkOptions& options) {
  options.validate();
  Rtjamg rt(t, demonstration, options.rtjamg);
  const Eigen::VectorXd lo = demonstration.colwise().minCoeff(), hi = demonstration.colwise().maxCoeff();
  const double extent = (hi - lo).norm();
  std::vector<BenchmarkRun> runs;
  for (const auto& scenario : options.scenarios) {
    const int draws = scenario == "none" ? 1 : options.draws;
    for (int k = 0; k < draws; ++k) {
      Draws rng{options.seed ^ (fnv1a(scenario) + 0x9E3779B97F4A7C15ull * (demonstration_index + 1) +
                                 0xD1B54A32D192ED03ull * static_cast<uint64_t>(k + 1))};
      const Perturbation p = draw(scenario, rng, demonstration.cols(), extent, rt.duration(), options.magnitude);
      for (const auto& method : kMethods) {
        BenchmarkRun r = simulate(method, p, rt, t, demonstration, extent);
        r.scenario = scenario;
        r.draw = k;
        runs.push_back(r);
      }
    }
  }
  return runs;
}

Table benchmark_table(const std::vector<BenchmarkRun>& runs) {
  using R = BenchmarkRun;
  Table t;
  t.add_column("method", runs, [](const R& r) { return r.method; });
  t.add_column("draw", runs, [](const R& r) { return static_cast<int64_t>(r.draw); });
  t.add_column("extent", runs, [](const R& r) { return r.extent; });
  t.add_column("perturbation", runs, [](const R& r) { return r.perturbation; });
  t.add_column("spatial_error", runs, [](const R& r) { return r.spatial_error; });
  t.add_column("speed_error", runs, [](const R& r) { return r.speed_error; });
  t.add_column("mean_jerk", runs, [](const R& r) { return r.mean_jerk; });
  t.add_column("max_jerk", runs, [](const R& r) { return r.max_jerk; });
  t.add_column("final_error", runs, [](const R& r) { return r.final_error; });
  return t;
}

}  // namespace motionkit
