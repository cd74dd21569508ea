#include "motionkit/smoothing/lambda_tradeoff.hpp"

#include <cmath>
#include <string>

#include "motionkit/core/error.hpp"

namespace motionkit {

std::vector<double> lambda_grid(double centre, int points, double span) {
  if (!std::isfinite(centre) || !(centre > 0)) {
    throw OptionError("centre = " + format_number(centre) + ": must be finite and > 0 (s⁻¹)");
  }
  if (points < 2) throw OptionError("points = " + std::to_string(points) + ": must be at least 2");
  if (!std::isfinite(span) || !(span > 1)) throw OptionError("span = " + format_number(span) + ": must be finite and > 1");
  std::vector<double> out;
  out.reserve(static_cast<size_t>(points));
  for (int i = 0; i < points; ++i) out.push_back(centre * std::pow(span, 2.0 * i / (points - 1) - 1.0));
  return out;
}

LambdaTradeoff lambda_tradeoff(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const std::vector<double>& lambdas,
                               const JaOptions& base) {
  if (lambdas.empty()) throw OptionError("lambdas is empty: give at least one λ");
  for (size_t i = 0; i < lambdas.size(); ++i) {
    if (!std::isfinite(lambdas[i]) || !(lambdas[i] > 0)) {
      throw OptionError("lambdas[" + std::to_string(i) + "] = " + format_number(lambdas[i]) + ": must be finite and > 0 (s⁻¹)");
    }
  }
  if (t.size() != y.rows()) {
    throw InputError("lambda_tradeoff: t has " + std::to_string(t.size()) + " times but y has " + std::to_string(y.rows()) +
                     " rows");
  }
  JaOptions options = base;
  options.bands = false;
  options.spline = false;
  LambdaTradeoff out;
  JaSmoother smoother;  // every λ fits the same samples: the buffers are reused
  for (double lambda : lambdas) {
    options.lambda = lambda;
    const JaSummary& s = smoother.smooth(t, y, options).summary;
    out.lambda.push_back(lambda);
    out.total_jerk.push_back(s.penalty);
    out.rms_error.push_back(std::sqrt(s.rss / static_cast<double>(s.samples)));
  }
  return out;
}

}  // namespace motionkit
