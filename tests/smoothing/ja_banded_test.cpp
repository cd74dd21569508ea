// Each step of the JA solve against a dense solve of the same small system in long double
// (Eigen, N ≈ 5…40): the banded form's symbol factorisation, cascades, corner correction,
// refinement and kinematics (smoothing/ja_banded_steps.hpp), and the state-space
// factorisation of JaSystem::solve on uneven steps with fixed ends (smoothing/ja_system.hpp).
//
// Tolerances follow from the conditioning: a backward-stable solve in double carries a relative
// error up to ≈ κ ε (ε = 2.2e-16), κ the condition number of the matrix solved, computed here
// from the dense matrix; the long-double reference is off by ≈ κ · 1.1e-19, far below.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/QR>
#include <cmath>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include "smoothing/ja_banded.hpp"
#include "smoothing/ja_banded_cascade.hpp"
#include "smoothing/ja_system.hpp"

namespace motionkit::detail {
namespace {

using Wide = long double;
using WideMatrix = Eigen::Matrix<Wide, Eigen::Dynamic, Eigen::Dynamic>;
using WideVector = Eigen::Matrix<Wide, Eigen::Dynamic, 1>;
constexpr double eps = std::numeric_limits<double>::epsilon();

// Smooth signals plus noise at unit steps, d columns.
Eigen::MatrixXd samples(Eigen::Index n, Eigen::Index d, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1e-2);
  Eigen::MatrixXd y(n, d);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index c = 0; c < d; ++c) y(i, c) = std::sin(0.11 * (c + 1) * i + c) + 0.3 * std::cos(0.05 * i) + noise(rng);
  }
  return y;
}

WideMatrix g_matrix(Eigen::Index m) {  // G_jk = ∫ B_j B_k
  WideMatrix g = WideMatrix::Zero(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    g(j, j) = banded::g0;
    if (j + 1 < m) g(j, j + 1) = g(j + 1, j) = banded::g1;
    if (j + 2 < m) g(j, j + 2) = g(j + 2, j) = banded::g2;
  }
  return g;
}

WideMatrix q_matrix(Eigen::Index n) {  // (Qᵀ y)_j = y_{j+3} − 3 y_{j+2} + 3 y_{j+1} − y_j
  WideMatrix q = WideMatrix::Zero(n, n - 3);
  for (Eigen::Index j = 0; j + 3 < n; ++j) {
    q(j, j) = -1;
    q(j + 1, j) = 3;
    q(j + 2, j) = -3;
    q(j + 3, j) = 1;
  }
  return q;
}

// A = G + μ Qᵀ W̃⁻¹ Q, W̃ = diag(½, 1, …, 1, ½).
WideMatrix a_matrix(Eigen::Index n, Wide mu) {
  WideVector w_inv = WideVector::Ones(n);
  w_inv(0) = w_inv(n - 1) = 2;
  const WideMatrix q = q_matrix(n);
  return g_matrix(n - 3) + mu * q.transpose() * w_inv.asDiagonal() * q;
}

Wide condition(const WideMatrix& symmetric) {
  const Eigen::SelfAdjointEigenSolver<WideMatrix> eigen(symmetric, Eigen::EigenvaluesOnly);
  const WideVector v = eigen.eigenvalues().cwiseAbs();
  return v.maxCoeff() / v.minCoeff();
}

double relative_error(const WideMatrix& got, const WideMatrix& want) {
  return static_cast<double>((got - want).cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff());
}

// F: the unit lower-triangular Toeplitz matrix of f(z) = Π (1 − p_k z), m × m.
WideMatrix f_matrix(const banded::Cascade& cascade, Eigen::Index m) {
  using Complex = std::complex<Wide>;
  std::vector<Complex> f{Complex(1)};
  for (const auto& p : cascade.roots) {
    std::vector<Complex> next(f.size() + 1, Complex(0));
    for (size_t k = 0; k < f.size(); ++k) {
      next[k] += f[k];
      next[k + 1] -= Complex(p.real(), p.imag()) * f[k];
    }
    f = next;
  }
  WideMatrix out = WideMatrix::Zero(m, m);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (Eigen::Index k = 0; k < 4 && i + k < m; ++k) out(i + k, i) = f[static_cast<size_t>(k)].real();
  }
  return out;
}

const double scaled_lambdas[] = {0.03, 0.08, 0.3, 1.0, 4.0};  // λΔt

// The symbol: three roots inside the unit circle, c f(z) f(1/z) = a(z) on the unit circle,
// and A − c F Fᵀ nonzero only in the 3 × 3 corner and the last diagonal entry (U C Uᵀ).
TEST(BandedSteps, TheSymbolFactorsIntoTheCascadesAndTheCorners) {
  for (double lt : scaled_lambdas) {
    const double lambda6 = std::pow(lt, 6), mu = 1.0 / lambda6;
    const auto factored = banded::factor_symbol(lambda6);
    ASSERT_TRUE(factored) << lt;
    const banded::Cascade& s = *factored;
    for (const auto& p : s.roots) EXPECT_LT(std::abs(p), 1.0) << lt;
    for (int k = 0; k <= 16; ++k) {
      const Wide theta = Wide(3.14159265358979323846L) * k / 16;
      const std::complex<Wide> z = std::polar(Wide(1), theta);
      std::complex<Wide> f = 1;
      for (const auto& p : s.roots) f *= Wide(1) - std::complex<Wide>(p.real(), p.imag()) * z;
      const Wide a = banded::g0 + 2 * banded::g1 * std::cos(theta) + 2 * banded::g2 * std::cos(2 * theta) +
                     Wide(mu) * std::pow(2 - 2 * std::cos(theta), 3);
      // The roots carry ≈ ε relative to their distance from 1, a product of six such factors
      // (and c) ≈ 16 ε; near θ = 0, where a ≈ 1 ≪ μ, c |f|² cancels nothing.
      EXPECT_NEAR(static_cast<double>(Wide(s.c()) * std::norm(f) / a), 1.0, 1e-12) << lt << " θ = " << theta;
    }
    for (Eigen::Index n : {8, 23, 40}) {
      const Eigen::Index m = n - 3;
      const WideMatrix f = f_matrix(s, m);
      const WideMatrix corners = a_matrix(n, mu) - Wide(s.c()) * f * f.transpose();
      // The entries of c F Fᵀ are sums of products c f_j f_k of the roots' coefficients, each
      // off by the roots' error: a few ε relative to c Σ f_k² (the diagonal), measured up to
      // 80 ε at λΔt = 4.
      const double floor = 256 * eps * static_cast<double>(Wide(s.c()) * f.col(0).squaredNorm());
      for (Eigen::Index i = 0; i < m; ++i) {
        for (Eigen::Index j = 0; j < m; ++j) {
          const bool corner = (i < 3 && j < 3) || (i == m - 1 && j == m - 1);
          if (!corner) EXPECT_LT(std::abs(static_cast<double>(corners(i, j))), floor) << lt << " n " << n << " (" << i << ", " << j << ")";
        }
      }
      EXPECT_GT(std::abs(static_cast<double>(corners(m - 1, m - 1))), floor);  // the half weight of the last sample
    }
  }
}

// The cascades: F⁻ᵀ F⁻¹ b by the causal and anticausal recursions against the dense solve,
// for 1–3 columns; and the two-halves schedule (warm > 0) against the single pass.
TEST(BandedSteps, TheCascadesSolveTheToeplitzFactors) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (double lt : scaled_lambdas) {
    const banded::Cascade s = *banded::factor_symbol(std::pow(lt, 6));
    for (Eigen::Index m : {5, 17, 37}) {
      for (Eigen::Index d = 1; d <= 3; ++d) {
        Eigen::MatrixXd b(m, d);
        for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = uniform(rng);
        Eigen::MatrixXd x(m, d);
        banded::apply_cascades(s, b.data(), x.data(), m, m, d, 1.0, 0);
        const WideMatrix f = f_matrix(s, m), fft = f * f.transpose();
        const WideMatrix want = fft.ldlt().solve(b.cast<Wide>());
        const double kappa = static_cast<double>(condition(fft));
        EXPECT_LT(relative_error(x.cast<Wide>(), want), 4 * kappa * eps) << lt << " m " << m << " κ " << kappa;
      }
    }
    // Long enough for the two halves (m ≥ 4 warm): they agree with one pass to the response
    // that the late half misses, 1e-20 of its peak, i.e. to rounding.
    const Eigen::Index warm = static_cast<Eigen::Index>(banded::impulse_response(s, 100000).size());
    const Eigen::Index m = 4 * warm + 7;
    Eigen::MatrixXd b(m, 2), one(m, 2), halves(m, 2);
    for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = uniform(rng);
    banded::apply_cascades(s, b.data(), one.data(), m, m, 2, 0.5, 0);
    banded::apply_cascades(s, b.data(), halves.data(), m, m, 2, 0.5, warm);
    EXPECT_LT((one - halves).cwiseAbs().maxCoeff(), 1e-13 * one.cwiseAbs().maxCoeff()) << lt;
  }
}

// The impulse response of F⁻¹ is F⁻¹'s first column.
TEST(BandedSteps, TheImpulseResponseIsTheFirstColumnOfTheInverseFactor) {
  for (double lt : scaled_lambdas) {
    const banded::Cascade s = *banded::factor_symbol(std::pow(lt, 6));
    const std::vector<Wide> h = banded::impulse_response(s, 40);
    const WideMatrix f = f_matrix(s, 40);
    const WideVector want = f.triangularView<Eigen::Lower>().solve(WideVector::Unit(40, 0));
    ASSERT_GE(h.size(), 33u);
    for (size_t i = 0; i < h.size(); ++i) EXPECT_NEAR(static_cast<double>(h[i] - want(static_cast<Eigen::Index>(i))), 0.0, 1e-13) << lt << " " << i;
  }
}

// The corner correction: μ A⁻¹ b (cascades and the Woodbury term) against the dense solve.
TEST(BandedSteps, TheCornerCorrectionGivesTheInverseOfTheWholeMatrix) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (double lt : scaled_lambdas) {
    const double lambda6 = std::pow(lt, 6), mu = 1.0 / lambda6;
    for (Eigen::Index n : {8, 16, 29, 40}) {
      const Eigen::Index m = n - 3, d = 2;
      const Eigen::MatrixXd y = samples(n, d, 3);
      BandedJa banded;
      ASSERT_TRUE(banded.solve(y, lambda6, false)) << lt << " n " << n;
      ASSERT_EQ(banded.unknowns(), m);
      Eigen::MatrixXd b(m, d);
      for (Eigen::Index i = 0; i < b.size(); ++i) b.data()[i] = uniform(rng);
      Eigen::MatrixXd x(m, d);
      banded.apply_inverse(b.data(), x, m);
      const WideMatrix a = a_matrix(n, mu);
      const WideMatrix want = Wide(mu) * a.partialPivLu().solve(b.cast<Wide>());
      // The cascades' output (c F Fᵀ)⁻¹ b carries κ(c F Fᵀ) ε of its own size, and the Woodbury
      // term cancels part of it near the first end: the bound is that error relative to the
      // result, plus the solve's own κ(A) ε.
      const banded::Cascade cascade = *banded::factor_symbol(lambda6);
      const WideMatrix f = f_matrix(cascade, m), cff = Wide(cascade.c()) * f * f.transpose();
      const WideMatrix cascades = Wide(mu) * cff.ldlt().solve(b.cast<Wide>());
      // The symbol's own error (A − c F Fᵀ away from the corners, relative to A) enters times κ(A).
      const double kappa = static_cast<double>(condition(a)), kappa_cascades = static_cast<double>(condition(cff));
      const double cancellation = static_cast<double>(cascades.cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff());
      const WideMatrix mismatch = (a - cff).block(3, 3, m - 4, m - 4);
      const double symbol = static_cast<double>(mismatch.cwiseAbs().maxCoeff() / a.cwiseAbs().maxCoeff());
      EXPECT_LT(relative_error(x.cast<Wide>(), want), 4 * eps * (kappa + kappa_cascades * cancellation) + 4 * kappa * symbol)
          << lt << " n " << n << " κ " << kappa << " κ cascades " << kappa_cascades << " cancellation " << cancellation
          << " symbol " << symbol;
    }
  }
}

// The dense fit in long double: γ from A γ = Qᵀ y, e = r − y = −μ W̃⁻¹ Q γ.
WideMatrix dense_errors(const Eigen::MatrixXd& y, double mu) {
  const Eigen::Index n = y.rows();
  WideVector w_inv = WideVector::Ones(n);
  w_inv(0) = w_inv(n - 1) = 2;
  const WideMatrix q = q_matrix(n);
  const WideMatrix gamma = a_matrix(n, mu).partialPivLu().solve(q.transpose() * y.cast<Wide>());
  return -Wide(mu) * w_inv.asDiagonal() * q * gamma;
}

// The refinement: positions of the refined solve against the dense fit, to their last bits
// (relative to the data's range), whatever the error of the unrefined solve (≈ κ(A) ε of e).
TEST(BandedSteps, TheRefinementBringsThePositionsToTheirLastBits) {
  for (double lt : scaled_lambdas) {
    const double lambda6 = std::pow(lt, 6), mu = 1.0 / lambda6;
    for (Eigen::Index n : {16, 27, 40}) {
      const Eigen::Index d = 3;
      const Eigen::MatrixXd y = samples(n, d, 4);
      const WideMatrix e = dense_errors(y, mu);
      const WideMatrix want = y.cast<Wide>() + e;
      const double range = y.cwiseAbs().maxCoeff();
      auto position_error = [&](const BandedJa& banded) {
        double worst = 0.0;
        for (Eigen::Index i = 0; i < n; ++i) {
          for (Eigen::Index c = 0; c < d; ++c) {
            worst = std::max(worst, std::abs(static_cast<double>(Wide(banded.position_at(i, c)) - want(i, c))));
          }
        }
        return worst / range;
      };
      BandedJa unrefined, refined;
      ASSERT_TRUE(unrefined.solve(y, lambda6, false));
      const double kappa = static_cast<double>(condition(a_matrix(n, mu)));
      const double e_size = static_cast<double>(e.cwiseAbs().maxCoeff()) / range;
      EXPECT_LT(position_error(unrefined), 4 * kappa * eps * e_size + 2 * eps) << lt << " n " << n;
      ASSERT_TRUE(refined.solve(y, lambda6, true)) << lt << " n " << n;
      // A position is rounded to ½ ulp of the range; the reference is off by κ · 1e-19 of e.
      EXPECT_LT(position_error(refined), 2 * eps + 4 * kappa * 1.1e-19 * e_size) << lt << " n " << n;
      // refine() on an unrefined solve reaches the refined solve's positions.
      ASSERT_TRUE(unrefined.refine());
      for (Eigen::Index i = 0; i < n; ++i) EXPECT_NEAR(unrefined.position_at(i, 0), refined.position_at(i, 0), 2 * eps * range);
    }
  }
}

// Derivatives 3–5 (rows) at the ends of the quintic Hermite piece between states a and b over
// unit length, in long double.
void hermite_wide(const Eigen::Matrix<Wide, 3, 1>& a, const Eigen::Matrix<Wide, 3, 1>& b, Wide* left, Wide* right) {
  const Wide d0 = b(0) - a(0) - a(1) - a(2) / 2, d1 = b(1) - a(1) - a(2), d2 = b(2) - a(2);
  const Wide c3 = (20 * d0 - 8 * d1 + d2) / 2, c4 = (-30 * d0 + 14 * d1 - 2 * d2) / 2, c5 = (12 * d0 - 6 * d1 + d2) / 2;
  left[0] = 6 * c3, left[1] = 24 * c4, left[2] = 120 * c5;
  right[0] = 6 * c3 + 24 * c4 + 60 * c5, right[1] = 24 * c4 + 120 * c5, right[2] = 120 * c5;
}

// The dense state-space fit in long double: states x_i = (r, r', r'') minimising
// Σ |M (x_{i+1} − Φ(h_i) x_i)|² + λ̃⁶ Σ w̃_i (x_i,0 − y_i)² over the free entries (`fixed`:
// entry 3 i + k → value), one coordinate, by Householder QR of the stacked least-squares
// problem (the square-root form: cond(R) = √cond(H)). States N × 3, log det H = 2 Σ log |R_jj|
// and H⁻¹ = R⁻¹ R⁻ᵀ over all entries (0 at fixed ones).
struct DenseFit {
  WideMatrix states;
  Wide log_det = 0;
  WideMatrix covariance;
};

DenseFit dense_state_space(const Eigen::VectorXd& tau, const Eigen::VectorXd& w, const Eigen::VectorXd& y, double lambda6,
                           const std::vector<std::pair<Eigen::Index, double>>& fixed) {
  const Eigen::Index n = tau.size(), size = 3 * n;
  std::vector<bool> is_fixed(static_cast<size_t>(size), false);
  for (const auto& [index, value] : fixed) is_fixed[static_cast<size_t>(index)] = true;
  WideMatrix j = WideMatrix::Zero(3 * (n - 1) + n, size);
  WideVector b = WideVector::Zero(j.rows());
  for (Eigen::Index i = 0; i + 1 < n; ++i) {
    // M(h) = L⁻¹ D⁻¹, Q(1) = L Lᵀ, D = diag(h^{5/2}, h^{3/2}, h^{1/2}) (ja_system.cpp).
    const Wide h = tau(i + 1) - tau(i);
    Eigen::Matrix<Wide, 3, 3> q1, phi;
    q1 << Wide(1) / 20, Wide(1) / 8, Wide(1) / 6, Wide(1) / 8, Wide(1) / 3, Wide(1) / 2, Wide(1) / 6, Wide(1) / 2, 1;
    const Eigen::Matrix<Wide, 3, 3> l = q1.llt().matrixL();
    const Eigen::Matrix<Wide, 3, 1> d_inv(std::pow(h, Wide(-2.5)), std::pow(h, Wide(-1.5)), std::pow(h, Wide(-0.5)));
    const Eigen::Matrix<Wide, 3, 3> root = l.triangularView<Eigen::Lower>().solve(Eigen::Matrix<Wide, 3, 3>::Identity()) * d_inv.asDiagonal();
    phi << 1, h, h * h / 2, 0, 1, h, 0, 0, 1;
    j.block(3 * i, 3 * i, 3, 3) = -root * phi;
    j.block(3 * i, 3 * i + 3, 3, 3) = root;
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (w(i) > 0 && !is_fixed[static_cast<size_t>(3 * i)]) {
      const Wide a = std::sqrt(Wide(lambda6) * w(i));
      j(3 * (n - 1) + i, 3 * i) = a;
      b(3 * (n - 1) + i) = a * y(i);
    }
  }
  WideVector known = WideVector::Zero(size);
  for (const auto& [index, value] : fixed) known(index) = value;
  b -= j * known;
  std::vector<Eigen::Index> free;
  for (Eigen::Index k = 0; k < size; ++k) {
    if (!is_fixed[static_cast<size_t>(k)]) free.push_back(k);
  }
  const auto count = static_cast<Eigen::Index>(free.size());
  WideMatrix jf(j.rows(), count);
  for (Eigen::Index a = 0; a < count; ++a) jf.col(a) = j.col(free[static_cast<size_t>(a)]);
  const Eigen::HouseholderQR<WideMatrix> qr(jf);
  const WideVector xf = qr.solve(b);
  const WideMatrix r = qr.matrixQR().topRows(count).triangularView<Eigen::Upper>();
  const WideMatrix r_inv = r.triangularView<Eigen::Upper>().solve(WideMatrix::Identity(count, count));
  const WideMatrix inv = r_inv * r_inv.transpose();
  DenseFit out;
  out.states = WideMatrix::Zero(n, 3);
  out.covariance = WideMatrix::Zero(size, size);
  WideVector x = known;
  for (Eigen::Index a = 0; a < count; ++a) {
    x(free[static_cast<size_t>(a)]) = xf(a);
    for (Eigen::Index c = 0; c < count; ++c) out.covariance(free[static_cast<size_t>(a)], free[static_cast<size_t>(c)]) = inv(a, c);
  }
  for (Eigen::Index i = 0; i < n; ++i) out.states.row(i) = x.segment(3 * i, 3).transpose();
  out.log_det = 2 * r.diagonal().array().abs().log().sum();
  return out;
}

// The kinematics: orders 0–5 at the knots from y, e and γ against the dense state-space fit
// (orders 3–5 from its quintic pieces; the fifth as the mean of the pieces on either side).
TEST(BandedSteps, TheKinematicsAgreeWithTheDenseFit) {
  for (double lt : {0.08, 0.3, 1.0, 4.0}) {
    const double lambda6 = std::pow(lt, 6);
    for (Eigen::Index n : {16, 31, 40}) {
      const Eigen::Index d = 2;
      const Eigen::MatrixXd y = samples(n, d, 5);
      BandedJa banded;
      ASSERT_TRUE(banded.solve(y, lambda6, true));
      Kinematics k;
      for (auto& v : k.value) v.resize(n, d);
      banded.kinematics(k, {1, 1, 1, 1, 1, 1}, 5);
      Eigen::VectorXd w = Eigen::VectorXd::Ones(n);
      w(0) = w(n - 1) = 0.5;
      const Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(n, 0, static_cast<double>(n - 1));
      for (Eigen::Index c = 0; c < d; ++c) {
        const DenseFit fit = dense_state_space(tau, w, y.col(c), lambda6, {});
        // The banded form's derivatives carry a few ε, growing like (1 + 1/λ̃)ᵏ through the
        // differences of y and e that form order k. The reference's states carry
        // cond(R) · 1.1e-19 of order 0's range, cond(R) = √cond(H) ≈ (π/λ̃)³ (ja_system.hpp),
        // and its quintic pieces multiply that by up to 720 (the Hermite coefficients) relative
        // to order 0: relative to order k's range, times range₀ / range_k.
        const double root_kappa = std::pow(3.1416 / std::min(lt, 1.0), 3);
        WideMatrix want(n, 6);
        want.leftCols(3) = fit.states;
        for (Eigen::Index i = 0; i < n; ++i) {
          Wide left[3] = {0, 0, 0}, right[3] = {0, 0, 0}, before[3] = {0, 0, 0}, after[3] = {0, 0, 0};
          if (i + 1 < n) hermite_wide(fit.states.row(i).transpose(), fit.states.row(i + 1).transpose(), after, right);
          if (i > 0) hermite_wide(fit.states.row(i - 1).transpose(), fit.states.row(i).transpose(), left, before);
          for (int o = 0; o < 2; ++o) want(i, 3 + o) = i + 1 < n ? after[o] : before[o];  // continuous
          want(i, 5) = i == 0 ? after[2] : i + 1 == n ? before[2] : (before[2] + after[2]) / 2;
        }
        for (int order = 0; order < 6; ++order) {
          const double scale = static_cast<double>(want.col(order).cwiseAbs().maxCoeff());
          const double ranges = static_cast<double>(want.col(0).cwiseAbs().maxCoeff()) / scale;
          const double tolerance = 64 * eps * std::pow(1 + 1 / lt, order) + 720 * root_kappa * 1.1e-19 * ranges;
          for (Eigen::Index i = 0; i < n; ++i) {
            EXPECT_NEAR(k.value[static_cast<size_t>(order)](i, c) / scale, static_cast<double>(want(i, order)) / scale, tolerance)
                << "λΔt " << lt << " n " << n << " order " << order << " knot " << i;
          }
        }
      }
    }
  }
}

// JaSystem::solve's state-space form (steady stretch, interior and end knots, refinement) on
// uneven steps with fixed ends against the dense fit: states, log det H and the blocks of H⁻¹.
TEST(StateSpaceSteps, TheFactorisationAgreesWithTheDenseFit) {
  struct Case {
    Eigen::Index n;
    JaBoundary boundary;
    bool even;  // an even stretch long enough for the transform to freeze (≈ 40 knots at λΔt = 0.6)
  };
  for (const Case& c : {Case{5, JaBoundary::free, false}, Case{12, JaBoundary::rest, false}, Case{40, JaBoundary::given, false},
                        Case{33, JaBoundary::free, false}, Case{200, JaBoundary::rest, true}}) {
    for (double lambda : {3.0, 20.0, 60.0}) {
      std::mt19937 rng(static_cast<unsigned>(c.n));
      std::uniform_real_distribution<double> step(0.6, 1.5);
      Eigen::VectorXd t(c.n);
      t(0) = 0.0;
      for (Eigen::Index i = 1; i < c.n; ++i) t(i) = t(i - 1) + 0.01 * (c.even && i > 4 ? 1.0 : step(rng));
      const Eigen::MatrixXd y = samples(c.n, 1, 6) * 0.1;
      EndState start, end;
      start.position = Eigen::VectorXd::Constant(1, 0.02);
      end.velocity = Eigen::VectorXd::Constant(1, -0.5);
      JaSystem system(t, y, c.boundary, start, end);
      system.use_state_space();
      system.solve(lambda, true);
      system.compute_marginals(true);
      const double s = system.scale();
      std::vector<std::pair<Eigen::Index, double>> fixed;
      if (c.boundary == JaBoundary::rest) fixed = {{1, 0.0}, {2, 0.0}, {3 * (c.n - 1) + 1, 0.0}, {3 * (c.n - 1) + 2, 0.0}};
      if (c.boundary == JaBoundary::given) fixed = {{0, 0.02}, {3 * (c.n - 1) + 1, -0.5 * s}};
      const DenseFit fit = dense_state_space(system.tau(), system.weights(), system.data().col(0), system.lambda_scaled6(), fixed);
      // The square-root form solves with cond(R) = √cond(H) ≈ (π/λ̃)³ (ja_system.hpp): the
      // states carry ≈ cond(R) ε of each order's range (the refinement's gradient is exact to
      // long double, its correction is solved with R), the reference cond(R) · 1.1e-19.
      const double lt = lambda * s;
      const double root_kappa = std::pow(3.1416 / std::min(lt, 1.0), 3);
      for (int order = 0; order < 3; ++order) {
        const double scale = static_cast<double>(fit.states.col(order).cwiseAbs().maxCoeff());
        for (Eigen::Index i = 0; i < c.n; ++i) {
          const double got = system.states()[static_cast<size_t>(i)](order, 0);
          EXPECT_NEAR(got / scale, static_cast<double>(fit.states(i, order)) / scale, 64 * eps + 4 * root_kappa * eps)
              << "n " << c.n << " λ " << lambda << " order " << order << " knot " << i;
        }
      }
      // log det H = 2 Σ log |R_jj|: each of the 3N pivots carries ≈ cond(R) ε.
      EXPECT_NEAR(system.log_det(), static_cast<double>(fit.log_det), 4 * 3 * static_cast<double>(c.n) * root_kappa * eps);
      // Marginals: the diagonal blocks of H⁻¹ = R⁻¹ R⁻ᵀ, ≈ cond(R) ε relative to each block's
      // largest entry, and on a steady stretch the recursion stops once Σ has converged to
      // JaSolveThresholds::steady_covariance.
      double worst = 0.0;
      for (Eigen::Index i = 0; i < c.n; ++i) {
        const Eigen::Matrix3d got = system.marginals()[static_cast<size_t>(i)];
        const WideMatrix want = fit.covariance.block(3 * i, 3 * i, 3, 3);
        const double scale = static_cast<double>(want.cwiseAbs().maxCoeff());
        worst = std::max(worst, static_cast<double>((got.cast<Wide>() - want).cwiseAbs().maxCoeff()) / scale);
      }
      EXPECT_LT(worst, 64 * root_kappa * eps + 16 * ja_solve_thresholds.steady_covariance) << "n " << c.n << " λ " << lambda;
    }
  }
}

}  // namespace
}  // namespace motionkit::detail
