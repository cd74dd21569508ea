#include "report_data.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <system_error>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"
#include "motionkit/invariants/invariants.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/smoothing/comparison_fir.hpp"
#include "motionkit/smoothing/filtering.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"

namespace motionkit::report {

StudyData read_study(const ResultsReader& file) {
  StudyData s;
  s.path = file.label();
  s.contents = file.contents();
  s.config = file.config();
  for (const char* scenario : {"none", "push", "target", "generalization", "continuous"}) {
    if (auto t = file.table(std::string("benchmark/") + scenario)) s.benchmark.emplace_back(scenario, std::move(*t));
  }
  s.tradeoff = file.table("benchmark/tradeoff");
  s.benchmark_summary = file.table("benchmark/summary");
  s.benchmark_tests = file.table("benchmark/wilcoxon");
  if (!s.contents.has_summary && s.benchmark.empty()) {
    throw InputError(s.path.string() + ": no /summary tables (motionkit run) and no /benchmark tables "
                     "(motionkit benchmark-mg): nothing to report");
  }
  s.movements = file.table("summary/movements").value_or(Table());
  s.subjects = file.table("summary/subjects").value_or(Table());
  s.failures = file.table("summary/failures").value_or(Table());
  s.fitts = file.table("summary/fitts").value_or(Table());
  s.fitts_conditions = file.table("summary/fitts_conditions").value_or(Table());
  for (size_t i = 0; i < s.contents.trials.size(); ++i) {
    const auto& tc = s.contents.trials[i];
    if (!s.trials_of.count(tc.subject)) s.subject_order.push_back(tc.subject);
    s.trials_of[tc.subject].push_back({tc.subject, tc.trial, i});
  }
  std::string unit;
  for (const auto& subject : s.subject_order) {
    const ReadResult first = file.trials({}, s.trials_of[subject].front().index, 1);
    const std::string u = first.trials.empty() ? std::string() : first.trials.front().unit;
    if (u.empty() || (!unit.empty() && u != unit)) {
      unit.clear();
      break;
    }
    unit = u;
  }
  if (!unit.empty()) s.unit = unit;
  return s;
}

struct TruthFiles::Companion {
  std::optional<ResultsReader> reader;
  std::map<std::pair<std::string, std::string>, size_t> index;  // (subject, trial) → file order
  std::string error;                                             // why it cannot be read
};

TruthFiles::TruthFiles(std::filesystem::path results) : folder_(results.parent_path()) {}
TruthFiles::TruthFiles(TruthFiles&&) noexcept = default;
TruthFiles& TruthFiles::operator=(TruthFiles&&) noexcept = default;
TruthFiles::~TruthFiles() = default;

TruthFiles::Found TruthFiles::of(const Trial& trial) {
  Found found;
  if (trial.source_file.empty() || trial.t.size() == 0) return found;
  // FILE.truth.h5 beside the source FILE.csv (datasets' truth_path_for): as recorded, else in
  // the results file's folder.
  const std::filesystem::path recorded = std::filesystem::path(trial.source_file).replace_extension(".truth.h5");
  std::vector<std::filesystem::path> candidates = {recorded};
  if (recorded.is_relative()) candidates.push_back(folder_ / recorded);
  candidates.push_back(folder_ / recorded.filename());
  std::filesystem::path path;
  for (const auto& c : candidates) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec)) {
      path = c;
      break;
    }
  }
  if (path.empty()) return found;
  found.file = path.string();
  auto& slot = open_[found.file];
  if (!slot) {
    slot = std::make_unique<Companion>();
    try {
      slot->reader.emplace(path);
      const ResultsContents contents = slot->reader->contents();
      if (contents.format != "motionkit-truth") {
        slot->error = "format = \"" + contents.format + "\", not a ground-truth file (motionkit-truth)";
      }
      for (size_t i = 0; i < contents.trials.size(); ++i) {
        slot->index[{contents.trials[i].subject, contents.trials[i].trial}] = i;
      }
    } catch (const Error& e) {
      slot->error = e.what();
    }
  }
  const Companion& c = *slot;
  if (!c.error.empty()) {
    found.missing = c.error;
    return found;
  }
  const auto at = c.index.find({trial.subject, trial.id});
  if (at == c.index.end()) {
    found.missing = found.file + " has no trial " + trial.subject + "/" + trial.id;
    return found;
  }
  try {
    ReadResult r = c.reader->trials({}, at->second, 1);
    if (r.trials.empty()) {
      found.missing = found.file + ": trial " + trial.subject + "/" + trial.id + " cannot be read";
      return found;
    }
    const Trial& generated = r.trials.front();
    const double scale = std::max(1.0, trial.t.size() ? trial.t.cwiseAbs().maxCoeff() : 1.0);
    if (generated.t.size() != trial.t.size() || (generated.t - trial.t).cwiseAbs().maxCoeff() > 1e-9 * scale) {
      found.missing = found.file + ": the truth's " + std::to_string(generated.t.size()) +
                      " sample times differ from the trial's " + std::to_string(trial.t.size());
      return found;
    }
    std::optional<Kinematics> k = c.reader->trial_kinematics(generated, "truth");
    if (!k) {
      found.missing = found.file + ": trial " + trial.subject + "/" + trial.id + " has no truth/ group";
      return found;
    }
    // The truth's coordinates are the trial's only when they are as many (a 3-D truth read
    // as a 2-D trial through --columns is not compared).
    for (const auto& v : k->value) {
      if (v.rows() != trial.t.size() || v.cols() != trial.dims()) {
        found.missing = found.file + ": the truth of " + trial.subject + "/" + trial.id + " has " +
                        std::to_string(v.cols()) + " coordinates, the trial " + std::to_string(trial.dims());
        return found;
      }
    }
    const double factor = unit_conversion_factor(generated.unit, trial.unit);
    for (auto& v : k->value) v *= factor;
    k->t = trial.t;
    found.truth = std::move(k);
  } catch (const Error& e) {
    found.missing = e.what();
  }
  return found;
}

namespace {

// The value of `"key":NUMBER` in the compact JSON of a config attribute, or NaN.
double config_number(const std::string& json, const std::string& key) {
  const std::string quoted = "\"" + key + "\":";
  const size_t at = json.find(quoted);
  if (at == std::string::npos) return std::nan("");
  const char* begin = json.c_str() + at + quoted.size();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  return end == begin ? std::nan("") : v;
}

}  // namespace

TrialData read_trial_data(const ResultsReader& file, const TrialRef& ref, TruthFiles* truth) {
  ReadResult r = file.trials({}, ref.index, 1);
  if (r.trials.empty()) throw InputError(file.label() + ": trial " + ref.subject + "/" + ref.trial + " cannot be read");
  return trial_data(file, ref, std::move(r.trials.front()), truth);
}

TrialData trial_data(const ResultsReader& file, const TrialRef& ref, Trial trial, TruthFiles* truth) {
  TrialData d;
  d.ref = ref;
  d.trial = std::move(trial);
  d.smooth = file.trial_kinematics(d.trial, "smooth");
  d.movements = file.trial_table(d.trial, "movements");
  d.minjerk = file.trial_table(d.trial, "fits/minjerk");
  d.macc = file.trial_table(d.trial, "fits/macc");
  d.invariants = file.trial_table(d.trial, "invariants");
  if (auto flags = file.trial_flags(d.trial, "quality/flags")) d.quality_flags = std::move(*flags);
  const double fraction = config_number(file.config(), "middle-fraction");
  if (fraction > 0 && fraction <= 1) d.middle_fraction = fraction;
  if (truth) {
    TruthFiles::Found found = truth->of(d.trial);
    d.truth = std::move(found.truth);
    d.truth_file = std::move(found.file);
    d.truth_missing = std::move(found.missing);
  }
  return d;
}

Eigen::MatrixXd fitted_samples(const TrialData& data) {
  Eigen::MatrixXd y = data.trial.positions;
  const auto n = static_cast<size_t>(y.rows());
  for (size_t i = 0; i < std::min(n, data.quality_flags.size()); ++i) {
    if (data.quality_flags[i] & (kInvalid | kHeld | kSpike)) y.row(static_cast<Eigen::Index>(i)).setConstant(std::nan(""));
  }
  // Without quality/flags (a run with an older format): the source's invalid marks.
  if (data.quality_flags.empty()) {
    for (size_t i = 0; i < std::min(n, data.trial.invalid.size()); ++i) {
      if (data.trial.invalid[i]) y.row(static_cast<Eigen::Index>(i)).setConstant(std::nan(""));
    }
  }
  return y;
}

std::vector<MovementD3> movement_d3(const TrialData& data) {
  std::vector<MovementD3> out;
  if (!data.invariants) return out;
  const Table& table = *data.invariants;
  auto column = [&](const char* name) {
    return table.has(name) ? table.numbers(name) : std::vector<double>(table.rows(), std::nan(""));
  };
  const auto index = column("index"), start = column("start_t"), T = column("T_measured"), lambda = column("lambda"),
             cv = column("D3_cv");
  const Eigen::VectorXd& t = data.trial.t;
  const Eigen::MatrixXd y = fitted_samples(data);
  for (size_t m = 0; m < table.rows(); ++m) {
    MovementD3 r;
    r.index = index[m];
    r.start_t = start[m];
    r.stop_t = start[m] + T[m];
    r.table_cv = cv[m];
    const double margin = 0.5 * (1 - data.middle_fraction) * T[m];
    r.from = r.start_t + margin;
    r.to = r.stop_t - margin;
    if (!std::isfinite(cv[m]) || !(T[m] > 0)) {
      r.missing = "its invariants were not computed (too few samples in the window)";
    } else if (!std::isfinite(lambda[m])) {
      r.missing = "its trajectory is the rest-to-rest fit (--invariants-ends rest), which is not recomputed here";
    } else {
      // start_t + T_measured may miss the window's end sample by an ulp: snapped to it.
      const double* end = std::lower_bound(t.data(), t.data() + t.size(), r.stop_t - 1e-12 * std::max(1.0, std::abs(r.stop_t)));
      if (end != t.data() + t.size() && std::abs(*end - r.stop_t) <= 1e-12 * std::max(1.0, std::abs(r.stop_t))) r.stop_t = *end;
      try {
        const Kinematics k = movement_kinematics(t, y, r.start_t, r.stop_t, lambda[m], 1.0);
        r.t = k.t;
        r.D3 = invariant_series(k).D3;
      } catch (const Error& e) {
        r.missing = e.what();
      }
    }
    out.push_back(std::move(r));
  }
  return out;
}

bool has_movements(const ResultsReader& file, const TrialRef& ref) {
  Trial named;  // trial_table needs the subject and id only
  named.subject = ref.subject;
  named.id = ref.trial;
  const auto m = file.trial_table(named, "movements");
  return m && m->rows() > 0;
}

DerivativeData derivative_data(const TrialData& data, int lambda_points) {
  const Trial& trial = data.trial;
  if (!data.smooth) throw InputError("the trial has no smoothed trajectory");
  if (data.smooth->t.size() != trial.t.size()) {
    throw InputError("the trial was smoothed onto a resampling grid, which is not compared sample by sample");
  }
  DerivativeData d;
  d.ref = data.ref;
  d.unit = trial.unit.empty() ? "unit" : trial.unit;
  d.t = trial.t;
  d.ja = *data.smooth;
  d.truth = data.truth;
  d.truth_file = data.truth_file;
  d.truth_missing = data.truth_missing;
  d.differences = {trial.positions};
  for (int order = 1; order <= 5; ++order) d.differences.push_back(gradient(d.differences.back(), d.t));

  // GCV λ of the natural fit: the trade-off curves below are that fit's (its penalty and
  // residuals), and the dashed line marks where GCV puts it.
  JaOptions natural;
  natural.boundary = JaBoundary::free;
  try {
    d.gcv_lambda = select_lambda(d.t, trial.positions, natural, LambdaMode::gcv, LambdaSearch{}).lambda[0];
  } catch (const Error& e) {
    d.gcv_missing = e.what();
  }
  const bool gcv = d.gcv_missing.empty();

  try {
    const double rate = even_rate(d.t, trial.positions, "fir");
    d.fir_options = comparison_fir(gcv ? d.gcv_lambda / (2 * M_PI) : 6.0, rate, d.t.size());
    d.fir = fir_smooth(d.t, trial.positions, d.fir_options);
  } catch (const Error& e) {
    d.fir_missing = e.what();
  }

  if (!gcv) {
    d.tradeoff_missing = "no GCV λ to centre the λ grid on (" + d.gcv_missing + ")";
  } else {
    try {
      d.tradeoff = lambda_tradeoff(d.t, trial.positions, lambda_grid(d.gcv_lambda, lambda_points), natural);
    } catch (const Error& e) {
      d.tradeoff_missing = e.what();
    }
  }
  return d;
}

}  // namespace motionkit::report
