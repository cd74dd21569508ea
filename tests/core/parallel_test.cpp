#include "motionkit/core/parallel.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace motionkit {
namespace {

TEST(Parallel, EveryIndexRunsOnceWhateverTheThreadCount) {
  for (unsigned threads : {1u, 2u, 3u, 0u}) {
    std::vector<int> hits(1000, 0);
    parallel_for(hits.size(), threads, [&](size_t i) { hits[i] += 1; });
    for (int h : hits) ASSERT_EQ(h, 1) << threads << " threads";
  }
  parallel_for(0, 4, [](size_t) { FAIL() << "no work for n = 0"; });
}

TEST(Parallel, AnExceptionReachesTheCaller) {
  EXPECT_THROW(parallel_for(100, 2,
                            [](size_t i) {
                              if (i == 37) throw std::runtime_error("boom");
                            }),
               std::runtime_error);
}

TEST(Parallel, ZeroMeansAllCores) { EXPECT_GE(resolve_threads(0), 1u); EXPECT_EQ(resolve_threads(3), 3u); }

}  // namespace
}  // namespace motionkit
