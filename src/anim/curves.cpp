// The user's curve choice applied to one track: auto resolves to the sampler's own interpolation,
// loops are decided here so bake, render and sample agree on which tracks wrap.
#include "anim/curves.h"

#include <algorithm>

namespace anim {

const std::optional<interp::Mode>& chosen_mode(const CurveSettings& s, Path path) {
  static const std::optional<interp::Mode> none;
  switch (path) {
    case Path::Translation: return s.translation;
    case Path::Rotation: return s.rotation;
    case Path::Scale: return s.scale;
    case Path::Weights: return s.weights;
    case Path::Pointer: return s.pointer;
  }
  return none;
}

interp::Mode resolve_mode(const Track& track, const CurveSettings& settings) {
  // A bool property is STEP only; a pointer the Object Model does not resolve plays as authored.
  if (track.path == Path::Pointer && track.property.step_only()) return interp::Mode::Step;
  const bool as_authored = track.path == Path::Pointer && !track.property.resolved;
  if (const auto& m = chosen_mode(settings, track.path); m && !as_authored) return *m;
  switch (track.interpolation) {
    case Interpolation::Step: return interp::Mode::Step;
    case Interpolation::Linear: return interp::Mode::Linear;  // slerp on rotations
    case Interpolation::CubicSpline: return interp::Mode::CubicSpline;
  }
  return interp::Mode::Linear;
}

bool loops(const Track& track, const CurveSettings& settings) {
  if (track.key_count() < 2) return false;  // one key: a constant, looped or not
  switch (settings.loop) {
    case CurveSettings::Loop::Off: return false;
    case CurveSettings::Loop::On: return true;
    case CurveSettings::Loop::Auto: return closes_loop(track);
  }
  return false;
}

std::string build_track_curve(const Track& track, const CurveSettings& settings, interp::Curve* out) {
  interp::Keys keys;
  keys.times = track.times;
  keys.values = track.values;
  // In place: the loaded file's floats, which outlive every curve of its bake; owned keys go with
  // their track, which a curve may outlive (a --report figure measures it after the track is gone).
  keys.borrow = !track.values.owns();
  keys.checked = track.times.checked() && track.values.checked();
  keys.in_tangents = track.in_tangents;
  keys.out_tangents = track.out_tangents;
  keys.width = track.width;
  const bool rotation = track.path == Path::Rotation || (track.path == Path::Pointer && track.property.quaternion);
  keys.kind = rotation && track.width == 4 ? interp::Kind::Rotation : interp::Kind::Vector;

  interp::Mode mode = resolve_mode(track, settings);
  if (interp::mode_is_rotation_only(mode) && !rotation)
    return std::string(interp::mode_name(mode)) + " applies to rotations only, not " + path_name(track.path);

  interp::Options options = settings.options;
  options.loop = loops(track, settings);
  options.period = options.loop ? settings.loop_period : 0;
  return interp::build_curve(keys, mode, options, out);
}

std::vector<double> held_times(const interp::Curve& curve, std::span<const double> times) {
  std::vector<double> out(times.begin(), times.end());
  if (curve.loop)
    for (double& t : out) t = std::clamp(t, interp::curve_start(curve), interp::curve_end(curve));
  return out;
}

}  // namespace anim
