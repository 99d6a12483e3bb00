#pragma once
// Whether every float of a long array is finite: the check every decoded key and every written
// value goes through, so it runs sixteen floats a loop in GCC vector types (plain SSE2, which GCC
// does not reach from the scalar loop) with no early exit.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace io {

inline bool all_finite(std::span<const float> v) {
  using U32x4 = uint32_t __attribute__((vector_size(16)));
  using U32x4u = uint32_t __attribute__((vector_size(16), aligned(4), may_alias));  // unaligned, the floats' bits
  constexpr uint32_t kExponent = 0x7F800000u;  // all ones: infinite or NaN
  const size_t n = v.size();
  U32x4 bad = {0, 0, 0, 0};
  size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const U32x4u* x = reinterpret_cast<const U32x4u*>(v.data() + i);
    bad |= U32x4((x[0] & kExponent) == kExponent) | U32x4((x[1] & kExponent) == kExponent) |
           U32x4((x[2] & kExponent) == kExponent) | U32x4((x[3] & kExponent) == kExponent);
  }
  for (; i + 4 <= n; i += 4) bad |= U32x4((*reinterpret_cast<const U32x4u*>(v.data() + i) & kExponent) == kExponent);
  uint32_t tail = bad[0] | bad[1] | bad[2] | bad[3];
  for (; i < n; ++i) tail |= uint32_t((std::bit_cast<uint32_t>(v[i]) & kExponent) == kExponent);
  return tail == 0;
}

}  // namespace io
