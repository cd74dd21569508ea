// Smoothing (and the stages after it) over numpy arrays and Trials.

#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <functional>

#include "bindings.hpp"
#include "convert.hpp"
#include "motionkit/core/error.hpp"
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
        plain<P>("segment_method", [](auto& p) -> auto& { return p.segmentation.method; }),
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
      [](const Trial& given, const py::dict& kw, const std::string& until_text) {
        const Until until = parse_until(until_text);
        PipelineOptions o;
        apply(o, kw, pipeline_fields(), "analyse");
        const Trial trial = given;
        o.segmentation = segmentation_for_trial(o.segmentation, trial);
        PipelineResult r;
        {
          py::gil_scoped_release release;
          if (until == Until::all) {
            analyse_trial(trial, o, r);
          } else {
            o.validate();
            smooth_stage(trial, o, r);
            segment_stage(trial, o, r);
            if (until == Until::fit) fit_stage(trial, o, r);
          }
        }
        return pipeline_to_python(std::move(r), trial.dims(), until);
      },
      py::arg("trial"), py::arg("options"), py::arg("until") = "all");
}

}  // namespace motionkit::python
