#pragma once
// MATLAB .mat files (v4, v5, v7.3) through matio. Two layouts:
//  - a numeric matrix (ReadOptions::mat_variable, mat_orientation, rate_hz): one sample per
//    row or column; the first row/column is time unless rate_hz > 0; then 1–3 coordinates;
//  - the LASA handwriting layout: a cell array `demos` whose cells are structs with fields
//    `pos` (d × N), `t` (1 × N) and optional `vel`, `acc`, `dt`; one trial per cell, id
//    "<stem>_demo<i>" (i from 1, as in MATLAB).

#include <filesystem>

#include "motionkit/io/read_options.hpp"

namespace motionkit {

ReadResult read_mat(const std::filesystem::path& path, const ReadOptions& options);

}  // namespace motionkit
