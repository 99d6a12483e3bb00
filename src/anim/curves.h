#pragma once
// The user's choice of curve per path, shared by bake, render and sample: `auto` keeps each
// sampler's own glTF interpolation; anything else reinterprets the keys with that interp::Mode.
#include <optional>
#include <string>

#include "anim/track.h"
#include "interp/curve.h"

namespace anim {

struct CurveSettings {
  // nullopt = auto: STEP -> step, LINEAR -> linear (slerp on rotations), CUBICSPLINE -> cubicspline.
  std::optional<interp::Mode> translation, rotation, scale, weights;
  interp::Options options;     // tension, continuity, bias, handle, Euler order, ends
  enum class Loop { Auto, On, Off } loop = Loop::Auto;  // Auto: loop tracks whose last key equals the first
  double loop_period = 0;      // > 0: the period that closes tracks lacking the closing key
};

// The mode a track gets under these settings (auto resolved).
interp::Mode resolve_mode(const Track& track, const CurveSettings& settings);

// Builds the track's curve. Returns "" on success, else a one-line reason naming the problem
// (for example a mode that does not apply to the path); the caller adds file and channel.
std::string build_track_curve(const Track& track, const CurveSettings& settings, interp::Curve* out);

}  // namespace anim
