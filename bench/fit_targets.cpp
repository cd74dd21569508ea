// The segmentation and fit targets on held-out synthetic recordings (bench/RESULTS.md):
// 4–8 reaches of 0.3–0.8 s and 5–25 cm, rests 0.25–0.8 s, half minimum jerk and half MACC
// (u_norm 34–60), 200 Hz, noise SD 0.3 mm. Usage: motionkit_fit_targets [TRIALS] [SEED] [NOISE_M].

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/smoothing/smoother.hpp"

using namespace motionkit;

int main(int argc, char** argv) {
  GenerateOptions o = target_recordings(argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 9001,
                                        argc > 1 ? std::atoi(argv[1]) : 50);
  if (argc > 3) o.noise_sd = std::atof(argv[3]);
  int reaches = 0, found = 0, missed = 0, invented = 0, right = 0;
  std::vector<double> t0_ms, T_pct, u_pct;
  for (const GeneratedTrial& g : generate(o)) {
    SmoothingOptions s;
    s.max_cutoff_hz = 12;  // as segment and fit do
    const Kinematics k = smooth(g.trial, s).kinematics;
    const auto movements = segment(k, SegmentOptions{}).movements;
    FitOptions f;
    f.threads = 0;
    const MovementFits fits = fit_movements(g.trial, k, movements, f);
    std::vector<bool> used(movements.size(), false);
    for (const auto& truth : g.movements) {
      ++reaches;
      const double middle = 0.5 * (truth.onset_t + truth.offset_t);
      int hit = -1, hits = 0;
      for (size_t i = 0; i < movements.size(); ++i) {
        if (movements[i].onset_t <= middle && middle <= movements[i].offset_t) {
          hit = static_cast<int>(i);
          ++hits;
        }
      }
      if (hits != 1 || used[static_cast<size_t>(hit)]) {
        ++missed;
        continue;
      }
      const auto i = static_cast<size_t>(hit);
      used[i] = true;
      ++found;
      right += (fits.macc[i].better_model == "mjc") == (truth.model == "minjerk");
      if (truth.model == "minjerk") {
        t0_ms.push_back(1000 * std::abs(fits.minjerk[i].t0 - truth.onset_t));
        T_pct.push_back(100 * std::abs(fits.minjerk[i].T / (truth.offset_t - truth.onset_t) - 1));
      } else {
        u_pct.push_back(100 * std::abs(fits.macc[i].u_norm / truth.u_norm - 1));
      }
    }
    invented += static_cast<int>(std::count(used.begin(), used.end(), false));
  }
  auto stats = [](std::vector<double> v, const char* what, double limit) {
    std::sort(v.begin(), v.end());
    const auto within = std::count_if(v.begin(), v.end(), [&](double x) { return x <= limit; });
    std::printf("%-28s median %6.2f  p90 %6.2f  max %6.2f  within %g: %ld/%zu\n", what, v[v.size() / 2],
                v[v.size() * 9 / 10], v.back(), limit, static_cast<long>(within), v.size());
  };
  std::printf("noise SD %g m; ", o.noise_sd);
  std::printf("recordings %d (seed %llu): %d reaches; found once %d, missed/split/merged %d, invented %d\n", o.trials,
              static_cast<unsigned long long>(o.seed), reaches, found, missed, invented);
  stats(t0_ms, "minjerk |t0 error| ms", 5);
  stats(T_pct, "minjerk |T error| %", 2);
  stats(u_pct, "macc |u_norm error| %", 5);
  std::printf("better_model right: %d/%d = %.1f%%\n", right, found, 100.0 * right / std::max(1, found));
  return 0;
}
