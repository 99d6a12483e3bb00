#include "anim/track.h"

#include <bit>
#include <cstdint>
#include <cstring>

namespace anim {

const char* path_name(Path p) {
  switch (p) {
    case Path::Translation: return "translation";
    case Path::Rotation: return "rotation";
    case Path::Scale: return "scale";
    case Path::Weights: return "weights";
    case Path::Pointer: return "pointer";
  }
  return "?";
}

bool closes_loop(const Track& track) {
  size_t n = track.key_count();
  if (n < 2) return false;
  // Bitwise, not approximate: a loop closes only when a player shows no jump at all. A rotation
  // may also close on -q, the same rotation (interp's curves accept that closing too).
  const float* a = track.value(0);
  const float* b = track.value(n - 1);
  if (std::memcmp(a, b, sizeof(float) * track.width) == 0) return true;
  if (track.path != Path::Rotation) return false;
  for (int i = 0; i < track.width; ++i)
    if (std::bit_cast<uint32_t>(a[i]) != (std::bit_cast<uint32_t>(b[i]) ^ 0x80000000u)) return false;
  return true;
}

}  // namespace anim
