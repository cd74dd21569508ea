#pragma once
// The rest-to-rest minimum-jerk profile s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ and its rate 30τ²(1 − τ)²
// (formulas.md §2), templated on the scalar so that models/minimum_jerk.cpp (double) and the
// Ceres fits (Jets) evaluate the same expressions.

namespace motionkit::detail {

// s(τ), held at 0 before the movement and at 1 after it (C² at both ends).
template <typename S>
S minimum_jerk_shape(const S& tau) {
  if (!(tau > 0.0)) return S(0.0);
  if (!(tau < 1.0)) return S(1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

// ds/dτ = 30 τ²(1 − τ)², zero outside (0, 1); peak 1.875 at τ = ½.
template <typename S>
S minimum_jerk_shape_rate(const S& tau) {
  if (!(tau > 0.0) || !(tau < 1.0)) return S(0.0);
  const S q = tau * (1.0 - tau);
  return 30.0 * q * q;
}

}  // namespace motionkit::detail
