#pragma once
// The Fitts movement of an analysed trial (docs/fitts.md): its main movement (the largest
// amplitude), the movement time by the chosen definition, and the task-space coordinates, width,
// condition, group and hit its metadata give — the input of fitts_statistics.

#include <optional>
#include <string>
#include <vector>

#include "motionkit/core/trial.hpp"
#include "motionkit/fitts/fitts.hpp"
#include "motionkit/pipeline.hpp"

namespace motionkit {

struct FittsMovementOptions {
  // fit (default: the minimum-jerk fit's T, s), threshold (the movement's offset − onset, s) or
  // column:NAME (metadata time NAME, s, minus mt_from).
  std::string mt = "fit";
  // For mt column:NAME: movement (default: the main movement's onset), trial (the trial's t = 0)
  // or column:NAME (metadata time NAME, s). mt_definition() also names "table" (MT read from a
  // trial-level table, which validate() refuses here).
  std::string mt_from = "movement";
  // Metadata columns grouping the trials; a movement's group is their values joined by ",".
  std::vector<std::string> by;
  // Throws OptionError naming the field (as its CLI flag), the value and the rule.
  void validate() const;
  // The MT definition as written in the output, e.g. "column:hit_t - movement onset".
  std::string mt_definition() const;
};

// The trial's main movement for the Fitts statistics: the largest-amplitude movement of
// `analysed`, with MT by options.mt (fit: the minimum-jerk T; threshold: offset − onset;
// column:NAME: metadata NAME − the movement's onset, the trial's t = 0 or metadata mt_from);
// W from metadata target_width (trial.unit); the nominal amplitude from metadata amplitude; the
// target centre from target_x[, target_y, target_z]; the start from start_x… (else the fit's or
// movement's start); the endpoint from end_x… (the selection; else the fit's or movement's end);
// hit from metadata hit (1 or 0); A2, A3, D3 from the invariants when computed.
// A trial without a movement still gives one (no measured amplitude, no invariants) when MT is a
// metadata time not measured from the movement and the metadata give start, target and end;
// otherwise std::nullopt. Throws InputError (naming the trial) when a needed metadata value is
// missing or not a number, target_width is not a finite width > 0, hit is not 0 or 1, MT ≤ 0,
// coordinates differ in count, or the fit failed under mt fit; OptionError for bad options.
std::optional<FittsMovement> fitts_movement(const Trial& trial, const PipelineResult& analysed,
                                            const FittsMovementOptions& options = {});

}  // namespace motionkit
