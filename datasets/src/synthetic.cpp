#include "motionkit/datasets/synthetic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "motionkit/core/error.hpp"
#include "motionkit/core/kinematics.hpp"
#include "motionkit/datasets/random.hpp"
#include "motionkit/io/output.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/models/macc.hpp"
#include "motionkit/models/minimum_jerk.hpp"

namespace motionkit {
namespace {

const std::vector<std::string> kKinds = {"reach", "macc", "via", "sines", "recording", "fitts", "submovements"};

std::string numbered(const char* prefix, int i, int width = 3) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%s%0*d", prefix, width, i);
  return buf;
}

Eigen::VectorXd sample_times(double duration, double rate_hz) {
  const auto n = static_cast<Eigen::Index>(std::floor(duration * rate_hz + 1e-9)) + 1;
  return Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) / rate_hz);
}

Eigen::VectorXd random_direction(Random& rng, int dims) {
  Eigen::VectorXd v(dims);
  do {
    for (int k = 0; k < dims; ++k) v(k) = rng.normal();
  } while (v.norm() < 1e-6);
  return v / v.norm();
}

// Fills trial.positions with truth[0] plus noise.
void add_noise(GeneratedTrial& g, Random& rng, double sd) {
  g.trial.positions = g.truth[0];
  if (sd <= 0) return;
  for (Eigen::Index i = 0; i < g.trial.positions.size(); ++i) g.trial.positions.data()[i] += sd * rng.normal();
}

GeneratedTrial reach_trial(const GenerateOptions& o, Random& rng, const Eigen::VectorXd& start,
                           const Eigen::VectorXd& end, double T) {
  GeneratedTrial g;
  MinimumJerkReach reach{start, end, o.rest, T};
  g.trial.t = sample_times(o.rest + T + o.rest, o.rate_hz);
  for (int k = 0; k < 6; ++k) g.truth[static_cast<size_t>(k)] = evaluate(reach, g.trial.t, k);
  g.movements.push_back({reach.t0, reach.t0 + T, (end - start).norm()});
  g.breakpoints = {reach.t0, reach.t0 + T};
  g.parameters["T"] = T;
  g.parameters["t0"] = reach.t0;
  g.parameters["L"] = (end - start).norm();
  add_noise(g, rng, o.noise_sd);
  return g;
}

GeneratedTrial make_reach(const GenerateOptions& o, Random& rng) {
  const Eigen::VectorXd start = Eigen::VectorXd::NullaryExpr(o.dims, [&] { return rng.uniform(-0.05, 0.05); });
  const double L = o.amplitude * rng.uniform(0.8, 1.2);
  const double T = o.movement_duration() * rng.uniform(0.8, 1.2);
  return reach_trial(o, rng, start, start + L * random_direction(rng, o.dims), T);
}

GeneratedTrial make_macc(const GenerateOptions& o, Random& rng) {
  const Eigen::VectorXd start = Eigen::VectorXd::NullaryExpr(o.dims, [&] { return rng.uniform(-0.05, 0.05); });
  const Eigen::VectorXd dir = random_direction(rng, o.dims);
  const double L = o.amplitude * rng.uniform(0.8, 1.2);
  const double T = o.movement_duration() * rng.uniform(0.8, 1.2);
  const MaccProfile profile = macc_profile(L, T, o.jerk_limit * L / (T * T * T));
  GeneratedTrial g;
  g.trial.t = sample_times(o.rest + T + o.rest, o.rate_hz);
  const Eigen::VectorXd local = g.trial.t.array() - o.rest;
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd x = evaluate(profile, local, k);
    g.truth[static_cast<size_t>(k)] = x * dir.transpose();
    if (k == 0) g.truth[0].rowwise() += start.transpose();
  }
  g.movements.push_back({o.rest, o.rest + T, L, "macc", o.jerk_limit});
  g.breakpoints = {o.rest, o.rest + profile.t1, o.rest + profile.t2, o.rest + T};
  g.parameters["T"] = T;
  g.parameters["t0"] = o.rest;
  g.parameters["L"] = L;
  g.parameters["u_max"] = profile.u;
  g.parameters["u_norm"] = o.jerk_limit;
  g.parameters["t1"] = profile.t1 + o.rest;
  g.parameters["t2"] = profile.t2 + o.rest;
  g.parameters["c0"] = profile.c0;
  g.parameters["vmax"] = macc_peak_speed(profile);
  add_noise(g, rng, o.noise_sd);
  return g;
}

GeneratedTrial make_via(const GenerateOptions& o, Random& rng) {
  const int m = o.via_points + 1;
  const double T = o.movement_duration();
  std::vector<double> times(static_cast<size_t>(m + 1));
  Eigen::MatrixXd points(m + 1, o.dims);
  for (int i = 0; i <= m; ++i) {
    const double jitter = (i == 0 || i == m) ? 0.0 : rng.uniform(-0.15, 0.15);
    times[static_cast<size_t>(i)] = o.rest + T * (i + jitter) / m;
    for (int k = 0; k < o.dims; ++k) points(i, k) = rng.uniform(-0.5, 0.5) * o.amplitude;
  }
  const PiecewiseQuintic path = minimum_jerk_through(times, points);
  GeneratedTrial g;
  g.trial.t = sample_times(o.rest + T + o.rest, o.rate_hz);
  for (int k = 0; k < 6; ++k) g.truth[static_cast<size_t>(k)] = evaluate(path, g.trial.t, k);
  g.movements.push_back({o.rest, o.rest + T, (points.row(m) - points.row(0)).norm(), "via"});
  g.breakpoints = times;
  g.parameters["T"] = T;
  g.parameters["t0"] = o.rest;
  g.parameters["via_points"] = static_cast<double>(o.via_points);
  add_noise(g, rng, o.noise_sd);
  return g;
}

GeneratedTrial make_sines(const GenerateOptions& o, Random& rng) {
  GeneratedTrial g;
  const double T = o.movement_duration();
  g.trial.t = sample_times(T, o.rate_hz);
  for (auto& m : g.truth) m = Eigen::MatrixXd::Zero(g.trial.t.size(), o.dims);
  const double a = o.amplitude / (2.0 * static_cast<double>(o.frequencies.size()));
  for (int c = 0; c < o.dims; ++c) {
    for (double f : o.frequencies) {
      const double w = 2 * M_PI * f, phase = rng.uniform(0, 2 * M_PI), amp = a * rng.uniform(0.5, 1.5);
      for (int k = 0; k < 6; ++k) {
        // d^k/dt^k sin(wt + φ) = w^k sin(wt + φ + kπ/2)
        g.truth[static_cast<size_t>(k)].col(c).array() +=
            amp * std::pow(w, k) * (w * g.trial.t.array() + phase + k * M_PI / 2).sin();
      }
    }
  }
  g.parameters["frequencies_hz"] = [&] {
    std::string s;
    for (size_t i = 0; i < o.frequencies.size(); ++i) s += (i ? "," : "") + format_number(o.frequencies[i]);
    return s;
  }();
  add_noise(g, rng, o.noise_sd);
  return g;
}

// One reach of a recording: a minimum-jerk or MACC rest-to-rest profile along `direction`.
struct RecordingReach {
  Eigen::VectorXd start, direction;
  double L, t0, T, u_norm;  // u_norm NaN for minimum jerk
  bool macc;
};

GeneratedTrial make_recording(const GenerateOptions& o, Random& rng) {
  auto draw = [&](double lo, double hi, double spread_lo, double spread_hi) {
    return hi > 0 ? rng.uniform(lo, hi) : lo * rng.uniform(spread_lo, spread_hi);
  };
  const int count = o.movements_max > 0
                        ? o.movements + static_cast<int>(std::floor(rng.uniform(0, 1) * (o.movements_max - o.movements + 1)))
                        : o.movements;
  // Which reaches are MACC: none, all, or a shuffled half.
  std::vector<char> macc(static_cast<size_t>(count), o.models == "macc");
  if (o.models == "mixed") {
    for (int i = 0; i < count; ++i) macc[static_cast<size_t>(i)] = i % 2 == 1;
    for (int i = count - 1; i > 0; --i) {
      const auto j = static_cast<size_t>(std::floor(rng.uniform(0, 1) * (i + 1)));
      std::swap(macc[static_cast<size_t>(i)], macc[std::min(j, static_cast<size_t>(i))]);
    }
  }
  std::vector<RecordingReach> reaches;
  Eigen::VectorXd here = Eigen::VectorXd::Zero(o.dims);
  const double reach_scale = o.amplitude_max > 0 ? o.amplitude_max : o.amplitude;
  double t = o.rest;
  for (int i = 0; i < count; ++i) {
    const double T = draw(o.movement_duration(), o.duration_max, 0.8, 1.2);
    const double L = draw(o.amplitude, o.amplitude_max, 0.7, 1.3);
    Eigen::VectorXd target = here + L * random_direction(rng, o.dims);
    if (target.norm() > 2 * reach_scale) target = here - L * (here / here.norm());  // stay near the origin
    const bool is_macc = macc[static_cast<size_t>(i)];
    const double u_norm = is_macc ? (o.jerk_limit_max > 0 ? rng.uniform(o.jerk_limit, o.jerk_limit_max) : o.jerk_limit)
                                  : std::numeric_limits<double>::quiet_NaN();
    reaches.push_back({here, (target - here) / L, L, t, T, u_norm, is_macc});
    here = target;
    t += T + draw(o.rest, o.rest_max, 1.0, 2.0);
  }
  GeneratedTrial g;
  g.trial.t = sample_times(t, o.rate_hz);
  for (auto& truth : g.truth) truth = Eigen::MatrixXd::Zero(g.trial.t.size(), o.dims);
  g.truth[0].rowwise() += reaches.front().start.transpose();
  for (const auto& r : reaches) {
    const Eigen::VectorXd local = g.trial.t.array() - r.t0;
    if (r.macc) {
      const MaccProfile profile = macc_profile(r.L, r.T, r.u_norm * r.L / (r.T * r.T * r.T));
      for (int k = 0; k < 6; ++k) g.truth[static_cast<size_t>(k)] += evaluate(profile, local, k) * r.direction.transpose();
      g.breakpoints.push_back(r.t0 + profile.t1);
      g.breakpoints.push_back(r.t0 + profile.t2);
    } else {
      const MinimumJerkReach reach{Eigen::VectorXd::Zero(o.dims), r.L * r.direction, r.t0, r.T};
      for (int k = 0; k < 6; ++k) g.truth[static_cast<size_t>(k)] += evaluate(reach, g.trial.t, k);
    }
    g.movements.push_back({r.t0, r.t0 + r.T, r.L, r.macc ? "macc" : "minjerk", r.u_norm});
    g.breakpoints.push_back(r.t0);
    g.breakpoints.push_back(r.t0 + r.T);
  }
  std::sort(g.breakpoints.begin(), g.breakpoints.end());
  g.parameters["movements"] = static_cast<double>(count);
  add_noise(g, rng, o.noise_sd);
  return g;
}

// One movement made of K overlapping minimum-jerk submovements (the submovement model of
// fitting/submovements.hpp, exactly): the amplitude L and each duration T_k drawn as for a
// recording's reaches; shares w_k ≥ f = min(submovement_fraction, 0.8 / K) of the amplitude,
// w = f + (1 − K f) × a uniform draw on the simplex; the first direction random, each further
// one within ±30° of it (never opposed, so the speed does not fall to rest between them); the
// displacements w_k u_k scaled so that their sum has length L (|D_k| ≥ f L then holds);
// onsets t0_{k+1} − t0_k uniform in [0.1, max(0.1, 0.6 T_k)] s, so that every submovement
// starts while the previous one still moves and segmentation sees one movement.
GeneratedTrial make_submovements(const GenerateOptions& o, Random& rng) {
  auto draw = [&](double lo, double hi, double spread_lo, double spread_hi) {
    return hi > 0 ? rng.uniform(lo, hi) : lo * rng.uniform(spread_lo, spread_hi);
  };
  const int K = o.submovements;
  const double L = draw(o.amplitude, o.amplitude_max, 0.8, 1.2);
  const double f = std::min(o.submovement_fraction, 0.8 / K);
  std::vector<double> w(static_cast<size_t>(K));
  double total = 0.0;
  for (double& x : w) total += x = -std::log(1.0 - rng.uniform(0, 1));
  for (double& x : w) x = f + (1 - K * f) * x / total;
  const Eigen::VectorXd u1 = random_direction(rng, o.dims);
  std::vector<GeneratedSubmovement> parts(static_cast<size_t>(K));
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(o.dims);
  double t0 = o.rest;
  for (int k = 0; k < K; ++k) {
    GeneratedSubmovement& p = parts[static_cast<size_t>(k)];
    Eigen::VectorXd u = u1;
    if (k > 0 && o.dims > 1) {
      Eigen::VectorXd across = random_direction(rng, o.dims);
      across -= across.dot(u1) * u1;
      if (across.norm() > 1e-6) {
        const double angle = rng.uniform(-M_PI / 6, M_PI / 6);
        u = std::cos(angle) * u1 + std::sin(angle) * across / across.norm();
      }
    }
    p.displacement = w[static_cast<size_t>(k)] * u;
    sum += p.displacement;
    p.T = draw(o.movement_duration(), o.duration_max, 0.8, 1.2);
    if (k > 0) {
      const GeneratedSubmovement& before = parts[static_cast<size_t>(k - 1)];
      t0 += rng.uniform(0.1, std::max(0.1, 0.6 * before.T));
    }
    p.t0 = t0;
  }
  double stop = 0.0;
  for (auto& p : parts) {
    p.displacement *= L / sum.norm();
    stop = std::max(stop, p.t0 + p.T);
  }
  GeneratedTrial g;
  g.trial.t = sample_times(stop + o.rest, o.rate_hz);
  const Eigen::VectorXd start = Eigen::VectorXd::NullaryExpr(o.dims, [&] { return rng.uniform(-0.05, 0.05); });
  for (auto& truth : g.truth) truth = Eigen::MatrixXd::Zero(g.trial.t.size(), o.dims);
  g.truth[0].rowwise() += start.transpose();
  for (const auto& p : parts) {
    const MinimumJerkReach reach{Eigen::VectorXd::Zero(o.dims), p.displacement, p.t0, p.T};
    for (int k = 0; k < 6; ++k) g.truth[static_cast<size_t>(k)] += evaluate(reach, g.trial.t, k);
    g.breakpoints.push_back(p.t0);
    g.breakpoints.push_back(p.t0 + p.T);
  }
  std::sort(g.breakpoints.begin(), g.breakpoints.end());
  g.movements.push_back({parts.front().t0, stop, L, "submovements"});
  g.submovements = std::move(parts);
  g.parameters["submovements"] = static_cast<double>(K);
  g.parameters["t0"] = o.rest;
  g.parameters["L"] = L;
  add_noise(g, rng, o.noise_sd);
  return g;
}

double index_of_difficulty(const std::string& law, double A, double W) {
  if (law == "shannon") return std::log2(A / W + 1);
  if (law == "fitts") return std::log2(2 * A / W);
  return std::sqrt(A / W);
}

void make_fitts(const GenerateOptions& o, Random& rng, const std::string& subject, std::vector<GeneratedTrial>& out) {
  int index = 0;
  for (double A : o.amplitudes) {
    for (double W : o.widths) {
      const double MT = o.fitts_a + o.fitts_b * index_of_difficulty(o.law, A, W);
      const std::string condition = "A" + format_number(A * 1000) + "_W" + format_number(W * 1000);
      Eigen::VectorXd from = Eigen::VectorXd::Zero(o.dims);
      for (int r = 0; r < o.trials; ++r) {
        const double target_x = (r % 2 == 0) ? A : 0.0;
        Eigen::VectorXd to = Eigen::VectorXd::Zero(o.dims);
        to(0) = target_x + rng.normal() * W / 4.133;  // endpoint spread: We = 4.133 SD = W
        for (int k = 1; k < o.dims; ++k) to(k) = rng.normal() * W / 8.0;
        // The law at the reach's own distance |to − from| (the endpoints scatter around the
        // targets): the amplitude the Table 1 rules (formulas.md §4) relate to the movement's
        // A2, A3 and D3. MT_law is the law at the nominal amplitude A.
        const double distance = (to - from).norm();
        const double law = o.fitts_a + o.fitts_b * index_of_difficulty(o.law, distance, W);
        const double drawn = o.mt_noise > 0 ? law * std::max(0.2, 1 + o.mt_noise * rng.normal()) : law;
        GeneratedTrial g = reach_trial(o, rng, from, to, drawn);
        g.trial.subject = subject;
        g.trial.id = numbered("t", ++index);
        g.parameters["MT"] = drawn;
        g.parameters["MT_law"] = MT;
        g.parameters["MT_distance"] = law;
        g.parameters["distance"] = distance;
        g.parameters["ID"] = index_of_difficulty(o.law, A, W);
        g.sheet["target_width"] = W;
        g.sheet["target_x"] = target_x;
        g.sheet["amplitude"] = A;
        g.sheet["condition"] = condition;
        from = to;
        out.push_back(std::move(g));
      }
    }
  }
}

}  // namespace

void GenerateOptions::validate() const {
  if (std::find(kKinds.begin(), kKinds.end(), kind) == kKinds.end()) {
    throw OptionError("kind = '" + kind + "': must be one of reach, macc, via, sines, recording, fitts, submovements");
  }
  auto positive = [](const char* field, double v) {
    if (!(v > 0) || !std::isfinite(v)) throw OptionError(std::string(field) + " = " + format_number(v) + ": must be > 0");
  };
  positive("rate", rate_hz);
  positive("amplitude", amplitude);
  if (!(noise_sd >= 0) || !std::isfinite(noise_sd)) throw OptionError("noise-sd = " + format_number(noise_sd) + ": must be ≥ 0");
  if (!(duration >= 0) || !std::isfinite(duration)) throw OptionError("duration = " + format_number(duration) + ": must be ≥ 0 (0 = default)");
  if (!(rest >= 0) || !std::isfinite(rest)) throw OptionError("rest = " + format_number(rest) + ": must be ≥ 0");
  if (subjects < 1) throw OptionError("subjects = " + std::to_string(subjects) + ": must be ≥ 1");
  if (trials < 1) throw OptionError("trials = " + std::to_string(trials) + ": must be ≥ 1");
  if (dims < 1 || dims > 3) throw OptionError("dims = " + std::to_string(dims) + ": must be 1, 2 or 3");
  if (!(jerk_limit >= 24)) throw OptionError("jerk-limit = " + format_number(jerk_limit) + ": must be ≥ 24 (L/T³ units); below, no MACC trajectory exists");
  if (via_points < 0) throw OptionError("via-points = " + std::to_string(via_points) + ": must be ≥ 0");
  if (movements < 1) throw OptionError("movements = " + std::to_string(movements) + ": must be ≥ 1");
  if (movements_max != 0 && movements_max < movements) {
    throw OptionError("movements-max = " + std::to_string(movements_max) + ": must be 0 or ≥ movements (" +
                      std::to_string(movements) + ")");
  }
  auto range = [](const char* field, double hi, double lo, const char* lo_name) {
    if (!std::isfinite(hi) || (hi != 0 && !(hi >= lo))) {
      throw OptionError(std::string(field) + " = " + format_number(hi) + ": must be 0 or ≥ " + lo_name + " (" +
                        format_number(lo) + ")");
    }
  };
  range("duration-max", duration_max, movement_duration(), "duration");
  range("amplitude-max", amplitude_max, amplitude, "amplitude");
  range("rest-max", rest_max, rest, "rest");
  range("jerk-limit-max", jerk_limit_max, jerk_limit, "jerk-limit");
  if (!(mt_noise >= 0) || !std::isfinite(mt_noise)) throw OptionError("mt-noise = " + format_number(mt_noise) + ": must be ≥ 0");
  if (models != "minjerk" && models != "macc" && models != "mixed") {
    throw OptionError("models = '" + models + "': must be minjerk, macc or mixed");
  }
  if (submovements < 1 || submovements > 8) {
    throw OptionError("submovements = " + std::to_string(submovements) + ": must be in [1, 8]");
  }
  if (!(submovement_fraction >= 0 && submovement_fraction <= 0.5)) {
    throw OptionError("submovement-fraction = " + format_number(submovement_fraction) + ": must be in [0, 0.5]");
  }
  if (kind == "submovements") {
    // Each submovement starts ≥ 0.1 s after the previous one and must still overlap it.
    const double shortest = duration_max > 0 ? movement_duration() : 0.8 * movement_duration();
    if (!(shortest >= 0.2)) {
      throw OptionError("duration = " + format_number(movement_duration()) +
                        ": submovements need durations ≥ 0.2 s (onsets are ≥ 0.1 s apart and overlap)");
    }
  }
  if (frequencies.empty()) throw OptionError("frequencies: needs at least one frequency");
  for (double f : frequencies) positive("frequencies", f);
  if (widths.empty() || amplitudes.empty()) throw OptionError("widths and amplitudes: need at least one value each");
  for (double w : widths) positive("widths", w);
  for (double a : amplitudes) positive("amplitudes", a);
  if (law != "shannon" && law != "fitts" && law != "sqrt") throw OptionError("law = '" + law + "': must be shannon, fitts or sqrt");
  if (!(fitts_b > 0)) throw OptionError("fitts-b = " + format_number(fitts_b) + ": must be > 0");
  if (!(fitts_a >= 0)) throw OptionError("fitts-a = " + format_number(fitts_a) + ": must be ≥ 0");
  if (movement_duration() * rate_hz < 10) {
    throw OptionError("duration × rate = " + format_number(movement_duration() * rate_hz) + " samples per movement: must be ≥ 10");
  }
}

double GenerateOptions::movement_duration() const {
  if (duration > 0) return duration;
  if (kind == "via") return 2.0;
  if (kind == "sines") return 4.0;
  return 0.8;
}

GenerateOptions target_recordings(uint64_t seed, int trials) {
  GenerateOptions o;
  o.kind = "recording";
  o.seed = seed;
  o.trials = trials;
  o.rate_hz = 200;
  o.noise_sd = 0.0003;
  o.movements = 4;
  o.movements_max = 8;
  o.duration = 0.3;
  o.duration_max = 0.8;
  o.amplitude = 0.05;
  o.amplitude_max = 0.25;
  o.rest = 0.25;
  o.rest_max = 0.8;
  o.models = "mixed";
  o.jerk_limit = 34;
  o.jerk_limit_max = 60;
  return o;
}

std::vector<GeneratedTrial> generate(const GenerateOptions& options) {
  options.validate();
  Random rng(options.seed);
  std::vector<GeneratedTrial> out;
  for (int s = 1; s <= options.subjects; ++s) {
    const std::string subject = numbered("S", s, 2);
    if (options.kind == "fitts") {
      make_fitts(options, rng, subject, out);
      continue;
    }
    for (int i = 1; i <= options.trials; ++i) {
      GeneratedTrial g;
      if (options.kind == "reach") g = make_reach(options, rng);
      else if (options.kind == "macc") g = make_macc(options, rng);
      else if (options.kind == "via") g = make_via(options, rng);
      else if (options.kind == "sines") g = make_sines(options, rng);
      else if (options.kind == "submovements") g = make_submovements(options, rng);
      else g = make_recording(options, rng);
      g.trial.subject = subject;
      g.trial.id = numbered(options.kind.c_str(), i);
      out.push_back(std::move(g));
    }
  }
  for (auto& g : out) {
    g.trial.unit = "m";
    g.parameters["kind"] = options.kind;
    g.parameters["seed"] = static_cast<double>(options.seed);
    g.parameters["noise_sd"] = options.noise_sd;
    g.parameters["rate_hz"] = options.rate_hz;
  }
  return out;
}

std::filesystem::path truth_path_for(const std::filesystem::path& csv) {
  std::filesystem::path p = csv;
  return p.replace_extension(".truth.h5");
}

std::filesystem::path sheet_path_for(const std::filesystem::path& csv) {
  std::filesystem::path p = csv;
  return p.replace_extension(".trials.csv");
}

void write_truth(const std::filesystem::path& path, const std::vector<GeneratedTrial>& trials,
                 const std::string& command_line, const std::string& config) {
  ResultsWriter writer(path, {"motionkit-truth", command_line, config});
  write_truth(writer, trials);
  writer.commit();
}

void write_truth(ResultsWriter& writer, const std::vector<GeneratedTrial>& trials) {
  for (const auto& g : trials) {
    writer.write_trial(g.trial);
    for (size_t k = 0; k < 6; ++k) writer.write_trial_dataset(g.trial, std::string("truth/") + kDerivativeNames[k], g.truth[k]);
    Table events;
    std::vector<double> onset, offset, amplitude, u_norm;
    std::vector<std::string> model;
    for (const auto& m : g.movements) {
      onset.push_back(m.onset_t);
      offset.push_back(m.offset_t);
      amplitude.push_back(m.amplitude);
      model.push_back(m.model);
      u_norm.push_back(m.u_norm);
    }
    events.add("onset_t", onset);
    events.add("offset_t", offset);
    events.add("amplitude", amplitude);
    events.add("model", model);
    events.add("u_norm", u_norm);
    writer.write_trial_table(g.trial, "truth/movements", events);
    const Eigen::VectorXd breakpoints =
        Eigen::Map<const Eigen::VectorXd>(g.breakpoints.data(), static_cast<Eigen::Index>(g.breakpoints.size()));
    writer.write_trial_vector(g.trial, "truth/breakpoints", breakpoints);
    if (!g.submovements.empty()) {
      Table parts;
      std::vector<int64_t> index;
      std::vector<double> t0, T;
      std::vector<std::vector<double>> displacement(static_cast<size_t>(g.trial.dims()));
      for (size_t k = 0; k < g.submovements.size(); ++k) {
        index.push_back(static_cast<int64_t>(k));
        t0.push_back(g.submovements[k].t0);
        T.push_back(g.submovements[k].T);
        for (size_t c = 0; c < displacement.size(); ++c) {
          displacement[c].push_back(g.submovements[k].displacement(static_cast<Eigen::Index>(c)));
        }
      }
      parts.add("submovement", index);
      parts.add("t0", t0);
      parts.add("T", T);
      for (size_t c = 0; c < displacement.size(); ++c) {
        parts.add(std::string("displacement_") + static_cast<char>('x' + c), displacement[c]);
      }
      writer.write_trial_table(g.trial, "truth/submovements", parts);
    }
    for (const auto& [key, value] : g.parameters) writer.write_trial_attribute(g.trial, "truth", key, value);
    for (const auto& [key, value] : g.sheet) writer.write_trial_attribute(g.trial, "truth", key, value);
  }
}

std::vector<std::string> trial_sheet_columns(const std::vector<GeneratedTrial>& trials) {
  std::vector<std::string> columns;
  for (const auto& g : trials) {
    for (const auto& [key, value] : g.sheet) {
      if (std::find(columns.begin(), columns.end(), key) == columns.end()) columns.push_back(key);
    }
  }
  return columns;
}

void write_trial_sheet(std::ostream& out, const std::vector<GeneratedTrial>& trials) {
  const std::vector<std::string> columns = trial_sheet_columns(trials);
  out << "subject,trial";
  for (const auto& c : columns) out << ',' << c;
  out << '\n';
  for (const auto& g : trials) {
    out << g.trial.subject << ',' << g.trial.id;
    for (const auto& c : columns) {
      out << ',';
      auto it = g.sheet.find(c);
      if (it != g.sheet.end()) out << to_string(it->second);
    }
    out << '\n';
  }
}

bool write_trial_sheet(const std::filesystem::path& path, const std::vector<GeneratedTrial>& trials,
                       const std::string& command) {
  if (trial_sheet_columns(trials).empty()) return false;
  OutputFile file(path, command);
  write_trial_sheet(file.stream(), trials);
  file.commit();
  return true;
}

}  // namespace motionkit
