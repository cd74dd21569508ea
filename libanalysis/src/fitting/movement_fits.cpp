#include "motionkit/fitting/movement_fits.hpp"

#include <algorithm>
#include <mutex>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/parallel.hpp"
#include "ceres_support.hpp"

namespace motionkit {

void FitOptions::validate() const {
  for (const auto& m : models) {
    if (m != "minjerk" && m != "macc" && m != "submovements") {
      throw OptionError("model = '" + m + "': must be minjerk, macc or submovements");
    }
  }
  if (data != "smooth" && data != "raw") throw OptionError("fit-data = '" + data + "': must be smooth or raw");
  minjerk.validate();
  macc.validate();
  submovements.validate();
}

bool FitOptions::wants(const std::string& model) const {
  return std::find(models.begin(), models.end(), model) != models.end();
}

MovementFits fit_movements(const Trial& trial, const Kinematics& k, const std::vector<Movement>& movements,
                           const FitOptions& o) {
  o.validate();
  detail::check_trial_shape("fit_movements", "trial", trial);
  detail::check_kinematics("fit_movements", "k", k, 2);
  MovementFits out;
  if (movements.empty()) return out;
  detail::check_at_least("fit_movements", "k.t", k.t.size(), 1);
  detail::check_size("fit_movements", "k.value[0]", k.value[0].cols(), trial.dims(), "columns (one per coordinate of trial)");
  const bool raw = o.data == "raw";
  std::vector<FitWindow> windows = fit_windows(movements, k.t(0), k.t(k.t.size() - 1));
  // No window reaches beyond the stretch of trajectory its movement lies in (the smoother
  // leaves NaN where the data support none).
  std::vector<std::pair<double, double>> runs;  // times of each supported run's first and last sample
  for (Eigen::Index i = 0; i < k.t.size(); ++i) {
    if (!k.value[0].row(i).allFinite()) continue;
    if (runs.empty() || (i > 0 && !k.value[0].row(i - 1).allFinite())) runs.emplace_back(k.t(i), k.t(i));
    runs.back().second = k.t(i);
  }
  for (size_t i = 0; i < movements.size(); ++i) {
    const double middle = 0.5 * (movements[i].onset_t + movements[i].offset_t);
    for (const auto& [first, last] : runs) {
      if (middle < first || middle > last) continue;
      windows[i].start = std::max(windows[i].start, first);
      windows[i].stop = std::min(windows[i].stop, last);
    }
  }
  const size_t n = movements.size();
  if (o.wants("minjerk") || o.wants("submovements")) out.minjerk.resize(n);
  if (o.wants("macc")) out.macc.resize(n);
  if (o.wants("submovements")) out.submovements.resize(n);
  std::mutex progress_mutex;
  Eigen::Index done = 0;
  parallel_for(n, o.threads, [&](size_t i) {
    // The data the fits see: the smoothed positions, or the observed samples of the window
    // (copied per movement: a long trial has many). The submovement fit always takes the
    // observed samples: its criterion needs independent residuals of the smoother's noise SD.
    Eigen::VectorXd window_t;
    Eigen::MatrixXd window_x;
    if (raw || !out.submovements.empty()) {
      const auto [a, b] = detail::sample_range(trial.t, windows[i].start, windows[i].stop);
      std::vector<Eigen::Index> keep;
      for (Eigen::Index j = a; j < b; ++j) {
        if (trial.positions.row(j).allFinite()) keep.push_back(j);
      }
      window_t.resize(static_cast<Eigen::Index>(keep.size()));
      window_x.resize(window_t.size(), trial.positions.cols());
      for (Eigen::Index j = 0; j < window_t.size(); ++j) {
        window_t(j) = trial.t(keep[static_cast<size_t>(j)]);
        window_x.row(j) = trial.positions.row(keep[static_cast<size_t>(j)]);
      }
    }
    const Eigen::VectorXd& t = raw ? window_t : k.t;
    const Eigen::MatrixXd& x = raw ? window_x : k.value[0];
    if (!out.minjerk.empty()) out.minjerk[i] = fit_minimum_jerk(t, x, movements[i], windows[i], o.minjerk);
    if (!out.macc.empty()) out.macc[i] = fit_macc(k, t, x, movements[i], windows[i], o.macc);
    if (!out.submovements.empty()) {
      out.submovements[i] = fit_submovements(window_t, window_x, movements[i], windows[i], o.submovements, &out.minjerk[i]);
    }
    if (o.progress) {
      std::lock_guard<std::mutex> lock(progress_mutex);
      o.progress("fits", ++done, static_cast<Eigen::Index>(n));
    }
  });
  if (!o.wants("minjerk")) out.minjerk.clear();  // fitted only to seed the submovements
  return out;
}

}  // namespace motionkit
