#include "motionkit/fitts/fitts.hpp"

#include <cmath>
#include <limits>
#include <map>

#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
}

LinearFit linear_fit(const std::vector<double>& x, const std::vector<double>& y) {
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

FittsResult fitts_statistics(const std::vector<FittsMovement>& movements) {
  for (const auto& m : movements) {
    if (!(m.W > 0)) throw InputError("trial " + m.trial + ": target_width = " + format_number(m.W) + ": must be > 0");
    if (!(m.A > 0) || !(m.MT > 0)) {
      throw InputError("trial " + m.trial + ": amplitude " + format_number(m.A) + ", movement time " +
                       format_number(m.MT) + " s: both must be > 0");
    }
  }
  if (movements.size() < 3) {
    throw InputError("Fitts statistics need at least 3 movements, got " + std::to_string(movements.size()));
  }
  FittsResult r;
  std::vector<double> mt, shannon, fitts, root, a3, x_a3, a2_mt, x_a2, d3, x_d3, ratio, x_ratio;
  for (const auto& m : movements) {
    mt.push_back(m.MT);
    shannon.push_back(std::log2(m.A / m.W + 1));
    fitts.push_back(std::log2(2 * m.A / m.W));
    root.push_back(std::sqrt(m.A / m.W));
    // Table 1 (formulas.md §4): A3 = 720 sqrt(W⁵/A), A2/T = (120/7) W², D3 = 3600 W³/A,
    // A3/A2 = 42 W/A.
    a3.push_back(m.A3);
    x_a3.push_back(std::sqrt(std::pow(m.W, 5) / m.A));
    a2_mt.push_back(m.A2 / m.MT);
    x_a2.push_back(m.W * m.W);
    d3.push_back(m.D3);
    x_d3.push_back(std::pow(m.W, 3) / m.A);
    ratio.push_back(m.A3 / m.A2);
    x_ratio.push_back(m.W / m.A);
  }
  auto add = [&](const char* name, const std::vector<double>& x, const std::vector<double>& y, double theory) {
    LinearFit f = linear_fit(x, y);
    f.model = name;
    f.theory = theory;
    r.fits.push_back(f);
  };
  add("shannon", shannon, mt, kNan);
  add("fitts", fitts, mt, kNan);
  add("sqrt", root, mt, kNan);
  add("A3~sqrt(W^5/A)", x_a3, a3, 720.0);
  add("A2/MT~W^2", x_a2, a2_mt, 120.0 / 7.0);
  add("D3~W^3/A", x_d3, d3, 3600.0);
  add("A3/A2~W/A", x_ratio, ratio, 42.0);

  // Per condition: effective amplitude and width along the task axis (the amplitude of each
  // movement is its displacement along its own direction), effective ID and throughput.
  std::map<std::string, std::vector<const FittsMovement*>> groups;
  for (const auto& m : movements) groups[m.condition.empty() ? "W" + format_number(m.W) : m.condition].push_back(&m);
  double we_sum = 0, tp_sum = 0;
  for (const auto& [name, group] : groups) {
    FittsCondition c;
    c.condition = name;
    c.n = static_cast<int>(group.size());
    c.W = group.front()->W;
    double sa = 0, smt = 0;
    for (const auto* m : group) {
      sa += m->A;
      smt += m->MT;
    }
    c.Ae = sa / c.n;
    c.MT = smt / c.n;
    double ss = 0;
    for (const auto* m : group) ss += (m->A - c.Ae) * (m->A - c.Ae);
    c.We = c.n > 1 ? 4.133 * std::sqrt(ss / (c.n - 1)) : kNan;
    c.IDe = std::log2(c.Ae / c.We + 1);
    c.throughput = c.IDe / c.MT;
    r.conditions.push_back(c);
    we_sum += c.We;
    tp_sum += c.throughput;
  }
  r.We = we_sum / static_cast<double>(r.conditions.size());
  r.throughput = tp_sum / static_cast<double>(r.conditions.size());
  return r;
}

Table fitts_table(const FittsResult& result) {
  using F = LinearFit;
  const auto& f = result.fits;
  Table t;
  t.add_column("model", f, [](const F& x) { return x.model; });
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
  t.add_column("condition", c, [](const C& x) { return x.condition; });
  t.add_column("W", c, [](const C& x) { return x.W; });
  t.add_column("Ae", c, [](const C& x) { return x.Ae; });
  t.add_column("We", c, [](const C& x) { return x.We; });
  t.add_column("IDe", c, [](const C& x) { return x.IDe; });
  t.add_column("MT", c, [](const C& x) { return x.MT; });
  t.add_column("throughput", c, [](const C& x) { return x.throughput; });
  t.add_column("n", c, [](const C& x) { return x.n; });
  return t;
}

}  // namespace motionkit
