#include "motionkit/smoothing/ja.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include "../core/memory.hpp"
#include "ja_system.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

namespace detail {

namespace {

// kinematics_at_knots for a state-space solution, into out.value (sized).
void state_space_kinematics(const JaSystem& system, const std::array<double, 6>& unscale, int last_order,
                            Kinematics& out) {
  const Eigen::Index n = system.knots(), d = system.dims();
  const auto& x = system.states();
  const Eigen::VectorXd& tau = system.tau();
  // The jump sums cancel terms of size λ̃⁶ |r − y|: above λΔt = 1 (little smoothing) they lose
  // digits (1e-7 of jerk's range at λΔt = 8, 1e-3 at 50) while the Hermite pieces, whose
  // cancellation grows as (λΔt)⁻⁵, are exact to rounding there.
  const bool from_jumps = last_order >= 3 && system.lambda_scaled6() < 1.0;
  if (from_jumps) {
    // Scaled time: the fifth derivative is constant on each piece and jumps by
    // J_j = λ̃⁶ w̃_j (r_j − y_j) at interior knot j; the fourth and third integrate it exactly.
    // Free ends start from 0 at the first knot (natural ends; the first piece's fifth is the jump
    // at knot 0). With fixed end entries the first piece's third, fourth and fifth derivatives are
    // unknowns: they are those of the quintic q = r − Σ_j J_j (τ − τ_j)₊⁵ / 120 on [τ₀, τ_K], from
    // the Hermite formula over that baseline, chosen ≈ 3/λ̃ long so that its cancellation,
    // (λ̃ H)⁻⁵, is O(1) instead of (λΔt)⁻⁵ on one piece.
    const double lambda6 = system.lambda_scaled6();
    const Eigen::VectorXd& w = system.weights();
    const Eigen::MatrixXd& y = system.data();
    auto jump = [&](Eigen::Index j, Eigen::Index c) {
      return w(j) > 0 ? lambda6 * w(j) * (x[static_cast<size_t>(j)](0, c) - y(j, c)) : 0.0;
    };
    const bool anchored = !system.free_ends();
    Block start = Block::Zero();  // rows: third, fourth, fifth on the first piece
    if (anchored) {
      const double baseline = 3.0 / std::pow(lambda6, 1.0 / 6);
      Eigen::Index k = 1;
      while (k < n - 1 && tau(k) - tau(0) < baseline) ++k;
      Block end = x[static_cast<size_t>(k)];
      for (Eigen::Index j = 1; j < k; ++j) {
        const double u = tau(k) - tau(j), u3 = u * u * u;
        for (Eigen::Index c = 0; c < d; ++c) {
          const double jc = jump(j, c);
          end(0, c) -= jc * u3 * u * u / 120;
          end(1, c) -= jc * u3 * u / 24;
          end(2, c) -= jc * u3 / 6;
        }
      }
      Block right;
      hermite_high_orders(x[0], end, tau(k) - tau(0), start, right);
    }
    for (Eigen::Index c = 0; c < d; ++c) {
      double third = start(0, c), fourth = start(1, c), fifth = start(2, c);
      for (Eigen::Index i = 0; i < n; ++i) {
        const double before = fifth;
        if (!(anchored && i == 0)) fifth += jump(i, c);
        const double at_knot = i == 0 ? fifth : i == n - 1 ? before : 0.5 * (before + fifth);
        out.value[3](i, c) = third * unscale[3];
        if (last_order >= 4) out.value[4](i, c) = fourth * unscale[4];
        if (last_order >= 5) out.value[5](i, c) = at_knot * unscale[5];
        if (i + 1 < n) {
          const double h = tau(i + 1) - tau(i);
          third += (fourth + fifth * h / 2) * h;
          fourth += fifth * h;
        }
      }
    }
  }
  Block left, right, previous_right = Block::Zero();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Block& xi = x[static_cast<size_t>(i)];
    for (int k = 0; k < 3; ++k) out.value[static_cast<size_t>(k)].row(i) = xi.row(k).head(d) * unscale[static_cast<size_t>(k)];
    if (last_order < 3 || from_jumps) continue;
    Block high;
    if (i + 1 < n) {
      hermite_high_orders(xi, x[static_cast<size_t>(i + 1)], tau(i + 1) - tau(i), left, right);
      high = i > 0 ? Block(0.5 * (left + previous_right)) : left;
      previous_right = right;
    } else {
      high = previous_right;
    }
    for (int k = 3; k <= last_order; ++k) {
      out.value[static_cast<size_t>(k)].row(i) = high.row(k - 3).head(d) * unscale[static_cast<size_t>(k)];
    }
  }
}

}  // namespace

Kinematics kinematics_at_knots(const JaSystem& system, const Eigen::VectorXd& t, JaSpline* spline, int last_order,
                               EndCorrection* correction, EndPrecision precision) {
  Kinematics out;
  kinematics_at_knots(system, t, out, spline, last_order, correction, precision);
  return out;
}

void kinematics_at_knots(const JaSystem& system, const Eigen::VectorXd& t, Kinematics& out, JaSpline* spline,
                         int last_order, EndCorrection* correction, EndPrecision precision) {
  const Eigen::Index n = system.knots(), d = system.dims();
  assign_advised(out.t, t);
  for (int k = 0; k < 6; ++k) {
    Eigen::MatrixXd& m = out.value[static_cast<size_t>(k)];
    if (k > std::max(last_order, 2)) {
      m.resize(0, 0);
    } else if (m.rows() != n || m.cols() != d) {
      m.resize(n, d);
      prefer_huge_pages(m);
    }
  }
  std::array<double, 6> unscale;  // s^−k: scaled derivative → unit/s^k
  for (int k = 0; k < 6; ++k) unscale[static_cast<size_t>(k)] = std::pow(system.scale(), -k);
  if (system.banded()) {
    system.banded_form().kinematics(out, unscale, std::max(last_order, 2));
  } else {
    state_space_kinematics(system, unscale, last_order, out);
  }
  if (system.corrected_ends()) {
    EndCorrection c = fit_end_correction(system, t, precision, correction != nullptr);
    apply_end_correction(c, out, 0, std::max(last_order, 2));
    if (correction) *correction = std::move(c);
  }
  if (spline) {
    assign_advised(spline->knots, t);
    for (size_t k = 0; k < 3; ++k) assign_advised(spline->state[k], out.value[k]);
  }
}

void add_bands(const JaSystem& system, double noise_var, Kinematics& k) {
  const Eigen::Index n = system.knots(), d = system.dims();
  const double s = system.scale();
  const double c = noise_var * system.lambda_scaled6() * system.mean_weight();
  for (auto& m : k.sd) m.resize(n, d);
  const auto& sigma = system.marginals();
  const auto& cross = system.cross_marginals();
  const Eigen::VectorXd& tau = system.tau();
  for (Eigen::Index i = 0; i < n; ++i) {
    const Mat3& si = sigma[static_cast<size_t>(i)];
    for (int order = 0; order < 3; ++order) {
      k.sd[static_cast<size_t>(order)].row(i).setConstant(std::sqrt(std::max(0.0, c * si(order, order))) / std::pow(s, order));
    }
    // Orders 3–5 are linear in the states of the two knots of one piece: K [x_a; x_b].
    const bool right_piece = i + 1 < n;
    const Eigen::Index a = right_piece ? i : i - 1;
    const double h = tau(a + 1) - tau(a);
    Eigen::Matrix<double, 3, 6> map;
    for (int j = 0; j < 6; ++j) {
      Block ea = Block::Zero(), eb = Block::Zero(), left, right;
      (j < 3 ? ea : eb)(j % 3, 0) = 1.0;
      hermite_high_orders(ea, eb, h, left, right);
      map.col(j) = right_piece ? left.col(0) : right.col(0);
    }
    Eigen::Matrix<double, 6, 6> joint;
    joint << sigma[static_cast<size_t>(a)], cross[static_cast<size_t>(a)], cross[static_cast<size_t>(a)].transpose(),
        sigma[static_cast<size_t>(a + 1)];
    const Eigen::Vector3d var = (map * joint * map.transpose()).diagonal();
    for (int order = 3; order < 6; ++order) {
      k.sd[static_cast<size_t>(order)].row(i).setConstant(std::sqrt(std::max(0.0, c * var(order - 3))) / std::pow(s, order));
    }
  }
}

}  // namespace detail

void JaOptions::validate(Eigen::Index dims) const {
  if (!(lambda > 0) || !std::isfinite(lambda)) {
    throw OptionError("lambda = " + format_number(lambda) + ": must be a finite number > 0 (s⁻¹)");
  }
  if (!(noise_sd >= 0) || !std::isfinite(noise_sd)) {
    throw OptionError("noise-sd = " + format_number(noise_sd) + ": must be ≥ 0 (0 = estimate)");
  }
  auto check = [&](const Eigen::VectorXd& v, const char* name) {
    if (v.size() != 0 && v.size() != dims) {
      throw OptionError(std::string(name) + " has " + std::to_string(v.size()) + " entries; the data has " +
                        std::to_string(dims) + " coordinates");
    }
    if (v.size() && !v.allFinite()) throw OptionError(std::string(name) + " must be finite");
  };
  check(start.position, "start position");
  check(start.velocity, "start velocity");
  check(start.acceleration, "start acceleration");
  check(end.position, "end position");
  check(end.velocity, "end velocity");
  check(end.acceleration, "end acceleration");
}

JaResult detail::ja_result(const JaSystem& system, const Eigen::VectorXd& t, const JaOptions& options, bool with_spline) {
  JaResult result;
  ja_result(system, t, options, with_spline, result);
  return result;
}

void detail::ja_result(const JaSystem& system, const Eigen::VectorXd& t, const JaOptions& options, bool with_spline,
                       JaResult& result) {
  EndCorrection correction;
  kinematics_at_knots(system, t, result.kinematics, with_spline ? &result.spline : nullptr, 5, &correction,
                      EndPrecision::full);
  if (!with_spline) result.spline = JaSpline{};
  JaSummary& s = result.summary;
  s = JaSummary{};
  s.lambda = options.lambda;
  s.cutoff_hz = options.lambda / (2 * M_PI);
  s.dof = system.trace_hat() + correction.dof;
  s.samples = system.observed();
  s.gaps = system.gaps();
  s.nullity = system.nullity();
  s.log_det = system.log_det();
  s.rss = std::max(0.0, system.weighted_rss() - correction.rss_drop) / system.mean_weight();
  s.penalty = system.penalty_scaled() / std::pow(system.scale(), 5);
  const double dof_left = std::max(1.0, static_cast<double>(s.samples) - s.dof);
  const double estimated_var = s.rss / (static_cast<double>(system.dims()) * dof_left);
  s.noise_sd = options.noise_sd > 0 ? options.noise_sd : std::sqrt(estimated_var);
  if (options.bands) {
    add_bands(system, s.noise_sd * s.noise_sd, result.kinematics);
    if (system.corrected_ends()) add_end_correction_bands(correction, s.noise_sd * s.noise_sd, result.kinematics);
  } else {
    for (auto& m : result.kinematics.sd) m.resize(0, 0);
  }
}

namespace {

// The system of (t, y) solved at options.lambda with the marginals options.bands needs
// (options validated); `recycle`: an earlier system whose buffers it takes over.
std::unique_ptr<detail::JaSystem> solved_system(const Eigen::VectorXd& t, const Eigen::MatrixXd& y,
                                                const JaOptions& options, detail::JaSystem* recycle) {
  options.validate(y.cols());
  auto system = std::make_unique<detail::JaSystem>(t, y, options.boundary, options.start, options.end, recycle);
  system->solve(options.lambda);
  system->compute_marginals(options.bands);
  return system;
}

}  // namespace

JaResult ja_smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const JaOptions& options) {
  return detail::ja_result(*solved_system(t, y, options, nullptr), t, options, options.spline);
}

JaSmoother::JaSmoother() = default;
JaSmoother::~JaSmoother() = default;
JaSmoother::JaSmoother(JaSmoother&&) noexcept = default;
JaSmoother& JaSmoother::operator=(JaSmoother&&) noexcept = default;

const JaResult& JaSmoother::smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const JaOptions& options) {
  auto system = solved_system(t, y, options, system_.get());
  detail::ja_result(*system, t, options, options.spline, result_);
  system_ = std::move(system);
  return result_;
}

Kinematics evaluate(const JaSpline& spline, const Eigen::VectorXd& at) {
  const Eigen::VectorXd& knots = spline.knots;
  const Eigen::Index n = knots.size(), d = spline.state[0].cols();
  if (n < 2) throw InputError("evaluate: the spline is empty (JaOptions::spline was false, or no fit made it)");
  for (const auto& s : spline.state) {
    if (s.rows() != n || s.cols() != d || d < 1 || d > 3) {
      throw InputError("evaluate: the spline's states do not match its " + std::to_string(n) + " knots");
    }
  }
  Kinematics out;
  out.t = at;
  for (auto& m : out.value) m.resize(at.size(), d);
  Eigen::Index cached = -1;
  detail::Block a = detail::Block::Zero(), b = detail::Block::Zero(), left, right;
  for (Eigen::Index j = 0; j < at.size(); ++j) {
    const double tj = at(j);
    const Eigen::Index seg =
        std::clamp<Eigen::Index>(std::upper_bound(knots.data(), knots.data() + n, tj) - knots.data() - 1, 0, n - 2);
    const double h = knots(seg + 1) - knots(seg);
    if (seg != cached) {
      for (int k = 0; k < 3; ++k) {
        a.row(k).head(d) = spline.state[static_cast<size_t>(k)].row(seg);
        b.row(k).head(d) = spline.state[static_cast<size_t>(k)].row(seg + 1);
      }
      detail::hermite_high_orders(a, b, h, left, right);  // left: orders 3–5 at the piece's start
      cached = seg;
    }
    // Taylor expansion of the quintic piece from its left knot (extrapolated outside).
    const double u = tj - knots(seg);
    std::array<Eigen::RowVectorXd, 6> taylor;
    for (int k = 0; k < 3; ++k) taylor[static_cast<size_t>(k)] = a.row(k).head(d);
    for (int k = 3; k < 6; ++k) taylor[static_cast<size_t>(k)] = left.row(k - 3).head(d);
    for (int k = 0; k < 6; ++k) {
      Eigen::RowVectorXd v = Eigen::RowVectorXd::Zero(d);
      double term = 1.0;
      for (int m = k; m < 6; ++m) {
        v += taylor[static_cast<size_t>(m)] * term;
        term *= u / (m - k + 1);
      }
      out.value[static_cast<size_t>(k)].row(j) = v;
    }
  }
  return out;
}

}  // namespace motionkit
