#pragma once
// Resampling one curve onto a grid as glTF sampler output, and measuring what a player of that
// output shows against the curve between the written keys.
#include <span>
#include <vector>

#include "bake/deviation.h"  // DeviationJob, the report's figure
#include "interp/curve.h"
#include "io/gltf.h"

namespace bake {

using io::Interpolation;  // what a written sampler plays: STEP, LINEAR or CUBICSPLINE

// Samples curve at times and writes glTF sampler output (ozz-style: fill, validate, run).
struct ResampleJob {
  const interp::Curve* curve = nullptr;
  std::span<const double> times;  // ascending sample times
  Interpolation output = Interpolation::Linear;
  // CUBICSPLINE: tangents are the curve's derivative on each side of a key (incoming, outgoing).
  // Rotations on a component-wise Hermite curve get the raw component tangents instead, so glTF's
  // normalize(Hermite) reproduces the curve exactly; otherwise the normalized curve's derivative.
  bool raw_rotation_tangents = false;
  // Copy the first key's value into the last (bit for bit), for loops that close on the grid.
  bool close_loop = false;
  std::span<float> values;  // out: times * width (LINEAR, STEP), 3 * times * width (CUBICSPLINE)

  size_t expected_size() const;
  bool validate() const;
  bool run() const;
};


// Whether glTF can play the curve back exactly from its keys with `output` (Hermite pieces as
// CUBICSPLINE, linear as LINEAR, step as STEP): keep-keys is lossless exactly then.
bool exact_at_keys(const interp::Curve& curve, Interpolation output);

// Makes written rotation keys hemisphere-continuous: a key whose dot product with the key before
// it is negative is negated (with its tangents for CUBICSPLINE), which is exact and the same
// rotation. glTF's CUBICSPLINE and every player that lerps or nlerps components without a dot test
// play consecutive keys component-wise, so a flipped key would swing the long way round.
// Returns whether the last key came out as the exact negation of the first (a loop that closes
// on the other hemisphere).
bool align_rotations(std::span<float> values, Interpolation output);

// --compress meshopt with 16-bit rotations: the quaternion filter's decoded keys when they stay
// hemisphere-continuous (the filter makes each key's largest component positive, which may flip
// consecutive keys apart); false, with values untouched, when they would not.
bool quaternion_filter_keys(std::span<float> values, Interpolation output);

// The glTF player of written keys (STEP, LINEAR with slerp, CUBICSPLINE as written, glTF
// Appendix C): interp's curve of those keys in that interpolation. values as written: per key
// width floats, CUBICSPLINE in-tangent, value, out-tangent.
bool player_curve(std::span<const float> times, std::span<const float> values, int width, interp::Kind kind,
                  Interpolation output, interp::Curve* out);

// Rounds values to what KHR_mesh_quantization's normalized integers of `bits` (8 or 16) decode
// to, signed or not, so the report and the writer see the same numbers.
void quantize_in_place(std::span<float> values, int bits, bool is_signed);

}  // namespace bake
