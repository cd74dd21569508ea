// The baselines against SciPy 1.10 (tests/data/scipy/make_reference.py made the vectors).

#include "motionkit/smoothing/baselines.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "motionkit/core/error.hpp"
#include "motionkit/smoothing/filtering.hpp"

namespace motionkit {
namespace {

// A numeric CSV with a header line, as rows × columns.
Eigen::MatrixXd load(const std::string& name) {
  std::ifstream in(std::string(MOTIONKIT_TEST_DATA) + "/scipy/" + name);
  EXPECT_TRUE(in) << name;
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    rows.emplace_back();
    while (std::getline(ss, cell, ',')) rows.back().push_back(std::stod(cell));
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(rows.front().size()));
  for (size_t i = 0; i < rows.size(); ++i) {
    for (size_t j = 0; j < rows[i].size(); ++j) m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j];
  }
  return m;
}

double relative(const Eigen::MatrixXd& got, const Eigen::MatrixXd& want) {
  EXPECT_EQ(got.rows(), want.rows());
  EXPECT_EQ(got.cols(), want.cols());
  return (got - want).cwiseAbs().maxCoeff() / want.cwiseAbs().maxCoeff();
}

struct Input {
  Eigen::VectorXd t;
  Eigen::MatrixXd x;
};
Input input() {
  const Eigen::MatrixXd m = load("input.csv");
  return {m.col(0), m.rightCols(2)};
}

TEST(Baselines, FirwinMatchesScipy) {
  EXPECT_LT(relative(fir_lowpass({25, 2.0, "hamming"}, 100.0), load("firwin_25_2hz_hamming.csv")), 1e-13);
  for (const char* window : {"hann", "blackman", "boxcar"}) {
    EXPECT_LT(relative(fir_lowpass({15, 5.0, window}, 100.0), load(std::string("firwin_15_5hz_") + window + ".csv")), 1e-13)
        << window;
  }
}

TEST(Baselines, ButterMatchesScipy) {
  for (auto [order, cutoff] : {std::pair{2, 5}, {4, 6}, {6, 10}}) {
    const auto [b, a] = butterworth_lowpass({order, static_cast<double>(cutoff), false}, 100.0);
    const Eigen::MatrixXd want = load("butter_" + std::to_string(order) + "_" + std::to_string(cutoff) + "hz.csv");
    EXPECT_LT(relative(b, want.col(0)), 1e-11) << order;
    EXPECT_LT(relative(a, want.col(1)), 1e-11) << order;
  }
}

TEST(Baselines, FiltfiltLfilterZiAndGradientMatchScipy) {
  const Input in = input();
  const auto [b, a] = butterworth_lowpass({4, 6.0, false}, 100.0);
  EXPECT_LT(relative(lfilter_zi(b, a), load("lfilter_zi_butter_4_6hz.csv")), 1e-11);
  EXPECT_LT(relative(filtfilt(b, a, in.x), load("butter_filtfilt.csv")), 1e-10);
  const Eigen::VectorXd fir = fir_lowpass({25, 2.0, "hamming"}, 100.0);
  const Eigen::MatrixXd smoothed = filtfilt(fir, Eigen::VectorXd::Ones(1), in.x);
  EXPECT_LT(relative(smoothed, load("fir_filtfilt.csv")), 1e-12);
  const Eigen::MatrixXd g = load("fir_gradient.csv");
  const Kinematics k = fir_smooth(in.t, in.x, {25, 2.0, "hamming"});
  EXPECT_LT(relative(k.value[1], g.leftCols(2)), 1e-10);
  EXPECT_LT(relative(k.value[2], g.rightCols(2)), 1e-10);
  const Eigen::MatrixXd uneven = load("gradient_uneven.csv");
  EXPECT_LT(relative(gradient(in.x.col(0), uneven.col(0)), uneven.col(1)), 1e-12);
}

TEST(Baselines, SavitzkyGolayMatchesScipyForEveryOrder) {
  const Input in = input();
  SavitzkyGolayOptions o;
  o.window_samples = 21;
  o.poly = 5;
  const Kinematics k = savitzky_golay(in.t, in.x, o);
  const Eigen::MatrixXd want = load("savgol_21_5.csv");
  for (int order = 0; order < 6; ++order) {
    EXPECT_LT(relative(k.value[static_cast<size_t>(order)], want.middleCols(2 * order, 2)), 1e-9) << "order " << order;
  }
  o.poly = 3;
  const Kinematics low = savitzky_golay(in.t, in.x, o);
  EXPECT_TRUE(low.value[4].array().isNaN().all()) << "orders above the polynomial are not available";
  EXPECT_TRUE(low.value[3].allFinite());
}

TEST(Baselines, DualPassCorrectionPutsTheCombinedHalfPowerAtTheCutoff) {
  // |H(f)|⁴ of the two passes at the cutoff is 1/2 with the correction.
  const double rate = 200.0, cutoff = 8.0;
  for (int order : {2, 4, 6}) {
    const auto [b, a] = butterworth_lowpass({order, cutoff, true}, rate);
    const std::complex<double> z = std::exp(std::complex<double>(0, 2 * M_PI * cutoff / rate));
    std::complex<double> num = 0, den = 0;
    for (Eigen::Index i = 0; i < b.size(); ++i) {
      num += b(i) * std::pow(z, -static_cast<double>(i));
      den += a(i) * std::pow(z, -static_cast<double>(i));
    }
    EXPECT_NEAR(std::pow(std::abs(num / den), 4), 0.5, 1e-9) << "order " << order;
  }
}

TEST(Baselines, UnevenSamplingGapsAndBadOptionsAreRefused) {
  Input in = input();
  in.t(10) += 0.003;
  try {
    fir_smooth(in.t, in.x, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fir needs even sampling"), std::string::npos) << e.what();
  }
  in = input();
  in.x(5, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(butterworth_smooth(in.t, in.x, {}), InputError);
  EXPECT_THROW(fir_lowpass({24, 2.0, "hamming"}, 100), OptionError);
  EXPECT_THROW(fir_lowpass({25, 60.0, "hamming"}, 100), OptionError);
  EXPECT_THROW(butterworth_lowpass({3, 5.0, false}, 100), OptionError);
  EXPECT_THROW(filtfilt(Eigen::VectorXd::Ones(25) / 25, Eigen::VectorXd::Ones(1), Eigen::MatrixXd::Zero(50, 1)), InputError);
}

}  // namespace
}  // namespace motionkit
