#pragma once
// A seeded random source whose streams are the same on every platform and standard library
// (std::normal_distribution is not), so generated data sets are reproducible from their seed.

#include <cstdint>

namespace motionkit {

class Random {
 public:
  explicit Random(uint64_t seed);
  uint64_t next();          // xoshiro256** step
  double uniform();         // [0, 1)
  double uniform(double lo, double hi);
  double normal();          // standard normal (Box–Muller)

 private:
  uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace motionkit
