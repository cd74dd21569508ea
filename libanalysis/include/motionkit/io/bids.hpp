#pragma once
// BIDS motion datasets (BIDS 1.9.0, "Motion", BEP029): reading *_motion.tsv recordings with
// their sidecars, and writing trials as a dataset (docs/formats.md "BIDS motion").
//
// A recording is sub-<label>/[ses-<label>/]motion/
//   sub-<label>[_ses-<label>]_task-<label>_tracksys-<label>[_acq-<label>][_run-<index>]_motion.tsv
// (tab-separated, no header row, one column per channel, "n/a" = missing) with the REQUIRED
// _channels.tsv (one row per column of the motion.tsv, in order; columns name, component, type,
// tracked_point, units) and _motion.json (TaskName, SamplingFrequency REQUIRED), and optionally
// an _events.tsv (onset, duration, trial_type / value). Sidecars are found by the inheritance
// principle: the nearest file, from the recording's folder up to the dataset root, whose
// entities are all the recording's; JSON sidecars are merged, the nearer overriding.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/io/read_options.hpp"

namespace motionkit {

// ---- Reading ----

// Whether `path` names a BIDS motion recording (its file name ends in "_motion.tsv").
bool is_bids_motion_file(const std::filesystem::path& path);

// Whether the directory `path` is read as BIDS: it holds dataset_description.json (a dataset
// root), its name begins with "sub-" or "ses-" (a subject or session folder), or it holds a
// *_motion.tsv file (a motion folder), so that its channels.tsv and events.tsv are read as
// sidecars, not as CSV inputs.
bool is_bids_directory(const std::filesystem::path& path);

// The *_motion.tsv files under a BIDS directory, at any depth, sorted by path; the folders
// derivatives/, sourcedata/, code/ and hidden ones are not entered (a derivative dataset is
// read by naming its own root). A recording without POS channels beside one of the same
// acquisition with them (the same entities but tracksys, e.g. an analog system) is left out:
// read_bids reads it as that one's channels. Throws InputError when there is none.
std::vector<std::filesystem::path> bids_motion_files(const std::filesystem::path& directory);

// Reads one *_motion.tsv with its sidecars: one trial per tracked point that has POS channels
// (components x, y, z → position columns in that order; 1 to 3 of them; units from
// channels.tsv, overridden by ReadOptions::unit, converted by ReadOptions::to_unit;
// ReadOptions::markers selects tracked points). Times: the LATENCY channel when there is one
// (s, on the recording's clock), else sample i at i / SamplingFrequency. The other channels of
// the trial's tracked point and of tracked points without POS channels become Trial::channels
// (at the trial's times, Channel::type = the BIDS type), but for a MISC channel
// "motionkit_invalid" of the tracked point, which gives Trial::invalid (0 or 1 in every row).
// The channels (but LATENCY) of every recording in the same folder of the same acquisition by
// another tracking system without POS channels (the same entities but tracksys; one whose
// scans.tsv row names another motionkit trial excepted) are added at their own times (shorter
// tracksys labels first, then in character order: K, K2, ..., K10), a name
// that is taken prefixed with that tracksys label and '_'. Events: one per events.tsv row, t = onset, label = trial_type, else
// value, else "event". Subject = the sub- label, id = the entities after sub- joined by "_"
// then the tracked point ("task-reach_tracksys-motionkit_run-1_pen"); metadata: session, task,
// acq, run, tracksys, desc, tracked_point and the subject's participants.tsv columns (numbers as
// numbers, n/a left out). The row of a scans.tsv (sub-<label>[_ses-<label>]_scans.tsv) naming the
// recording restores, from the columns motionkit writes (motionkit_subject, motionkit_trial,
// motionkit_metadata: a JSON object), the exported trial's subject, id (when the recording has
// one tracked point) and metadata, in place of the above.
// Throws InputError "<file>:<line>: <rule>" for a broken file (a row whose field count differs
// from the channels.tsv's rows, a missing channels.tsv or SamplingFrequency, a field that is
// not a number or n/a, a recording without POS channels, ...).
ReadResult read_bids(const std::filesystem::path& motion_tsv, const ReadOptions& options);

// ---- Labels ----

// A BIDS label for `name`: its ASCII letters and digits in order, everything else dropped;
// "x" + 16 hex digits of a stable hash of `name` when none is left. Distinct names can map to
// one label; bids_labels makes a set unique.
std::string bids_label(const std::string& name);

// Labels for `names` (in order), unique: a name whose label an earlier name took gets "n2",
// "n3", ... appended (so "a-1" and "a1" become "a1" and "a1n2").
std::vector<std::string> bids_labels(const std::vector<std::string>& names);

// ---- Writing ----

struct BidsExportOptions {
  // dataset_description.json Name. Non-empty.
  std::string name = "motionkit export";
  // Task of a trial whose metadata has no "task": the BIDS task label (letters and digits)
  // and TaskName. Non-empty, alphanumeric.
  std::string task = "motion";
  // The tracksys- label of every recording (TrackingSystemName keeps it too). Non-empty,
  // alphanumeric.
  std::string tracksys = "motionkit";
  // tracked_point of a trial whose metadata has no "tracked_point" or "marker". Non-empty, no
  // tab or line end.
  std::string tracked_point = "point";
  // Throws OptionError naming the field, its value and the rule.
  void validate() const;
};

// A trial to write, with its smoothed trajectory when the results file holds one (written to
// derivatives/motionkit/ as POS, VEL and ACCEL channels under the raw recording's name).
struct BidsTrialData {
  Trial trial;
  std::optional<Kinematics> smooth;
};

// A dataset as files: path relative to the dataset root → contents.
struct BidsFiles {
  std::vector<std::pair<std::string, std::string>> files;
  std::vector<std::string> warnings;  // what could not be written, one line each
};

// The BIDS files for `trials`. Layout: dataset_description.json (BIDSVersion 1.9.0,
// DatasetType raw), README, participants.tsv/.json (participant_id, motionkit_subject = the
// original subject, and every metadata key whose value all of the subject's trials share), and
// per trial sub-<S>/[ses-<session>/]motion/sub-<S>[_ses-…]_task-<T>_tracksys-<K>_run-<R>_
// {motion.tsv, channels.tsv, motion.json[, events.tsv]}: S = bids_labels of the subjects, T the
// label of metadata "task" (else options.task), K that of metadata "tracksys" (else
// options.tracksys), R = 1, 2, … per subject, session, task and tracksys in input order.
// Positions are POS channels <tp>_x/_y/_z in the trial's unit; channels at the trial's times
// are columns of their Channel::type when BIDS motion has it for such a channel (ACCEL,
// ANGACCEL, GYRO, JNTANG, MAGN, MISC, ORNT, VEL; others are written as MISC with a warning),
// else MISC, in their unit; Trial::invalid, when set, is the MISC column motionkit_invalid
// (0/1, with a description column in channels.tsv). Channels with their own times go to one
// recording per distinct time base, tracksys-<K>analog (then <K>analog2, ...) of the same run,
// tracked_point n/a. Samples are
// printed in the shortest form that reads back exactly, NaN as n/a. Times: a trial sampled
// exactly at i / f (t(0) = 0, every t(i) equal to i / f in double arithmetic, f = (N − 1) /
// t(N − 1) or its nearest integer) gets SamplingFrequency f and no time column; any other gets
// a LATENCY channel (first column) holding t as is, SamplingFrequency = the median rate and
// SamplingFrequencyEffective = (N − 1) / duration (the median rate is rounded to an integer
// within 1e-9 of it). Each subject's (session's) scans.tsv lists its recordings with the
// motionkit subject, trial id and metadata (JSON), for read_bids; scans.json at the root
// describes those columns (motion.json admits no fields beyond the spec's: the validator's
// schema forbids them). Trials with a smooth also give
// derivatives/motionkit/ (DatasetType derivative, GeneratedBy motionkit) with a recording of
// the raw one's name on the smooth's times (no desc- entity: bids-validator 1.15 names
// derivative motion files by the raw rules and refuses it).
BidsFiles bids_dataset(const std::vector<BidsTrialData>& trials, const BidsExportOptions& options);

}  // namespace motionkit
