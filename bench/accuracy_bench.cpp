// Accuracy of the JA smoother against the lab baselines (bench/RESULTS.md). Run by hand:
//   build/bin/motionkit_accuracy_bench [seeds per case, default 5]
// Ground truth from motionkit's generators (exact derivatives 1–5). Metric: relative RMSE
// per derivative order (RMSE / RMS of the true derivative) over the middle 90% of each trial,
// median over cases. JA rows use the product's default, corrected ends, unless they say
// "natural ends". "oracle" rows choose, per case and per order, the cutoff (Butterworth)
// or the window and polynomial (Savitzky–Golay) that minimise the error with the truth.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/smoothing/baselines.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"

using namespace motionkit;

namespace {

using Errors = std::array<double, 6>;

Errors errors_of(const GeneratedTrial& g, const Kinematics& k) {
  const Eigen::Index n = g.trial.t.size(), a = n / 20, b = n - n / 20;
  Errors e{};
  for (size_t order = 0; order < 6; ++order) {
    const Eigen::MatrixXd diff = (k.value[order] - g.truth[order]).middleRows(a, b - a);
    const double truth = g.truth[order].middleRows(a, b - a).squaredNorm();
    e[order] = k.value[order].allFinite() ? std::sqrt(diff.squaredNorm() / truth) : INFINITY;
  }
  return e;
}

Errors best_of(const std::vector<Errors>& candidates) {
  Errors best;
  best.fill(INFINITY);
  for (const auto& c : candidates) {
    for (size_t k = 0; k < 6; ++k) best[k] = std::min(best[k], c[k]);
  }
  return best;
}

Errors ja_with(const GeneratedTrial& g, LambdaMode mode, JaBoundary boundary = JaBoundary::corrected) {
  JaOptions base;
  base.boundary = boundary;
  const LambdaChoice c = select_lambda(g.trial.t, g.trial.positions, base, mode, {});
  Errors e{};
  for (size_t k = 0; k < 6; ++k) {
    JaOptions o = base;
    o.lambda = c.lambda[k];
    e[k] = errors_of(g, ja_smooth(g.trial.t, g.trial.positions, o).kinematics)[k];
  }
  return e;
}

Errors ja_fixed(const GeneratedTrial& g, double lambda, JaBoundary boundary = JaBoundary::corrected) {
  JaOptions o;
  o.lambda = lambda;
  o.boundary = boundary;
  return errors_of(g, ja_smooth(g.trial.t, g.trial.positions, o).kinematics);
}

struct Table {
  std::map<std::string, std::vector<Errors>> rows;
  std::vector<std::string> order;
  void add(const std::string& name, const Errors& e) {
    if (!rows.count(name)) order.push_back(name);
    rows[name].push_back(e);
  }
  void print(const char* title) const {
    std::printf("\n%s (median relative RMSE over %zu cases)\n", title, rows.begin()->second.size());
    std::printf("| method | velocity | acceleration | jerk | snap | crackle |\n|---|---:|---:|---:|---:|---:|\n");
    for (const auto& name : order) {
      std::printf("| %s |", name.c_str());
      for (size_t k = 1; k < 6; ++k) {
        std::vector<double> v;
        for (const auto& e : rows.at(name)) v.push_back(e[k]);
        std::sort(v.begin(), v.end());
        std::printf(" %.3f |", v[v.size() / 2]);
      }
      std::printf("\n");
    }
  }
};

void run_case(Table& table, const GeneratedTrial& g, double rate) {
  table.add("JA auto (per-order λ)", ja_with(g, LambdaMode::per_order));
  table.add("JA auto, natural ends (`--boundary free`)", ja_with(g, LambdaMode::per_order, JaBoundary::free));
  table.add("JA gcv (one λ)", ja_with(g, LambdaMode::gcv));
  table.add("JA ml (one λ)", ja_with(g, LambdaMode::ml));
  table.add("JA λ = 25", ja_fixed(g, 25.0));
  table.add("FIR 25 taps, 2 Hz (paper Fig. 5)", errors_of(g, fir_smooth(g.trial.t, g.trial.positions, {25, 2.0, "hamming"})));
  table.add("Butterworth 4th order, 6 Hz (lab)", errors_of(g, butterworth_smooth(g.trial.t, g.trial.positions, {4, 6.0, false})));
  SavitzkyGolayOptions lab_sg;
  lab_sg.window_s = 0.1;
  lab_sg.poly = 5;
  if (lab_sg.samples(rate) <= 5) lab_sg.window_samples = 7;
  table.add("Savitzky–Golay 0.1 s, poly 5 (lab)", errors_of(g, savitzky_golay(g.trial.t, g.trial.positions, lab_sg)));
  std::vector<Errors> bw, sg, ja, ja_natural;
  for (double cutoff = 1.0; cutoff < std::min(30.0, 0.45 * rate); cutoff *= 1.1) {
    bw.push_back(errors_of(g, butterworth_smooth(g.trial.t, g.trial.positions, {4, cutoff, false})));
  }
  for (int poly : {3, 5}) {
    for (int w = poly + 2 + (poly % 2 == 0); w < g.trial.t.size() / 2; w = std::max(w + 2, static_cast<int>(w * 1.15) | 1)) {
      SavitzkyGolayOptions o;
      o.window_samples = w;
      o.poly = poly;
      sg.push_back(errors_of(g, savitzky_golay(g.trial.t, g.trial.positions, o)));
    }
  }
  for (double lambda = 3; lambda < 150; lambda *= 1.1) {
    ja.push_back(ja_fixed(g, lambda));
    ja_natural.push_back(ja_fixed(g, lambda, JaBoundary::free));
  }
  table.add("oracle Butterworth (cutoff per order)", best_of(bw));
  table.add("oracle Savitzky–Golay (window, poly per order)", best_of(sg));
  table.add("oracle JA (λ per order)", best_of(ja));
  table.add("oracle JA, natural ends", best_of(ja_natural));
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 5;
  Table fig5, suite;
  for (int seed = 1; seed <= seeds; ++seed) {
    GenerateOptions o;
    o.kind = "via";
    o.seed = static_cast<uint64_t>(seed);
    o.rate_hz = 100;  // N = 200 over 2 s
    o.duration = 1.99;
    o.rest = 0;
    o.noise_sd = 0.0005;
    run_case(fig5, generate(o).front(), 100);
  }
  fig5.print("Paper Fig. 5 setting: via-point minimum jerk, N = 200 over 2 s, 2-D, noise SD 0.5 mm");
  for (const char* kind : {"via", "sines"}) {
    for (double rate : {100.0, 200.0, 500.0}) {
      for (double noise : {0.0005, 0.002}) {
        for (int dims : {2, 3}) {
          for (int seed = 1; seed <= seeds; ++seed) {
            GenerateOptions o;
            o.kind = kind;
            o.seed = static_cast<uint64_t>(1000 * seed + dims);
            o.rate_hz = rate;
            o.noise_sd = noise;
            o.dims = dims;
            o.rest = 0;
            o.duration = std::string(kind) == "via" ? 2.0 : 4.0;
            o.frequencies = {0.3, 0.6, 0.9, 1.4};
            run_case(suite, generate(o).front(), rate);
          }
        }
      }
    }
  }
  suite.print("Suite: via-point drawings and sums of sinusoids (0.3–1.4 Hz), 100/200/500 Hz, noise 0.5 and 2 mm, 2-D and 3-D");
  return 0;
}
