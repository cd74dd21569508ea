// Generate a recording of reaches with exact truth, then run every analysis stage on it (data
// quality, smoothing, segmentation, fits, invariants) with the documented defaults.
// Usage: analyse_trial
#include <cstdio>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/pipeline.hpp"

int main() {
  try {
    motionkit::GenerateOptions g;
    g.kind = "recording";  // rests and 4 minimum-jerk reaches, 200 Hz
    g.noise_sd = 0.0002;   // m
    const motionkit::GeneratedTrial generated = motionkit::generate(g).front();

    motionkit::PipelineOptions options;  // JA with one automatic λ per order, capped at 12 Hz
    options.fits.models = {"minjerk"};
    const motionkit::PipelineResult r = motionkit::analyse_trial(generated.trial, options);
    for (size_t i = 0; i < r.movements.size(); ++i) {
      const auto& fit = r.fits.minjerk[i];
      std::printf("movement %zu: onset %.3f s, T = %.3f ± %.3f s, %s, D3 %.4g\n", i, r.movements[i].onset_t, fit.T,
                  fit.T_se, fit.valid ? "valid" : fit.reason.c_str(), r.invariants[i].D3_mean);
    }
    return r.movements.size() == generated.movements.size() ? 0 : 1;
  } catch (const motionkit::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
