#pragma once
// The JA fit's trade-off between smoothness and accuracy over λ (paper 000 Fig. 7): for each λ
// of a grid, the total squared jerk of the fixed-λ fit and its RMS distance to the samples.
// Jerk rises with λ (a larger λ is a higher cutoff λ/2π, so the fit follows the noise) from the
// smoothest fit towards the jerk of the samples, while the distance falls.

#include <Eigen/Core>
#include <vector>

#include "motionkit/smoothing/ja.hpp"

namespace motionkit {

struct LambdaTradeoff {
  std::vector<double> lambda;      // s⁻¹, as given
  std::vector<double> total_jerk;  // ∫ |r'''|² dt of the fit at each λ (JaSummary::penalty), unit²/s⁵
  std::vector<double> rms_error;   // sqrt(JaSummary::rss / JaSummary::samples): RMS distance to the observed samples, unit
};

// `points` values of λ log-spaced over centre × span^[−1, 1] (s⁻¹): centre × span^(2i/(points − 1) − 1)
// for i = 0 … points − 1, so an odd count has `centre` in the middle. Throws OptionError for a
// centre that is not finite and > 0, points < 2, or span ≤ 1.
std::vector<double> lambda_grid(double centre, int points, double span = 16.0);

// The fixed-λ JA fit of samples y (N × d, NaN rows = gaps) at times t (s) for each of
// `lambdas`, with every other option from `base` (its λ is replaced; bands and the spline are
// not computed, since only the fit's summary is used). The values are those of
// ja_smooth(t, y, base with λ) at each λ. Throws OptionError for an empty `lambdas` or one
// that is not finite and > 0 (naming its index), InputError when t and y differ in length, and
// whatever ja_smooth throws for the samples.
LambdaTradeoff lambda_tradeoff(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const std::vector<double>& lambdas,
                               const JaOptions& base = {});

}  // namespace motionkit
