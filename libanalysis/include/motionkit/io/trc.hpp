#pragma once
// TRC marker files (OpenSim / Motion Analysis / Motek text): a 5-line header (PathFileType;
// DataRate ... Units names; their values; Frame# Time marker names; X1 Y1 Z1 ...), then one
// frame per line. Empty cells are missing markers (NaN). One trial per marker, 3-D, in the
// file's Units unless ReadOptions::unit overrides. NumMarkers may declare unnamed markers
// ("marker<k>") but not more than the file holds; times follow check_time (core/trial.hpp).

#include <filesystem>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

// Trial ids are "<file stem>_<marker>"; metadata `marker` holds the marker name. Throws
// InputError naming the file and line for a broken header or frame. ReadResult::warnings
// counts frames that disagree with the header: a NumFrames other than the frames held, values
// past the last marker (not read), frames too short for every marker (gaps).
ReadResult read_trc(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace motionkit
