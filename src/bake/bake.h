#pragma once
// Baking a document's animations: one frame grid per animation, every channel's chosen curve
// resampled onto it (or onto its own keys), ready for io::write. Shaped like an ozz job: fill
// BakeJob, validate(), run().
#include <deque>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "anim/curves.h"
#include "bake/report.h"
#include "bake/resample.h"
#include "io/document.h"
#include "io/write.h"

namespace bake {

// A choice that does not fit this file (a mode for a path it cannot drive, a loop without a
// period, an animation that does not exist): the CLI's usage error.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct Settings {
  anim::CurveSettings curves;
  double fps = 30;
  Output output = Output::Linear;
  bool keep_keys = false;           // the curve at the source key times, no densification
  bool has_range = false;
  double range_start = 0, range_end = 0;
  bool keep_times = false;          // with a range: keep source times instead of starting at 0
  std::vector<std::string> animations;  // names or indices to bake; empty: all
  int quantize_bits = 0;            // 0, 8 or 16: rotations and weights as normalized integers
  bool measure = false;             // compute max_deviation per channel (report, -v)
  std::function<void(size_t done, size_t total)> progress;  // called after each channel
};

struct Result {
  std::vector<io::AnimationOut> animations;  // for io::write; spans point into storage
  std::deque<std::vector<float>> storage;
  Report report;
  std::vector<std::string> warnings;  // problems in the input that did not stop the bake
};

struct BakeJob {
  const io::Document* doc = nullptr;
  Settings settings;
  Result* result = nullptr;

  std::string validate() const;  // "" or the problem with the settings
  // Throws io::Error for bad input and bake::UsageError for choices that do not fit the file.
  void run() const;
};

// Indices of the animations `selectors` name (by exact name first, then by index); throws
// UsageError naming the ones that match nothing.
std::vector<int> select_animations(const io::Document& doc, const std::vector<std::string>& selectors);

}  // namespace bake
