#pragma once
// One animation channel as a curve: every interpolation of the seed (step, lerp/slerp, Hermite
// with finite-difference, cardinal, Catmull-Rom and Kochanek-Bartels tangents, glTF CUBICSPLINE,
// Bezier on the quaternion sphere, Euler-angle curves), open or looped, behind one interface that
// bake, render and sample share. See docs/interpolation.md for what each mode does.
//
// Use: build_curve() once per track (about a copy of the keys), then evaluate whole sorted batches
// of times with SampleJob, whose cursor walks the segments (no search per sample); each segment is
// prepared the first time a batch reaches it (see Curve).
//
// Guarantees:
//  - A time exactly on a key gives that key's value bit for bit. For rotations the curve is kept
//    hemisphere-continuous, so a key may come out as its exact negation (the same rotation) when
//    continuity with the keys before it requires the flip (never for step and cubicspline, whose
//    keys come out as authored, nor for linear with Options::keep_key_signs).
//  - Open curves clamp outside the key range (glTF), derivative 0 there.
//  - Looped curves repeat outside [curve_start, curve_end]: value(t + period) = value(t), times
//    loop_sign for rotations (-1 when the loop's quaternions close on the other hemisphere).
//    value(curve_start) and value(curve_end) are equal bit for bit (rotations: up to that sign).
//  - derivatives are per second, of the curve as output (rotations: of the normalized
//    quaternion). At a key where the curve has a corner it is the outgoing one, except at
//    curve_end where it is the incoming one.
#include <cstdint>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "math/euler.h"
#include "math/floats.h"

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
  // How densely the curve will be sampled over its life, in samples per second of curve time
  // (a bake at 30 fps that evaluates each frame once: 30). bezier-sphere uses it to fit only the
  // segments that will see enough samples to repay a fit, and to evaluate the seed's
  // construction per sample in the others; 0 = unknown: fit every segment used (the choice for a
  // curve sampled over and over). Either way the curve is within 1e-7 of the construction, and
  // the same options always give the same bits.
  double sample_rate = 0;
  // Rotations under linear, as glTF plays LINEAR (Appendix C): each segment slerps from its first
  // key as authored along the shorter arc, so every key comes out as authored, bit for bit, and
  // the quaternions change hemisphere where the keys do (the rotations stay continuous). Off:
  // keys are first flipped onto one hemisphere, so the quaternions are continuous too, which
  // derivatives across keys need (for CUBICSPLINE output). Other modes ignore it.
  bool keep_key_signs = false;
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
  // values outlive the curve (a loaded file's floats): the curve reads them in place, and copies
  // them only where it changes a key (a rotation's sign, a loop's closing key).
  bool borrow = false;
  // The caller checked times (finite, strictly increasing) and values (finite) already, as
  // anim's read does: build_curve does not read them all again to check.
  bool checked = false;
};

// How a segment (the span between two keys) is evaluated, chosen by build_curve. s = (t - t_j) /
// (t_{j+1} - t_j) in [0, 1]; the layouts of what a segment prepares are in src/interp/segment.cpp.
//   Step               key j is held
//   Lerp               (1 - s) v_j + s v_{j+1}, straight from the keys
//   Slerp              cos(s W) q_j + sin(s W) q_perp (q_perp, W prepared on first use)
//   Hermite            glTF Appendix C cubic in power basis; cubicspline reads its tangents from the
//                      keys per batch, the other Hermite modes prepare tangents on first use
//   HermiteNormalized  Hermite on hemisphere-aligned quaternion components, then normalized
//   Bezier             the seed's spherical Bezier, fitted on first use by normalized polynomials
//   Euler              three angle curves turned into a quaternion exactly, per sample
enum class Form : uint8_t { Step, Lerp, Slerp, Hermite, HermiteNormalized, Bezier, Euler };

// Vector storage whose resize leaves new elements uninitialized: a segment's preparation writes
// every double it takes, and zeroing a whole curve's segments first cost a tenth of a --report.
template <class T>
struct UninitializedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitializedAllocator<U>;
  };
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
using Cache = std::vector<double, UninitializedAllocator<double>>;

// A prepared curve. Treat the fields as read-only outside src/interp/.
//
// Building is about a copy of the keys (checks, hemisphere signs, Euler angles for euler): what a
// segment needs beyond its keys (tangents, slerp planes, bezier fits) is prepared the first time
// a SampleJob touches it and kept in the cache below, so the cost follows what is sampled. What a
// segment prepares depends on its keys only, never on which segments or times came before, so
// results are the same bits whatever was sampled earlier and in whatever batches. The cache makes
// sampling write to the curve: sample one Curve from one thread at a time (different curves in
// parallel are fine); copying a curve copies its cache.
struct Curve {
  Mode mode = Mode::Step;
  Kind kind = Kind::Vector;
  int width = 0;
  bool loop = false;
  float loop_sign = 1;  // rotations: value(t + period) = loop_sign * value(t)

  // interp's own from here on.
  Form form = Form::Step;
  Options options;                // as given to build_curve (tangent and handle parameters)
  std::vector<double> knots;      // key times (a loop's closing key included); back() = curve_end
  math::Floats keys;              // per key: width floats output exactly at its time (Keys::borrow: in place)
  std::vector<uint8_t> flipped;   // rotations: 1 where keys holds the authored key negated
  std::vector<float> in_tangents, out_tangents;  // cubicspline: per key, as authored
  // The keys as evaluated (width doubles each; rotations normalized) come from `keys`; a virtual
  // key one segment beyond each end (open) or across the seam (loop) completes the neighbours of
  // the end segments: pad_times[0] before the first key, pad_times[1] after the last.
  double pad_times[2] = {0, 0};
  std::vector<double> pads;       // 2 * eval width: values of the two virtual keys
  Cache angles;  // euler: unwrapped angles of every key, 3 each (exact on first use), then a state byte per key
  bool zero_first = false, zero_last = false;  // open ends with zero slope

  // Segments prepared so far: cache_at[j] is the offset of segment j's data in cache, or -1.
  mutable std::vector<int64_t> cache_at;
  mutable Cache cache;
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
// tangents. False when none does (bezier-sphere and euler curves are not glTF pieces).
bool exact_gltf_mode(const Curve& curve, Mode* out);

// bezier-sphere: for each interval of a glTF LINEAR player of written rotation keys (times,
// values as the player decodes them; source time = time + shift), an upper bound on the angle
// between the curve and the player anywhere in it, from the control polygons alone (bound.cpp),
// as tan(angle / 2); +inf where none is known (other modes, wide polygons, past the curve's keys).
void slerp_player_bounds(const Curve& curve, std::span<const float> times, std::span<const float> values,
                         double shift, std::span<double> out);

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
