// Smoothing (and the stages after it) over numpy arrays and Trials.

#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <map>
#include <optional>

#include "bindings.hpp"
#include "convert.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/parallel.hpp"
#include "motionkit/fitts/fitts_movement.hpp"
#include "motionkit/fitting/macc_fit.hpp"
#include "motionkit/fitting/minimum_jerk_fit.hpp"
#include "motionkit/fitting/submovements.hpp"
#include "motionkit/pipeline.hpp"
#include "motionkit/smoothing/smoother.hpp"

namespace motionkit::python {

namespace {

// One keyword of a Python function and the options field behind it: how a value is set and
// how the field reads back (for the defaults, and the type named when a value is wrong).
template <class O>
struct Field {
  std::string name;
  std::function<void(O&, const py::handle&)> set;
  std::function<py::object(const O&)> get;
};
template <class O>
using Fields = std::vector<Field<O>>;

// A field `access(o)` returns (a reference), set and read as its own C++ type.
template <class O, class Access>
Field<O> plain(std::string name, Access access) {
  return {std::move(name),
          [access](O& o, const py::handle& v) {
            auto& field = access(o);
            field = v.cast<std::decay_t<decltype(field)>>();
          },
          [access](const O& o) { return py::cast(access(o)); }};
}

// The fields of `inner`, reached through `access` from an outer options struct.
template <class O, class I, class Access>
void nest(Fields<O>& out, const Fields<I>& inner, Access access) {
  for (const Field<I>& f : inner) {
    out.push_back({f.name, [set = f.set, access](O& o, const py::handle& v) { set(access(o), v); },
                   [get = f.get, access](const O& o) { return get(access(o)); }});
  }
}

// The keyword → value dict of `fields` on default options `o`.
template <class O>
py::dict defaults(const Fields<O>& fields, const O& o) {
  py::dict d;
  for (const Field<O>& f : fields) d[py::str(f.name)] = f.get(o);
  return d;
}

// Applies the keyword options `kw`; an unknown key, or a value of another type than the
// field's (`type` names it), is an OptionError naming `who`. None leaves the default.
template <class O>
void apply(O& o, const py::dict& kw, const Fields<O>& fields, const char* who) {
  for (const auto& [key_handle, value] : kw) {
    const auto key = py::cast<std::string>(key_handle);
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const Field<O>& f) { return f.name == key; });
    if (it == fields.end()) throw OptionError(std::string(who) + ": unknown option '" + key + "'");
    if (value.is_none()) continue;
    try {
      it->set(o, value);
    } catch (const py::cast_error&) {
      const std::string type = key == "lam" ? "float or str"
                                            : py::cast<std::string>(py::type::of(it->get(O{})).attr("__name__"));
      throw OptionError(std::string(who) + ": " + key + " = " + py::cast<std::string>(py::repr(value)) +
                        ": must be of type " + type);
    }
  }
}

// The keywords of smooth()'s smoothing (python/motionkit/__init__.py, docs/python.md).
const Fields<SmoothingOptions>& smoothing_fields() {
  using O = SmoothingOptions;
  using H = const py::handle&;
  static const Fields<O> f = {
      {"method", [](O& o, H v) { o.method = parse_smoothing_method(v.cast<std::string>()); },
       [](const O& o) { return py::cast(smoothing_method_name(o.method)); }},
      {"lam",
       [](O& o, H v) {
         o.lambda = py::isinstance<py::str>(v) ? parse_lambda(v.cast<std::string>()) : Lambda::fixed(v.cast<double>());
       },
       [](const O& o) { return py::cast(lambda_name(o.lambda)); }},
      plain<O>("noise_sd", [](auto& o) -> auto& { return o.noise_sd; }),
      {"boundary", [](O& o, H v) { o.boundary = parse_boundary(v.cast<std::string>()); },
       [](const O& o) { return py::cast(boundary_name(o.boundary)); }},
      plain<O>("bands", [](auto& o) -> auto& { return o.bands; }),
      plain<O>("resample_hz", [](auto& o) -> auto& { return o.resample_hz; }),
      plain<O>("max_cutoff_hz", [](auto& o) -> auto& { return o.max_cutoff_hz; }),
      plain<O>("max_gap", [](auto& o) -> auto& { return o.max_gap; }),
      plain<O>("fir_taps", [](auto& o) -> auto& { return o.fir.taps; }),
      plain<O>("fir_cutoff_hz", [](auto& o) -> auto& { return o.fir.cutoff_hz; }),
      plain<O>("fir_window", [](auto& o) -> auto& { return o.fir.window; }),
      plain<O>("butterworth_order", [](auto& o) -> auto& { return o.butterworth.order; }),
      plain<O>("butterworth_cutoff_hz", [](auto& o) -> auto& { return o.butterworth.cutoff_hz; }),
      plain<O>("dual_pass_correction", [](auto& o) -> auto& { return o.butterworth.dual_pass_correction; }),
      plain<O>("savgol_window_s", [](auto& o) -> auto& { return o.savgol.window_s; }),
      plain<O>("savgol_window_samples", [](auto& o) -> auto& { return o.savgol.window_samples; }),
      plain<O>("savgol_poly", [](auto& o) -> auto& { return o.savgol.poly; }),
  };
  return f;
}

// The data quality step's keywords (smooth() and analyse()).
const Fields<QualityOptions>& quality_fields() {
  using Q = QualityOptions;
  static const Fields<Q> f = {
      plain<Q>("artefacts", [](auto& q) -> auto& { return q.artefacts; }),
      plain<Q>("max_acceleration", [](auto& q) -> auto& { return q.max_acceleration; }),
      plain<Q>("noise_factor", [](auto& q) -> auto& { return q.noise_factor; }),
      plain<Q>("max_burst", [](auto& q) -> auto& { return q.max_burst; }),
      plain<Q>("sampling", [](auto& q) -> auto& { return q.sampling; }),
      plain<Q>("event_rate_hz", [](auto& q) -> auto& { return q.event_rate_hz; }),
  };
  return f;
}

// smooth(): the data quality step and the smoothing, as `motionkit denoise` runs them.
struct Denoise {
  QualityOptions quality;
  SmoothingOptions smoothing;
};

const Fields<Denoise>& denoise_fields() {
  static const Fields<Denoise> f = [] {
    Fields<Denoise> f;
    nest(f, smoothing_fields(), [](auto& d) -> auto& { return d.smoothing; });
    nest(f, quality_fields(), [](auto& d) -> auto& { return d.quality; });
    return f;
  }();
  return f;
}

// analyse()'s keywords: smooth()'s, then the other stages' (docs/python.md). Segmentation
// lengths are in metres, as on the command line (segmentation_for_trial converts them).
const Fields<PipelineOptions>& pipeline_fields() {
  using P = PipelineOptions;
  using H = const py::handle&;
  static const Fields<P> f = [] {
    Fields<P> f;
    nest(f, smoothing_fields(), [](auto& p) -> auto& { return p.smoothing; });
    nest(f, quality_fields(), [](auto& p) -> auto& { return p.quality; });
    const Fields<P> own = {
        {"segment_method", [](P& p, H v) { p.segmentation.set_method(v.cast<std::string>()); },
         [](const P& p) { return py::cast(p.segmentation.method_spelling()); }},
        plain<P>("threshold", [](auto& p) -> auto& { return p.segmentation.threshold; }),
        plain<P>("hysteresis", [](auto& p) -> auto& { return p.segmentation.hysteresis; }),
        plain<P>("min_duration", [](auto& p) -> auto& { return p.segmentation.min_duration; }),
        plain<P>("min_rest", [](auto& p) -> auto& { return p.segmentation.min_rest; }),
        plain<P>("min_peak_speed", [](auto& p) -> auto& { return p.segmentation.min_peak_speed; }),  // m/s
        plain<P>("min_amplitude", [](auto& p) -> auto& { return p.segmentation.min_amplitude; }),    // m
        plain<P>("max_deviation", [](auto& p) -> auto& { return p.segmentation.max_deviation; }),
        plain<P>("models", [](auto& p) -> auto& { return p.fits.models; }),
        plain<P>("fit_data", [](auto& p) -> auto& { return p.fits.data; }),
        {"margin", [](P& p, H v) { p.fits.minjerk.margin = p.fits.submovements.margin = v.cast<double>(); },
         [](const P& p) { return py::cast(p.fits.minjerk.margin); }},
        plain<P>("loss", [](auto& p) -> auto& { return p.fits.minjerk.loss; }),
        plain<P>("loss_scale", [](auto& p) -> auto& { return p.fits.minjerk.loss_scale; }),
        plain<P>("macc_data", [](auto& p) -> auto& { return p.fits.macc.data; }),
        plain<P>("macc_window", [](auto& p) -> auto& { return p.fits.macc.window; }),
        plain<P>("macc_fit_timing", [](auto& p) -> auto& { return p.fits.macc.fit_timing; }),
        {"min_r2", [](P& p, H v) { p.fits.minjerk.min_r2 = p.fits.macc.min_r2 = v.cast<double>(); },
         [](const P& p) { return py::cast(p.fits.minjerk.min_r2); }},
        plain<P>("max_submovements", [](auto& p) -> auto& { return p.fits.submovements.max_submovements; }),
        plain<P>("min_submovement_fraction", [](auto& p) -> auto& { return p.fits.submovements.min_fraction; }),
        plain<P>("threads", [](auto& p) -> auto& { return p.fits.threads; }),
        plain<P>("middle_fraction", [](auto& p) -> auto& { return p.invariants.middle_fraction; }),
        plain<P>("invariants_ends", [](auto& p) -> auto& { return p.invariants.ends; }),
        plain<P>("invariants_lambda", [](auto& p) -> auto& { return p.invariants.lambda; }),
        plain<P>("lambda_factor", [](auto& p) -> auto& { return p.invariants.lambda_factor; }),
        plain<P>("metrics_smoothing", [](auto& p) -> auto& { return p.invariants.metrics_smoothing; }),
    };
    f.insert(f.end(), own.begin(), own.end());
    return f;
  }();
  return f;
}

py::dict smoothing_to_python(SmoothingResult&& r) {
  py::dict out;
  Kinematics& k = r.kinematics;
  out["t"] = to_numpy(std::move(k.t));
  for (size_t order = 0; order < kDerivativeNames.size(); ++order) {
    out[kDerivativeNames[order]] = to_numpy(std::move(k.value[order]));
    if (k.sd[order].size() > 0) out[py::str(std::string(kDerivativeNames[order]) + "_sd")] = to_numpy(std::move(k.sd[order]));
  }
  out["support"] = to_numpy(std::move(r.support));
  const SmoothingSummary& s = r.summary;
  out["method"] = s.method;
  out["lambda_mode"] = s.lambda_mode;
  out["lam"] = std::vector<double>(s.lambda.begin(), s.lambda.end());
  out["cutoff_hz"] = std::vector<double>(s.cutoff_hz.begin(), s.cutoff_hz.end());
  out["dof"] = s.dof;
  out["noise_sd"] = s.noise_sd;
  out["gaps"] = s.gaps;
  out["unsupported"] = s.unsupported;
  py::list segments;
  for (const auto& g : r.segments) segments.append(py::make_tuple(g.first, g.last, g.start_t, g.stop_t, g.observed));
  out["segments"] = segments;
  out["parameters"] = metadata_to_python(s.parameters);
  return out;
}

py::dict quality_to_python(const QualityReport& q) {
  py::dict d;
  d["samples"] = q.samples;
  d["missing"] = q.missing;
  d["invalid"] = q.invalid;
  d["held"] = q.held;
  d["spikes"] = q.spikes;
  d["jumps"] = q.jumps;
  d["artefacts_checked"] = q.artefacts_checked;
  d["events"] = q.events;
  d["event_rate_hz"] = q.event_rate_hz;
  d["noise_sd"] = q.noise_sd;
  return d;
}

// The stages run: up to segmentation, up to the fits, or all (analyse_trial).
enum class Until { segment, fit, all };

Until parse_until(const std::string& text) {
  if (text == "segment") return Until::segment;
  if (text == "fit") return Until::fit;
  if (text == "all") return Until::all;
  throw OptionError("until = '" + text + "': must be segment, fit or all");
}

py::dict pipeline_to_python(PipelineResult&& r, Eigen::Index dims, Until until) {
  py::dict out;
  if (r.checked) out["quality"] = quality_to_python(r.checked->report);
  if (r.smoothed) out["smoothed"] = smoothing_to_python(std::move(*r.smoothed));
  out["movements"] = table_to_python(movements_table(r.movements));
  if (r.segmented) {
    py::dict counts;
    counts["rejected_short"] = r.segmented->rejected_short;
    counts["rejected_small"] = r.segmented->rejected_small;
    counts["merged"] = r.segmented->merged;
    counts["rejected_held"] = r.segmented->rejected_held;
    counts["rejected_unsupported"] = r.segmented->rejected_unsupported;
    out["segmentation"] = counts;
  }
  out["warnings"] = r.warnings;
  if (until == Until::segment) return out;
  const int d = static_cast<int>(dims);
  if (r.fitted.wants("minjerk")) out["minjerk"] = table_to_python(minimum_jerk_table(r.fits.minjerk, d));
  if (r.fitted.wants("macc")) out["macc"] = table_to_python(macc_table(r.fits.macc));
  if (r.fitted.wants("submovements")) out["submovements"] = table_to_python(submovements_table(r.fits.submovements, d));
  if (until == Until::all) out["invariants"] = table_to_python(invariants_table(r.invariants));
  return out;
}


// One trial of fitts_movements: its Fitts movement (absent when it has none), or the stage and
// message of its failure.
struct FittsTrial {
  std::optional<FittsMovement> movement;
  std::string failed_stage, message;
};

// The Fitts movements as a table (python/motionkit/__init__.py fitts_movements): the columns of
// FittsMovement, hit as int64 (1, 0, −1 unknown), start/target/end per axis up to the most any
// movement has (NaN where one has fewer).
Table fitts_movements_table(const std::vector<std::string>& subjects, const std::vector<FittsMovement>& m) {
  Table out;
  out.add("subject", subjects);
  out.add_column("trial", m, [](const FittsMovement& f) { return f.trial; });
  out.add_column("MT", m, [](const FittsMovement& f) { return f.MT; });
  out.add_column("A", m, [](const FittsMovement& f) { return f.A; });
  out.add_column("A_nominal", m, [](const FittsMovement& f) { return f.A_nominal; });
  out.add_column("W", m, [](const FittsMovement& f) { return f.W; });
  out.add_column("condition", m, [](const FittsMovement& f) { return f.condition; });
  out.add_column("group", m, [](const FittsMovement& f) { return f.group; });
  out.add_column("endpoint", m, [](const FittsMovement& f) { return f.endpoint; });
  out.add_column("hit", m, [](const FittsMovement& f) { return static_cast<int64_t>(f.hit); });
  size_t dims = 0;
  for (const FittsMovement& f : m) dims = std::max(dims, f.target.size());
  const char* axes[] = {"_x", "_y", "_z"};
  for (const char* what : {"start", "target", "end"}) {
    for (size_t k = 0; k < dims; ++k) {
      out.add_column(std::string(what) + axes[k], m, [&](const FittsMovement& f) {
        const std::vector<double>& v = what[0] == 's' ? f.start : what[0] == 't' ? f.target : f.end;
        return k < v.size() ? v[k] : std::numeric_limits<double>::quiet_NaN();
      });
    }
  }
  out.add_column("A2", m, [](const FittsMovement& f) { return f.A2; });
  out.add_column("A3", m, [](const FittsMovement& f) { return f.A3; });
  out.add_column("D3", m, [](const FittsMovement& f) { return f.D3; });
  return out;
}

// The FittsMovements of one subject from fitts_movements_table's columns (a dict of sequences),
// rows `rows`.
std::vector<FittsMovement> fitts_movements_from(const py::dict& columns, const std::vector<size_t>& rows) {
  const auto numbers = [&](const char* name) {
    if (!columns.contains(name)) return std::vector<double>();
    return columns[name].cast<std::vector<double>>();
  };
  const auto strings = [&](const char* name) {
    if (!columns.contains(name)) return std::vector<std::string>();
    return columns[name].cast<std::vector<std::string>>();
  };
  const auto trial = strings("trial"), condition = strings("condition"), group = strings("group"),
             endpoint = strings("endpoint");
  const auto MT = numbers("MT"), A = numbers("A"), A_nominal = numbers("A_nominal"), W = numbers("W"),
             hit = numbers("hit"), A2 = numbers("A2"), A3 = numbers("A3"), D3 = numbers("D3");
  std::vector<std::vector<double>> start, target, end;
  for (const char* axis : {"_x", "_y", "_z"}) {
    if (!columns.contains(std::string("target") + axis)) break;
    start.push_back(columns[py::str(std::string("start") + axis)].cast<std::vector<double>>());
    target.push_back(columns[py::str(std::string("target") + axis)].cast<std::vector<double>>());
    end.push_back(columns[py::str(std::string("end") + axis)].cast<std::vector<double>>());
  }
  const auto at = [](const std::vector<double>& v, size_t i) {
    return i < v.size() ? v[i] : std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<FittsMovement> out;
  for (const size_t i : rows) {
    FittsMovement f;
    f.trial = i < trial.size() ? trial[i] : std::to_string(i);
    f.MT = at(MT, i);
    f.A = at(A, i);
    f.A_nominal = at(A_nominal, i);
    f.W = at(W, i);
    if (i < condition.size()) f.condition = condition[i];
    if (i < group.size()) f.group = group[i];
    if (i < endpoint.size()) f.endpoint = endpoint[i];
    const double h = at(hit, i);
    if (h != 0 && h != 1 && h != -1 && !std::isnan(h)) {
      throw InputError("fitts: trial " + f.trial + ": hit = " + format_number(h) + ": must be 1, 0 or -1 (unknown)");
    }
    f.hit = std::isnan(h) ? -1 : static_cast<int>(h);
    for (size_t k = 0; k < target.size() && std::isfinite(target[k].at(i)); ++k) {
      f.start.push_back(start[k].at(i));
      f.target.push_back(target[k].at(i));
      f.end.push_back(end[k].at(i));
    }
    f.A2 = at(A2, i);
    f.A3 = at(A3, i);
    f.D3 = at(D3, i);
    out.push_back(std::move(f));
  }
  return out;
}

// A trajectory from Python ({"t": [N], "position": N × d, … "crackle"}; jerk, snap and crackle
// may be missing or None). Throws InputError naming the array whose shape does not fit.
Kinematics kinematics_from_python(const py::dict& arrays, Eigen::Index dims) {
  static const char* names[6] = {"position", "velocity", "acceleration", "jerk", "snap", "crackle"};
  if (!arrays.contains("t")) throw InputError("smoothed: no array 't' (times, s)");
  Kinematics k;
  k.t = to_vector(arrays["t"].cast<py::array>(), "t");
  for (size_t order = 0; order < 6; ++order) {
    if (!arrays.contains(names[order]) || arrays[names[order]].is_none()) {
      if (order < 3) throw InputError(std::string("smoothed: no array '") + names[order] + "'; segmentation needs position, velocity and acceleration");
      continue;
    }
    k.value[order] = to_matrix(arrays[names[order]].cast<py::array>(), names[order]);
    if (k.value[order].rows() != k.t.size() || k.value[order].cols() != dims) {
      throw InputError(std::string("smoothed: ") + names[order] + " is " + std::to_string(k.value[order].rows()) + " × " +
                       std::to_string(k.value[order].cols()) + "; must be " + std::to_string(k.t.size()) +
                       " (the times) × " + std::to_string(dims) + " (the trial's coordinates)");
    }
  }
  for (Eigen::Index i = 1; i < k.t.size(); ++i) {
    if (!(k.t(i) > k.t(i - 1))) throw InputError("smoothed: t is not strictly increasing at sample " + std::to_string(i));
  }
  if (k.t.size() < 2) throw InputError("smoothed: needs at least 2 samples");
  return k;
}

}  // namespace

void bind_analysis(py::module_& m) {
  m.def("_smoothing_defaults", [] { return defaults(denoise_fields(), Denoise{}); });
  m.def("_pipeline_defaults", [] { return defaults(pipeline_fields(), PipelineOptions{}); });
  // The trial is copied while the GIL is held: another thread may replace its arrays while the
  // library works on the copy.
  m.def(
      "_smooth",
      [](const Trial& given, const py::dict& kw) {
        Denoise o;
        apply(o, kw, denoise_fields(), "smooth");
        const Trial trial = given;
        CheckedRecording checked;
        SmoothingResult r;
        const auto start = std::chrono::steady_clock::now();
        {
          py::gil_scoped_release release;
          checked = check_recording(trial, o.quality);
          r = smooth(checked.smoother_input(trial), o.smoothing, checked.breaks);
        }
        const std::chrono::duration<double> library = std::chrono::steady_clock::now() - start;
        py::dict out = smoothing_to_python(std::move(r));
        out["quality"] = quality_to_python(checked.report);
        out["library_seconds"] = library.count();  // the C++ calls alone (bench/python_bench.py)
        return out;
      },
      py::arg("trial"), py::arg("options"));
  m.def(
      "_analyse",
      [](const Trial& given, const py::dict& kw, const std::string& until_text, const py::object& windows,
         const py::object& trajectory) {
        const Until until = parse_until(until_text);
        PipelineOptions o;
        apply(o, kw, pipeline_fields(), "analyse");
        const Trial trial = given;
        if (!kw.contains("segment_method") || kw["segment_method"].is_none()) {
          o.segmentation.method = default_segment_method(trial);  // pen for a pen recording (SVC)
        }
        o.segmentation = segmentation_for_trial(o.segmentation, trial);
        if (until == Until::all && !o.fits.wants("minjerk")) o.fits.models.push_back("minjerk");
        o.validate();
        PipelineResult r;
        // Movements found elsewhere: segmentation by the given windows.
        PipelineOptions segmentation = o;
        if (!windows.is_none()) {
          segmentation.segmentation.method = "windows";
          segmentation.segmentation.windows = windows.cast<std::vector<std::pair<double, double>>>();
          segmentation.segmentation.windows_label = "given";
          segmentation.segmentation.validate();
        }
        if (!trajectory.is_none()) r.given = kinematics_from_python(trajectory.cast<py::dict>(), trial.dims());
        {
          py::gil_scoped_release release;
          if (trajectory.is_none()) {
            smooth_stage(trial, o, r);
          } else {
            r.checked = check_recording(trial, o.quality);
          }
          segment_stage(trial, segmentation, r);
          if (until != Until::segment) fit_stage(trial, o, r);
          if (until == Until::all) invariants_stage(trial, o, r);
        }
        return pipeline_to_python(std::move(r), trial.dims(), until);
      },
      py::arg("trial"), py::arg("options"), py::arg("until") = "all", py::arg("windows") = py::none(),
      py::arg("trajectory") = py::none());
  m.def(
      "_fitts_movements",
      [](const std::vector<Trial>& trials, const std::vector<std::string>& sampling, const py::dict& kw,
         const std::string& mt, const std::string& mt_from, const std::vector<std::string>& by, unsigned threads) {
        PipelineOptions o;
        apply(o, kw, pipeline_fields(), "fitts");
        const bool method_given = kw.contains("segment_method") && !kw["segment_method"].is_none();
        FittsMovementOptions fitts;
        fitts.mt = mt;
        fitts.mt_from = mt_from;
        fitts.by = by;
        o.fits.threads = 1;  // the trials are the parallel work
        fitts.validate();
        std::vector<FittsTrial> out(trials.size());
        {
          py::gil_scoped_release release;
          parallel_for(trials.size(), threads, [&](size_t i) {
            const Trial& trial = trials[i];
            if (!trial.metadata.count("target_width")) return;  // not an aimed movement (as run)
            PipelineOptions own = o;
            own.quality.sampling = sampling[i];
            PipelineResult r;
            try {
              SegmentOptions segmentation = o.segmentation;
              if (!method_given) segmentation.method = default_segment_method(trial);
              own.segmentation = segmentation_for_trial(segmentation, trial);
              analyse_trial(trial, own, r);
            } catch (const InputError& e) {
              out[i] = {std::nullopt, "analysis", e.what()};
              return;
            }
            try {
              out[i].movement = fitts_movement(trial, r, fitts);
            } catch (const InputError& e) {
              out[i] = {std::nullopt, "fitts", e.what()};
            }
          });
        }
        std::vector<std::string> subjects;
        std::vector<FittsMovement> movements;
        py::list failures, skipped;
        for (size_t i = 0; i < trials.size(); ++i) {
          if (out[i].movement) {
            subjects.push_back(trials[i].subject);
            movements.push_back(std::move(*out[i].movement));
          } else if (!out[i].failed_stage.empty()) {
            py::dict f;
            f["subject"] = trials[i].subject;
            f["trial"] = trials[i].id;
            f["stage"] = out[i].failed_stage;
            f["message"] = out[i].message;
            failures.append(f);
          } else {
            skipped.append(trials[i].label());
          }
        }
        return py::make_tuple(table_to_python(fitts_movements_table(subjects, movements)), failures, skipped);
      },
      py::arg("trials"), py::arg("sampling"), py::arg("options"), py::arg("mt"), py::arg("mt_from"),
      py::arg("by"), py::arg("threads"));
  m.def(
      "_fitts_statistics",
      [](const py::dict& columns, const std::string& id, const std::string& fit_on, const std::string& deviation,
         const std::string& misses) {
        FittsOptions statistics;
        statistics.id = id;
        statistics.fit_on = fit_on;
        statistics.deviation = deviation;
        statistics.misses = misses;
        statistics.validate();
        const auto subject = columns.contains("subject") ? columns["subject"].cast<std::vector<std::string>>()
                                                          : std::vector<std::string>();
        const size_t n = columns.contains("MT") ? py::len(columns["MT"]) : 0;
        std::map<std::string, std::vector<size_t>> rows;  // by subject, in order
        for (size_t i = 0; i < n; ++i) rows[i < subject.size() ? subject[i] : "all"].push_back(i);
        py::list out;
        for (const auto& [name, indices] : rows) {
          const std::vector<FittsMovement> movements = fitts_movements_from(columns, indices);
          py::dict d;
          d["subject"] = name;
          try {
            FittsResult r;
            {
              py::gil_scoped_release release;
              r = fitts_statistics(movements, statistics);
            }
            d["fits"] = table_to_python(fitts_table(r));
            d["conditions"] = table_to_python(fitts_conditions_table(r));
            d["We"] = r.We;
            d["throughput"] = r.throughput;
          } catch (const InputError& e) {
            d["message"] = std::string("no Fitts statistics: ") + e.what();
          }
          out.append(d);
        }
        return out;
      },
      py::arg("movements"), py::arg("id"), py::arg("fit_on"), py::arg("deviation"), py::arg("misses"));
}

}  // namespace motionkit::python
