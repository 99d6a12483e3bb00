#pragma once
// How far a glTF player of a written sampler is from the chosen curve: the figure of bake's
// --report (max_deviation), measured at probe times between the written keys.
#include <span>

#include "interp/curve.h"
#include "io/gltf.h"

namespace bake {

using io::Interpolation;  // what a written sampler plays: STEP, LINEAR or CUBICSPLINE

// The largest difference between the chosen curve and what a glTF player shows of the written
// sampler, at times where both are evaluated (never an estimate): every written key, the `extra`
// times (the source's own keys, where a piecewise-linear source has its corners and where the
// curve is its key, so only the player is evaluated there), just before each key for STEP (where
// a held value is furthest off), and uniform points wherever those leave a gap wider than
// 1 / (probes + 1) of an interval. bezier-sphere, whose construction swings off a steady pace
// between keys and back, gets a point in every gap between source keys and finer points in the
// intervals near the worst; CUBICSPLINE output keeps 9 uniform points an interval besides (a
// Hermite fit's residual has two humps an interval, or is float noise). Then each interval whose best probe is inside it and whose parabola
// through that probe and its neighbours peaks near the worst is probed at the vertex, and again
// (successive parabolic interpolation): for a smooth error closer to its peak than a dense
// uniform comb. bezier-sphere against LINEAR output, where interp::slerp_player_bounds bounds
// every interval, is probed best-first instead: the intervals in the order of their bounds, each
// with all of the above and parabolic steps from both its first and its fine probes, until the
// next bound is below the worst measured (the figure is never below what probing every interval
// alike gives, since that one's interval is reached and probed with more). The player is glTF's
// (Appendix C) of the written keys and interpolation.
// Rotations: angle in degrees; others: Euclidean distance (weights: the largest difference of one
// weight), in scene units. The same inputs give the same bits whatever ran before.
struct DeviationJob {
  const interp::Curve* curve = nullptr;  // the chosen curve, on the source timeline
  std::span<const float> key_times;      // the written sampler's key times (the file's timeline)
  std::span<const float> values;         // its output as a player decodes it (quantized included)
  Interpolation output = Interpolation::Linear;
  double shift = 0;                      // source time = written time + shift
  std::span<const double> extra;         // more source times to probe, ascending
  bool weights = false;                  // per-component (max) rather than Euclidean distance
  int probes = 3;                        // the widest gap inside an interval: 1 / (probes + 1) of it
  int refinements = 4;                   // parabolic steps at each interval near the worst
  double* result = nullptr;              // out

  bool validate() const;
  bool run() const;
};

}  // namespace bake
