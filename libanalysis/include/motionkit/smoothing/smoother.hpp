#pragma once
// One entry point for every smoothing method, so that consumers (denoise, segmentation, the
// pipeline) can swap methods: smooth(trial, options) → kinematics + summary.

#include <array>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/trial.hpp"
#include "motionkit/smoothing/baselines.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"

namespace motionkit {

enum class SmoothingMethod {
  ja,           // the jerk-accuracy smoother (smoothing/ja.hpp)
  fir,          // baselines (smoothing/baselines.hpp)
  butterworth,
  savgol,
};

// "ja", "fir", "butterworth", "savgol" (the names --method takes and smooth/ records). Throws
// OptionError naming the text and the rule.
SmoothingMethod parse_smoothing_method(const std::string& text);
const char* smoothing_method_name(SmoothingMethod method);

// "corrected", "free", "rest" (the names --boundary takes and smooth/ records; JaBoundary::given
// needs end states and has no name here). Throws OptionError naming the text and the rule.
JaBoundary parse_boundary(const std::string& text);
const char* boundary_name(JaBoundary boundary);

struct SmoothingOptions {
  SmoothingMethod method = SmoothingMethod::ja;
  // JA (smoothing/ja.hpp, lambda_selection.hpp)
  Lambda lambda;                  // fixed (s⁻¹) or a rule; default: automatic, one λ per derivative order
  double noise_sd = 0.0;          // known per-sample noise SD in the trial's unit; 0 = estimate
  // corrected (free ends, boundary bias removed), free (natural) or rest; not given.
  JaBoundary boundary = JaBoundary::corrected;
  bool bands = false;             // posterior SDs for every order
  double resample_hz = 0.0;       // JA only: > 0 evaluates on an even grid at this rate
  double max_cutoff_hz = 0.0;     // JA automatic λ: largest cutoff λ/2π searched, Hz (0 = 0.45 × the rate)
  // JA: gaps (between two observed samples) up to max_gap s are bridged by the fit; a longer
  // gap ends a segment, and segments are fitted independently (with the λ chosen on the
  // longest). Before the first and after the last observed sample of a segment nothing is
  // extrapolated: the outputs are NaN there. ≥ 0; inf bridges every gap.
  double max_gap = 0.2;
  // JA on long trials (docs/smoothing.md "Long trials"): λ is chosen on at most
  // selection_samples samples (the middle ones of the longest segment), and a segment longer
  // than that is fitted in pieces of piece_samples, each with margins of 80/λ s beyond which
  // the fit does not reach (so the pieces join to rounding). Memory then grows with the
  // output only.
  Eigen::Index selection_samples = Eigen::Index{1} << 20;  // ≥ 64
  Eigen::Index piece_samples = Eigen::Index{1} << 18;      // ≥ 16, ≤ selection_samples
  // Called from the calling thread as a long trial's pieces are fitted: (stage, samples done,
  // samples in all). Empty = none.
  std::function<void(const std::string& stage, Eigen::Index done, Eigen::Index total)> progress;
  // Baselines (smoothing/baselines.hpp); they need even sampling and no gaps.
  FirOptions fir;
  ButterworthOptions butterworth;
  SavitzkyGolayOptions savgol;

  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

struct SmoothingSummary {
  std::string method;                  // ja, fir, butterworth, savgol
  std::string lambda_mode;             // JA: auto, gcv, ml, discrepancy or fixed
  std::array<double, 6> lambda{};      // s⁻¹ per derivative order (JA)
  std::array<double, 6> cutoff_hz{};   // cutoff per order, Hz (JA: λ/2π; filters: their cutoff; savgol: 0)
  double dof = 0.0;                    // effective degrees of freedom per coordinate (of the order-0 fit)
  double noise_sd = 0.0;               // per-sample noise SD, trial unit
  Eigen::Index gaps = 0;               // samples without data inside a segment, bridged by the fit
  Eigen::Index unsupported = 0;        // output samples outside every segment (NaN)
  Eigen::Index segments = 0;           // stretches fitted independently
  std::map<std::string, MetaValue> parameters;  // every option that shaped the result
  bool per_order() const { return lambda[5] != lambda[0] || cutoff_hz[5] != cutoff_hz[0]; }
};

// What supports each output sample (SmoothingResult::support).
inline constexpr std::uint8_t kSupportNone = 0;      // outside every segment: the outputs are NaN
inline constexpr std::uint8_t kSupportObserved = 1;  // a sample (or, resampled, between two) with data
inline constexpr std::uint8_t kSupportBridged = 2;   // inside a segment, in a gap the fit bridges

struct SmoothedSegment {
  Eigen::Index first = 0, last = 0;    // sample indices of the trial, inclusive (both observed)
  double start_t = 0.0, stop_t = 0.0;  // s
  Eigen::Index observed = 0;           // samples with data
};

struct SmoothingResult {
  Kinematics kinematics;  // at the sample times, or on the resampling grid; NaN without support
  SmoothingSummary summary;
  std::vector<std::uint8_t> support;     // per output sample: kSupportNone, kSupportObserved or kSupportBridged
  std::vector<SmoothedSegment> segments;  // in time order
};

// The stretches JA smoothing fits on its own (SmoothingOptions::max_gap, `breaks` as for
// smooth): from an observed sample to an observed sample, with no gap longer than max_gap and
// no break inside. Stretches with fewer than `min_observed` observed samples are not returned.
std::vector<SmoothedSegment> data_segments(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double max_gap,
                                           const std::vector<Eigen::Index>& breaks, Eigen::Index min_observed = 3);

// `breaks`: sample indices b (ascending) where the recording is discontinuous (a jump the data
// quality step found, quality/quality.hpp): samples b − 1 and b are never bridged. Throws
// InputError naming the trial when no segment has enough samples to be smoothed.
SmoothingResult smooth(const Trial& trial, const SmoothingOptions& options, const std::vector<Eigen::Index>& breaks = {});

}  // namespace motionkit
