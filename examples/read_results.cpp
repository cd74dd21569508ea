// Read a motionkit results file (e.g. from `motionkit run`) and print each trial's movements.
// Usage: read_results FILE.h5
#include <cstdio>

#include "motionkit/core/error.hpp"
#include "motionkit/io/read_options.hpp"
#include "motionkit/io/results.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: read_results FILE.h5\n");
    return 2;
  }
  try {
    const motionkit::ReadResult r = motionkit::read_results(argv[1], motionkit::ReadOptions{});
    for (const motionkit::Trial& trial : r.trials) {
      const auto movements = motionkit::read_trial_table(argv[1], trial, "movements");
      std::printf("%s: %lld samples, %zu movements\n", trial.label().c_str(), static_cast<long long>(trial.samples()),
                  movements ? movements->rows() : size_t{0});
    }
    return r.trials.empty() ? 1 : 0;
  } catch (const motionkit::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
