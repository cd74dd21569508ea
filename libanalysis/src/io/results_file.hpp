#pragma once
// Internal: the parts of the results file layout (docs/hdf5-schema.md) that ResultsReader and
// ResultsWriter share: opening a motionkit file, finding its trial groups, and a reader of a
// file a writer holds open.

#include <hdf5.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "hdf5_handle.hpp"
#include "motionkit/io/results.hpp"

namespace motionkit::detail {

// Opens `path` read-only with the file access list `access`. Throws InputError when it is not
// a readable HDF5 file or its root `format` attribute does not start with "motionkit". The file
// is checked as untrusted input (hdf5_untrusted.hpp) unless `written_here` (a file this process
// committed with a ResultsWriter).
Hdf5Handle open_results_file(const std::filesystem::path& path, hid_t access = H5P_DEFAULT, bool written_here = false);

// Every trial group of a results file in file order: (subject link, trial link). Throws
// InputError naming `label` when /subjects, a subject or its trials is not a group.
std::vector<std::pair<std::string, std::string>> trial_links(hid_t file, const std::string& label = "");

// Opens /subjects/<subject>/trials/<id> of `file`, or an invalid handle when it is absent.
Hdf5Handle open_trial_group(hid_t file, const std::string& subject, const std::string& id);

struct ResultsReaderAccess {
  // A reader of the open file `file`, holding a reference of its own (closing the reader does
  // not close the file for others); messages name `label`.
  static ResultsReader of_open_file(hid_t file, const std::string& label);
};

}  // namespace motionkit::detail
