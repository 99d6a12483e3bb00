#pragma once
// The glTF 2.0 spec's vocabulary that every room speaks: accessor component types and sampler
// interpolations. Header only and free of dependencies, so interp, anim, bake and the writer all
// name these the same way.
#include <cstddef>
#include <string_view>

namespace io {

// accessor.componentType (glTF 2.0, 3.6.2.2).
enum ComponentType : int {
  kByte = 5120,
  kUnsignedByte = 5121,
  kShort = 5122,
  kUnsignedShort = 5123,
  kUnsignedInt = 5125,
  kFloat = 5126,
};

// Bytes per component; 0 for a type the spec does not define (so it doubles as the check).
constexpr size_t component_size(int type) {
  return type == kByte || type == kUnsignedByte ? 1 : type == kShort || type == kUnsignedShort ? 2
         : type == kUnsignedInt || type == kFloat                                            ? 4
                                                                                              : 0;
}

// animation.sampler.interpolation (glTF 2.0, 3.11; Appendix C says how each plays).
enum class Interpolation { Step, Linear, CubicSpline };

constexpr const char* interpolation_name(Interpolation i) {
  return i == Interpolation::Step ? "STEP" : i == Interpolation::Linear ? "LINEAR" : "CUBICSPLINE";
}

// "STEP", "LINEAR", "CUBICSPLINE" as the file spells them; false for anything else.
constexpr bool parse_interpolation(std::string_view s, Interpolation* out) {
  if (s == "STEP") *out = Interpolation::Step;
  else if (s == "LINEAR") *out = Interpolation::Linear;
  else if (s == "CUBICSPLINE") *out = Interpolation::CubicSpline;
  else return false;
  return true;
}

}  // namespace io
