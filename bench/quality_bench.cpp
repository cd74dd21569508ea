// The data quality step measured on generated recordings with exact truth
// (docs/data-quality.md, bench/RESULTS.md). Run by hand:
//   build/bin/motionkit_quality_bench [trials per case, default 40]
// 1. False positives: samples the artefact step removes (held, spike) or splits at (jumps)
//    on clean and white-noise recordings, per sample rate and noise level.
// 2. Detection: spikes and bursts of 1–3 samples (5–50 mm), held values ended by a jump,
//    injected into noisy recordings: how many are found exactly.
// 3. Bridging: the JA fit across a gap of g seconds centred on a reach's peak speed: the
//    largest position error and speed error in the gap, against the truth (median over trials).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/smoothing/smoother.hpp"

using namespace motionkit;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::vector<GeneratedTrial> recordings(const std::string& kind, double rate, double noise, int trials, uint64_t seed) {
  GenerateOptions o;
  o.kind = kind;
  o.rate_hz = rate;
  o.noise_sd = noise;
  o.trials = trials;
  o.seed = seed;
  o.dims = 3;
  return generate(o);
}

void false_positives(int trials) {
  std::printf("1. False positives (%d trials per row, 3-D, m)\n", trials);
  std::printf("| kind | rate Hz | noise mm | samples | held | spikes | jumps |\n|---|---|---|---|---|---|---|\n");
  for (const char* kind : {"recording", "sines"}) {
    for (double rate : {60.0, 100.0, 200.0, 1000.0}) {
      for (double noise : {0.0, 0.0001, 0.0005, 0.002}) {
        long samples = 0, held = 0, spikes = 0, jumps = 0;
        for (const auto& g : recordings(kind, rate, noise, trials, 7)) {
          const QualityReport r = check_recording(g.trial, QualityOptions{}).report;
          samples += r.samples;
          held += r.held;
          spikes += r.spikes;
          jumps += r.jumps;
        }
        std::printf("| %s | %.0f | %.1f | %ld | %ld | %ld | %ld |\n", kind, rate, noise * 1000, samples, held, spikes, jumps);
      }
    }
  }
}

void detection(int trials) {
  std::printf("\n2. Detection of injected artefacts (recording, 3-D, noise 0.3 mm; %d trials per row)\n", trials);
  std::printf("| rate Hz | artefact | injected | found exactly | other samples removed | jumps |\n|---|---|---|---|---|---|\n");
  for (double rate : {100.0, 200.0, 1000.0}) {
    for (int length : {1, 2, 3, 8}) {  // 8: held values (a frozen tracker) ended by a jump
      std::mt19937_64 rng(static_cast<uint64_t>(rate) * 10 + static_cast<uint64_t>(length));
      long injected = 0, exact = 0, extra = 0, jumps = 0;
      for (auto g : recordings("recording", rate, 0.0003, trials, 11)) {
        Trial& t = g.trial;
        const Eigen::Index n = t.samples();
        std::uniform_int_distribution<Eigen::Index> at(20, n - 30);
        std::uniform_real_distribution<double> size(0.005, 0.05);
        const Eigen::Index first = at(rng);
        std::vector<Eigen::Index> bad;
        if (length <= 3) {
          Eigen::Vector3d offset = Eigen::Vector3d::Random().normalized() * size(rng);
          for (Eigen::Index i = first; i < first + length; ++i) {
            t.positions.row(i) += offset.transpose();
            bad.push_back(i);
          }
        } else {
          for (Eigen::Index i = first + 1; i <= first + length; ++i) {
            t.positions.row(i) = t.positions.row(first);
            bad.push_back(i);
          }
          // The marker comes back where it is: a jump only when it moved meanwhile.
          if ((t.positions.row(first + length + 1) - t.positions.row(first)).norm() < 0.005) continue;
        }
        injected += static_cast<long>(bad.size());
        const CheckedRecording c = check_recording(t, QualityOptions{});
        long found = 0, other = 0;
        for (Eigen::Index i = 0; i < n; ++i) {
          const bool removed = c.flags[static_cast<size_t>(i)] & (kHeld | kSpike);
          const bool is_bad = std::find(bad.begin(), bad.end(), i) != bad.end();
          found += removed && is_bad;
          other += removed && !is_bad;
        }
        exact += found;
        extra += other;
        jumps += c.report.jumps;
      }
      std::printf("| %.0f | %s | %ld | %ld | %ld | %ld |\n", rate,
                  length <= 3 ? (std::to_string(length) + "-sample spike").c_str() : "8 held values", injected, exact,
                  extra, jumps);
    }
  }
}

void bridging(int trials) {
  std::printf("\n3. Bridging a gap centred on the peak speed (reach 0.8 s, 0.1 m, noise 0.3 mm, 2-D; median of %d)\n",
              trials);
  std::printf("| rate Hz | gap s | max position error mm | max speed error %% of peak |\n|---|---|---|---|\n");
  for (double rate : {100.0, 200.0}) {
    for (double gap : {0.05, 0.1, 0.2, 0.3, 0.5}) {
      std::vector<double> position_errors, speed_errors;
      GenerateOptions o;
      o.kind = "reach";
      o.rate_hz = rate;
      o.noise_sd = 0.0003;
      o.trials = trials;
      o.seed = 5;
      for (const auto& g : generate(o)) {
        Trial t = g.trial;
        const Eigen::VectorXd true_speed = g.truth[1].rowwise().norm();
        Eigen::Index peak = 0;
        true_speed.maxCoeff(&peak);
        std::vector<Eigen::Index> hole;
        for (Eigen::Index i = 0; i < t.samples(); ++i) {
          if (std::abs(t.t(i) - t.t(peak)) < gap / 2) {
            t.positions.row(i).setConstant(NAN);
            hole.push_back(i);
          }
        }
        SmoothingOptions s;
        s.max_gap = gap + 1;
        s.max_cutoff_hz = 12;
        s.boundary = JaBoundary::free;
        const SmoothingResult r = smooth(t, s);
        const Eigen::VectorXd speed = r.kinematics.value[1].rowwise().norm();
        double pe = 0, se = 0;
        for (Eigen::Index i : hole) {
          pe = std::max(pe, (r.kinematics.value[0].row(i) - g.truth[0].row(i)).norm());
          se = std::max(se, std::abs(speed(i) - true_speed(i)));
        }
        position_errors.push_back(pe * 1000);
        speed_errors.push_back(100 * se / true_speed.maxCoeff());
      }
      std::printf("| %.0f | %.2f | %.2f | %.1f |\n", rate, gap, median(position_errors), median(speed_errors));
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int trials = argc > 1 ? std::atoi(argv[1]) : 40;
  false_positives(trials);
  detection(trials);
  bridging(trials);
  return 0;
}
