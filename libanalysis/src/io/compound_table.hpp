#pragma once
// Internal: a Table (core/table.hpp) as a 1-D HDF5 compound dataset and back. One row per
// entry, one member per column: float64 → IEEE f64 LE, int64 → I64 LE, strings → fixed
// length, null-padded, as long as the column's longest value (so h5py, pandas, R and MATLAB
// read them without variable-length handling). Layout: docs/hdf5-schema.md.

#include <hdf5.h>

#include <string>
#include <vector>

#include "motionkit/core/table.hpp"

namespace motionkit::detail {

// Writes `table` as the dataset `link` under `parent`. Throws Error for a table without
// columns, IoError when HDF5 fails.
void write_compound(hid_t parent, const std::string& link, const Table& table);

// Appends `piece` to the extendable dataset `link` under `parent`, creating it with
// `layout`'s columns (chunks of 1024 rows) at the first call, so that a large table is written
// part by part. Columns of the layout that the piece lacks get NaN, 0 or "" (TableLayout::
// conform). Throws Error for a layout without columns or a string longer than its column.
void append_compound(hid_t parent, const std::string& link, const TableLayout& layout, const Table& piece);

// Reads the compound dataset `link` under `parent` into a Table, member by member (float →
// double, integer → int64, fixed-length string → string). Throws InputError naming `where`
// when it is not a dataset, not a compound of rank 1, has another member type or cannot be
// read.
Table read_compound(hid_t parent, const std::string& link, const std::string& where);
// Only the members named in `columns`, in the dataset's order; names it lacks are skipped.
Table read_compound(hid_t parent, const std::string& link, const std::string& where,
                    const std::vector<std::string>& columns);

}  // namespace motionkit::detail
