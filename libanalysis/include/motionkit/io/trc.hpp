#pragma once
// TRC marker files (OpenSim / Motion Analysis / Motek text): a 5-line header (PathFileType;
// DataRate ... Units names; their values; Frame# Time marker names; X1 Y1 Z1 ...), then one
// frame per line. Empty cells are missing markers (NaN). One trial per marker, 3-D, in the
// file's Units unless ReadOptions::unit overrides.

#include <filesystem>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

// Trial ids are "<file stem>_<marker>"; metadata `marker` holds the marker name.
ReadResult read_trc(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace motionkit
