#pragma once
// The user's choice of curve per path, shared by bake, render and sample: `auto` keeps each
// sampler's own glTF interpolation; anything else reinterprets the keys with that interp::Mode.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "anim/track.h"
#include "interp/curve.h"

namespace anim {

struct CurveSettings {
  // nullopt = auto: STEP -> step, LINEAR -> linear (slerp on rotations), CUBICSPLINE -> cubicspline.
  std::optional<interp::Mode> translation, rotation, scale, weights;
  // KHR_animation_pointer channels on anything but a node's TRS or weights (materials, cameras,
  // lights, texture transforms): --interp. Node pointers follow their path's choice above.
  std::optional<interp::Mode> pointer;
  interp::Options options;     // tension, continuity, bias, handle, Euler order, ends
  enum class Loop { Auto, On, Off } loop = Loop::Auto;  // Auto: loop tracks whose last key equals the first
  double loop_period = 0;      // > 0: the period that closes tracks lacking the closing key
};

// The mode the user asked for on this path (Path::Pointer: the other pointer properties); nullopt
// for auto.
const std::optional<interp::Mode>& chosen_mode(const CurveSettings& settings, Path path);

// The mode a track gets under these settings (auto resolved to the sampler's own interpolation).
// A bool pointer property is always step (KHR_animation_pointer).
interp::Mode resolve_mode(const Track& track, const CurveSettings& settings);

// The loop rule, the one every command follows: --loop on loops every track of two or more keys,
// off none, auto those that close themselves (closes_loop).
bool loops(const Track& track, const CurveSettings& settings);

// Builds the track's curve. Returns "" on success, else a one-line reason naming the problem
// (for example a mode that does not apply to the path); the caller adds file and channel.
std::string build_track_curve(const Track& track, const CurveSettings& settings, interp::Curve* out);

// The times a glTF player evaluates the curve at: a looped curve repeats past its ends, but a
// player holds a track's first and last values outside its keys, so times clamp to the curve's
// range (open curves clamp by themselves; their times are returned as they are).
std::vector<double> held_times(const interp::Curve& curve, std::span<const double> times);

}  // namespace anim
