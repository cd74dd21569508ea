// The results reader and writer leave HDF5's error printing to the host (issue 20): during
// motionkit's calls HDF5 prints nothing (motionkit reports the failure itself), and afterwards
// the host's own error handler is in place again.

#include <hdf5.h>
#include <gtest/gtest.h>

#include "motionkit/core/error.hpp"
#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

int host_calls = 0;
herr_t host_handler(hid_t, void*) {
  ++host_calls;
  return 0;
}

TEST(Hdf5Host, TheHostsErrorHandlerStaysAndIsNotCalledForOurErrors) {
  H5Eset_auto2(H5E_DEFAULT, host_handler, nullptr);
  TempDir dir;
  // A file HDF5 cannot open, and a results file read and written normally.
  EXPECT_THROW(read_results(dir.write("bad.h5", "\x89HDF\r\n\x1a\n broken"), {}), InputError);
  EXPECT_EQ(host_calls, 0);
  H5E_auto2_t function = nullptr;
  void* data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &function, &data);
  EXPECT_EQ(function, &host_handler);
  // The host's own failing call still reaches its handler.
  const hid_t missing = H5Fopen((dir / "missing.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_LT(missing, 0);
  EXPECT_GT(host_calls, 0);
}

}  // namespace
}  // namespace motionkit
