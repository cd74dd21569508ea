#pragma once
// Derived signals: trials formed from several markers of one recording — the distance between
// two markers (grip aperture), one marker relative to another, the centroid of a cluster.
//
// Syntax of one derivation (--derive, read(derive=[...]), docs/formats.md "Derived signals"):
//
//   NAME=distance(A,B)       |A − B| per sample: a 1-D trial in the markers' unit
//   NAME=relative(A,B)       A − B per coordinate: a d-D trial
//   NAME=centroid(A,B[,C…])  the mean position of the markers: a d-D trial
//
// Blanks around NAME, the operation and the marker names are dropped. A marker name may hold
// any character but ',', '(' and ')'; NAME may hold none of '=', ',', '(', ')'.
//
// Markers of a recording are the trials a reader made from one recording, one per marker:
// TRC and C3D markers, CSV marker column groups (--columns index.x=indexXraw,...). Each has
// metadata "marker" (its name) and the id "<recording>_<marker>", where <recording> is the
// file's stem (TRC, C3D) or the trial column's value (CSV). A recording is identified by its
// source file, subject and <recording>. The derived trial is "<recording>_<NAME>".

#include <string>
#include <vector>

#include "motionkit/core/trial.hpp"

namespace motionkit {

struct ReadResult;

struct DeriveSpec {
  enum class Op { distance, relative, centroid };
  std::string name;                  // the derived trial's marker-like name, e.g. "aperture"
  Op op = Op::distance;
  std::vector<std::string> markers;  // distance, relative: exactly 2; centroid: ≥ 2; distinct

  // Throws OptionError "derive = '<spec>': <rule>" naming the field that breaks a rule: name
  // non-empty without '=', ',', '(', ')'; marker names non-empty, distinct, without ',', '(',
  // ')'; the count the operation needs.
  void validate() const;
  // "aperture=distance(index,thumb)": the canonical spelling, which parse_derive reads back.
  std::string to_string() const;
};

const char* op_name(DeriveSpec::Op op);

// Parses "NAME=OP(A,B,...)" and validates it. Throws OptionError "derive = '<text>': <rule>".
DeriveSpec parse_derive(const std::string& text);

// Throws OptionError when two derivations share a name ("derive: name 'x' is given twice").
void validate_derive_list(const std::vector<DeriveSpec>& specs);

// The trial `spec` derives from the marker trials `markers` (in the order spec.markers names
// them) of one recording. Preconditions: markers.size() == spec.markers.size(). Rules (InputError
// naming the recording and the markers): the same times (size and values) and the same number of
// coordinates and unit. A sample is NaN when any marker's is NaN in any coordinate; a sample is
// invalid when any marker's is. Metadata, events, channels and source_file come from the first
// marker (without its "marker" entry), plus metadata "derived" = spec.to_string(); source_columns
// is spec.to_string(); id `id`.
Trial derive_trial(const DeriveSpec& spec, const std::vector<const Trial*>& markers, const std::string& id);

// Adds the derived trials of every recording in `result` (after the trials of the file, in the
// order of `specs`, recordings in the order their first marker comes), and with `derive_only`
// removes every other trial. Throws InputError "<file>: recording '<subject>/<recording>': derive
// <spec>: no marker 'X'; markers are: a, b" for a marker the recording lacks, "...: has a marker
// named 'NAME'" for a derived name equal to one of its markers, and "<file>: derive <spec>: no
// trial has markers ..." when the file's trials have no markers at all. A recording whose marker
// trial failed to read gets a TrialFailure for the derived trial instead. `keep_markers`, when
// non-empty, are the markers to keep beside the derived trials (the --marker choice); the others
// were read only to derive from and are removed.
void apply_derive(ReadResult& result, const std::vector<DeriveSpec>& specs, bool derive_only,
                  const std::vector<std::string>& keep_markers = {});

}  // namespace motionkit
