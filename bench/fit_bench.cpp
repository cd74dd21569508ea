// Speed of the per-movement fits (issue: each fit of a 1-s movement at 200 Hz ≤ 1 ms median;
// 10,000 movements ≤ 15 s on 2 cores). bench/run_fit_bench.sh runs it beside the SciPy peer.

#include <benchmark/benchmark.h>

#include <random>

#include "motionkit/core/parallel.hpp"
#include "motionkit/fitting/macc_fit.hpp"
#include "motionkit/fitting/minimum_jerk_fit.hpp"
#include "motionkit/fitting/submovements.hpp"
#include "motionkit/models/macc.hpp"
#include "motionkit/models/minimum_jerk.hpp"

namespace {

using namespace motionkit;

// A 1-s rest-to-rest movement (minimum jerk or MACC u_norm 45) of 20 cm in 2-D at 200 Hz with
// 0.1 s of rest each side and 0.3 mm noise; exact derivatives stand in for the smoother's.
struct Movement1s {
  Kinematics k;
  Eigen::VectorXd t;
  Eigen::MatrixXd x;
  Movement m;
  FitWindow window;
};

Movement1s make(bool macc, uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<double> noise(0, 0.0003);
  Movement1s s;
  s.t = Eigen::VectorXd::LinSpaced(241, 0, 1.2);
  const Eigen::Vector2d direction(0.8, 0.6);
  s.k.t = s.t;
  if (macc) {
    const MaccProfile p = macc_profile(0.2, 1.0, 45 * 0.2);
    const Eigen::VectorXd local = s.t.array() - 0.1;
    for (int o = 0; o < 6; ++o) s.k.value[static_cast<size_t>(o)] = evaluate(p, local, o) * direction.transpose();
  } else {
    const MinimumJerkReach r{Eigen::Vector2d::Zero(), 0.2 * direction, 0.1, 1.0};
    for (int o = 0; o < 6; ++o) s.k.value[static_cast<size_t>(o)] = evaluate(r, s.t, o);
  }
  s.x = s.k.value[0].unaryExpr([&](double v) { return v + noise(rng); });
  s.m.onset_t = 0.159;
  s.m.offset_t = 1.041;
  s.m.amplitude = 0.2;
  s.m.method = "speed";
  s.window = {0.0, 1.2};
  return s;
}

void BM_MinimumJerkFit(benchmark::State& state) {
  const Movement1s s = make(false, 1);
  for (auto _ : state) benchmark::DoNotOptimize(fit_minimum_jerk(s.t, s.x, s.m, s.window, {}).T);
}
BENCHMARK(BM_MinimumJerkFit)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_MaccFit(benchmark::State& state) {
  const Movement1s s = make(true, 2);
  for (auto _ : state) benchmark::DoNotOptimize(fit_macc(s.k, s.t, s.x, s.m, s.window, {}).u_norm);
}
BENCHMARK(BM_MaccFit)->Unit(benchmark::kMicrosecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_SubmovementFit(benchmark::State& state) {
  const Movement1s s = make(false, 3);
  const MinimumJerkFit seed = fit_minimum_jerk(s.t, s.x, s.m, s.window, {});
  SubmovementOptions o;
  o.noise_sd = 0.0003;  // the noise SD the smoother would report
  for (auto _ : state) {
    benchmark::DoNotOptimize(fit_submovements(s.t, s.x, s.m, s.window, o, &seed).parts.size());
  }
}
BENCHMARK(BM_SubmovementFit)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);

// 10,000 movements (half minimum jerk, half MACC), the minimum-jerk and MACC fit of each, on
// all cores.
void BM_TenThousandMovements(benchmark::State& state) {
  std::vector<Movement1s> movements;
  for (uint64_t i = 0; i < 10000; ++i) movements.push_back(make(i % 2 == 1, i));
  std::vector<double> out(movements.size());
  for (auto _ : state) {
    parallel_for(movements.size(), 0, [&](size_t i) {
      const Movement1s& s = movements[i];
      out[i] = fit_minimum_jerk(s.t, s.x, s.m, s.window, {}).T + fit_macc(s.k, s.t, s.x, s.m, s.window, {}).u_norm;
    });
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(movements.size()));
}
BENCHMARK(BM_TenThousandMovements)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
