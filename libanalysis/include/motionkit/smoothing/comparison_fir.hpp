#pragma once
// The FIR low-pass that stands beside a JA fit in a derivative comparison (paper 000 Fig. 5):
// a windowed-sinc filter (FirOptions' default window) at the JA cutoff λ/2π, whose taps span
// about one period of that cutoff — what a lab would pick to match the smoother.

#include <Eigen/Core>

#include "motionkit/smoothing/baselines.hpp"

namespace motionkit {

// For evenly sampled data at rate_hz (Hz; even_rate gives it) with `samples` samples:
//   cutoff_hz = min(cutoff_hz, 0.4 × rate_hz), so the filter stays below the Nyquist frequency;
//   taps = the odd number nearest above rate_hz / cutoff_hz (one cutoff period), at least 3 and
//          at most a third of the samples (odd), so that the filter fits the recording.
// The result passes FirOptions::validate(rate_hz). Throws OptionError for a cutoff_hz or rate_hz
// that is not finite and > 0, or fewer than 3 samples.
FirOptions comparison_fir(double cutoff_hz, double rate_hz, Eigen::Index samples);

}  // namespace motionkit
