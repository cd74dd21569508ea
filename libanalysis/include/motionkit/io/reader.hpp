#pragma once
// Choosing a reader for a path, and expanding directory arguments.

#include <filesystem>
#include <string>
#include <vector>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

enum class InputFormat { csv, mat, trc, c3d, svc, results, bids };

// Format from the file's first bytes (HDF5 signature → results, MATLAB header → mat, C3D key
// → c3d, "PathFileType" → trc), a BIDS motion recording's name (*_motion.tsv → bids) and else
// its extension (.csv .tsv .txt .dat → csv, .svc → svc). Throws
// InputError when neither tells.
InputFormat detect_format(const std::filesystem::path& path);
const char* format_name(InputFormat format);

// Reads any supported input. File-level problems throw InputError; per-trial problems are
// in ReadResult::failures.
ReadResult read_input(const std::filesystem::path& path, const ReadOptions& options);

// Files named by the arguments: a file as is; a directory expands to the regular files in it
// (not recursive, sorted by name) whose format detect_format recognises, and a BIDS directory
// (is_bids_directory, io/bids.hpp: a dataset root, a sub- or ses- folder) to its *_motion.tsv
// recordings at any depth (bids_motion_files). Throws InputError for a path that does not exist.
std::vector<std::filesystem::path> expand_inputs(const std::vector<std::string>& arguments);

}  // namespace motionkit
