#pragma once
// SVC pen-tablet text files (Wacom tablets; the SVC2004 signature competition layout, BDALab's
// handwriting-sample package): line 1 holds the sample count, then one sample per line,
// whitespace-separated: x y time pen_status azimuth altitude pressure. One trial per file,
// 2-D (x, y), with the channels pen_status, pressure, azimuth and altitude (docs/formats.md).
//
// Two conventions exist and the file states neither:
//  - raw, as the tablet reports: positions in device units, time in ms (e.g. 354642400);
//  - converted: positions in mm, time in s.
// The time unit is ReadOptions::time_unit when given, else detected from the median time step:
// ≥ 0.1 → ms (tablets sample at 100–1000 Hz: steps of 1–10 ms, or 0.001–0.01 s), below → s;
// a file of one sample is read in s. The position unit is ReadOptions::unit when given, else
// "device" for times in ms (raw) and "mm" for times in s (converted). ReadOptions::scale
// (device units per mm) converts device units to mm.

#include <filesystem>
#include <string>
#include <vector>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

// The median step (in the file's time unit) from which svc_time_unit() says ms.
inline constexpr double kSvcMillisecondStep = 0.1;

// "ms" or "s" for times in the file's unit (as read, unconverted), by the rule above.
std::string svc_time_unit(const std::vector<double>& times);

// The trial's id is the file stem. Every row is a sample, pen-up (hover, pen_status 0) ones
// included. Throws InputError naming the file, the line and the rule for a line 1 that is not a
// whole number, a row without 7 fields, a value that is not a finite number, times that do not
// increase (check_time), and --scale on positions that are not in device units. A sample count
// other than the rows held is a warning (ReadResult::warnings); the rows held are read.
ReadResult read_svc(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace motionkit
