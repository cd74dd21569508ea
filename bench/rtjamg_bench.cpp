// Cost of one RTJAMG control step (issue target: ≤ 20 µs), of the closed-form solve behind it
// and of one whole benchmark run. A LASA-like demonstration: 1,000 samples over 3 s, 2-D.

#include <benchmark/benchmark.h>

#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/regeneration/benchmark.hpp"
#include "motionkit/regeneration/closed_form.hpp"
#include "motionkit/regeneration/rtjamg.hpp"

namespace {

using namespace motionkit;

struct Demo {
  Eigen::VectorXd t;
  Eigen::MatrixXd y;
};

Demo demo() {
  const std::vector<double> times = {0, 0.6, 1.2, 1.8, 2.4, 3.0};
  Eigen::MatrixXd points(6, 2);
  points << 80, 10, 60, 40, 30, 20, 20, -20, -10, -5, 0, 0;  // mm, ends at the origin as LASA
  Demo d;
  d.t = Eigen::VectorXd::LinSpaced(1000, 0.0, 3.0);
  d.y = evaluate(minimum_jerk_through(times, points), d.t, 0);
  return d;
}

void BM_RtjamgControlStep(benchmark::State& state) {
  const Demo d = demo();
  Rtjamg rt(d.t, d.y, RtjamgOptions{});
  Eigen::VectorXd x = d.y.row(0).transpose(), v = Eigen::VectorXd::Zero(2);
  double t = 0;
  for (auto _ : state) {
    const Eigen::VectorXd u = rt.command(t, x, v);
    x += 0.01 * u;
    v = u;
    t += 0.01;
    if (t > 3.2) {
      t = 0;
      x = d.y.row(0).transpose();
      v.setZero();
    }
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_RtjamgControlStep)->Unit(benchmark::kMicrosecond);

void BM_ClosedFormSolve(benchmark::State& state) {
  const JaBoundarySolver solver(100.0, 0.2);
  const EndState a{Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4), Eigen::Vector2d(0, 0)};
  const EndState b{Eigen::Vector2d(2, 1), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, 0)};
  const PolynomialTemplate p = quintic_between(a, b, 0.2);
  for (auto _ : state) benchmark::DoNotOptimize(solver.solve(p, a, b).coefficients.data());
}
BENCHMARK(BM_ClosedFormSolve)->Unit(benchmark::kMicrosecond);

void BM_AffineOrbitsSolve(benchmark::State& state) {
  const EndState a{Eigen::Vector2d(1, 2), Eigen::Vector2d(3, 4), Eigen::Vector2d(0, 0)};
  const EndState b{Eigen::Vector2d(2, 1), Eigen::Vector2d(0, 1), Eigen::Vector2d(0, 0)};
  const PolynomialTemplate p = quintic_between(a, b, 0.2);
  for (auto _ : state) benchmark::DoNotOptimize(ja_affine_orbits(p, 0.2, 100.0, a, b).q[0].data());
}
BENCHMARK(BM_AffineOrbitsSolve)->Unit(benchmark::kMicrosecond);

void BM_PushScenarioAllMethods(benchmark::State& state) {
  const Demo d = demo();
  BenchmarkOptions o;
  o.scenarios = {"push"};
  o.draws = 1;
  for (auto _ : state) benchmark::DoNotOptimize(benchmark_demonstration(d.t, d.y, 0, o).size());
}
BENCHMARK(BM_PushScenarioAllMethods)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
