// comparison_fir: the cutoff capped below Nyquist, one cutoff period of taps (odd, 3 to a third
// of the samples), a result fir_smooth accepts, and bad arguments named.

#include "motionkit/smoothing/comparison_fir.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

TEST(ComparisonFir, OneCutoffPeriodOfTaps) {
  const FirOptions o = comparison_fir(4.0, 100.0, 1000);
  EXPECT_EQ(o.cutoff_hz, 4.0);
  EXPECT_EQ(o.taps, 25);  // 100 / 4 = 25, odd
  EXPECT_EQ(comparison_fir(5.0, 100.0, 1000).taps, 21);  // 20 → the odd number above
  EXPECT_NO_THROW(o.validate(100.0));
}

TEST(ComparisonFir, CutoffBelowNyquistAndTapsWithinTheRecording) {
  const FirOptions fast = comparison_fir(80.0, 100.0, 1000);
  EXPECT_EQ(fast.cutoff_hz, 40.0);
  EXPECT_EQ(fast.taps, 3);
  EXPECT_NO_THROW(fast.validate(100.0));
  const FirOptions slow = comparison_fir(0.5, 100.0, 60);
  EXPECT_EQ(slow.taps, 21);  // 201 wanted; a third of 60 samples, odd
  EXPECT_EQ(comparison_fir(0.5, 100.0, 3).taps, 3);
  for (Eigen::Index n : {3, 4, 10, 61, 1000}) {
    for (double cutoff : {0.1, 1.0, 7.0, 100.0}) {
      const FirOptions f = comparison_fir(cutoff, 120.0, n);
      EXPECT_EQ(f.taps % 2, 1) << n << " " << cutoff;
      EXPECT_GE(f.taps, 3);
      EXPECT_LE(f.taps, std::max<Eigen::Index>(3, n / 3 | 1));
      EXPECT_NO_THROW(f.validate(120.0));
    }
  }
}

TEST(ComparisonFir, FiltersAnEvenRecording) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(200, 0.0, 1.99);
  Eigen::MatrixXd y(200, 1);
  for (Eigen::Index i = 0; i < 200; ++i) y(i, 0) = std::sin(2 * M_PI * t[i]);
  const FirOptions o = comparison_fir(6.0, even_rate(t, y, "fir"), t.size());
  const Kinematics k = fir_smooth(t, y, o);
  EXPECT_EQ(o.taps, 17);  // 100 Hz / 6 Hz ≈ 16.7
  // A 1 Hz sine passes the 6 Hz low-pass: away from the ends the filtered values follow it
  // within the short window's passband droop (≈ 3 % at 1 Hz for 17 taps).
  for (Eigen::Index i = 50; i < 150; ++i) EXPECT_NEAR(k.value[0](i, 0), y(i, 0), 0.04) << i;
}

TEST(ComparisonFir, NamesBadArguments) {
  try {
    comparison_fir(0.0, 100.0, 100);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "cutoff_hz = 0: must be finite and > 0");
  }
  EXPECT_THROW(comparison_fir(std::nan(""), 100.0, 100), OptionError);
  EXPECT_THROW(comparison_fir(5.0, -1.0, 100), OptionError);
  EXPECT_THROW(comparison_fir(5.0, 100.0, 2), OptionError);
}

}  // namespace
}  // namespace motionkit
