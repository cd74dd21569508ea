// Smoothing (and the stages after it) over numpy arrays and Trials.

#include <pybind11/stl.h>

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

template <class Options>
using Setters = std::map<std::string, std::function<void(Options&, const py::handle&)>>;

// Applies the keyword options `kw` through `setters`; a key without a setter is refused,
// naming `who`, and a value of the wrong type names the type of its default in `defaults`.
// None leaves the default.
template <class Options>
void apply(Options& o, const py::dict& kw, const Setters<Options>& setters, const char* who, const py::dict& defaults) {
  for (const auto& [key_handle, value] : kw) {
    const auto key = py::cast<std::string>(key_handle);
    const auto it = setters.find(key);
    if (it == setters.end()) throw OptionError(std::string(who) + ": unknown option '" + key + "'");
    if (value.is_none()) continue;
    try {
      it->second(o, value);
    } catch (const py::cast_error&) {
      const std::string type = defaults.contains(key)
                                   ? py::cast<std::string>(py::type::of(defaults[py::str(key)]).attr("__name__"))
                                   : std::string("?");
      throw OptionError(std::string(who) + ": " + key + " = " + py::cast<std::string>(py::repr(value)) + ": must be of type " +
                        (key == "lam" ? std::string("float or str") : type));
    }
  }
}

// The keyword names of smooth() (python/motionkit/__init__.py, docs/python.md).
const Setters<SmoothingOptions>& smoothing_setters() {
  using O = SmoothingOptions;
  using H = const py::handle&;
  static const Setters<O> s = {
      {"method", [](O& o, H v) { o.method = parse_smoothing_method(v.cast<std::string>()); }},
      {"lam", [](O& o, H v) {
         o.lambda = py::isinstance<py::str>(v) ? parse_lambda(v.cast<std::string>()) : Lambda::fixed(v.cast<double>());
       }},
      {"noise_sd", [](O& o, H v) { o.noise_sd = v.cast<double>(); }},
      {"boundary", [](O& o, H v) { o.boundary = parse_boundary(v.cast<std::string>()); }},
      {"bands", [](O& o, H v) { o.bands = v.cast<bool>(); }},
      {"resample_hz", [](O& o, H v) { o.resample_hz = v.cast<double>(); }},
      {"max_cutoff_hz", [](O& o, H v) { o.max_cutoff_hz = v.cast<double>(); }},
      {"max_gap", [](O& o, H v) { o.max_gap = v.cast<double>(); }},
      {"fir_taps", [](O& o, H v) { o.fir.taps = v.cast<int>(); }},
      {"fir_cutoff_hz", [](O& o, H v) { o.fir.cutoff_hz = v.cast<double>(); }},
      {"fir_window", [](O& o, H v) { o.fir.window = v.cast<std::string>(); }},
      {"butterworth_order", [](O& o, H v) { o.butterworth.order = v.cast<int>(); }},
      {"butterworth_cutoff_hz", [](O& o, H v) { o.butterworth.cutoff_hz = v.cast<double>(); }},
      {"dual_pass_correction", [](O& o, H v) { o.butterworth.dual_pass_correction = v.cast<bool>(); }},
      {"savgol_window_s", [](O& o, H v) { o.savgol.window_s = v.cast<double>(); }},
      {"savgol_window_samples", [](O& o, H v) { o.savgol.window_samples = v.cast<int>(); }},
      {"savgol_poly", [](O& o, H v) { o.savgol.poly = v.cast<int>(); }},
  };
  return s;
}

py::dict smoothing_defaults(const SmoothingOptions& o) {
  py::dict d;
  d["method"] = smoothing_method_name(o.method);
  d["lam"] = lambda_name(o.lambda);
  d["noise_sd"] = o.noise_sd;
  d["boundary"] = boundary_name(o.boundary);
  d["bands"] = o.bands;
  d["resample_hz"] = o.resample_hz;
  d["max_cutoff_hz"] = o.max_cutoff_hz;
  d["max_gap"] = o.max_gap;
  d["fir_taps"] = o.fir.taps;
  d["fir_cutoff_hz"] = o.fir.cutoff_hz;
  d["fir_window"] = o.fir.window;
  d["butterworth_order"] = o.butterworth.order;
  d["butterworth_cutoff_hz"] = o.butterworth.cutoff_hz;
  d["dual_pass_correction"] = o.butterworth.dual_pass_correction;
  d["savgol_window_s"] = o.savgol.window_s;
  d["savgol_window_samples"] = o.savgol.window_samples;
  d["savgol_poly"] = o.savgol.poly;
  return d;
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

// The data quality step's keywords (smooth() and analyse()).
const Setters<QualityOptions>& quality_setters() {
  using Q = QualityOptions;
  using H = const py::handle&;
  static const Setters<Q> s = {
      {"artefacts", [](Q& q, H v) { q.artefacts = v.cast<bool>(); }},
      {"max_acceleration", [](Q& q, H v) { q.max_acceleration = v.cast<double>(); }},
      {"noise_factor", [](Q& q, H v) { q.noise_factor = v.cast<double>(); }},
      {"max_burst", [](Q& q, H v) { q.max_burst = v.cast<int>(); }},
      {"sampling", [](Q& q, H v) { q.sampling = v.cast<std::string>(); }},
      {"event_rate_hz", [](Q& q, H v) { q.event_rate_hz = v.cast<double>(); }},
  };
  return s;
}

py::dict quality_defaults(const QualityOptions& q) {
  py::dict d;
  d["artefacts"] = q.artefacts;
  d["max_acceleration"] = q.max_acceleration;
  d["noise_factor"] = q.noise_factor;
  d["max_burst"] = q.max_burst;
  d["sampling"] = q.sampling;
  d["event_rate_hz"] = q.event_rate_hz;
  return d;
}

// smooth(): the data quality step and the smoothing, as `motionkit denoise` runs them.
struct Denoise {
  QualityOptions quality;
  SmoothingOptions smoothing;
};

const Setters<Denoise>& denoise_setters() {
  using D = Denoise;
  using H = const py::handle&;
  static const Setters<D> s = [] {
    Setters<D> s;
    for (const auto& [key, set] : smoothing_setters()) s[key] = [set](D& d, H v) { set(d.smoothing, v); };
    for (const auto& [key, set] : quality_setters()) s[key] = [set](D& d, H v) { set(d.quality, v); };
    return s;
  }();
  return s;
}

py::dict denoise_defaults() {
  py::dict d = smoothing_defaults(SmoothingOptions{});
  for (const auto& [k, v] : quality_defaults(QualityOptions{})) d[k] = v;
  return d;
}

// analyse()'s keywords: the smoothing and quality ones (smooth()), then the other stages'
// (docs/python.md). Segmentation lengths are in metres, as on the command line.
const Setters<PipelineOptions>& pipeline_setters() {
  using P = PipelineOptions;
  using H = const py::handle&;
  static const Setters<P> s = [] {
    Setters<P> s;
    for (const auto& [key, set] : smoothing_setters()) {
      s[key] = [set](P& p, H v) { set(p.smoothing, v); };
    }
    for (const auto& [key, set] : quality_setters()) s[key] = [set](P& p, H v) { set(p.quality, v); };
    s["segment_method"] = [](P& p, H v) { p.segmentation.method = v.cast<std::string>(); };
    s["threshold"] = [](P& p, H v) { p.segmentation.threshold = v.cast<double>(); };
    s["hysteresis"] = [](P& p, H v) { p.segmentation.hysteresis = v.cast<double>(); };
    s["min_duration"] = [](P& p, H v) { p.segmentation.min_duration = v.cast<double>(); };
    s["min_rest"] = [](P& p, H v) { p.segmentation.min_rest = v.cast<double>(); };
    s["min_peak_speed"] = [](P& p, H v) { p.segmentation.min_peak_speed = v.cast<double>(); };
    s["min_amplitude"] = [](P& p, H v) { p.segmentation.min_amplitude = v.cast<double>(); };
    s["max_deviation"] = [](P& p, H v) { p.segmentation.max_deviation = v.cast<double>(); };
    s["models"] = [](P& p, H v) { p.fits.models = v.cast<std::vector<std::string>>(); };
    s["fit_data"] = [](P& p, H v) { p.fits.data = v.cast<std::string>(); };
    s["margin"] = [](P& p, H v) { p.fits.minjerk.margin = p.fits.submovements.margin = v.cast<double>(); };
    s["loss"] = [](P& p, H v) { p.fits.minjerk.loss = v.cast<std::string>(); };
    s["loss_scale"] = [](P& p, H v) { p.fits.minjerk.loss_scale = v.cast<double>(); };
    s["macc_data"] = [](P& p, H v) { p.fits.macc.data = v.cast<std::string>(); };
    s["macc_window"] = [](P& p, H v) { p.fits.macc.window = v.cast<std::string>(); };
    s["min_r2"] = [](P& p, H v) { p.fits.minjerk.min_r2 = p.fits.macc.min_r2 = v.cast<double>(); };
    s["macc_fit_timing"] = [](P& p, H v) { p.fits.macc.fit_timing = v.cast<bool>(); };
    s["max_submovements"] = [](P& p, H v) { p.fits.submovements.max_submovements = v.cast<int>(); };
    s["min_submovement_fraction"] = [](P& p, H v) { p.fits.submovements.min_fraction = v.cast<double>(); };
    s["threads"] = [](P& p, H v) { p.fits.threads = v.cast<unsigned>(); };
    s["middle_fraction"] = [](P& p, H v) { p.invariants.middle_fraction = v.cast<double>(); };
    s["invariants_ends"] = [](P& p, H v) { p.invariants.ends = v.cast<std::string>(); };
    s["invariants_lambda"] = [](P& p, H v) { p.invariants.lambda = v.cast<std::string>(); };
    s["lambda_factor"] = [](P& p, H v) { p.invariants.lambda_factor = v.cast<double>(); };
    s["metrics_smoothing"] = [](P& p, H v) { p.invariants.metrics_smoothing = v.cast<std::string>(); };
    return s;
  }();
  return s;
}

py::dict pipeline_defaults() {
  const PipelineOptions o;
  py::dict d = smoothing_defaults(o.smoothing);
  for (const auto& [k, v] : quality_defaults(o.quality)) d[k] = v;
  d["segment_method"] = o.segmentation.method;
  d["threshold"] = o.segmentation.threshold;
  d["hysteresis"] = o.segmentation.hysteresis;
  d["min_duration"] = o.segmentation.min_duration;
  d["min_rest"] = o.segmentation.min_rest;
  d["min_peak_speed"] = o.segmentation.min_peak_speed;  // m/s (segmentation_for_trial)
  d["min_amplitude"] = o.segmentation.min_amplitude;    // m
  d["max_deviation"] = o.segmentation.max_deviation;
  d["models"] = o.fits.models;
  d["fit_data"] = o.fits.data;
  d["margin"] = o.fits.minjerk.margin;
  d["loss"] = o.fits.minjerk.loss;
  d["loss_scale"] = o.fits.minjerk.loss_scale;
  d["macc_data"] = o.fits.macc.data;
  d["macc_window"] = o.fits.macc.window;
  d["min_r2"] = o.fits.minjerk.min_r2;
  d["macc_fit_timing"] = o.fits.macc.fit_timing;
  d["max_submovements"] = o.fits.submovements.max_submovements;
  d["min_submovement_fraction"] = o.fits.submovements.min_fraction;
  d["threads"] = o.fits.threads;
  d["middle_fraction"] = o.invariants.middle_fraction;
  d["invariants_ends"] = o.invariants.ends;
  d["invariants_lambda"] = o.invariants.lambda;
  d["lambda_factor"] = o.invariants.lambda_factor;
  d["metrics_smoothing"] = o.invariants.metrics_smoothing;
  return d;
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

py::dict pipeline_to_python(PipelineResult&& r, Eigen::Index dims) {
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
  const int d = static_cast<int>(dims);
  if (r.fitted.wants("minjerk")) out["minjerk"] = table_to_python(minimum_jerk_table(r.fits.minjerk, d));
  if (r.fitted.wants("macc")) out["macc"] = table_to_python(macc_table(r.fits.macc));
  if (r.fitted.wants("submovements")) out["submovements"] = table_to_python(submovements_table(r.fits.submovements, d));
  out["invariants"] = table_to_python(invariants_table(r.invariants));
  out["warnings"] = r.warnings;
  return out;
}

}  // namespace

void bind_analysis(py::module_& m) {
  m.def("_smoothing_defaults", &denoise_defaults);
  m.def("_pipeline_defaults", &pipeline_defaults);
  // The trial is copied while the GIL is held: another thread may replace its arrays while the
  // library works on the copy.
  m.def(
      "_smooth",
      [](const Trial& given, const py::dict& kw) {
        Denoise o;
        apply(o, kw, denoise_setters(), "smooth", denoise_defaults());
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
      [](const Trial& given, const py::dict& kw) {
        PipelineOptions o;
        apply(o, kw, pipeline_setters(), "analyse", pipeline_defaults());
        const Trial trial = given;
        o.segmentation = segmentation_for_trial(o.segmentation, trial);
        PipelineResult r;
        {
          py::gil_scoped_release release;
          analyse_trial(trial, o, r);
        }
        return pipeline_to_python(std::move(r), trial.dims());
      },
      py::arg("trial"), py::arg("options"));
}

}  // namespace motionkit::python
