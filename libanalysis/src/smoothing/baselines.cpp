#include "motionkit/smoothing/baselines.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/smoothing/filtering.hpp"

namespace motionkit {
namespace {

void check_cutoff(const char* method, double cutoff_hz, double rate_hz) {
  if (!(cutoff_hz > 0) || !(cutoff_hz < rate_hz / 2)) {
    throw OptionError(std::string(method) + " cutoff = " + format_number(cutoff_hz) + " Hz: must be > 0 and below the Nyquist frequency " +
                      format_number(rate_hz / 2) + " Hz");
  }
}

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(M_PI * x) / (M_PI * x); }

// Coefficients of Π (x − r_k), highest power first (numpy.poly).
std::vector<std::complex<double>> poly(const std::vector<std::complex<double>>& roots) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& r : roots) {
    std::vector<std::complex<double>> next(c.size() + 1, 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
      next[i] += c[i];
      next[i + 1] -= r * c[i];
    }
    c = next;
  }
  return c;
}

// Position and derivatives 1–5 of a filtered signal: repeated central differences.
Kinematics differentiate(const Eigen::VectorXd& t, const Eigen::MatrixXd& filtered) {
  Kinematics k;
  k.t = t;
  k.value[0] = filtered;
  for (size_t order = 1; order < 6; ++order) k.value[order] = gradient(k.value[order - 1], t);
  return k;
}

}  // namespace

double even_rate(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const std::string& method) {
  detail::check_rows(method, "t", t.size(), "y", y.rows());
  detail::check_at_least(method, "y columns", y.cols(), 1);
  if (t.size() < 2) throw InputError(method + " needs at least 2 samples");
  const double step = (t(t.size() - 1) - t(0)) / static_cast<double>(t.size() - 1);
  for (Eigen::Index i = 1; i < t.size(); ++i) {
    const double h = t(i) - t(i - 1);
    if (std::abs(h - step) > 1e-6 * step) {
      throw InputError(method + " needs even sampling; step " + format_number(h) + " s at sample " + std::to_string(i) +
                       " differs from the mean step " + format_number(step) + " s (use ja, which handles uneven sampling)");
    }
  }
  for (Eigen::Index i = 0; i < y.rows(); ++i) {
    if (y.row(i).array().isNaN().any()) {
      throw InputError(method + " cannot bridge gaps; sample " + std::to_string(i) + " is NaN (use ja, which does)");
    }
  }
  return 1.0 / step;
}

void FirOptions::validate(double rate_hz) const {
  if (taps < 3 || taps % 2 == 0) throw OptionError("taps = " + std::to_string(taps) + ": must be odd and ≥ 3");
  check_cutoff("fir", cutoff_hz, rate_hz);
  if (window != "hamming" && window != "hann" && window != "blackman" && window != "boxcar") {
    throw OptionError("window = '" + window + "': must be hamming, hann, blackman or boxcar");
  }
}

void ButterworthOptions::validate(double rate_hz) const {
  if (order < 2 || order > 12 || order % 2) throw OptionError("order = " + std::to_string(order) + ": must be even, 2–12");
  check_cutoff("butterworth", cutoff_hz, rate_hz);
}

int SavitzkyGolayOptions::samples(double rate_hz) const {
  if (window_samples > 0) return window_samples;
  const auto half = static_cast<int>(std::lround(window_s * rate_hz / 2));
  return 2 * half + 1;
}

void SavitzkyGolayOptions::validate(double rate_hz) const {
  if (poly < 1) throw OptionError("poly = " + std::to_string(poly) + ": must be ≥ 1");
  if (window_samples < 0 || (window_samples > 0 && window_samples % 2 == 0)) {
    throw OptionError("window = " + std::to_string(window_samples) + " samples: must be odd");
  }
  if (window_samples == 0 && !(window_s > 0)) throw OptionError("window = " + format_number(window_s) + " s: must be > 0");
  if (samples(rate_hz) <= poly) {
    throw OptionError("window = " + std::to_string(samples(rate_hz)) + " samples: must exceed poly = " + std::to_string(poly));
  }
}

Eigen::VectorXd fir_lowpass(const FirOptions& options, double rate_hz) {
  options.validate(rate_hz);
  const int n = options.taps;
  const double c = options.cutoff_hz / (rate_hz / 2);  // fraction of Nyquist
  const double alpha = 0.5 * (n - 1);
  Eigen::VectorXd h(n);
  for (int i = 0; i < n; ++i) {
    const double m = i - alpha;
    const double x = 2 * M_PI * i / (n - 1);
    double w = 1.0;  // symmetric windows (scipy.signal.get_window(..., fftbins=False))
    if (options.window == "hamming") w = 0.54 - 0.46 * std::cos(x);
    else if (options.window == "hann") w = 0.5 - 0.5 * std::cos(x);
    else if (options.window == "blackman") w = 0.42 - 0.5 * std::cos(x) + 0.08 * std::cos(2 * x);
    h(i) = c * sinc(c * m) * w;
  }
  return h / h.sum();  // unit gain at 0 Hz
}

std::pair<Eigen::VectorXd, Eigen::VectorXd> butterworth_lowpass(const ButterworthOptions& options, double rate_hz) {
  options.validate(rate_hz);
  const int n = options.order;
  // Prewarped analog corner for the bilinear transform with fs = 2 (normalised frequency).
  double warped = std::tan(M_PI * options.cutoff_hz / rate_hz);
  if (options.dual_pass_correction) warped /= std::pow(std::sqrt(2.0) - 1.0, 1.0 / (2.0 * n));
  if (!(warped > 0) || !std::isfinite(warped) || warped > 1e6) {
    throw OptionError("butterworth cutoff = " + format_number(options.cutoff_hz) + " Hz: corrected corner beyond Nyquist");
  }
  const double wo = 4.0 * warped;  // 2 · fs · tan(π Wn / fs) with fs = 2
  std::vector<std::complex<double>> poles, zeros(static_cast<size_t>(n), -1.0);
  std::complex<double> gain_den = 1.0;
  for (int m = -n + 1; m < n; m += 2) {
    const std::complex<double> p = -std::exp(std::complex<double>(0, M_PI * m / (2.0 * n))) * wo;  // buttap, lp2lp
    gain_den *= (4.0 - p);
    poles.push_back((4.0 + p) / (4.0 - p));  // bilinear, fs2 = 4
  }
  const double k = std::pow(wo, n) * std::real(1.0 / gain_den);
  const auto bz = poly(zeros), az = poly(poles);
  Eigen::VectorXd b(n + 1), a(n + 1);
  for (int i = 0; i <= n; ++i) {
    b(i) = k * bz[static_cast<size_t>(i)].real();
    a(i) = az[static_cast<size_t>(i)].real();
  }
  return {b, a};
}

Kinematics savitzky_golay(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const SavitzkyGolayOptions& options) {
  const double rate = even_rate(t, y, "savgol");
  options.validate(rate);
  const int w = options.samples(rate), half = w / 2, p = options.poly;
  const Eigen::Index n = y.rows(), d = y.cols();
  if (w > n) throw InputError("savgol window of " + std::to_string(w) + " samples is longer than the trial (" + std::to_string(n) + ")");
  const double delta = 1.0 / rate;
  // Least-squares polynomial in the scaled position v = (j − half) / half ∈ [−1, 1] (a
  // well-conditioned basis for long windows): β = (AᵀA)⁻¹ Aᵀ · window, (p+1) × w.
  const double scale = std::max(1, half);
  Eigen::MatrixXd a(w, p + 1);
  for (int j = 0; j < w; ++j) {
    for (int m = 0; m <= p; ++m) a(j, m) = std::pow((j - half) / scale, m);
  }
  const Eigen::MatrixXd pinv = (a.transpose() * a).ldlt().solve(a.transpose());
  Kinematics out;
  out.t = t;
  for (auto& m : out.value) m.setConstant(n, d, std::numeric_limits<double>::quiet_NaN());
  for (Eigen::Index i = 0; i < n; ++i) {
    // Interior points use the window centred on them (u = 0); the first and last half windows
    // use the end windows' polynomials (mode "interp").
    const Eigen::Index start = std::clamp<Eigen::Index>(i - half, 0, n - w);
    const double u = static_cast<double>(i - start - half) / scale;
    const Eigen::MatrixXd beta = pinv * y.middleRows(start, w);  // (p+1) × d
    for (int order = 0; order <= std::min(p, 5); ++order) {
      Eigen::RowVectorXd v = Eigen::RowVectorXd::Zero(d);
      for (int m = order; m <= p; ++m) {
        double factor = 1.0;
        for (int j = 0; j < order; ++j) factor *= m - j;
        v += factor * std::pow(u, m - order) * beta.row(m);
      }
      out.value[static_cast<size_t>(order)].row(i) = v / std::pow(delta * scale, order);
    }
  }
  return out;
}

Kinematics fir_smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const FirOptions& options) {
  const double rate = even_rate(t, y, "fir");
  const Eigen::VectorXd b = fir_lowpass(options, rate);
  return differentiate(t, filtfilt(b, Eigen::VectorXd::Ones(1), y));
}

Kinematics butterworth_smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const ButterworthOptions& options) {
  const double rate = even_rate(t, y, "butterworth");
  const auto [b, a] = butterworth_lowpass(options, rate);
  return differentiate(t, filtfilt(b, a, y));
}

}  // namespace motionkit
