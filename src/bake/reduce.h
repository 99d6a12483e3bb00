#pragma once
// Error-bounded key reduction in world space: the fewest keys (a subset of each channel's
// candidates: the frame grid and the source's own key times) whose glTF playback keeps every
// node's virtual points within a distance of the chosen curves' playback, at every time probed,
// with parent errors carried down the hierarchy.
//
// The virtual points of a node (as in animation compressors such as ACL) are its origin and the
// three points along its local axes that lie at world distance L from it at rest. Each node gets a
// budget; its translation, rotation and scale channels share it (so they are reduced together,
// not against separate tolerances that add up unseen), and the budgets along any path from a root
// first add up to the bound, split where trial reductions say they save the most keys. The written
// result is then played back and composed down the hierarchy (probed densely, each node's peaks
// bisected between probes), and where a node is off by more than the bound the budgets of that
// node and its ancestors shrink and their channels are reduced again; the pass that held with the
// fewest keys is the one written. Morph weights have their own absolute bound.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anim/pose.h"
#include "bake/resample.h"

namespace bake {

// One channel as the reduction sees it: candidates in, the kept keys out.
struct ReduceChannel {
  const anim::Track* track = nullptr;
  const interp::Curve* curve = nullptr;  // the chosen curve (the truth), source timeline
  Interpolation output = Interpolation::Linear;
  std::span<const double> samples;  // candidate times on the source timeline
  std::span<const float> times;     // the same candidates as written times
  std::span<const float> values;    // the candidates' output (CUBICSPLINE: in-tangent, value, out-tangent)
  int quantize_bits = 0;            // 0, or 8 / 16: written as normalized integers (decoded values kept)
  bool quantize_signed = true;
  bool quaternion_filter = false;   // 16-bit rotations through meshopt's filter where it keeps continuity
  int filter_bits = 16;             // the filter's bits per component
  // The reduction picks quantize_bits (8, 16 or 0 = float) and, with filter_allowed (compressed
  // output), the quaternion filter's bits for rotations: the narrowest whose written values still
  // hold the bound.
  bool choose_encoding = false;
  bool filter_allowed = false;
  bool filter_only = false;         // --quantize 16: only the filter's bits are chosen (12, 14, 16)

  // Out.
  std::vector<uint32_t> kept;   // candidate indices that are written, ascending
  std::vector<float> written;   // their output as a player decodes it (quantized, hemisphere-aligned)
  bool dropped = false;         // --drop-constant: the channel holds the rest value; write nothing
  bool filtered = false;        // written through the quaternion filter (else plain integers)
  double error = -1;            // measured: the node's largest world error (units); weights: largest difference
};

struct ReduceSettings {
  double max_error = 0;          // world units; 0: lossless (only keys the playback reproduces bit for bit go)
  double max_error_weights = 1e-4;
  double point_distance = 0;     // L: the virtual points' distance from their node at rest (world units)
  double shift = 0;              // source time = written time + shift
  bool drop_constant = false;
};

struct ReduceResult {
  double max_error = 0;  // largest world-space error measured over the animation
  int worst_node = -1;
  bool held = true;      // false: some node stays over the bound even with every candidate kept
  int passes = 0;        // reduce-and-verify rounds
};

struct ReduceJob {
  const anim::Rig* rig = nullptr;
  ReduceSettings settings;
  std::span<ReduceChannel> channels;
  ReduceResult* result = nullptr;

  std::string validate() const;
  bool run() const;
};

}  // namespace bake
