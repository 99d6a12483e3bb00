#pragma once
// Whether every float of a long array is finite: the check every decoded key, every curve's keys
// and every written value go through, so it runs sixteen floats a loop in GCC vector types (plain
// SSE2, which GCC does not reach from the scalar loop) with no early exit.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

namespace math {

inline bool all_finite(std::span<const float> v) {
  using U32x4 = uint32_t __attribute__((vector_size(16)));
  constexpr uint32_t kExponent = 0x7F800000u;  // all ones: infinite or NaN
  const size_t n = v.size();
  const float* p = v.data();
  U32x4 bad = {0, 0, 0, 0};
  size_t i = 0;
  // memcpy: unaligned loads of the floats' bits.
  for (; i + 16 <= n; i += 16) {
    U32x4 a, b, c, d;
    std::memcpy(&a, p + i, 16), std::memcpy(&b, p + i + 4, 16), std::memcpy(&c, p + i + 8, 16), std::memcpy(&d, p + i + 12, 16);
    bad |= U32x4((a & kExponent) == kExponent) | U32x4((b & kExponent) == kExponent) |
           U32x4((c & kExponent) == kExponent) | U32x4((d & kExponent) == kExponent);
  }
  for (; i + 4 <= n; i += 4) {
    U32x4 a;
    std::memcpy(&a, p + i, 16);
    bad |= U32x4((a & kExponent) == kExponent);
  }
  uint32_t tail = bad[0] | bad[1] | bad[2] | bad[3];
  for (; i < n; ++i) tail |= uint32_t((std::bit_cast<uint32_t>(v[i]) & kExponent) == kExponent);
  return tail == 0;
}

}  // namespace math
