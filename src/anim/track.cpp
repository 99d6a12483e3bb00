#include "anim/track.h"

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

const char* interpolation_name(Interpolation i) {
  switch (i) {
    case Interpolation::Step: return "STEP";
    case Interpolation::Linear: return "LINEAR";
    case Interpolation::CubicSpline: return "CUBICSPLINE";
  }
  return "?";
}

bool closes_loop(const Track& track) {
  size_t n = track.key_count();
  if (n < 2) return false;
  // Bitwise, not approximate: a loop closes only when a player shows no jump at all.
  return std::memcmp(track.value(0), track.value(n - 1), sizeof(float) * track.width) == 0;
}

}  // namespace anim
