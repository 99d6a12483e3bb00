#pragma once
// KHR_animation_pointer targets as the glTF 2.0 Asset Object Model types them: which properties
// may be animated, with which value type, within which legal range, and whether the file has the
// property (present, or defaulted inside an object that is). bake, sample, diff and inspect read
// a pointer channel through this table only.
#include <limits>
#include <span>
#include <string>

#include "io/document.h"
#include "io/gltf.h"

namespace anim {

// The Object Model's data types (ObjectModel.adoc "Data Types"; matrices are never mutable).
enum class PointerType { Float, Float2, Float3, Float4, FloatArray, Bool };
const char* pointer_type_name(PointerType t);  // "float", "float2", ..., "float[]", "bool"

struct PointerProperty {
  bool resolved = false;       // false: unknown to the table, absent from the file, or a type mismatch
  std::string problem;         // why not resolved (one clause, no file or channel)
  std::string property;        // the table's template, e.g. "/materials/{}/emissiveFactor"
  std::string target;          // the object it lives on, e.g. `materials[2] "Red"`
  PointerType type = PointerType::Float;
  int components = 1;          // per accessor element: 1 (float, float[], bool), 2, 3, 4
  int array_length = 0;        // float[]: the elements per key (the morph target count)
  bool quaternion = false;     // a unit quaternion (EXT_lights_image_based rotation): rotation curves
  // The legal range of every component (the property's JSON schema); lo_open: lo itself is not
  // legal (camera yfov > 0). Unconstrained: -inf, +inf.
  float lo = -std::numeric_limits<float>::infinity(), hi = std::numeric_limits<float>::infinity();
  bool lo_open = false;

  bool step_only() const { return type == PointerType::Bool; }  // KHR_animation_pointer: int and bool are STEP
  bool constrained() const { return lo > -std::numeric_limits<float>::infinity() || hi < std::numeric_limits<float>::infinity(); }
};

// Matches pointer (RFC 6901) against the Object Model table and resolves it in the document.
// Node TRS and weights pointers are not in the table: read_track resolves them as node channels.
PointerProperty resolve_pointer(const io::Json& doc, const std::string& pointer);

// Whether a sampler's output fits the property (KHR_animation_pointer "Output Accessor Types"):
// float types take float or any integer accessor (converted, normalized ones decoded), bool takes
// non-normalized unsigned bytes and STEP; components per element and, for float[], the count per
// key must match. "" or the problem.
std::string check_pointer_output(const PointerProperty& p, int component_type, bool normalized, int components, int width,
                                 io::Interpolation interpolation);

// Keeps baked values legal: every value component into the property's range, widened to the
// source keys' own extremes (so a key is never moved, and a file already out of range is not made
// worse); an open bound clamps to the nearest float past it. CUBICSPLINE output (per key
// in-tangent, value, out-tangent): each segment's end tangents are also shortened until the
// Hermite piece cannot leave the range (dt |m| <= 1.5 x the key's distance to the bound; a key on
// a bound gets a zero tangent on that side). source_values: the
// track's keys (n * width). Returns how many components were changed.
size_t clamp_to_property(const PointerProperty& p, std::span<const float> source_values, int width,
                         io::Interpolation output, std::span<const float> times, std::span<float> values);

}  // namespace anim
