#include "motionkit/core/json.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace motionkit {
namespace {

TEST(Json, ObjectInInsertionOrderWithEscapes) {
  JsonObject inner;
  inner.set("lambda", 25.0);
  JsonObject o;
  o.set("columns", std::string("t=a,x=\"b\"\n"))
      .set("force", false)
      .set("markers", std::vector<std::string>{"A", "B\\C"})
      .set("nan", std::numeric_limits<double>::quiet_NaN())
      .set("denoise", inner);
  EXPECT_EQ(o.dump(),
            "{\"columns\":\"t=a,x=\\\"b\\\"\\n\",\"force\":false,\"markers\":[\"A\",\"B\\\\C\"],\"nan\":null,"
            "\"denoise\":{\"lambda\":25}}");
}

TEST(Json, SettingAKeyAgainReplacesIt) {
  JsonObject o;
  o.set("a", 1.0).set("b", 2.0).set("a", 3.0);
  EXPECT_EQ(o.dump(), "{\"a\":3,\"b\":2}");
}

TEST(Json, ControlCharactersAreEscaped) { EXPECT_EQ(json_quote(std::string("\x01", 1)), "\"\\u0001\""); }

}  // namespace
}  // namespace motionkit
