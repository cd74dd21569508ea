#include "motionkit/regeneration/benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <tuple>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/parallel.hpp"
#include "motionkit/core/statistics.hpp"
#include "motionkit/generators/generator.hpp"

namespace motionkit {

namespace {

const std::vector<std::string> kScenarios = {"none", "push", "target", "generalization", "continuous"};
const std::vector<std::string> kMethods = {"rtjamg", "tpgmm", "promp", "clfdm", "dmp", "replay", "minjerk-replan"};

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

// RTJAMG as a generator: the target is the template's end shifted.
class RtjamgGenerator final : public MovementGenerator {
 public:
  explicit RtjamgGenerator(const Rtjamg& rt) : rt_(rt), end_(rt.template_state(rt.duration()).position) {}
  void reset(const Eigen::VectorXd&, const Eigen::VectorXd&, double, double) override {}
  Eigen::VectorXd command(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& v, const Eigen::VectorXd& target) override {
    return rt_.command(t, x, v, target - end_);
  }

 private:
  Rtjamg rt_;
  Eigen::VectorXd end_;
};

class ReplayGenerator final : public MovementGenerator {
 public:
  explicit ReplayGenerator(const Rtjamg& rt) : rt_(rt) {}
  void reset(const Eigen::VectorXd&, const Eigen::VectorXd&, double, double) override {}
  Eigen::VectorXd command(double t, const Eigen::VectorXd&, const Eigen::VectorXd&, const Eigen::VectorXd&) override {
    return rt_.template_state(t).velocity;
  }

 private:
  const Rtjamg& rt_;
};

class MinjerkReplanGenerator final : public MovementGenerator {
 public:
  void reset(const Eigen::VectorXd& start, const Eigen::VectorXd&, double duration, double step) override {
    duration_ = duration;
    step_ = step;
    velocity_ = acceleration_ = Eigen::VectorXd::Zero(start.size());
  }
  Eigen::VectorXd command(double t, const Eigen::VectorXd& x, const Eigen::VectorXd&, const Eigen::VectorXd& target) override {
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(x.size());
    const double left = std::max(duration_ - t, 2 * step_);
    const EndState next = quintic_between({x, velocity_, acceleration_}, {target, zero, zero}, left).state(step_);
    velocity_ = next.velocity;
    acceleration_ = next.acceleration;
    return (next.position - x) / step_;
  }

 private:
  double duration_ = 1.0, step_ = 0.01;
  Eigen::VectorXd velocity_, acceleration_;
};

// The learned models of one shape.
struct Models {
  std::optional<PrompModel> promp;
  std::optional<TpgmmModel> tpgmm;
  std::optional<ClfdmModel> clfdm;
  std::optional<DmpModel> dmp;
};

std::unique_ptr<MovementGenerator> make_generator(const std::string& method, const Rtjamg& rt, const Models& models) {
  if (method == "rtjamg") return std::make_unique<RtjamgGenerator>(rt);
  if (method == "replay") return std::make_unique<ReplayGenerator>(rt);
  if (method == "minjerk-replan") return std::make_unique<MinjerkReplanGenerator>();
  if (method == "promp") return std::make_unique<PrompGenerator>(*models.promp);
  if (method == "tpgmm") return std::make_unique<TpgmmGenerator>(*models.tpgmm);
  if (method == "clfdm") return std::make_unique<ClfdmGenerator>(*models.clfdm);
  return std::make_unique<DmpGenerator>(*models.dmp);
}

BenchmarkRun simulate(MovementGenerator& generator, const Perturbation& p, const Rtjamg& rt, const Eigen::VectorXd& t,
                      const Eigen::MatrixXd& demo, double extent) {
  const RtjamgOptions& o = rt.options();
  const double dt = 1.0 / o.rate_hz, T = rt.duration(), W = o.window;
  const Eigen::Index d = demo.cols();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(d);
  const long steps = static_cast<long>(std::ceil((T + W) / dt));
  const Eigen::VectorXd end = rt.template_state(T).position;
  Eigen::VectorXd x = demo.row(0).transpose() + p.start_offset, v = zero;
  generator.reset(x, end, T, dt);
  bool pushed = false;
  std::vector<Eigen::VectorXd> commands;
  double spatial = 0, speed = 0, seconds = 0, longest = 0;
  long counted = 0;
  for (long k = 0; k <= steps; ++k) {
    const double now = static_cast<double>(k) * dt;
    if (!pushed && now >= p.push_t) {
      x += p.push;
      pushed = true;
    }
    const Eigen::VectorXd shift = p.target * p.ramp(now);
    const auto before = std::chrono::steady_clock::now();
    const Eigen::VectorXd u = generator.command(now, x, v, end + shift);
    const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    seconds += took;
    longest = std::max(longest, took);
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
  r.steps = static_cast<long>(commands.size());
  r.step_seconds = seconds;
  r.max_step_seconds = longest;
  return r;
}

// The template at the demonstration's samples: what the learners learn from.
DemoTrajectory template_samples(const Rtjamg& rt, const Eigen::VectorXd& t) {
  DemoTrajectory d;
  d.t = t.array() - t[0];
  const Eigen::Index n = t.size(), dims = rt.dims();
  d.position.resize(n, dims);
  d.velocity.resize(n, dims);
  d.acceleration.resize(n, dims);
  for (Eigen::Index j = 0; j < n; ++j) {
    const EndState s = rt.template_state(d.t[j]);
    d.position.row(j) = s.position.transpose();
    d.velocity.row(j) = s.velocity.transpose();
    d.acceleration.row(j) = s.acceleration.transpose();
  }
  return d;
}

}  // namespace

std::string benchmark_method(const std::string& name) {
  if (name == "minjerk") return "minjerk-replan";
  if (std::find(kMethods.begin(), kMethods.end(), name) == kMethods.end()) {
    throw OptionError("methods = '" + name + "': must be rtjamg, tpgmm, promp, clfdm, dmp, replay or minjerk-replan (minjerk)");
  }
  return name;
}

void BenchmarkOptions::validate() const {
  if (scenarios.empty()) throw OptionError("scenarios: give at least one of none, push, target, generalization, continuous");
  for (const auto& s : scenarios) {
    if (std::find(kScenarios.begin(), kScenarios.end(), s) == kScenarios.end()) {
      throw OptionError("scenarios = '" + s + "': must be none, push, target, generalization or continuous");
    }
  }
  if (methods.empty()) throw OptionError("methods: give at least one of rtjamg, tpgmm, promp, clfdm, dmp, replay, minjerk-replan");
  std::set<std::string> seen;
  for (const auto& m : methods) {
    if (!seen.insert(benchmark_method(m)).second) throw OptionError("methods = '" + m + "': listed twice");
  }
  if (draws < 1) throw OptionError("draws = " + std::to_string(draws) + ": must be at least 1");
  if (!(magnitude > 0) || !std::isfinite(magnitude)) {
    throw OptionError("magnitude = " + format_number(magnitude) + ": must be > 0");
  }
  rtjamg.validate();
  promp.validate();
  tpgmm.validate();
  clfdm.validate();
  dmp.validate();
}

std::vector<BenchmarkRun> benchmark_shape(const std::vector<BenchmarkDemonstration>& demonstrations, size_t shape_index,
                                          const BenchmarkOptions& options, unsigned threads) {
  options.validate();
  if (demonstrations.empty()) throw InputError("benchmark: a shape without demonstrations");
  for (size_t i = 0; i < demonstrations.size(); ++i) {
    const std::string name = "demonstrations[" + std::to_string(i) + "]";
    detail::check_rows("benchmark", name + ".t", demonstrations[i].t.size(), name + ".positions",
                       demonstrations[i].positions.rows());
    detail::check_coordinates("benchmark", name + ".positions", demonstrations[i].positions.cols(), 1, 3);
  }
  std::vector<std::string> methods;
  for (const auto& m : options.methods) methods.push_back(benchmark_method(m));
  const size_t n = demonstrations.size();
  // Each demonstration's template (RTJAMG's offline stage), then the learners on all of them.
  std::vector<std::optional<Rtjamg>> templates(n);
  parallel_for(n, threads, [&](size_t i) {
    templates[i].emplace(demonstrations[i].t, demonstrations[i].positions, options.rtjamg);
  });
  std::vector<DemoTrajectory> learn;
  for (size_t i = 0; i < n; ++i) learn.push_back(template_samples(*templates[i], demonstrations[i].t));
  Models models;
  const std::vector<std::string> learned = {"promp", "tpgmm", "clfdm", "dmp"};
  parallel_for(learned.size(), threads, [&](size_t k) {
    const std::string& m = learned[k];
    if (std::find(methods.begin(), methods.end(), m) == methods.end()) return;
    if (m == "promp") models.promp = learn_promp(learn, options.promp);
    if (m == "tpgmm") models.tpgmm = learn_tpgmm(learn, options.tpgmm);
    if (m == "clfdm") models.clfdm = learn_clfdm(learn, options.clfdm);
    if (m == "dmp") models.dmp = learn_dmp(learn, options.dmp);
  });
  std::vector<double> extents(n);
  for (size_t i = 0; i < n; ++i) {
    const Eigen::MatrixXd& y = demonstrations[i].positions;
    extents[i] = (y.colwise().maxCoeff() - y.colwise().minCoeff()).norm();
  }
  // One task per scenario and demonstration: its generators, reset for each draw.
  struct Task {
    std::string scenario;
    size_t demonstration;
  };
  std::vector<Task> tasks;
  for (const auto& scenario : options.scenarios) {
    for (size_t i = 0; i < n; ++i) tasks.push_back({scenario, i});
  }
  std::vector<std::vector<BenchmarkRun>> out(tasks.size());
  parallel_for(tasks.size(), threads, [&](size_t j) {
    const Task& task = tasks[j];
    const size_t i = task.demonstration;
    const Rtjamg& rt = *templates[i];
    std::vector<std::unique_ptr<MovementGenerator>> generators;
    for (const auto& method : methods) generators.push_back(make_generator(method, rt, models));
    const int draws = task.scenario == "none" ? 1 : options.draws;
    for (int k = 0; k < draws; ++k) {
      // Seeded by shape, scenario and draw: the same numbers for every demonstration of the shape.
      Draws rng{options.seed ^ (fnv1a(task.scenario) + 0x9E3779B97F4A7C15ull * (shape_index + 1) +
                                0xD1B54A32D192ED03ull * static_cast<uint64_t>(k + 1))};
      const Perturbation p =
          draw(task.scenario, rng, demonstrations[i].positions.cols(), extents[i], rt.duration(), options.magnitude);
      for (size_t m = 0; m < methods.size(); ++m) {
        BenchmarkRun r = simulate(*generators[m], p, rt, demonstrations[i].t, demonstrations[i].positions, extents[i]);
        r.scenario = task.scenario;
        r.method = methods[m];
        r.demonstration = static_cast<int>(i);
        r.draw = k;
        out[j].push_back(std::move(r));
      }
    }
  });
  std::vector<BenchmarkRun> runs;
  for (auto& part : out) runs.insert(runs.end(), part.begin(), part.end());
  return runs;
}

std::vector<BenchmarkRun> benchmark_demonstration(const Eigen::VectorXd& t, const Eigen::MatrixXd& demonstration,
                                                  size_t demonstration_index, const BenchmarkOptions& options) {
  return benchmark_shape({{t, demonstration}}, demonstration_index, options);
}

Table benchmark_table(const std::vector<BenchmarkRun>& runs) {
  using R = BenchmarkRun;
  Table t;
  t.add_column("shape", runs, [](const R& r) { return r.shape; });
  t.add_column("method", runs, [](const R& r) { return r.method; });
  t.add_column("demonstration", runs, [](const R& r) { return static_cast<int64_t>(r.demonstration); });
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

std::vector<BenchmarkUnit> benchmark_units(const std::vector<BenchmarkRun>& runs) {
  // (scenario, method, shape, draw) → the demonstrations' values of each metric, in first-seen order.
  using Key = std::tuple<std::string, std::string, std::string, int>;
  std::map<Key, size_t> index;
  std::vector<Key> keys;
  std::vector<std::vector<std::vector<double>>> values;
  for (const auto& r : runs) {
    const Key key{r.scenario, r.method, r.shape, r.draw};
    auto [it, fresh] = index.emplace(key, keys.size());
    if (fresh) {
      keys.push_back(key);
      values.emplace_back(kBenchmarkMetrics.size());
    }
    auto& v = values[it->second];
    v[0].push_back(r.spatial_error);
    v[1].push_back(r.speed_error);
    v[2].push_back(r.mean_jerk);
    v[3].push_back(r.max_jerk);
  }
  std::vector<BenchmarkUnit> units;
  for (size_t i = 0; i < keys.size(); ++i) {
    BenchmarkUnit u;
    std::tie(u.scenario, u.method, u.shape, u.draw) = keys[i];
    for (const auto& v : values[i]) u.metrics.push_back(median(v));
    units.push_back(std::move(u));
  }
  return units;
}

BenchmarkStatistics benchmark_statistics(const std::vector<BenchmarkUnit>& units) {
  // The scenarios in first-seen order, then "all" (the perturbation scenarios pooled).
  std::vector<std::string> scenarios, methods;
  for (const auto& u : units) {
    if (std::find(scenarios.begin(), scenarios.end(), u.scenario) == scenarios.end()) scenarios.push_back(u.scenario);
    if (std::find(methods.begin(), methods.end(), u.method) == methods.end()) methods.push_back(u.method);
  }
  const bool pooled = std::count_if(scenarios.begin(), scenarios.end(), [](const std::string& s) { return s != "none"; }) > 1;
  if (pooled) scenarios.push_back("all");
  struct SummaryRow {
    std::string scenario, metric, method;
    int64_t units, rank;
    double mean, se;
  };
  struct TestRow {
    std::string scenario, metric, comparison, a, b;
    double mean_a, mean_b;
    int64_t pairs;
    double statistic, z, p, log10_p;
    int64_t exact;
  };
  std::vector<SummaryRow> summary;
  std::vector<TestRow> tests;
  for (const auto& scenario : scenarios) {
    auto within = [&](const BenchmarkUnit& u) { return scenario == "all" ? u.scenario != "none" : u.scenario == scenario; };
    for (size_t m = 0; m < kBenchmarkMetrics.size(); ++m) {
      // Per method: unit (scenario, shape, draw) → value.
      std::map<std::string, std::map<std::tuple<std::string, std::string, int>, double>> by_method;
      for (const auto& u : units) {
        if (within(u)) by_method[u.method][{u.scenario, u.shape, u.draw}] = u.metrics[m];
      }
      std::vector<std::pair<double, std::string>> ranked;
      std::map<std::string, MeanSe> stats;
      for (const auto& method : methods) {
        if (!by_method.count(method)) continue;
        std::vector<double> v;
        for (const auto& [key, value] : by_method[method]) v.push_back(value);
        stats[method] = mean_and_se(v);
        ranked.emplace_back(stats[method].mean, method);
      }
      std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      for (const auto& method : methods) {
        if (!stats.count(method)) continue;
        const auto rank = std::find_if(ranked.begin(), ranked.end(), [&](const auto& r) { return r.second == method; }) - ranked.begin();
        summary.push_back({scenario, kBenchmarkMetrics[m], method, static_cast<int64_t>(stats[method].n),
                           static_cast<int64_t>(rank + 1), stats[method].mean, stats[method].se});
      }
      auto test = [&](const std::string& comparison, std::string a, std::string b) {
        if (stats[a].mean > stats[b].mean) std::swap(a, b);
        std::vector<double> x, y;
        for (const auto& [key, value] : by_method[a]) {
          const auto other = by_method[b].find(key);
          if (other == by_method[b].end()) continue;
          x.push_back(value);
          y.push_back(other->second);
        }
        const WilcoxonResult w = wilcoxon_signed_rank(x, y);
        tests.push_back({scenario, kBenchmarkMetrics[m], comparison, a, b, stats[a].mean, stats[b].mean,
                         static_cast<int64_t>(w.n), w.statistic, w.z, w.p_value, w.log10_p, w.exact ? 1 : 0});
      };
      if (ranked.size() >= 2) test("best two", ranked[0].second, ranked[1].second);
      const bool both = stats.count("rtjamg") && stats.count("tpgmm");
      const bool already = ranked.size() >= 2 && std::set<std::string>{ranked[0].second, ranked[1].second} ==
                                                     std::set<std::string>{"rtjamg", "tpgmm"};
      if (both && !already) test("rtjamg-tpgmm", "rtjamg", "tpgmm");
    }
  }
  BenchmarkStatistics s;
  s.summary.add_column("scenario", summary, [](const SummaryRow& r) { return r.scenario; });
  s.summary.add_column("metric", summary, [](const SummaryRow& r) { return r.metric; });
  s.summary.add_column("method", summary, [](const SummaryRow& r) { return r.method; });
  s.summary.add_column("units", summary, [](const SummaryRow& r) { return r.units; });
  s.summary.add_column("mean", summary, [](const SummaryRow& r) { return r.mean; });
  s.summary.add_column("se", summary, [](const SummaryRow& r) { return r.se; });
  s.summary.add_column("rank", summary, [](const SummaryRow& r) { return r.rank; });
  s.tests.add_column("scenario", tests, [](const TestRow& r) { return r.scenario; });
  s.tests.add_column("metric", tests, [](const TestRow& r) { return r.metric; });
  s.tests.add_column("comparison", tests, [](const TestRow& r) { return r.comparison; });
  s.tests.add_column("method_a", tests, [](const TestRow& r) { return r.a; });
  s.tests.add_column("method_b", tests, [](const TestRow& r) { return r.b; });
  s.tests.add_column("mean_a", tests, [](const TestRow& r) { return r.mean_a; });
  s.tests.add_column("mean_b", tests, [](const TestRow& r) { return r.mean_b; });
  s.tests.add_column("pairs", tests, [](const TestRow& r) { return r.pairs; });
  s.tests.add_column("statistic", tests, [](const TestRow& r) { return r.statistic; });
  s.tests.add_column("z", tests, [](const TestRow& r) { return r.z; });
  s.tests.add_column("p_value", tests, [](const TestRow& r) { return r.p; });
  s.tests.add_column("log10_p", tests, [](const TestRow& r) { return r.log10_p; });
  s.tests.add_column("exact", tests, [](const TestRow& r) { return r.exact; });
  return s;
}

Table benchmark_step_times(const std::vector<BenchmarkRun>& runs) {
  std::vector<std::string> order;
  std::map<std::string, std::tuple<long, double, double>> sums;
  for (const auto& r : runs) {
    if (!sums.count(r.method)) order.push_back(r.method);
    auto& [steps, seconds, longest] = sums[r.method];
    steps += r.steps;
    seconds += r.step_seconds;
    longest = std::max(longest, r.max_step_seconds);
  }
  struct Row {
    std::string method;
    int64_t steps;
    double mean_us, max_us;
  };
  std::vector<Row> rows;
  for (const auto& m : order) {
    const auto& [steps, seconds, longest] = sums[m];
    rows.push_back({m, static_cast<int64_t>(steps), steps ? 1e6 * seconds / static_cast<double>(steps) : 0.0, 1e6 * longest});
  }
  Table t;
  t.add_column("method", rows, [](const Row& r) { return r.method; });
  t.add_column("steps", rows, [](const Row& r) { return r.steps; });
  t.add_column("mean_us", rows, [](const Row& r) { return r.mean_us; });
  t.add_column("max_us", rows, [](const Row& r) { return r.max_us; });
  return t;
}

}  // namespace motionkit
