#pragma once
// The lab baselines the JA smoother is compared with. Each returns position and derivatives
// 1–5 at the sample times; they need even sampling and no gaps.
//
//  FIR          windowed-sinc low-pass (scipy.signal.firwin: taps, cutoff, window; unit DC gain),
//               applied zero-phase with filtfilt; derivatives by repeated central differences.
//  Butterworth  scipy.signal.butter(order, cutoff) applied with filtfilt. Two passes square the
//               magnitude response, so the −3 dB point of the result lies below the design
//               cutoff; with dual_pass_correction the design cutoff is raised so that the
//               combined response is −3 dB at `cutoff` (Winter: the warped corner
//               tan(π f_c / f_s) is divided by (√2 − 1)^{1/(2·order)}). Derivatives by repeated
//               central differences.
//  Savitzky–Golay  local least-squares polynomials (scipy.signal.savgol_filter, mode "interp":
//               the first and last half windows from the polynomial of the end windows);
//               derivatives analytic from the polynomials up to min(poly, 5), NaN above.

#include <Eigen/Core>
#include <string>

#include "motionkit/core/kinematics.hpp"

namespace motionkit {

struct FirOptions {
  int taps = 25;            // odd, ≥ 3
  double cutoff_hz = 2.0;   // > 0, below the Nyquist frequency
  std::string window = "hamming";  // hamming, hann, blackman or boxcar
  void validate(double rate_hz) const;
};

struct ButterworthOptions {
  int order = 4;            // per pass, even, 2–12
  double cutoff_hz = 6.0;   // > 0, below the Nyquist frequency
  bool dual_pass_correction = false;
  void validate(double rate_hz) const;
};

struct SavitzkyGolayOptions {
  int window_samples = 0;   // odd, > poly; 0 = from window_s
  double window_s = 0.1;    // window length in seconds when window_samples = 0 (rounded to odd samples)
  int poly = 5;             // polynomial order, ≥ 1
  void validate(double rate_hz) const;
  int samples(double rate_hz) const;  // the odd window length in samples
};

// scipy.signal.firwin(taps, cutoff, window) for sampling rate rate_hz.
Eigen::VectorXd fir_lowpass(const FirOptions& options, double rate_hz);
// scipy.signal.butter(order, cutoff, fs=rate_hz) as (b, a), cutoff corrected when asked.
std::pair<Eigen::VectorXd, Eigen::VectorXd> butterworth_lowpass(const ButterworthOptions& options, double rate_hz);
// The Savitzky–Golay filter (all orders 0–5) of each column of y.
Kinematics savitzky_golay(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const SavitzkyGolayOptions& options);

// Filter, then central differences. Throw InputError for uneven sampling or gaps.
Kinematics fir_smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const FirOptions& options);
Kinematics butterworth_smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const ButterworthOptions& options);

// The sample rate of evenly sampled times; throws InputError naming the uneven step otherwise
// (steps may differ by 1e-6 relative), and for a gap (NaN) in y.
double even_rate(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const std::string& method);

}  // namespace motionkit
