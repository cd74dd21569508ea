// The submovement count on generated movements (issue 18 item 3; bench/RESULTS.md): true K
// (1, 2, 3 overlapping minimum-jerk submovements, `motionkit generate submovements`) × the K
// `motionkit fit` chooses, per sample rate (200, 500 Hz) and noise SD (0, 0.1, 0.3 mm), through
// the same steps as the command: data quality, JA smoothing (12 Hz cap, free ends),
// segmentation, the minimum-jerk fit, then the submovement fit with the smoother's noise SD.
// Also the time of the submovement fit per movement. Usage:
//   motionkit_submovement_confusion [TRIALS per cell (100)] [SEED (18)]

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/smoothing/smoother.hpp"

using namespace motionkit;

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 100;
  const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 18;
  constexpr int kMaxK = 4;
  double fit_seconds[4] = {};  // per true K
  long fitted[4] = {};
  std::printf("| rate | noise SD | true K | segmented as one | K = 1 | K = 2 | K = 3 | K = 4 | right |\n");
  std::printf("|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const double rate : {200.0, 500.0}) {
    for (const double noise : {0.0, 1e-4, 3e-4}) {
      for (int K = 1; K <= 3; ++K) {
        GenerateOptions o;
        o.kind = "submovements";
        o.submovements = K;
        o.seed = seed + static_cast<uint64_t>(K);
        o.trials = trials;
        o.rate_hz = rate;
        o.noise_sd = noise;
        o.duration = 0.3;
        o.duration_max = 0.8;
        o.amplitude = 0.05;
        o.amplitude_max = 0.25;
        int one = 0;
        std::vector<int> chosen(kMaxK + 1, 0);
        for (const GeneratedTrial& g : generate(o)) {
          const CheckedRecording checked = check_recording(g.trial, QualityOptions{});
          SmoothingOptions s;
          s.max_cutoff_hz = 12;  // as segment and fit do
          s.boundary = JaBoundary::free;
          const SmoothingResult smoothed = smooth(checked.smoother_input(g.trial), s, checked.breaks);
          const auto movements = segment(smoothed.kinematics, SegmentOptions{}, checked.holds).movements;
          if (movements.size() != 1) continue;
          ++one;
          FitOptions f;
          f.models = {"minjerk"};
          const Trial& samples = checked.samples(g.trial);
          const auto a = std::chrono::steady_clock::now();
          fit_movements(samples, smoothed.kinematics, movements, f);
          const auto b = std::chrono::steady_clock::now();
          f.models = {"minjerk", "submovements"};
          f.submovements.noise_sd = smoothed.summary.noise_sd;
          const MovementFits fits = fit_movements(samples, smoothed.kinematics, movements, f);
          const auto c = std::chrono::steady_clock::now();
          fit_seconds[K] += std::chrono::duration<double>((c - b) - (b - a)).count();
          ++fitted[K];
          ++chosen[std::min<size_t>(kMaxK, fits.submovements[0].parts.size())];
        }
        std::printf("| %g Hz | %g mm | %d | %d/%d | %d | %d | %d | %d | %.1f%% |\n", rate, noise * 1000, K, one, trials,
                    chosen[1], chosen[2], chosen[3], chosen[4], 100.0 * chosen[static_cast<size_t>(K)] / std::max(1, one));
        std::fflush(stdout);
      }
    }
  }
  std::printf("\nsubmovement fit, mean per movement (one thread):");
  for (int K = 1; K <= 3; ++K) std::printf(" true K = %d: %.0f µs;", K, 1e6 * fit_seconds[K] / std::max(1L, fitted[K]));
  std::printf("\n");
  return 0;
}
