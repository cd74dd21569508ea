#include "motionkit/io/names.hpp"

#include <gtest/gtest.h>

#include <random>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

TEST(LinkNames, PlainNamesAreKept) {
  EXPECT_EQ(escape_link_name("S01"), "S01");
  EXPECT_EQ(escape_link_name("trial 3 (left)"), "trial 3 (left)");
}

TEST(LinkNames, InvalidCharactersAreEscaped) {
  EXPECT_EQ(escape_link_name("a/b"), "a%2Fb");
  EXPECT_EQ(escape_link_name("50%"), "50%25");
  EXPECT_EQ(escape_link_name("."), "%2E");
  EXPECT_EQ(escape_link_name("tab\there"), "tab%09here");
}

TEST(LinkNames, RoundTripOfRandomNames) {
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> byte(1, 255), length(1, 20);
  for (int i = 0; i < 2000; ++i) {
    std::string name(static_cast<size_t>(length(rng)), ' ');
    for (char& c : name) c = static_cast<char>(byte(rng));
    const std::string link = escape_link_name(name);
    EXPECT_EQ(link.find('/'), std::string::npos);
    EXPECT_NE(link, ".");
    EXPECT_EQ(unescape_link_name(link), name);
  }
}

TEST(LinkNames, MalformedEscapeIsAnError) { EXPECT_THROW(unescape_link_name("a%zz"), InputError); }

}  // namespace
}  // namespace motionkit
