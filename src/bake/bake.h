#pragma once
// Baking a document's animations: one frame grid per animation, every channel's chosen curve
// resampled onto it (or onto its own keys), ready for io::write. Shaped like an ozz job: fill
// BakeJob, validate(), run(). run() reads the document only through anim/ (outlines and Tracks).
#include <deque>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "anim/curves.h"
#include "bake/clip.h"
#include "bake/grid.h"
#include "bake/report.h"
#include "bake/resample.h"
#include "io/document.h"
#include "io/write.h"

namespace bake {

struct Settings {
  anim::CurveSettings curves;
  double fps = 30;
  Interpolation output = Interpolation::Linear;
  bool keep_keys = false;           // the curve at the source key times, no densification
  bool has_range = false;
  double range_start = 0, range_end = 0;
  bool keep_times = false;          // with a range: keep source times instead of starting at 0
  std::vector<std::string> animations;  // names or indices to bake; empty: all
  int quantize_bits = 0;            // 0, 8 or 16: rotations and weights as normalized integers; 32: --quantize float
  bool measure = false;             // compute max_deviation per channel (report, -v)
  // Measure how far the frames of a LINEAR source miss its keys (the report's grid_miss and
  // key_rate, and the warning they make): false when neither is read (-q without --report).
  bool grid_miss = true;
  // Key reduction (bake/reduce.h): the fewest keys within a world-space bound. Unset: a plain grid.
  std::optional<double> max_error;   // scene units, or a percentage of the rest-pose scene size
  bool max_error_percent = false;
  double max_error_weights = 1e-4;   // absolute, for morph weights
  bool drop_constant = false;        // with max_error: leave out channels that hold the rest value
  bool compress_meshopt = false;     // the writer compresses: 16-bit rotations go through the quaternion filter
  ClipSettings clip;                 // --split, --loop-blend, --root-motion (bake/clip.h)
  std::function<void(size_t done, size_t total)> progress;  // called after each channel
};

struct Result {
  std::vector<io::AnimationOut> animations;  // for io::write; spans point into storage
  std::deque<std::vector<float>> storage;    // deque: growing it never moves what spans point at
  Report report;
  std::vector<std::string> warnings;  // problems in the input that did not stop the bake
  std::vector<std::pair<size_t, std::string>> split_names;  // animations[i] is the split of this name (name_splits)
};

struct BakeJob {
  const io::Document* doc = nullptr;
  Settings settings;
  Result* result = nullptr;

  std::string validate() const;  // "" or the problem with the settings
  // Throws io::Error for bad input and io::UsageError for choices that do not fit the file.
  void run() const;
};

// One selected animation's timeline: the baked range on the source timeline, the shift that
// makes a trimmed clip start at 0, and the shared frame grid (empty with keep-keys).
struct Plan {
  double start = 0, end = 0, shift = 0;
  Grid grid;
  std::span<const float> grid_times;  // grid.times, as stored in Result::storage (written once)
  ClipPlan clip;                      // the root-motion node (bake/clip.h)
};

}  // namespace bake
