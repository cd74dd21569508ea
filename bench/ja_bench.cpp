// JA smoother speed (bench/run_ja_bench.sh runs it beside the SciPy peers; bench/RESULTS.md).

#include <benchmark/benchmark.h>

#include <random>

#include "motionkit/smoothing/lambda_selection.hpp"

namespace {

struct Data {
  Eigen::VectorXd t;
  Eigen::MatrixXd y;
};

// n samples × 2 at 1 kHz: slow sinusoids plus 1 mm noise.
Data data(long n) {
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0, 0.001);
  Data d{Eigen::VectorXd::LinSpaced(n, 0, static_cast<double>(n - 1) / 1000.0), Eigen::MatrixXd(n, 2)};
  for (long i = 0; i < n; ++i) d.y.row(i) << 0.1 * std::sin(2 * d.t(i)) + noise(rng), 0.05 * std::cos(3 * d.t(i)) + noise(rng);
  return d;
}

// Last argument: 1 = corrected ends (the product's default), 0 = natural ends.
motionkit::JaBoundary boundary(const benchmark::State& state, int argument) {
  return state.range(argument) ? motionkit::JaBoundary::corrected : motionkit::JaBoundary::free;
}

void BM_JaFixedLambda(benchmark::State& state) {
  const Data d = data(state.range(0));
  motionkit::JaOptions o;
  o.lambda = 25;
  o.spline = !state.range(1);  // second argument 1: kinematics only (the target's output), 0: with the spline
  o.boundary = boundary(state, 2);
  for (auto _ : state) benchmark::DoNotOptimize(motionkit::ja_smooth(d.t, d.y, o).kinematics.value[5].data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_JaFixedLambda)
    ->Args({100000, 1, 0})
    ->Args({1000000, 1, 0})
    ->Args({1000000, 0, 0})
    ->Args({1000000, 1, 1})
    ->Unit(benchmark::kMillisecond);

// The same through a JaSmoother, as a batch of equal-length trials runs: buffers kept between calls.
void BM_JaSmootherFixedLambda(benchmark::State& state) {
  const Data d = data(state.range(0));
  motionkit::JaOptions o;
  o.lambda = 25;
  o.spline = false;
  o.boundary = boundary(state, 1);
  motionkit::JaSmoother smoother;
  for (auto _ : state) benchmark::DoNotOptimize(smoother.smooth(d.t, d.y, o).kinematics.value[5].data());
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_JaSmootherFixedLambda)->Args({100000, 0})->Args({1000000, 0})->Args({1000000, 1})->Unit(benchmark::kMillisecond);

void BM_JaAutoLambda(benchmark::State& state) {
  const Data d = data(state.range(0));
  motionkit::JaOptions base;
  base.boundary = boundary(state, 1);
  for (auto _ : state) {
    benchmark::DoNotOptimize(motionkit::select_lambda(d.t, d.y, base, motionkit::LambdaMode::per_order, {}).lambda[0]);
  }
}
BENCHMARK(BM_JaAutoLambda)->Args({100000, 0})->Args({100000, 1})->Args({1000000, 0})->Args({1000000, 1})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
