// The user's curve choice applied to one track: auto resolves to the sampler's own interpolation,
// loops are decided here so bake, render and sample agree on which tracks wrap.
#include "anim/curves.h"

#include "anim/pose.h"

namespace anim {

static const std::optional<interp::Mode>& chosen(const Track& track, const CurveSettings& s) {
  static const std::optional<interp::Mode> none;
  switch (track.path) {
    case Path::Translation: return s.translation;
    case Path::Rotation: return s.rotation;
    case Path::Scale: return s.scale;
    case Path::Weights: return s.weights;
    case Path::Pointer: return none;  // pointer channels are not reinterpreted (yet)
  }
  return none;
}

interp::Mode resolve_mode(const Track& track, const CurveSettings& settings) {
  if (const auto& m = chosen(track, settings)) return *m;
  switch (track.interpolation) {
    case Interpolation::Step: return interp::Mode::Step;
    case Interpolation::Linear: return interp::Mode::Linear;  // slerp on rotations
    case Interpolation::CubicSpline: return interp::Mode::CubicSpline;
  }
  return interp::Mode::Linear;
}

std::string build_track_curve(const Track& track, const CurveSettings& settings, interp::Curve* out) {
  interp::Keys keys;
  keys.times = track.times;
  keys.values = track.values;
  keys.in_tangents = track.in_tangents;
  keys.out_tangents = track.out_tangents;
  keys.width = track.width;
  // A KHR_animation_pointer track on /nodes/N/rotation is a quaternion too (slerp for LINEAR).
  Path drives = track.path;
  if (int node; track.path == Path::Pointer && !node_target(track, &node, &drives)) drives = Path::Pointer;
  keys.kind = drives == Path::Rotation && track.width == 4 ? interp::Kind::Rotation : interp::Kind::Vector;

  interp::Mode mode = resolve_mode(track, settings);
  if (interp::mode_is_rotation_only(mode) && track.path != Path::Rotation)
    return std::string(interp::mode_name(mode)) + " applies to rotations only, not " + path_name(track.path);

  interp::Options options = settings.options;
  switch (settings.loop) {
    case CurveSettings::Loop::Off: options.loop = false; break;
    case CurveSettings::Loop::On: options.loop = true; break;
    // Auto wraps only what closes by itself: a track whose last key repeats the first.
    case CurveSettings::Loop::Auto: options.loop = closes_loop(track); break;
  }
  if (track.key_count() < 2) options.loop = false;  // one key: a constant, looped or not
  options.period = options.loop ? settings.loop_period : 0;
  return interp::build_curve(keys, mode, options, out);
}

}  // namespace anim
