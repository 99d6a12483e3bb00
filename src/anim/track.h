#pragma once
// The animation model: one plain Track per glTF channel, its keys in contiguous float arrays.
// Everything downstream (interp/, bake/, render/, sample) reads these and nothing else of glTF.
#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "anim/pointer.h"
#include "io/gltf.h"
#include "math/floats.h"

namespace anim {

// What a track animates: a node's translation, rotation, scale or morph weights, or (Pointer) any
// other property a KHR_animation_pointer names.
enum class Path { Translation, Rotation, Scale, Weights, Pointer };
const char* path_name(Path p);  // "translation", ...

using io::Interpolation;  // the sampler's glTF interpolation

// One key array of a track: the file's own floats read in place (then the io::Document they come
// from must outlive the track), or floats it owns (decoded from integers or from a sparse or
// strided accessor, split from CUBICSPLINE, normalized, made by a clip tool or a test).
using Floats = math::Floats;

struct Track {
  int animation = -1;  // index into gltf.animations
  int channel = -1;    // index into that animation's channels
  int sampler = -1;    // index into that animation's samplers
  // The node and path it drives, resolved once when the channel is read: the channel's target, or
  // for a KHR_animation_pointer on /nodes/N/{translation,rotation,scale,weights} node N and that
  // path (it plays exactly like the node channel). Other pointers: node -1, path Pointer.
  int node = -1;
  Path path = Path::Translation;
  std::string pointer;  // the KHR_animation_pointer JSON pointer of a pointer channel, else empty
  // A pointer channel's property as the glTF Object Model types it (anim/pointer.h), resolved when
  // read. Unresolved (not animatable, absent, a type mismatch, a second channel on it): commands
  // leave the channel as it was, with a warning. Node pointers are resolved as their node path.
  PointerProperty property;
  Interpolation interpolation = Interpolation::Linear;
  int width = 0;  // floats per key: 3 (T, S), 4 (R, as x y z w), N morph targets, pointer's size

  Floats times;         // key count n, strictly increasing, >= 0
  Floats values;        // n * width
  Floats in_tangents;   // n * width for CUBICSPLINE, empty otherwise
  Floats out_tangents;  // n * width for CUBICSPLINE, empty otherwise

  size_t key_count() const { return times.size(); }
  bool is_pointer() const { return !pointer.empty(); }
  // A pointer at something other than a node's TRS or weights (materials, cameras, lights, ...).
  bool is_property() const { return path == Path::Pointer; }
  // Components per output accessor element: 1 for weights and float[] pointers, else width.
  int element_width() const {
    return path == Path::Weights || (path == Path::Pointer && property.type == PointerType::FloatArray) ? 1 : width;
  }
  const float* value(size_t k) const { return values.data() + k * width; }
};

// True when the track's last key value equals its first bit for bit (for rotations also its exact
// negation, the same rotation): the track closes a loop itself. bake's `--loop auto` and inspect use it.
bool closes_loop(const Track& track);

struct Clip {
  int index = -1;
  std::string name;
  float start = 0, end = 0;  // smallest and largest key time over its tracks
  std::vector<Track> tracks;
};

}  // namespace anim
