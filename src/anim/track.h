#pragma once
// The animation model: one plain Track per glTF channel, its keys in contiguous float arrays.
// Everything downstream (interp/, bake/, render/, sample) reads these and nothing else of glTF.
#include <cstdint>
#include <string>
#include <vector>

namespace anim {

enum class Path { Translation, Rotation, Scale, Weights, Pointer };
enum class Interpolation { Step, Linear, CubicSpline };

const char* path_name(Path p);                    // "translation", ...
const char* interpolation_name(Interpolation i);  // "STEP", "LINEAR", "CUBICSPLINE"

struct Track {
  int animation = -1;  // index into gltf.animations
  int channel = -1;    // index into that animation's channels
  int sampler = -1;    // index into that animation's samplers
  int node = -1;       // target node, -1 for a pointer channel
  std::string pointer; // KHR_animation_pointer JSON pointer, empty otherwise
  Path path = Path::Translation;
  Interpolation interpolation = Interpolation::Linear;
  int width = 0;  // floats per key: 3 (T, S), 4 (R, as x y z w), N morph targets, pointer's size

  std::vector<float> times;         // key count n, strictly increasing, >= 0
  std::vector<float> values;        // n * width
  std::vector<float> in_tangents;   // n * width for CUBICSPLINE, empty otherwise
  std::vector<float> out_tangents;  // n * width for CUBICSPLINE, empty otherwise

  size_t key_count() const { return times.size(); }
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
