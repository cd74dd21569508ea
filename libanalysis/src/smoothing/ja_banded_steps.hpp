#pragma once
// Internal: the steps of the banded JA solve (ja_banded.hpp), one source file each:
//
//   ja_banded_symbol.cpp      factor_symbol: a(z) = c f(z) f(1/z), the three roots inside
//   ja_banded_cascade.hpp/.cpp  apply_cascades, impulse_response: (c F Fᵀ)⁻¹ as a causal and
//                             an anticausal recursion
//   ja_banded_corner.cpp      BandedJa::factor_corners, apply_inverse: the corners U C Uᵀ by
//                             the Woodbury identity, giving μ A⁻¹
//   ja_banded_refine.cpp      BandedJa::refine and its residuals: η to its last bit
//   ja_banded_kinematics.cpp  BandedJa::kinematics: derivatives at the knots from y, e and γ
//   ja_banded.cpp             BandedJa::solve (the steps in order), RSS, penalty, dof, log det
//
// Everything here works in scaled time (unit steps), on one system of m = N − 3 unknowns.

#include <Eigen/Core>
#include <array>
#include <complex>
#include <optional>
#include <vector>

namespace motionkit::detail::banded {

using Wide = long double;

// G_jk = ∫ B_j B_k for |j − k| = 0, 1, 2 (cardinal quadratic B-splines: the quintic B-spline
// at the integers).
inline constexpr double g0 = 66.0 / 120, g1 = 26.0 / 120, g2 = 1.0 / 120;

// The factored symbol: a(z) = g(z) + μ (2 − z − z⁻¹)³ = c f(z) f(1/z), f(z) = Π_k (1 − p_k z),
// |p_k| < 1. The recursion (c F Fᵀ)⁻¹ applies: section 1 is x_n = b_n + p x_{n−1}; section 2,
// the other two roots, in delta form d_n = x_n + r2 d_{n−1} − q z_{n−1}, z_n = z_{n−1} + d_n,
// with r2 = p₂ p₃ and q = (1 − p₂)(1 − p₃).
struct Cascade {
  double p = 0.0, r2 = 0.0, q = 0.0;
  double one_minus_p = 0.0;                     // −u₁, kept apart from p for precision
  std::array<std::complex<double>, 3> roots{};  // p_k, |p_k| < 1 (p₁ real)
  // c from a(1) = g(1) = 1 = c f(1)², f(1) = Π (1 − p_k) = −u₁ q.
  double c() const {
    const double f_at_1 = one_minus_p * q;
    return 1.0 / (f_at_1 * f_at_1);
  }
};

// The roots of the symbol for λ̃⁶ = lambda6 > 0, found as u_k = p_k − 1 to full relative
// precision (eigenvalues of a well-scaled companion matrix, then Newton). nullopt when the
// eigenvalue solve does not give exactly three roots inside the unit circle.
std::optional<Cascade> factor_symbol(double lambda6);

// One step of the cascade 1 / ((1 − p z⁻¹)(1 − p₂ z⁻¹)(1 − p₃ z⁻¹)): section 1 x, section 2 in
// delta form (d, z); returns the output z.
template <class T>
T cascade_step(T in, T& x1, T& dd, T& z, double p, double r2, double q) {
  x1 = in + p * x1;
  dd = x1 + r2 * dd - q * z;
  z += dd;
  return z;
}

// The impulse response h of F⁻¹ (h₀ = 1) over at most m rows, in long double, until it has
// decayed to 1e-20 of its peak (at least 33 rows). Its length is the decay length.
std::vector<Wide> impulse_response(const Cascade& cascade, Eigen::Index m);

// apply_cascades (ja_banded_cascade.hpp): F⁻ᵀ F⁻¹ by the two recursions.

// Δ³ of (v₀, v₁, v₂, v₃) = v₃ − 3v₂ + 3v₁ − v₀ as three rounds of first differences: on a
// finely sampled smooth sequence neighbours are within a factor 2, so each round is exact
// (Sterbenz) and only the rare round near a zero crossing rounds, by an ulp of a small value.
// (Grouped as (v₃ − v₀) + 3(v₁ − v₂) the product by 3 rounds at the size of a first difference.)
inline double third_difference(double v0, double v1, double v2, double v3) {
  const double f0 = v1 - v0, f1 = v2 - v1, f2 = v3 - v2;
  return (f2 - f1) - (f1 - f0);
}

// The same with the first differences exact (Knuth's two-sum: a − b = s + err): where the
// sequence changes sign its neighbours are not within a factor 2, and a first difference of η
// rounds at the size of η's change per step (1e-17 at λΔt = 0.025 against e ≈ 5e-4, which
// stalled the refinement at 1e-14 of the right-hand side); later rounds round at the size of
// a second or third difference, far smaller.
inline double third_difference_exact(double v0, double v1, double v2, double v3) {
  auto two_difference = [](double a, double b, double& err) {
    const double s = a - b, bb = s - a;
    err = (a - (s - bb)) - (b + bb);
    return s;
  };
  double e0, e1, e2;
  const double f0 = two_difference(v1, v0, e0), f1 = two_difference(v2, v1, e1), f2 = two_difference(v3, v2, e2);
  return ((f2 - f1) - (f1 - f0)) + ((e2 - e1) - (e1 - e0));
}

// Central second difference v₋ − 2v₀ + v₊ as a difference of first differences.
inline double second_difference(double before, double at, double after) { return (after - at) - (at - before); }

}  // namespace motionkit::detail::banded
