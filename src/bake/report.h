#pragma once
// What a bake did, per channel: for --report (JSON) and the summary on stderr.
#include <string>
#include <vector>

namespace bake {

struct ChannelReport {
  int channel = -1;
  int node = -1;
  std::string path;     // "translation", ..., "pointer"
  std::string pointer;  // KHR_animation_pointer target, if any
  std::string pointer_type;  // its Object Model type ("float4", "bool", ...) when baked
  size_t clamped = 0;   // components moved back into the property's legal range (anim/pointer.h)
  std::string mode;     // curve mode used ("linear", "catmull-rom", ...); empty when kept
  std::string source_interpolation, output_interpolation;
  size_t source_keys = 0, output_keys = 0;
  size_t candidates = 0;      // with --max-error: the keys reduction chose from (frames and source key times)
  bool looped = false;       // the curve wraps (tangents across the seam)
  bool loop_closed = false;  // the last written key equals the first bit for bit (rotations: or its negation)
  int loop_sign = 1;         // -1: a rotation loop closed on the other hemisphere (last = -first)
  bool kept = false;         // written as it was (not reinterpreted); note says why
  std::string note;
  double max_deviation = -1;  // largest deviation of the playback from the curve; < 0: not measured
  double world_error = -1;   // with --max-error: the node's largest world-space error, measured on the written keys
  double grid_miss = -1;      // LINEAR source on a LINEAR grid: how far the frames play from its keys
  int key_rate = 0;           // with grid_miss: the common frame rate whose grid holds the source's keys (0: none)
  const char* deviation_unit = "";  // "degrees" (rotation) or "units"
  // --loop-blend: the end-start gap closed (degrees for rotations, else units) and its slope's (per second).
  double blend_gap = -1, blend_slope_gap = -1;
  // --root-motion: this channel is the root's; the removed world motion at the clip's frames
  // (translation: x, y, z per frame; rotation: yaw in degrees per frame).
  bool root_motion = false;
  std::vector<float> root_times;
  std::vector<double> root_removed;
};

struct AnimationReport {
  int index = -1;
  std::string name;
  bool baked = false;  // false: not selected, written as it was
  double start = 0, end = 0;  // the baked range on the source timeline
  double time_shift = 0;      // subtracted from written times (trimmed clips start at 0)
  size_t frames = 0;
  double max_error_bound = -1;  // with --max-error: the bound in scene units
  double max_world_error = -1;  // ... the largest world-space error measured, and where
  int worst_node = -1;
  bool bound_held = true;
  std::string split_of;  // --split: the source animation's name (name is the split's)
  std::vector<ChannelReport> channels;
};

// --root-motion: what was taken out of the root over the clip (world units, +Y up).
struct RootMotionFigures {
  bool any = false;
  int node = -1;
  double distance = 0;            // horizontal path length
  double displacement[3] = {};    // from the first frame to the last
  double velocity[3] = {};        // displacement / duration
  double yaw = 0;                 // degrees, last frame against the first (in-place-yaw)
};
RootMotionFigures root_motion_figures(const AnimationReport& a);

struct Report {
  std::string input, output;
  double fps = 0;
  std::string output_interpolation;  // "LINEAR", "STEP", "CUBICSPLINE", or "keys" for --keep-keys
  std::vector<AnimationReport> animations;
  std::vector<std::string> notes;
};

std::string report_json(const Report& report);      // pretty-printed, ends with a newline
std::string report_summary(const Report& report, bool verbose);  // lines for stderr

}  // namespace bake
