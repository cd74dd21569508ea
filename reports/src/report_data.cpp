#include "report_data.hpp"

#include <cmath>

#include "motionkit/core/error.hpp"
#include "motionkit/smoothing/comparison_fir.hpp"
#include "motionkit/smoothing/filtering.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"

namespace motionkit::report {

StudyData read_study(const ResultsReader& file) {
  StudyData s;
  s.path = file.label();
  s.contents = file.contents();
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
  return s;
}

TrialData read_trial_data(const ResultsReader& file, const TrialRef& ref) {
  ReadResult r = file.trials({}, ref.index, 1);
  if (r.trials.empty()) throw InputError(file.label() + ": trial " + ref.subject + "/" + ref.trial + " cannot be read");
  return trial_data(file, ref, std::move(r.trials.front()));
}

TrialData trial_data(const ResultsReader& file, const TrialRef& ref, Trial trial) {
  TrialData d;
  d.ref = ref;
  d.trial = std::move(trial);
  d.smooth = file.trial_kinematics(d.trial, "smooth");
  d.movements = file.trial_table(d.trial, "movements");
  d.minjerk = file.trial_table(d.trial, "fits/minjerk");
  d.macc = file.trial_table(d.trial, "fits/macc");
  return d;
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
