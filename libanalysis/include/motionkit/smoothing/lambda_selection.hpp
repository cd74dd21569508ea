#pragma once
// Automatic choice of the JA smoothing parameter λ (s⁻¹). See docs/smoothing.md.
//
//  gcv          generalised cross-validation: min (RSS/n) / (1 − dof/n)²
//  ml           marginal likelihood of the thrice-integrated white-noise prior (σ² profiled out)
//  discrepancy  the λ whose residual mean square equals the known noise variance (noise_sd)
//  per_order    one λ per derivative order k = 0…5: the minimiser of a spectral estimate of that
//               order's error, Σ_ω ω^{2k} [(1 − H)² S(ω) + H² N], H = λ⁶/(λ⁶ + ω⁶), with the
//               signal power S from the data's periodogram less the noise floor N (noise SD from
//               a GCV pilot fit). The best λ for crackle is smaller than the best λ for position.

#include <Eigen/Core>
#include <array>
#include <string>

#include "motionkit/smoothing/ja.hpp"

namespace motionkit {

enum class LambdaMode { fixed, gcv, ml, discrepancy, per_order };

// "fixed", "gcv", "ml", "discrepancy", "auto" (per_order). Throws OptionError otherwise.
LambdaMode parse_lambda_mode(const std::string& text);
const char* lambda_mode_name(LambdaMode mode);

// The smoothing parameter λ a smoother is asked for: a fixed value, or a rule that chooses it
// from the data (select_lambda). The default is the per-order automatic choice.
struct Lambda {
  LambdaMode mode = LambdaMode::per_order;
  double value = 0.0;  // s⁻¹, with mode = fixed: finite, > 0 (cutoff λ/2π Hz)

  static Lambda fixed(double per_second) { return {LambdaMode::fixed, per_second}; }
  static Lambda automatic(LambdaMode rule = LambdaMode::per_order) { return {rule, 0.0}; }
  bool is_fixed() const { return mode == LambdaMode::fixed; }
  // Throws OptionError naming the value and the rule (a fixed λ that is not finite and > 0).
  void validate() const;
  friend bool operator==(const Lambda&, const Lambda&) = default;
};

// "auto", "gcv", "ml", "discrepancy" or a number of s⁻¹ (finite, > 0), as --lambda takes it.
// Throws OptionError naming the text and the rule.
Lambda parse_lambda(const std::string& text);
// The inverse of parse_lambda: the rule's name, or the fixed value (format_number).
std::string lambda_name(const Lambda& lambda);

struct LambdaSearch {
  double min_cutoff_hz = 0.1;     // search range of the equivalent cutoff λ/2π, Hz, > 0
  double max_cutoff_fraction = 0.45;  // upper end as a fraction of the median sample rate, (0, 0.5]
  double max_cutoff_hz = 0.0;     // and at most this, Hz (0 = no cap beyond the fraction), ≥ 0
  int grid_points = 11;           // coarse log-spaced grid before the golden-section refinement, ≥ 5
  double noise_sd = 0.0;          // known per-sample noise SD (discrepancy; optional elsewhere)
  void validate() const;
};

struct LambdaChoice {
  LambdaMode mode = LambdaMode::per_order;
  std::array<double, 6> lambda{};  // s⁻¹, per derivative order (all equal except per_order)
  double criterion = 0.0;          // value of the criterion at the choice (per_order: order 0)
  double noise_sd = 0.0;           // estimated (or given) per-sample noise SD
  int evaluations = 0;             // smoother solves used
  bool at_bound = false;           // the choice sits at an end of the search range
  std::string message;             // one line for logs
};

// Chooses λ for samples y at times t (as ja_smooth) with the boundary handling of `base`.
LambdaChoice select_lambda(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const JaOptions& base,
                           LambdaMode mode, const LambdaSearch& search);

}  // namespace motionkit
