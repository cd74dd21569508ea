#include "motionkit/fitting/movement_fits.hpp"

#include <algorithm>

#include "motionkit/core/error.hpp"
#include "motionkit/core/parallel.hpp"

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
  MovementFits out;
  if (movements.empty()) return out;
  Eigen::VectorXd t = k.t;
  Eigen::MatrixXd x = k.value[0];
  if (o.data == "raw") {
    std::vector<Eigen::Index> keep;
    for (Eigen::Index i = 0; i < trial.positions.rows(); ++i) {
      if (trial.positions.row(i).allFinite()) keep.push_back(i);
    }
    t.resize(static_cast<Eigen::Index>(keep.size()));
    x.resize(t.size(), trial.positions.cols());
    for (Eigen::Index j = 0; j < t.size(); ++j) {
      t(j) = trial.t(keep[static_cast<size_t>(j)]);
      x.row(j) = trial.positions.row(keep[static_cast<size_t>(j)]);
    }
  }
  const std::vector<FitWindow> windows = fit_windows(movements, k.t(0), k.t(k.t.size() - 1));
  const size_t n = movements.size();
  if (o.wants("minjerk") || o.wants("submovements")) out.minjerk.resize(n);
  if (o.wants("macc")) out.macc.resize(n);
  if (o.wants("submovements")) out.submovements.resize(n);
  parallel_for(n, o.threads, [&](size_t i) {
    if (!out.minjerk.empty()) out.minjerk[i] = fit_minimum_jerk(t, x, movements[i], windows[i], o.minjerk);
    if (!out.macc.empty()) out.macc[i] = fit_macc(k, t, x, movements[i], windows[i], o.macc);
    if (!out.submovements.empty()) {
      out.submovements[i] = fit_submovements(k.t, k.value[1], movements[i], windows[i], o.submovements, &out.minjerk[i]);
    }
  });
  if (!o.wants("minjerk")) out.minjerk.clear();  // fitted only to seed the submovements
  return out;
}

}  // namespace motionkit
