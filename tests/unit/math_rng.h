#pragma once
// Deterministic numbers for the math tests, the same on every standard library (std's
// distributions are not): splitmix64 (Steele, Lea and Flood 2014), one seed per test file.
#include <cstdint>

namespace mtest {

struct SplitMix {
  uint64_t s;
  explicit SplitMix(uint64_t seed) : s(seed) {}
  double next(double lo, double hi) {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return lo + (hi - lo) * double(z >> 11) / double(1ull << 53);
  }
};

}  // namespace mtest
