// The symbol's factorisation (ja_banded_steps.hpp): a(z) = c f(z) f(1/z).
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

#include "ja_banded_steps.hpp"

namespace motionkit::detail::banded {

std::optional<Cascade> factor_symbol(double lambda6) {
  // z³ a(z) = h(z) − μ (z − 1)⁶ with h(z) = z³ g(z) = (z + 26 z² + 66 z³ + 26 z⁴ + z⁵) / 120.
  // With z = 1 + u and u = λ̃ v (μ λ̃⁶ = 1): v⁶ = Σ_k h_k λ̃ᵏ vᵏ, h(1 + u) = Σ_k h_k uᵏ; for small λ̃
  // the roots are v ≈ the sixth roots of unity, so the monic polynomial is well scaled.
  const double lt = std::pow(lambda6, 1.0 / 6);
  const double a[6] = {0, 1, 26, 66, 26, 1};
  double hk[6] = {};
  for (int power = 1; power <= 5; ++power) {
    double binomial = 1.0;
    for (int k = 0; k <= power; ++k) {
      hk[k] += a[power] * binomial / 120;
      binomial = binomial * (power - k) / (k + 1);
    }
  }
  double coeff[6];  // of vᵏ on the right-hand side
  for (int k = 0; k < 6; ++k) coeff[k] = hk[k] * std::pow(lt, k);
  Eigen::Matrix<double, 6, 6> companion = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < 5; ++k) companion(k + 1, k) = 1.0;
  for (int k = 0; k < 6; ++k) companion(k, 5) = coeff[k];
  const Eigen::EigenSolver<Eigen::Matrix<double, 6, 6>> eigen(companion, false);
  using Complex = std::complex<double>;
  std::vector<Complex> inside;
  for (int r = 0; r < 6; ++r) {
    Complex v = eigen.eigenvalues()(r);
    for (int iteration = 0; iteration < 4; ++iteration) {  // Newton on F(v) = v⁶ − Σ coeff_k vᵏ
      Complex f = v * v * v * v * v * v, df = 6.0 * v * v * v * v * v;
      Complex power = 1.0;
      for (int k = 0; k < 6; ++k) {
        f -= coeff[k] * power;
        if (k < 5) df -= static_cast<double>(k + 1) * coeff[k + 1] * power;
        power *= v;
      }
      const Complex step = f / df;
      if (!std::isfinite(step.real()) || !std::isfinite(step.imag())) break;
      v -= step;
    }
    const Complex u = lt * v;
    if (std::abs(1.0 + u) < 1.0) inside.push_back(u);
  }
  // The symbol is positive on the unit circle and its roots come in pairs (z, 1/z): three inside
  // (anything else would be a failed eigenvalue solve; the state-space form then solves).
  if (inside.size() != 3) return std::nullopt;
  // Section 1 takes the root nearest the real axis (one of a conjugate-closed triple is real).
  std::sort(inside.begin(), inside.end(), [](Complex x, Complex y) { return std::abs(x.imag()) < std::abs(y.imag()); });
  Cascade out;
  out.p = 1.0 + inside[0].real();
  out.one_minus_p = -inside[0].real();
  out.r2 = ((1.0 + inside[1]) * (1.0 + inside[2])).real();
  out.q = (inside[1] * inside[2]).real();
  for (int k = 0; k < 3; ++k) out.roots[static_cast<size_t>(k)] = 1.0 + (k == 0 ? Complex(inside[0].real(), 0.0) : inside[static_cast<size_t>(k)]);
  return out;
}

}  // namespace motionkit::detail::banded
