#pragma once
// Reversible escaping of subject and trial ids into HDF5 link names. A link name may not
// contain '/', be empty or be "."; escaping writes '%', '/', control characters and a lone
// "." as %XX (hex), and leaves everything else as is.

#include <string>

namespace motionkit {

std::string escape_link_name(const std::string& name);
// Inverse of escape_link_name. Throws InputError for a malformed %XX sequence.
std::string unescape_link_name(const std::string& link);

}  // namespace motionkit
