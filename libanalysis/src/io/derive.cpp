#include "motionkit/io/derive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "motionkit/core/error.hpp"
#include "motionkit/io/read_options.hpp"
#include "text.hpp"

namespace motionkit {
namespace {

bool has_any(const std::string& s, const char* chars) { return s.find_first_of(chars) != std::string::npos; }

// The marker name of a marker trial ("" for a trial that is not one).
std::string marker_of(const Trial& trial) {
  const auto it = trial.metadata.find("marker");
  if (it == trial.metadata.end()) return {};
  const auto* name = std::get_if<std::string>(&it->second);
  return name ? *name : std::string();
}

// The recording id of a marker trial: its id without the "_<marker>" suffix (the id itself when
// it has none).
std::string recording_of(const Trial& trial, const std::string& marker) {
  const std::string suffix = "_" + marker;
  if (trial.id.size() > suffix.size() && trial.id.compare(trial.id.size() - suffix.size(), suffix.size(), suffix) == 0) {
    return trial.id.substr(0, trial.id.size() - suffix.size());
  }
  return trial.id;
}

using RecordingKey = std::tuple<std::string, std::string, std::string>;  // source file, subject, recording

}  // namespace

const char* op_name(DeriveSpec::Op op) {
  switch (op) {
    case DeriveSpec::Op::distance: return "distance";
    case DeriveSpec::Op::relative: return "relative";
    case DeriveSpec::Op::centroid: return "centroid";
  }
  return "unknown";
}

std::string DeriveSpec::to_string() const { return name + "=" + op_name(op) + "(" + detail::join(markers, ",") + ")"; }

void DeriveSpec::validate() const {
  const std::string where = "derive = '" + to_string() + "': ";
  if (name.empty()) throw OptionError(where + "name is empty; give NAME=OP(A,B,...)");
  if (has_any(name, "=,()")) throw OptionError(where + "name '" + name + "' holds one of = , ( ); a name may not");
  for (size_t i = 0; i < markers.size(); ++i) {
    if (markers[i].empty()) throw OptionError(where + "marker " + std::to_string(i + 1) + " is empty");
    if (has_any(markers[i], ",()")) {
      throw OptionError(where + "marker '" + markers[i] + "' holds one of , ( ); a marker name may not");
    }
    for (size_t j = 0; j < i; ++j) {
      if (markers[j] == markers[i]) throw OptionError(where + "marker '" + markers[i] + "' is named twice");
    }
  }
  if (op == Op::centroid) {
    if (markers.size() < 2) {
      throw OptionError(where + "centroid takes at least 2 markers, not " + std::to_string(markers.size()));
    }
  } else if (markers.size() != 2) {
    throw OptionError(where + op_name(op) + " takes exactly 2 markers (A,B), not " + std::to_string(markers.size()));
  }
}

DeriveSpec parse_derive(const std::string& text) {
  const std::string where = "derive = '" + text + "': ";
  const size_t eq = text.find('=');
  if (eq == std::string::npos) throw OptionError(where + "expected NAME=OP(A,B,...), e.g. aperture=distance(index,thumb)");
  DeriveSpec spec;
  spec.name = std::string(detail::trim(std::string_view(text).substr(0, eq)));
  const std::string_view rest = detail::trim(std::string_view(text).substr(eq + 1));
  const size_t open = rest.find('(');
  if (open == std::string_view::npos || rest.empty() || rest.back() != ')') {
    throw OptionError(where + "expected OP(A,B,...) after '=', e.g. distance(index,thumb)");
  }
  const std::string op(detail::trim(rest.substr(0, open)));
  if (op == "distance") spec.op = DeriveSpec::Op::distance;
  else if (op == "relative") spec.op = DeriveSpec::Op::relative;
  else if (op == "centroid") spec.op = DeriveSpec::Op::centroid;
  else throw OptionError(where + "operation '" + op + "' is not distance, relative or centroid");
  const std::string_view inside = rest.substr(open + 1, rest.size() - open - 2);
  if (inside.find_first_of("()") != std::string_view::npos) {
    throw OptionError(where + "a marker name may not hold '(' or ')'");
  }
  if (!detail::trim(inside).empty()) {
    size_t start = 0;
    while (true) {
      const size_t comma = inside.find(',', start);
      spec.markers.emplace_back(detail::trim(inside.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
  }
  try {
    spec.validate();
  } catch (const OptionError& e) {
    // The rule, with the text as the user wrote it.
    const std::string message = e.what();
    throw OptionError(where + message.substr(message.find("': ") + 3));
  }
  return spec;
}

void validate_derive_list(const std::vector<DeriveSpec>& specs) {
  std::set<std::string> names;
  for (const DeriveSpec& spec : specs) {
    spec.validate();
    if (!names.insert(spec.name).second) {
      throw OptionError("derive = '" + spec.to_string() + "': name '" + spec.name + "' is given twice");
    }
  }
}

Trial derive_trial(const DeriveSpec& spec, const std::vector<const Trial*>& markers, const std::string& id) {
  const Trial& first = *markers.front();
  const std::string where = first.source_file + ": derive " + spec.to_string() + ": ";
  for (size_t m = 1; m < markers.size(); ++m) {
    const Trial& other = *markers[m];
    const std::string pair = "markers '" + spec.markers[0] + "' (trial '" + first.id + "') and '" + spec.markers[m] +
                             "' (trial '" + other.id + "')";
    const std::string rule = "; markers of one recording must share their time base";
    if (other.samples() != first.samples()) {
      throw InputError(where + pair + " have " + std::to_string(first.samples()) + " and " +
                       std::to_string(other.samples()) + " samples" + rule);
    }
    for (Eigen::Index i = 0; i < first.samples(); ++i) {
      if (other.t(i) != first.t(i)) {
        throw InputError(where + pair + " have different times (sample " + std::to_string(i) + ": " +
                         format_number(first.t(i)) + " s and " + format_number(other.t(i)) + " s)" + rule);
      }
    }
    if (other.dims() != first.dims()) {
      throw InputError(where + pair + " have " + std::to_string(first.dims()) + " and " + std::to_string(other.dims()) +
                       " coordinates");
    }
    if (other.unit != first.unit) {
      throw InputError(where + pair + " have the units " + first.unit + " and " + other.unit);
    }
  }
  const Eigen::Index n = first.samples(), d = first.dims();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Trial out = first.description();
  out.metadata.erase("marker");
  out.metadata["derived"] = spec.to_string();
  out.channels = first.channels;
  out.id = id;
  out.source_columns = spec.to_string();
  out.t = first.t;
  Eigen::Array<bool, Eigen::Dynamic, 1> gap = Eigen::Array<bool, Eigen::Dynamic, 1>::Constant(n, false);
  for (const Trial* m : markers) gap = gap || m->positions.array().isNaN().rowwise().any();
  switch (spec.op) {
    case DeriveSpec::Op::distance:
      out.positions = (markers[0]->positions - markers[1]->positions).rowwise().norm();
      break;
    case DeriveSpec::Op::relative:
      out.positions = markers[0]->positions - markers[1]->positions;
      break;
    case DeriveSpec::Op::centroid: {
      out.positions = Eigen::MatrixXd::Zero(n, d);
      for (const Trial* m : markers) out.positions += m->positions;
      out.positions /= static_cast<double>(markers.size());
      break;
    }
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    if (gap(i)) out.positions.row(i).setConstant(nan);
  }
  const bool any_invalid = std::any_of(markers.begin(), markers.end(), [](const Trial* m) { return !m->invalid.empty(); });
  if (any_invalid) {
    out.invalid.assign(static_cast<size_t>(n), 0);
    for (const Trial* m : markers) {
      for (size_t i = 0; i < m->invalid.size(); ++i) out.invalid[i] = static_cast<std::uint8_t>(out.invalid[i] | (m->invalid[i] != 0));
    }
  }
  return out;
}

void apply_derive(ReadResult& result, const std::vector<DeriveSpec>& specs, bool derive_only,
                  const std::vector<std::string>& keep_markers) {
  if (specs.empty()) return;
  struct Recording {
    RecordingKey key;
    std::map<std::string, size_t> markers;  // marker → index into result.trials
    std::vector<std::string> order;         // markers as read
  };
  std::vector<Recording> recordings;
  std::map<RecordingKey, size_t> index_of;
  for (size_t i = 0; i < result.trials.size(); ++i) {
    const Trial& trial = result.trials[i];
    const std::string marker = marker_of(trial);
    if (marker.empty()) continue;
    RecordingKey key{trial.source_file, trial.subject, recording_of(trial, marker)};
    const auto found = index_of.try_emplace(key, recordings.size());
    if (found.second) recordings.push_back({key, {}, {}});
    Recording& r = recordings[found.first->second];
    if (r.markers.emplace(marker, i).second) r.order.push_back(marker);
  }
  // Marker trials that failed to read, by recording.
  std::map<RecordingKey, std::set<std::string>> failed;
  for (const TrialFailure& f : result.failures) {
    for (const Recording& r : recordings) {
      const auto& [file, subject, recording] = r.key;
      if (f.source_file != file || f.subject != subject || f.trial.rfind(recording + "_", 0) != 0) continue;
      failed[r.key].insert(f.trial.substr(recording.size() + 1));
    }
  }
  if (recordings.empty() && !result.failures.empty()) {
    // Nothing read to derive from; the failures say why.
    if (derive_only) result.trials.clear();
    return;
  }
  if (recordings.empty()) {
    std::string file = result.trials.empty() ? std::string("input") : result.trials.front().source_file;
    throw InputError(file + ": derive " + specs.front().to_string() +
                     ": no trial has markers (TRC/C3D markers, or CSV marker columns --columns NAME.x=COLUMN,...)");
  }
  std::vector<Trial> derived;
  for (const Recording& r : recordings) {
    const auto& [file, subject, recording] = r.key;
    const std::string where = file + ": recording '" + subject + "/" + recording + "': ";
    for (const DeriveSpec& spec : specs) {
      if (r.markers.count(spec.name)) {
        throw InputError(where + "derive " + spec.to_string() + ": has a marker named '" + spec.name +
                         "'; give the derived signal another name");
      }
      std::vector<const Trial*> inputs;
      std::string missing_failed;
      for (const std::string& name : spec.markers) {
        const auto it = r.markers.find(name);
        if (it != r.markers.end()) {
          inputs.push_back(&result.trials[it->second]);
          continue;
        }
        const auto f = failed.find(r.key);
        if (f != failed.end() && f->second.count(name)) {
          missing_failed = name;
          break;
        }
        throw InputError(where + "derive " + spec.to_string() + ": no marker '" + name +
                         "'; markers are: " + detail::join(r.order));
      }
      const std::string id = recording + "_" + spec.name;
      if (!missing_failed.empty()) {
        result.failures.push_back({file, subject, id,
                                   where + "derive " + spec.to_string() + ": marker '" + missing_failed +
                                       "' could not be read (trial '" + id + "' skipped)"});
        continue;
      }
      Trial trial = derive_trial(spec, inputs, id);
      try {
        trial.validate();
      } catch (const InputError& e) {
        result.failures.push_back({file, subject, id, e.what()});
        continue;
      }
      derived.push_back(std::move(trial));
    }
  }
  if (derive_only) {
    result.trials = std::move(derived);
    return;
  }
  if (!keep_markers.empty()) {
    std::vector<Trial> kept;
    for (Trial& trial : result.trials) {
      const std::string marker = marker_of(trial);
      if (marker.empty() || std::find(keep_markers.begin(), keep_markers.end(), marker) != keep_markers.end()) {
        kept.push_back(std::move(trial));
      }
    }
    result.trials = std::move(kept);
  }
  for (Trial& trial : derived) result.trials.push_back(std::move(trial));
}

}  // namespace motionkit
