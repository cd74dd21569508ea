// The segmentation and fit targets on held-out synthetic recordings (bench/RESULTS.md):
// 4–8 reaches of 0.3–0.8 s and 5–25 cm, rests 0.25–0.8 s, half minimum jerk and half MACC
// (u_norm 34–60), 200 Hz, noise SD 0.3 mm. Usage: motionkit_fit_targets [TRIALS] [SEED] [NOISE_M].
// MACC: u_norm errors of the valid fits against the Cramér–Rao SD at the truth (computed here
// from the generated parameters, as bench/macc_crb.py does) and the fits' own standard errors
// against it; MOTIONKIT_FIT_TARGETS_VERBOSE=1 lists the reaches beyond 2 SDs with the residual
// SS of the truth's and the fit's parameters on the same samples.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/models/macc.hpp"
#include "motionkit/smoothing/smoother.hpp"

using namespace motionkit;

namespace {

// The Cramér–Rao SD of u_norm for a MACC reach (bench/macc_crb.py, here at the sample times of
// the recording): Fisher information of the positions along the movement, white noise `sigma`,
// over 0.15 T of rest each side, parameters (u_norm, t0, T, L, start) by central differences.
double macc_crb_sd(const Eigen::VectorXd& times, double t0, double T, double L, double u_norm, double sigma) {
  std::vector<double> ts;
  for (Eigen::Index i = 0; i < times.size(); ++i) {
    if (times(i) >= t0 - 0.15 * T && times(i) <= t0 + 1.15 * T) ts.push_back(times(i));
  }
  const Eigen::Map<const Eigen::VectorXd> t(ts.data(), static_cast<Eigen::Index>(ts.size()));
  auto model = [&](const Eigen::Matrix<double, 5, 1>& p) {
    const MaccProfile profile = macc_profile(p(3), p(2), p(0) * p(3) / (p(2) * p(2) * p(2)));
    return Eigen::VectorXd(evaluate(profile, (t.array() - p(1)).matrix(), 0).array() + p(4));
  };
  Eigen::Matrix<double, 5, 1> p;
  p << u_norm, t0, T, L, 0.0;
  Eigen::MatrixXd J(t.size(), 5);
  for (int k = 0; k < 5; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(p(k)));
    Eigen::Matrix<double, 5, 1> a = p, b = p;
    a(k) += h;
    b(k) -= h;
    J.col(k) = (model(a) - model(b)) / (2 * h);
  }
  const Eigen::MatrixXd F = J.transpose() * J / (sigma * sigma);
  return std::sqrt(F.inverse()(0, 0));
}

}  // namespace

int main(int argc, char** argv) {
  GenerateOptions o = target_recordings(argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 9001,
                                        argc > 1 ? std::atoi(argv[1]) : 50);
  if (argc > 3) o.noise_sd = std::atof(argv[3]);
  int reaches = 0, found = 0, missed = 0, invented = 0, right = 0;
  std::vector<double> t0_ms, T_pct, u_pct, u_z, se_ratio;
  int invalid_minjerk = 0, invalid_macc = 0;
  for (const GeneratedTrial& g : generate(o)) {
    SmoothingOptions s;
    s.max_cutoff_hz = 12;  // as segment and fit do
    const Kinematics k = smooth(g.trial, s).kinematics;
    const auto movements = segment(k, SegmentOptions{}).movements;
    FitOptions f;
    f.threads = 0;
    const MovementFits fits = fit_movements(g.trial, k, movements, f);
    std::vector<bool> used(movements.size(), false);
    for (const auto& truth : g.movements) {
      ++reaches;
      const double middle = 0.5 * (truth.onset_t + truth.offset_t);
      int hit = -1, hits = 0;
      for (size_t i = 0; i < movements.size(); ++i) {
        if (movements[i].onset_t <= middle && middle <= movements[i].offset_t) {
          hit = static_cast<int>(i);
          ++hits;
        }
      }
      if (hits != 1 || used[static_cast<size_t>(hit)]) {
        ++missed;
        continue;
      }
      const auto i = static_cast<size_t>(hit);
      used[i] = true;
      ++found;
      right += (fits.macc[i].better_model == "mjc") == (truth.model == "minjerk");
      if (truth.model == "minjerk") {
        invalid_minjerk += !fits.minjerk[i].valid;
        t0_ms.push_back(1000 * std::abs(fits.minjerk[i].t0 - truth.onset_t));
        T_pct.push_back(100 * std::abs(fits.minjerk[i].T / (truth.offset_t - truth.onset_t) - 1));
      } else {
        const MaccFit& f = fits.macc[i];
        invalid_macc += !f.valid;
        if (f.valid) u_pct.push_back(100 * std::abs(f.u_norm / truth.u_norm - 1));
        const double crb = macc_crb_sd(g.trial.t, truth.onset_t, truth.offset_t - truth.onset_t, truth.amplitude,
                                       truth.u_norm, o.noise_sd);
        if (f.valid) u_z.push_back((f.u_norm - truth.u_norm) / crb);
        if (std::getenv("MOTIONKIT_FIT_TARGETS_VERBOSE") && std::abs(u_z.back()) > 2) {
          // Residual SS (best start) of the truth's and the fit's parameters on the same samples.
          const double T0 = truth.offset_t - truth.onset_t;
          const auto [a, b] = std::pair{std::lower_bound(g.trial.t.data(), g.trial.t.data() + g.trial.t.size(), truth.onset_t - 0.15 * T0) - g.trial.t.data(),
                                        std::upper_bound(g.trial.t.data(), g.trial.t.data() + g.trial.t.size(), truth.offset_t + 0.15 * T0) - g.trial.t.data()};
          const Eigen::VectorXd ts = g.trial.t.segment(a, b - a);
          const Eigen::MatrixXd xs = g.trial.positions.middleRows(a, b - a);
          Eigen::VectorXd e = (g.truth[0].row(b - 1) - g.truth[0].row(a)).transpose();
          e.normalize();
          auto ss = [&](double un, double t0, double T, double L) {
            const MaccProfile pr = macc_profile(L, T, un * L / (T * T * T));
            const Eigen::VectorXd along = evaluate(pr, (ts.array() - t0).matrix(), 0);
            Eigen::MatrixXd r = xs - along * e.transpose();
            r.rowwise() -= r.colwise().mean();
            return r.squaredNorm();
          };
          std::printf("  SS truth %.4g, fit %.4g (mm²)\n", 1e6 * ss(truth.u_norm, truth.onset_t, T0, truth.amplitude),
                      1e6 * ss(f.u_norm, f.t0, f.T, f.L));
          std::printf("  %s movement %d: u_norm %.1f (true %.1f, CRB SD %.2f, se %.2f) L %.3f T %.3f (true %.3f) valid %d %s\n",
                      g.trial.id.c_str(), movements[i].index, f.u_norm, truth.u_norm, crb, f.u_norm_se, truth.amplitude,
                      f.T, truth.offset_t - truth.onset_t, f.valid, f.reason.c_str());
        }
        if (f.valid) se_ratio.push_back(f.u_norm_se / crb);
      }
    }
    invented += static_cast<int>(std::count(used.begin(), used.end(), false));
  }
  auto stats = [](std::vector<double> v, const char* what, double limit) {
    std::sort(v.begin(), v.end());
    const auto within = std::count_if(v.begin(), v.end(), [&](double x) { return x <= limit; });
    std::printf("%-28s median %6.2f  p90 %6.2f  max %6.2f  within %g: %ld/%zu\n", what, v[v.size() / 2],
                v[v.size() * 9 / 10], v.back(), limit, static_cast<long>(within), v.size());
  };
  std::printf("noise SD %g m; ", o.noise_sd);
  std::printf("recordings %d (seed %llu): %d reaches; found once %d, missed/split/merged %d, invented %d\n", o.trials,
              static_cast<unsigned long long>(o.seed), reaches, found, missed, invented);
  stats(t0_ms, "minjerk |t0 error| ms", 5);
  stats(T_pct, "minjerk |T error| %", 2);
  stats(u_pct, "macc |u_norm error| %", 5);
  std::printf("better_model right: %d/%d = %.1f%%\n", right, found, 100.0 * right / std::max(1, found));
  std::printf("invalid fits: minjerk %d of %zu minimum-jerk reaches, macc %d of %zu MACC reaches\n", invalid_minjerk,
              t0_ms.size(), invalid_macc, u_pct.size() + static_cast<size_t>(invalid_macc));
  if (o.noise_sd > 0 && !u_z.empty()) {
    double sum = 0;
    int beyond = 0;
    for (double z : u_z) sum += z * z, beyond += std::abs(z) > 4;
    std::printf("macc u_norm error / Cramér–Rao SD (valid fits): RMS %.3f, beyond 4 SDs %d of %zu\n", std::sqrt(sum / u_z.size()),
                beyond, u_z.size());
    stats(se_ratio, "macc u_norm_se / CRB SD", 1.5);
  }
  return 0;
}
