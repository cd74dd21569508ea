// Smooth a noisy signal with the JA smoother and automatic λ, and print its derivatives at the
// middle sample. Usage: smooth_signal
#include <cmath>
#include <cstdio>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/core/trial.hpp"
#include "motionkit/smoothing/smoother.hpp"

int main() {
  try {
    // x(t) = sin(2π t) sampled at 200 Hz for 2 s, with 1 mm of white noise (m).
    motionkit::Trial trial;
    trial.subject = "demo";
    trial.id = "sine";
    trial.t = Eigen::VectorXd::LinSpaced(401, 0.0, 2.0);
    trial.positions.resize(trial.t.size(), 1);
    std::mt19937 rng(1);
    std::normal_distribution<double> noise(0.0, 0.001);
    for (Eigen::Index i = 0; i < trial.t.size(); ++i) trial.positions(i, 0) = std::sin(2 * M_PI * trial.t(i)) + noise(rng);

    motionkit::SmoothingOptions options;  // JA, one automatic λ per derivative order
    const motionkit::SmoothingResult r = motionkit::smooth(trial, options);
    const Eigen::Index mid = trial.t.size() / 2;
    std::printf("t = %.3f s: position %.4f m, velocity %.4f m/s (true %.4f), λ₀ = %.1f 1/s\n", trial.t(mid),
                r.kinematics.value[0](mid, 0), r.kinematics.value[1](mid, 0), 2 * M_PI * std::cos(2 * M_PI * trial.t(mid)),
                r.summary.lambda[0]);
    return std::abs(r.kinematics.value[1](mid, 0) - 2 * M_PI * std::cos(2 * M_PI * trial.t(mid))) < 0.1 ? 0 : 1;
  } catch (const motionkit::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
