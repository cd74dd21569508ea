// Reader and writer throughput. Run by hand (bench/run_io_bench.sh runs it beside the
// Python peer); results in bench/RESULTS.md.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <unistd.h>

#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/io/csv.hpp"
#include "motionkit/io/results.hpp"

namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("motionkit-bench-" + std::to_string(::getpid()) + "-" + name);
}

// One trial of `samples` 2-D samples at 1 kHz with noise.
std::vector<motionkit::Trial> one_long_trial(long samples) {
  motionkit::GenerateOptions o;
  o.kind = "sines";
  o.rate_hz = 1000;
  o.duration = static_cast<double>(samples - 1) / 1000.0;
  o.noise_sd = 0.001;
  std::vector<motionkit::Trial> trials;
  for (auto& g : motionkit::generate(o)) trials.push_back(std::move(g.trial));
  return trials;
}

void BM_ReadCsv(benchmark::State& state) {
  const auto path = scratch("read.csv");
  motionkit::write_csv(path, one_long_trial(state.range(0)));
  const auto bytes = fs::file_size(path);
  for (auto _ : state) {
    auto result = motionkit::read_csv(path, {});
    benchmark::DoNotOptimize(result.trials.front().positions.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.SetBytesProcessed(state.iterations() * static_cast<int64_t>(bytes));
  fs::remove(path);
}
BENCHMARK(BM_ReadCsv)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

void BM_WriteResults(benchmark::State& state) {
  const auto trials = one_long_trial(state.range(0));
  const auto path = scratch("write.h5");
  for (auto _ : state) {
    motionkit::ResultsWriter writer(path, {});
    writer.write_trial(trials.front());
    writer.commit();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  fs::remove(path);
}
BENCHMARK(BM_WriteResults)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

void BM_ReadResults(benchmark::State& state) {
  const auto trials = one_long_trial(state.range(0));
  const auto path = scratch("read.h5");
  {
    motionkit::ResultsWriter writer(path, {});
    writer.write_trial(trials.front());
    writer.commit();
  }
  for (auto _ : state) {
    auto result = motionkit::read_results(path, {});
    benchmark::DoNotOptimize(result.trials.front().positions.data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  fs::remove(path);
}
BENCHMARK(BM_ReadResults)->Arg(1000000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
