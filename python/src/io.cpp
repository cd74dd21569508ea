// Trial, reading inputs (every format the command line reads) and results files.

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/metadata.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/quality/quality.hpp"

namespace motionkit::python {

namespace {

// Read-only copies of a Trial's arrays: assigning a new array to the trial cannot leave them
// dangling, and writing into them fails loudly instead of changing nothing.
template <class Array>
py::array read_only(Array&& a) {
  a.attr("flags").attr("writeable") = false;
  return std::forward<Array>(a);
}

// The keyword options of read() (docs/python.md) as ReadOptions; unknown keys are refused.
ReadOptions read_options(const py::dict& kw) {
  ReadOptions o;
  for (const auto& [key_handle, value] : kw) {
    const std::string key = key_handle.cast<std::string>();
    if (value.is_none()) continue;
    if (key == "subject") o.subject = value.cast<std::string>();
    else if (key == "unit") o.unit = value.cast<std::string>();
    else if (key == "to_unit") o.to_unit = value.cast<std::string>();
    else if (key == "time_unit") o.time_unit = value.cast<std::string>();
    else if (key == "scale") o.scale = value.cast<double>();
    else if (key == "columns") {
      if (py::isinstance<py::str>(value)) o.columns = parse_column_map(value.cast<std::string>());
      else o.columns = value.cast<std::map<std::string, std::string>>();
    } else if (key == "markers") o.markers = value.cast<std::vector<std::string>>();
    else if (key == "analog") {
      if (py::isinstance<py::str>(value)) o.analog = {value.cast<std::string>()};
      else o.analog = value.cast<std::vector<std::string>>();
    }
    else if (key == "mat_variable") o.mat_variable = value.cast<std::string>();
    else if (key == "mat_orientation") o.mat_orientation = value.cast<std::string>();
    else if (key == "rate_hz") o.rate_hz = value.cast<double>();
    else if (key == "start_time") o.start_time = value.cast<double>();
    else if (key == "invalid_when") {
      if (py::isinstance<py::str>(value)) o.invalid_when.push_back(parse_validity(value.cast<std::string>()));
      else for (const auto& v : value) o.invalid_when.push_back(parse_validity(v.cast<std::string>()));
    } else if (key == "derive") {
      if (py::isinstance<py::str>(value)) o.derive.push_back(parse_derive(value.cast<std::string>()));
      else for (const auto& v : value) o.derive.push_back(parse_derive(v.cast<std::string>()));
    } else if (key == "derive_only") o.derive_only = value.cast<bool>();
    else {
      throw OptionError("read: unknown option '" + key + "'");
    }
  }
  o.validate();
  return o;
}

py::list failures_to_python(const std::vector<TrialFailure>& failures) {
  py::list out;
  for (const auto& f : failures) {
    py::dict d;
    d["source_file"] = f.source_file;
    d["subject"] = f.subject;
    d["trial"] = f.trial;
    d["message"] = f.message;
    out.append(d);
  }
  return out;
}

// Runs `read` (a results-file read returning an optional) without the GIL, and converts what
// it found; None when absent.
template <class Read, class Convert>
py::object read_optional(Read read, Convert convert) {
  decltype(read()) found;
  {
    py::gil_scoped_release release;
    found = read();
  }
  if (!found) return py::none();
  return convert(std::move(*found));
}

py::dict kinematics_to_python(Kinematics&& k) {
  py::dict out;
  out["t"] = to_numpy(std::move(k.t));
  for (size_t order = 0; order < kDerivativeNames.size(); ++order) {
    out[kDerivativeNames[order]] = to_numpy(std::move(k.value[order]));
    if (k.sd[order].size() > 0) out[py::str(std::string(kDerivativeNames[order]) + "_sd")] = to_numpy(std::move(k.sd[order]));
  }
  return out;
}

py::dict channels_to_python(const std::vector<Channel>& channels) {
  py::dict out;
  for (const Channel& c : channels) {
    py::dict d;
    d["unit"] = c.unit;
    d["type"] = c.type;
    d["t"] = c.t.size() > 0 ? py::object(read_only(to_numpy(Eigen::VectorXd(c.t)))) : py::object(py::none());
    d["values"] = read_only(to_numpy(Eigen::VectorXd(c.values)));
    out[py::str(c.name)] = d;
  }
  return out;
}

// {name: {"values": [M], "unit": str, "type": str, "t": [M] or None (all but values optional)}}
// → channels.
std::vector<Channel> channels_from_python(const py::dict& channels) {
  std::vector<Channel> out;
  for (const auto& [k, v] : channels) {
    Channel c;
    c.name = py::str(k).cast<std::string>();
    if (!py::isinstance<py::dict>(v)) {
      throw OptionError("channels['" + c.name + "']: must be a dict with values (and unit, type, t)");
    }
    const py::dict d = v.cast<py::dict>();
    if (!d.contains("values")) throw OptionError("channels['" + c.name + "']: no 'values'");
    c.values = to_vector(d["values"].cast<py::array>(), "values");
    if (d.contains("unit")) c.unit = d["unit"].cast<std::string>();
    if (d.contains("type")) c.type = d["type"].cast<std::string>();
    if (d.contains("t") && !d["t"].is_none()) c.t = to_vector(d["t"].cast<py::array>(), "t");
    out.push_back(std::move(c));
  }
  return out;
}

py::list events_to_python(const std::vector<Event>& events) {
  py::list out;
  for (const Event& e : events) out.append(py::make_tuple(e.t, e.duration, e.label));
  return out;
}

std::vector<Event> events_from_python(const py::iterable& events) {
  std::vector<Event> out;
  for (const auto& item : events) {
    const auto row = item.cast<py::sequence>();
    if (row.size() != 3) throw OptionError("events: each is (t, duration, label); one has " + std::to_string(row.size()) + " fields");
    out.push_back({row[0].cast<double>(), row[1].cast<double>(), row[2].cast<std::string>()});
  }
  return out;
}

}  // namespace

void bind_io(py::module_& m) {
  py::class_<Trial>(m, "Trial", py::dynamic_attr(), R"doc(One recorded trial: sample times t (s, strictly increasing), positions
(N × d, d = 1–3, in `unit`; NaN marks a missing sample), per-sample invalid flags, metadata
(numbers and strings) and where the samples came from. Reading an array gives a read-only
copy; assigning one replaces the trial's (copied in).)doc")
      .def(py::init<>())
      .def_readwrite("subject", &Trial::subject, "subject id")
      .def_readwrite("id", &Trial::id, "trial id (unique within the subject)")
      .def_readwrite("unit", &Trial::unit, "position unit: m, cm, mm, px or a device unit")
      .def_readwrite("source_file", &Trial::source_file, "the file the samples came from")
      .def_readwrite("source_columns", &Trial::source_columns, "which columns, markers or variables, e.g. t=time,x=px")
      .def_property(
          "t", [](const Trial& trial) { return read_only(to_numpy(Eigen::VectorXd(trial.t))); },
          [](Trial& trial, const py::array& a) { trial.t = to_vector(a, "t"); },
          "sample times, s [N] (a read-only copy; assign an array to change them)")
      .def_property(
          "positions", [](const Trial& trial) { return read_only(to_numpy(Eigen::MatrixXd(trial.positions))); },
          [](Trial& trial, const py::array& a) { trial.positions = to_matrix(a, "positions"); },
          "positions, N × d in `unit`, NaN = missing (a read-only copy; assign an array to change them)")
      .def_property(
          "invalid",
          [](const Trial& trial) { return read_only(to_numpy(std::vector<std::uint8_t>(trial.invalid))); },
          [](Trial& trial, const py::array& a) {
            const auto flags = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(a);
            if (!flags || flags.ndim() != 1) throw InputError("invalid: one flag per sample ([N] of 0 and 1)");
            std::vector<std::uint8_t> out(static_cast<size_t>(flags.size()));
            for (py::ssize_t i = 0; i < flags.size(); ++i) {
              const double v = flags.data()[i];
              if (v != 0 && v != 1) {
                throw InputError("invalid[" + std::to_string(i) + "] = " + format_number(v) + ": flags are 0 or 1");
              }
              out[static_cast<size_t>(i)] = static_cast<std::uint8_t>(v);
            }
            trial.invalid = std::move(out);
          },
          "1 where the source marks a sample unreliable ([N] uint8 of 0 and 1, or empty; a read-only copy)")
      .def_property(
          "metadata", [](const Trial& trial) { return metadata_to_python(trial.metadata); },
          [](Trial& trial, const py::dict& d) {
            trial.metadata.clear();
            for (const auto& [k, v] : d) {
              const std::string key = py::str(k).cast<std::string>();
              trial.metadata[key] = to_meta(v, key);
            }
          },
          "metadata values (float or str) by name (a copy: assign a whole dict to change it)")
      .def_property(
          "channels", [](const Trial& trial) { return channels_to_python(trial.channels); },
          [](Trial& trial, const py::dict& d) { trial.channels = channels_from_python(d); },
          "signals beside the positions (pen pressure, analog channels): {name: {\"unit\": str, \"type\": str (a BIDS channel type or \"\"), \"t\": its own "
          "times in s or None (the trial's t), \"values\": [M]}} (a copy: assign a whole dict to change them)")
      .def_property(
          "_events", [](const Trial& trial) { return events_to_python(trial.events); },
          [](Trial& trial, const py::iterable& e) { trial.events = events_from_python(e); })
      .def_property_readonly("samples", &Trial::samples)
      .def_property_readonly("dims", &Trial::dims)
      .def_property_readonly("duration", &Trial::duration, "t[-1] − t[0], s")
      .def_property_readonly("label", &Trial::label, "\"<subject>/<id>\"")
      .def("validate", &Trial::validate, "Raises InputError naming the rule a trial breaks.")
      // Pickling (process pools, copy.deepcopy): every field, and the Python attributes
      // (file_sampling from read()).
      .def(py::pickle(
          [](py::object self) {
            const Trial& t = self.cast<const Trial&>();
            return py::make_tuple(t.subject, t.id, t.unit, to_numpy(Eigen::VectorXd(t.t)),
                                  to_numpy(Eigen::MatrixXd(t.positions)), to_numpy(std::vector<std::uint8_t>(t.invalid)),
                                  metadata_to_python(t.metadata), t.source_file, t.source_columns,
                                  self.attr("__dict__"), channels_to_python(t.channels), events_to_python(t.events));
          },
          [](const py::tuple& state) {
            if (state.size() != 12) throw InputError("Trial: a pickled state of " + std::to_string(state.size()) + " fields; 12 expected");
            Trial t;
            t.subject = state[0].cast<std::string>();
            t.id = state[1].cast<std::string>();
            t.unit = state[2].cast<std::string>();
            t.t = to_vector(state[3].cast<py::array>(), "t");
            t.positions = to_matrix(state[4].cast<py::array>(), "positions");
            const auto invalid = state[5].cast<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>();
            t.invalid.assign(invalid.data(), invalid.data() + invalid.size());
            for (const auto& [k, v] : state[6].cast<py::dict>()) {
              const std::string key = py::str(k).cast<std::string>();
              t.metadata[key] = to_meta(v, key);
            }
            t.source_file = state[7].cast<std::string>();
            t.source_columns = state[8].cast<std::string>();
            t.channels = channels_from_python(state[10].cast<py::dict>());
            t.events = events_from_python(state[11].cast<py::iterable>());
            return std::make_pair(std::move(t), state[9].cast<py::dict>());
          }))
      .def("__repr__", [](const Trial& t) {
        return "<motionkit.Trial " + t.label() + ": " + std::to_string(t.samples()) + " samples × " +
               std::to_string(t.dims()) + ", " + t.unit + ">";
      });

  m.def(
      "_read",
      [](const std::vector<std::string>& paths, const py::dict& kw, const std::string& sheet_path) {
        const ReadOptions options = read_options(kw);
        SheetMatch match;
        std::vector<Trial> trials;
        std::vector<std::string> sampling;  // per trial: its file's sampling ("events" or "regular")
        std::vector<TrialFailure> failures;
        {
          py::gil_scoped_release release;
          for (const auto& path : expand_inputs(paths)) {
            // As the commands: a file that cannot be read is a failure, and the others are read.
            ReadResult r;
            try {
              r = read_input(path, options);
            } catch (const InputError& e) {
              failures.push_back({path.string(), "", "", e.what()});
              continue;
            }
            const std::string decided = looks_event_driven(r.trials) ? "events" : "regular";
            for (auto& t : r.trials) {
              trials.push_back(std::move(t));
              sampling.push_back(decided);
            }
            for (auto& f : r.failures) failures.push_back(std::move(f));
          }
          // As the commands' --trials: every row's values into the metadata of the trials it matches.
          if (!sheet_path.empty()) match = apply_trial_sheet(read_trial_sheet(sheet_path), trials);
        }
        py::dict sheet;
        sheet["trials_without_row"] = match.trials_without_row;
        sheet["unused_rows"] = match.unused_rows;
        return py::make_tuple(py::cast(std::move(trials)), sampling, failures_to_python(failures), sheet);
      },
      py::arg("paths"), py::arg("options"), py::arg("sheet") = "");

  m.def("_detect_format", [](const std::filesystem::path& p) { return std::string(format_name(detect_format(p))); });

  m.def(
      "_read_table",
      [](const std::filesystem::path& file, const std::string& path) {
        return read_optional([&] { return read_table(file, path); }, table_to_python);
      },
      py::arg("file"), py::arg("path"));
  m.def(
      "_read_trial_table",
      [](const std::filesystem::path& file, const Trial& trial, const std::string& relative) {
        const Trial named = trial.description();
        return read_optional([&] { return read_trial_table(file, named, relative); }, table_to_python);
      },
      py::arg("file"), py::arg("trial"), py::arg("relative"));
  m.def(
      "_read_subject_table",
      [](const std::filesystem::path& file, const std::string& subject, const std::string& relative) {
        return read_optional([&] { return read_subject_table(file, subject, relative); }, table_to_python);
      },
      py::arg("file"), py::arg("subject"), py::arg("relative"));
  m.def(
      "_read_trial_kinematics",
      [](const std::filesystem::path& file, const Trial& trial, const std::string& group) {
        const Trial copy = trial;  // its times are the smooth's unless the group holds its own
        return read_optional([&] { return read_trial_kinematics(file, copy, group); }, kinematics_to_python);
      },
      py::arg("file"), py::arg("trial"), py::arg("group"));
  m.def(
      "_read_trial_flags",
      [](const std::filesystem::path& file, const Trial& trial, const std::string& relative) {
        const Trial named = trial.description();
        return read_optional([&] { return read_trial_flags(file, named, relative); },
                             [](std::vector<std::uint8_t>&& flags) { return to_numpy(std::move(flags)); });
      },
      py::arg("file"), py::arg("trial"), py::arg("relative"));
  m.def("_inspect_results", [](const std::filesystem::path& file) {
    const ResultsContents c = inspect_results(file);
    py::dict out;
    out["format"] = c.format;
    out["format_version"] = c.format_version;
    out["software_version"] = c.software_version;
    out["created"] = c.created;
    out["command_line"] = c.command_line;
    out["has_summary"] = c.has_summary;
    py::list trials;
    for (const auto& t : c.trials) trials.append(py::make_tuple(t.subject, t.trial, t.stages));
    out["trials"] = trials;
    return out;
  });
}

}  // namespace motionkit::python
