#include "motionkit/core/units.hpp"

#include <gtest/gtest.h>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

TEST(Units, LengthFactors) {
  EXPECT_DOUBLE_EQ(unit_conversion_factor("mm", "m"), 1e-3);
  EXPECT_DOUBLE_EQ(unit_conversion_factor("m", "cm"), 100.0);
  EXPECT_DOUBLE_EQ(unit_conversion_factor("cm", "mm"), 10.0);
  EXPECT_DOUBLE_EQ(unit_conversion_factor("px", "px"), 1.0);
}

TEST(Units, RoundTripIsIdentity) {
  for (const char* a : {"m", "cm", "mm"}) {
    for (const char* b : {"m", "cm", "mm"}) {
      EXPECT_NEAR(unit_conversion_factor(a, b) * unit_conversion_factor(b, a), 1.0, 1e-15);
    }
  }
}

TEST(Units, PixelsDoNotConvert) {
  try {
    unit_conversion_factor("px", "m");
    FAIL() << "expected OptionError";
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("from 'px' to 'm'"), std::string::npos);
  }
}

TEST(Units, TimeUnits) {
  EXPECT_DOUBLE_EQ(seconds_per_time_unit("ms"), 1e-3);
  EXPECT_DOUBLE_EQ(seconds_per_time_unit("s"), 1.0);
  EXPECT_THROW(seconds_per_time_unit("min"), OptionError);
}

}  // namespace
}  // namespace motionkit
