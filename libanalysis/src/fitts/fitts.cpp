#include "motionkit/fitts/fitts.hpp"

#include <cmath>
#include <limits>
#include <map>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
}

LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y) {
  detail::check_size("linear_fit", "y", static_cast<Eigen::Index>(y.size()), static_cast<Eigen::Index>(x.size()),
                     "entries (one per x)");
  LinearFit f;
  std::vector<double> xs, ys;
  for (size_t i = 0; i < x.size(); ++i) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) {
      xs.push_back(x[i]);
      ys.push_back(y[i]);
    }
  }
  f.n = static_cast<int>(xs.size());
  if (f.n < 3) {
    f.a = f.b = f.a_se = f.b_se = f.r2 = kNan;
    return f;
  }
  const double n = f.n;
  double mx = 0, my = 0;
  for (int i = 0; i < f.n; ++i) {
    mx += xs[static_cast<size_t>(i)] / n;
    my += ys[static_cast<size_t>(i)] / n;
  }
  double sxx = 0, sxy = 0, syy = 0;
  for (int i = 0; i < f.n; ++i) {
    const double dx = xs[static_cast<size_t>(i)] - mx, dy = ys[static_cast<size_t>(i)] - my;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  if (!(sxx > 0)) {
    f.a = f.b = f.a_se = f.b_se = f.r2 = kNan;
    return f;
  }
  f.b = sxy / sxx;
  f.a = my - f.b * mx;
  const double rss = std::max(0.0, syy - f.b * sxy);
  const double s2 = rss / (n - 2);
  f.b_se = std::sqrt(s2 / sxx);
  f.a_se = std::sqrt(s2 * (1 / n + mx * mx / sxx));
  f.r2 = syy > 0 ? 1 - rss / syy : kNan;
  return f;
}

double nominal_amplitude(const FittsMovement& m) {
  if (std::isfinite(m.A_nominal)) return m.A_nominal;
  if (!m.start.empty() && m.start.size() == m.target.size()) {
    double s = 0;
    for (size_t k = 0; k < m.start.size(); ++k) s += (m.target[k] - m.start[k]) * (m.target[k] - m.start[k]);
    return std::sqrt(s);
  }
  return m.A;
}

void FittsOptions::validate() const {
  if (id != "nominal" && id != "effective") throw OptionError("id = '" + id + "': must be nominal or effective");
  if (fit_on != "means" && fit_on != "trials") throw OptionError("fit-on = '" + fit_on + "': must be means or trials");
  if (deviation != "univariate" && deviation != "bivariate") {
    throw OptionError("deviation = '" + deviation + "': must be univariate or bivariate");
  }
  if (misses != "include" && misses != "exclude") {
    throw OptionError("misses = '" + misses + "': must be include or exclude");
  }
}

namespace {

double sd(const std::vector<double>& v) {
  if (v.size() < 2) return kNan;
  double m = 0;
  for (double x : v) m += x / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

bool has_endpoint(const FittsMovement& m) {
  return !m.end.empty() && m.end.size() == m.target.size() && m.start.size() == m.target.size();
}

// One condition's effective measures (FittsCondition). The endpoint's deviation from the target
// centre e = end − target; the task axis u = (target − start) / |target − start|; dx = e·u; the
// trial's effective distance |target − start| + dx. Bivariate: the deviations e in the task frame
// (along u, and for 2-D across it; for 3-D the world residual e − dx u), their SD
// sqrt(Σ |e_i − ē|² / (n − 1)).
FittsCondition condition_measures(const std::string& group, const std::string& name,
                                  const std::vector<const FittsMovement*>& trials, const FittsOptions& o) {
  FittsCondition c;
  c.group = group;
  c.condition = name;
  c.n = static_cast<int>(trials.size());
  c.W = trials.front()->W;
  std::vector<double> mt, distance, along, nominal;
  std::vector<std::vector<double>> across;
  bool endpoints = true;
  for (const auto* m : trials) endpoints = endpoints && has_endpoint(*m);
  int known = 0;
  for (const auto* m : trials) {
    mt.push_back(m->MT);
    nominal.push_back(nominal_amplitude(*m));
    int hit = m->hit;
    if (endpoints) {
      const size_t d = m->target.size();
      double length = 0;
      for (size_t k = 0; k < d; ++k) length += (m->target[k] - m->start[k]) * (m->target[k] - m->start[k]);
      length = std::sqrt(length);
      if (!(length > 0)) throw InputError("trial " + m->trial + ": the start is the target centre: no task axis");
      double dx = 0;
      std::vector<double> e(d), u(d);
      for (size_t k = 0; k < d; ++k) {
        u[k] = (m->target[k] - m->start[k]) / length;
        e[k] = m->end[k] - m->target[k];
        dx += e[k] * u[k];
      }
      along.push_back(dx);
      distance.push_back(length + dx);
      std::vector<double> rest;
      if (d == 2) rest = {-e[0] * u[1] + e[1] * u[0]};
      else if (d == 3) rest = {e[0] - dx * u[0], e[1] - dx * u[1], e[2] - dx * u[2]};
      across.push_back(rest);
      if (hit < 0) hit = std::abs(dx) <= m->W / 2 ? 1 : 0;
    } else {
      distance.push_back(m->A);
    }
    if (hit >= 0) {
      ++known;
      c.misses += hit == 0;
    }
    if (hit == 0 && o.misses == "exclude") {
      mt.pop_back();
      nominal.pop_back();
      distance.pop_back();
      if (endpoints) {
        along.pop_back();
        across.pop_back();
      }
    }
  }
  c.n = static_cast<int>(mt.size());
  double sum_mt = 0, sum_a = 0, sum_nominal = 0;
  for (size_t i = 0; i < mt.size(); ++i) {
    sum_mt += mt[i];
    sum_a += distance[i];
    sum_nominal += nominal[i];
  }
  c.MT = sum_mt / c.n;
  c.MT_sd = sd(mt);
  c.A = sum_nominal / c.n;
  c.ID = std::log2(c.A / c.W + 1);
  c.Ae = sum_a / c.n;
  if (endpoints) {
    double spread = sd(along);
    if (o.deviation == "bivariate" && c.n > 1) {
      // Σ |e_i − ē|² over the components: along the axis, then across it.
      double ss = spread * spread * (c.n - 1);
      for (size_t k = 0; k < across.front().size(); ++k) {
        std::vector<double> component;
        for (const auto& r : across) component.push_back(r[k]);
        const double s = sd(component);
        ss += s * s * (c.n - 1);
      }
      spread = std::sqrt(ss / (c.n - 1));
    }
    c.We = 4.133 * spread;
    c.endpoint = trials.front()->endpoint.empty() ? "selection" : trials.front()->endpoint;
  } else {
    c.We = 4.133 * sd(distance);
    c.endpoint = "amplitude";
  }
  c.IDe = std::log2(c.Ae / c.We + 1);
  c.throughput = c.IDe / c.MT;
  c.error_rate = known > 0 ? static_cast<double>(c.misses) / known : kNan;
  return c;
}

// The Shannon, Fitts and square-root indices of A / W.
double index_of(const std::string& model, double ratio) {
  if (model == "shannon") return std::log2(ratio + 1);
  if (model == "fitts") return std::log2(2 * ratio);
  return std::sqrt(ratio);
}

}  // namespace

FittsResult fitts_statistics(const std::vector<FittsMovement>& movements, const FittsOptions& options) {
  options.validate();
  for (const auto& m : movements) {
    if (!(m.W > 0) || !std::isfinite(m.W)) {
      throw InputError("trial " + m.trial + ": target_width = " + format_number(m.W) + ": must be > 0");
    }
    const double A = std::isfinite(m.A) ? m.A : nominal_amplitude(m);
    if (!(A > 0) || !(m.MT > 0) || !std::isfinite(m.MT)) {
      throw InputError("trial " + m.trial + ": amplitude " + format_number(A) + ", movement time " +
                       format_number(m.MT) + " s: both must be > 0");
    }
    if (!(m.A_nominal > 0) && std::isfinite(m.A_nominal)) {
      throw InputError("trial " + m.trial + ": amplitude = " + format_number(m.A_nominal) + ": must be > 0");
    }
    if ((!m.start.empty() && m.start.size() != m.target.size()) || (!m.end.empty() && m.end.size() != m.target.size())) {
      throw InputError("trial " + m.trial + ": start, target and end have different numbers of coordinates (" +
                       std::to_string(m.start.size()) + ", " + std::to_string(m.target.size()) + ", " +
                       std::to_string(m.end.size()) + ")");
    }
  }
  if (movements.size() < 3) {
    throw InputError("Fitts statistics need at least 3 movements, got " + std::to_string(movements.size()));
  }
  FittsResult r;
  r.options = options;

  // Per group and condition: the effective measures.
  std::map<std::string, std::map<std::string, std::vector<const FittsMovement*>>> groups;
  for (const auto& m : movements) {
    groups[m.group][m.condition.empty() ? "W" + format_number(m.W) : m.condition].push_back(&m);
  }
  std::map<const FittsMovement*, size_t> condition_of;
  for (const auto& [group, conditions] : groups) {
    for (const auto& [name, trials] : conditions) {
      for (const auto* m : trials) condition_of[m] = r.conditions.size();
      r.conditions.push_back(condition_measures(group, name, trials, options));
    }
  }
  const bool effective = options.id == "effective";
  if (effective) {
    bool any = false;
    for (const auto& c : r.conditions) any = any || (std::isfinite(c.IDe) && c.We > 0);
    if (!any) {
      throw InputError("no condition has an effective width (no endpoints with start and target coordinates, no "
                       "measured amplitudes, or one trial per condition): pass --id nominal");
    }
  }

  // The regressions per group, then pooled over the groups ("all").
  // (group, pooled): each group, then every trial when there are several groups.
  std::vector<std::pair<std::string, bool>> fitted;
  for (const auto& [group, conditions] : groups) fitted.emplace_back(group, groups.size() == 1);
  if (groups.size() > 1) fitted.emplace_back("all", true);
  for (const std::string model : {"shannon", "fitts", "sqrt"}) {
    for (const auto& [group, pooled] : fitted) {
      std::vector<double> x, y;
      if (options.fit_on == "means") {
        for (const auto& c : r.conditions) {
          if (!pooled && c.group != group) continue;
          x.push_back(index_of(model, effective ? c.Ae / c.We : c.A / c.W));
          y.push_back(c.MT);
        }
      } else {
        for (const auto& m : movements) {
          if (!pooled && m.group != group) continue;
          const FittsCondition& c = r.conditions[condition_of[&m]];
          x.push_back(index_of(model, effective ? c.Ae / c.We : nominal_amplitude(m) / m.W));
          y.push_back(m.MT);
        }
      }
      LinearFit f = linear_fit(x, y);
      f.model = model;
      f.group = pooled ? "all" : group;
      f.id = options.id;
      f.on = options.fit_on;
      r.fits.push_back(f);
    }
  }

  // Table 1 (formulas.md §4): A3 = 720 sqrt(W⁵/A), A2/T = (120/7) W², D3 = 3600 W³/A,
  // A3/A2 = 42 W/A, over every movement with A its measured amplitude (the distance the
  // movement's A2, A3 and D3 belong to; the generator draws MT from the same amplitude).
  std::vector<double> a3, x_a3, a2_mt, x_a2, d3, x_d3, ratio, x_ratio;
  for (const auto& m : movements) {
    a3.push_back(m.A3);
    x_a3.push_back(std::sqrt(std::pow(m.W, 5) / m.A));
    a2_mt.push_back(m.A2 / m.MT);
    x_a2.push_back(m.W * m.W);
    d3.push_back(m.D3);
    x_d3.push_back(std::pow(m.W, 3) / m.A);
    ratio.push_back(m.A3 / m.A2);
    x_ratio.push_back(m.W / m.A);
  }
  auto rule = [&](const char* name, const std::vector<double>& x, const std::vector<double>& y, double theory) {
    LinearFit f = linear_fit(x, y);
    f.model = name;
    f.group = "all";
    f.on = "trials";
    f.theory = theory;
    r.fits.push_back(f);
  };
  rule("A3~sqrt(W^5/A)", x_a3, a3, 720.0);
  rule("A2/MT~W^2", x_a2, a2_mt, 120.0 / 7.0);
  rule("D3~W^3/A", x_d3, d3, 3600.0);
  rule("A3/A2~W/A", x_ratio, ratio, 42.0);

  double we_sum = 0, tp_sum = 0;
  int counted = 0;
  for (const auto& c : r.conditions) {
    if (!std::isfinite(c.throughput)) continue;
    we_sum += c.We;
    tp_sum += c.throughput;
    ++counted;
  }
  r.We = counted ? we_sum / counted : kNan;
  r.throughput = counted ? tp_sum / counted : kNan;
  return r;
}

Table fitts_table(const FittsResult& result) {
  using F = LinearFit;
  const auto& f = result.fits;
  Table t;
  t.add_column("model", f, [](const F& x) { return x.model; });
  t.add_column("group", f, [](const F& x) { return x.group; });
  t.add_column("id", f, [](const F& x) { return x.id; });
  t.add_column("on", f, [](const F& x) { return x.on; });
  t.add_column("a", f, [](const F& x) { return x.a; });
  t.add_column("b", f, [](const F& x) { return x.b; });
  t.add_column("a_se", f, [](const F& x) { return x.a_se; });
  t.add_column("b_se", f, [](const F& x) { return x.b_se; });
  t.add_column("r2", f, [](const F& x) { return x.r2; });
  t.add_column("n", f, [](const F& x) { return x.n; });
  t.add_column("theory", f, [](const F& x) { return x.theory; });
  return t;
}

Table fitts_conditions_table(const FittsResult& result) {
  using C = FittsCondition;
  const auto& c = result.conditions;
  Table t;
  t.add_column("group", c, [](const C& x) { return x.group; });
  t.add_column("condition", c, [](const C& x) { return x.condition; });
  t.add_column("A", c, [](const C& x) { return x.A; });
  t.add_column("W", c, [](const C& x) { return x.W; });
  t.add_column("ID", c, [](const C& x) { return x.ID; });
  t.add_column("Ae", c, [](const C& x) { return x.Ae; });
  t.add_column("We", c, [](const C& x) { return x.We; });
  t.add_column("IDe", c, [](const C& x) { return x.IDe; });
  t.add_column("MT", c, [](const C& x) { return x.MT; });
  t.add_column("MT_sd", c, [](const C& x) { return x.MT_sd; });
  t.add_column("throughput", c, [](const C& x) { return x.throughput; });
  t.add_column("n", c, [](const C& x) { return x.n; });
  t.add_column("misses", c, [](const C& x) { return x.misses; });
  t.add_column("error_rate", c, [](const C& x) { return x.error_rate; });
  t.add_column("endpoint", c, [](const C& x) { return x.endpoint; });
  return t;
}

}  // namespace motionkit
