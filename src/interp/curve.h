#pragma once
// One animation channel as a curve: every interpolation of the seed (step, lerp/slerp, Hermite
// with finite-difference, cardinal, Catmull-Rom and Kochanek-Bartels tangents, glTF CUBICSPLINE,
// Bezier on the quaternion sphere, Euler-angle curves), open or looped, behind one interface that
// bake, render and sample share. See docs/interpolation.md for what each mode does.
//
// Use: build_curve() once per track (tangents, control points and per-segment coefficients are
// computed there, contiguous), then evaluate whole sorted batches of times with SampleJob, whose
// cursor walks the segments (no search and no allocation per sample).
//
// Guarantees:
//  - A time exactly on a key gives that key's value bit for bit. For rotations the curve is kept
//    hemisphere-continuous, so a key may come out as its exact negation (the same rotation) when
//    continuity with the keys before it requires the flip (never for step and cubicspline, whose
//    keys come out as authored).
//  - Open curves clamp outside the key range (glTF), derivative 0 there.
//  - Looped curves repeat outside [curve_start, curve_end]: value(t + period) = value(t), times
//    loop_sign for rotations (-1 when the loop's quaternions close on the other hemisphere).
//    value(curve_start) and value(curve_end) are equal bit for bit (rotations: up to that sign).
//  - derivatives are per second, of the curve as output (rotations: of the normalized
//    quaternion). At a key where the curve has a corner it is the outgoing one, except at
//    curve_end where it is the incoming one.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "math/euler.h"

namespace interp {

enum class Mode {
  Step,              // "step": hold each key until the next
  Linear,            // "linear": lerp; on rotations shortest-path slerp
  Slerp,             // "slerp": rotations only, same as linear
  FiniteDifference,  // "finite-difference": Hermite, m = average of the two neighbouring slopes
  Cardinal,          // "cardinal": Hermite, m = (1 - tension) * central slope
  CatmullRom,        // "catmull-rom": cardinal with tension 0
  KochanekBartels,   // "kochanek-bartels": tension, continuity, bias; in and out tangents
  CubicSpline,       // "cubicspline": glTF CUBICSPLINE tangents as authored
  BezierSphere,      // "bezier-sphere": rotations only; seed's spherical Bezier (DoubleArc, BisectArc)
  Euler,             // "euler": rotations only; curves on unwrapped Euler angles
};
bool parse_mode(std::string_view name, Mode* out);  // the spellings in quotes above
const char* mode_name(Mode m);
std::span<const Mode> all_modes();                  // in the order above
bool mode_is_rotation_only(Mode m);                 // slerp, bezier-sphere, euler

enum class Kind { Vector, Rotation };  // Rotation: width 4, quaternions stored x, y, z, w (glTF)
enum class Ends { Extrapolate, ZeroSlope };

struct Options {
  float tension = 0;     // cardinal's c and Kochanek-Bartels' T, in [-1, 1]
  float continuity = 0;  // Kochanek-Bartels' C, in [-1, 1]
  float bias = 0;        // Kochanek-Bartels' B, in [-1, 1]
  double handle = 1.0;   // bezier-sphere handle as a fraction of the seed's arc, in [0, 1];
                         // 1 = the seed's construction, 1/3 = Catmull-Rom-like tangents
  math::EulerOrder euler_order;   // euler mode: default extrinsic "xyz" (Blender's "XYZ Euler")
  Mode euler_curve = Mode::Linear;  // euler mode: step, linear or a Hermite mode for the angles
  // Open ends: Extrapolate puts a virtual key beyond each end (linear extrapolation, DoubleArc
  // for quaternions), so the end tangent is the end segment's slope; ZeroSlope gives zero
  // tangents at the first and last key. Ignored by loops and by cubicspline.
  Ends ends = Ends::Extrapolate;
  bool loop = false;  // wrap knots, values and tangents cyclically
  // Loop period in seconds. 0: the track must close itself (last key = first key), and its key
  // range is the period. Longer than the key range: a closing key t_first + period, v_first is
  // added (also to a track that closes itself, so every track of a clip loops in step). Equal
  // to the key range (to float rounding): the track must close itself. Shorter: an error.
  double period = 0;
};

// One channel's keys, glTF layout: values are key_count * width floats (key k's components at
// k * width); tangents likewise, both empty unless the sampler is CUBICSPLINE.
struct Keys {
  std::span<const float> times;
  std::span<const float> values;
  std::span<const float> in_tangents;
  std::span<const float> out_tangents;
  int width = 0;
  Kind kind = Kind::Vector;
};

// How a curve is evaluated inside a piece (chosen by build_curve). coefs per piece, with
// s = (t - knots[p]) * inv_span[p] in [0, 1] and layout [power][component] (stride doubles):
//   Step             none: key_at[p]'s key is held
//   Poly1            v = c0 + c1 s                                  (stride 2 * width)
//   Poly3            v = c0 + c1 s + c2 s^2 + c3 s^3, the Hermite   (stride 4 * width)
//                    segment of the keys at knots p and p + 1, so c1 / span is the outgoing
//                    tangent at knot p and (c1 + 2 c2 + 3 c3) / span the incoming one at p + 1
//   Poly3Normalized  Poly3 on quaternion components (hemisphere-aligned), then normalized
//   FitNormalized    degree-7 power basis in s - 1/2, then normalized (stride 32); a segment
//                    may span several pieces (key_at = -1 inside it)
//   Slerp            q0 (4), q_perp (4), omega: cos(s omega) q0 + sin(s omega) q_perp (stride 9)
enum class Form : uint8_t { Step, Poly1, Poly3, Poly3Normalized, FitNormalized, Slerp };

// A prepared curve. Treat the fields as read-only outside src/interp/.
struct Curve {
  Mode mode = Mode::Step;
  Kind kind = Kind::Vector;
  int width = 0;
  bool loop = false;
  float loop_sign = 1;  // rotations: value(t + period) = loop_sign * value(t)
  Form form = Form::Step;

  // The time axis is cut into pieces: one per key segment, or several where a fitted segment
  // needed subdividing. knots has pieces + 1 entries; knots.back() is curve_end.
  std::vector<double> knots;
  std::vector<double> inv_span;   // per piece: 1 / (knots[p + 1] - knots[p])
  std::vector<int32_t> key_at;    // per knot: the key that sits there, or -1 inside a segment
  std::vector<float> keys;        // per key: width floats output exactly at its time
  std::vector<double> coefs;      // per piece, see Form (src/interp/sample.cpp)
  int stride = 0;                 // doubles of coefs per piece
};

// Builds *out from keys. Returns "" on success, else a one-line reason, e.g. "bezier-sphere
// applies to rotations only", "cubicspline needs CUBICSPLINE keys", "loop needs a period when
// the last key differs from the first".
std::string build_curve(const Keys& keys, Mode mode, const Options& options, Curve* out);

double curve_start(const Curve& curve);  // first key time
double curve_end(const Curve& curve);    // last key time; looped: first key time + period
double curve_period(const Curve& curve); // looped: curve_end - curve_start; open: 0

// What callers outside interp may ask of a built curve; its fields are interp's own.

// The times at which the curve passes through a key exactly: the source keys (and a loop's
// closing key), ascending.
std::vector<double> key_times(const Curve& curve);

// The glTF interpolation that plays the curve back exactly from its values at key_times():
// Mode::Step, Mode::Linear (slerp for rotations) or Mode::CubicSpline with knot_tangents() as
// tangents. False when none does (bezier-sphere and euler curves are fitted, not glTF pieces).
bool exact_gltf_mode(const Curve& curve, Mode* out);

// For curves whose pieces are cubic polynomials on the components (Hermite modes and cubicspline,
// rotations before normalizing): the one-sided per-second derivatives of that polynomial at the
// key time t, width floats each (an end's missing side copies the other). glTF's CUBICSPLINE
// with these tangents reproduces the curve exactly. False when t is not a key time or the curve
// is not of that kind.
bool knot_tangents(const Curve& curve, double t, std::span<float> in, std::span<float> out);

// Evaluates the curve at a sorted batch of times (ozz-style job: fill, validate, run).
struct SampleJob {
  const Curve* curve = nullptr;
  std::span<const double> times;  // seconds, ascending (equal times allowed)
  std::span<float> values;        // out: times.size() * width
  std::span<float> derivatives;   // out, optional: per-second derivatives, same size, or empty
  bool validate() const;
  bool run() const;  // false (and nothing written) when validate() fails
};

// One time, for callers that evaluate many channels at a single instant (render). value and
// derivative hold width floats; derivative may be empty. Returns false on a size mismatch.
bool sample_at(const Curve& curve, double time, std::span<float> value,
               std::span<float> derivative = {});

}  // namespace interp
