// Generate a recording of reaches with exact truth, then smooth, segment and fit each movement's
// minimum-jerk profile. Usage: analyse_trial
#include <cstdio>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/segmentation/segmentation.hpp"
#include "motionkit/smoothing/smoother.hpp"

int main() {
  try {
    motionkit::GenerateOptions g;
    g.kind = "recording";  // rests and 4 minimum-jerk reaches, 200 Hz
    g.noise_sd = 0.0002;   // m
    const motionkit::GeneratedTrial generated = motionkit::generate(g).front();
    const motionkit::Trial& trial = generated.trial;

    motionkit::SmoothingOptions s;
    s.max_cutoff_hz = 12;  // as motionkit segment does
    const motionkit::Kinematics k = motionkit::smooth(trial, s).kinematics;
    const auto movements = motionkit::segment(k, motionkit::SegmentOptions{}).movements;
    motionkit::FitOptions f;
    f.models = {"minjerk"};
    const motionkit::MovementFits fits = motionkit::fit_movements(trial, k, movements, f);
    for (size_t i = 0; i < movements.size(); ++i) {
      const auto& fit = fits.minjerk[i];
      std::printf("movement %zu: onset %.3f s, T = %.3f ± %.3f s, %s\n", i, movements[i].onset_t, fit.T, fit.T_se,
                  fit.valid ? "valid" : fit.reason.c_str());
    }
    return movements.size() == generated.movements.size() ? 0 : 1;
  } catch (const motionkit::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
