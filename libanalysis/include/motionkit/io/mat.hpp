#pragma once
// MATLAB .mat files (v4, v5, v7.3) through matio. Two layouts:
//  - a numeric matrix (ReadOptions::mat_variable, mat_orientation, rate_hz): one sample per
//    row or column; the first row/column is time unless rate_hz > 0; then 1–3 coordinates;
//  - the LASA handwriting layout: a cell array `demos` whose cells are structs with fields
//    `pos` (d × N), `t` (1 × N) and optional `vel`, `acc`, `dt`; one trial per cell, id
//    "<stem>_demo<i>" (i from 1, as in MATLAB).
// A v4/v5 file's layout is checked before matio opens it (every element inside the file and its
// parent, numeric data holding exactly the declared elements, cells and fields present), as
// matio itself reads what the dimensions declare; v7.3 (HDF5) errors come through matio's log.
// A broken file throws InputError naming the file and the rule; a LASA demonstration that breaks
// one becomes a failure of its own.

#include <filesystem>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

ReadResult read_mat(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace motionkit
