#pragma once
// C3D (c3d.org) point data, read from the format's documentation: the 512-byte header, the
// parameter section (groups and parameters) and the 3-D point frames. Supports the Intel,
// DEC (VAX F-float) and SGI/MIPS (big-endian) processor types, integer storage (scaled by
// POINT:SCALE) and float storage. A point whose residual word is negative is missing (NaN).
// Analog data is skipped.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

enum class C3dProcessor { intel, dec, mips };

struct C3dPoints {
  C3dProcessor processor = C3dProcessor::intel;
  bool float_storage = false;
  double scale = 1.0;          // POINT:SCALE (header word 7–8); negative in the file = float storage
  double rate_hz = 0.0;        // POINT:RATE (else the header's frame rate)
  int first_frame = 1;         // 1-based frame number of the first stored frame
  std::string units;           // POINT:UNITS, e.g. "mm"
  std::vector<std::string> labels;   // POINT:LABELS (+ LABELS2, ...), trimmed
  // One matrix per point: frames × 3, in `units`; NaN where the marker is missing.
  std::vector<Eigen::MatrixXd> coordinates;
  Eigen::Index frames() const { return coordinates.empty() ? 0 : coordinates.front().rows(); }
};

// Throws InputError naming the file and the broken rule: bad key or processor type, a parameter
// or the parameter section past its end, POINT:USED unlike the header, POINT:SCALE zero or not
// finite, a float residual outside −32768…65535, fewer frames than declared, ... Every offset,
// count and dimension product is checked against the file before it is used.
C3dPoints read_c3d_points(const std::filesystem::path& path);

// One trial per chosen marker (ReadOptions::markers; all when empty), id "<stem>_<marker>",
// time (first_frame − 1 + i) / rate seconds, metadata `marker` and `rate_hz`.
ReadResult read_c3d(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace motionkit
