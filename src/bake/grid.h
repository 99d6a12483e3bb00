#pragma once
// The frame grid of one baked animation.
#include <span>
#include <string>
#include <vector>

namespace bake {

struct Grid {
  std::vector<float> times;     // written key times, strictly increasing as floats
  std::vector<double> samples;  // where the curve is evaluated for each frame (source timeline)
};

// Frames t_k = start + k / fps, each computed from k in double (no accumulated drift), while
// t_k < end; then end itself, so the clip keeps its duration exactly even when the last interval
// is shorter. Written times are t_k - shift (a trimmed clip starts at 0). With shift 0 the curve
// is sampled at the written float time, so a frame that lands on a float key time hits the key
// exactly; the first and last frames are sampled exactly at start and end. Frames closer to the
// next than float resolution allows are dropped. start > end gives an empty grid.
Grid make_grid(double start, double end, double fps, double shift = 0);

// The most frames one grid may hold (about 1.5 GB of float values for a single vec4 track): a
// file claiming a clip of 1e30 s gets an error, not an allocation that never ends.
constexpr double kMaxFrames = 5e7;
// How many frames make_grid(start, end, fps) would make (as a double, so it cannot overflow).
double frame_count(double start, double end, double fps);
// "" or the one-line reason why that grid is too large.
std::string check_frame_count(double start, double end, double fps);

// The key times inside [start, end] plus the two cut points (keep-keys and STEP tracks on a
// trimmed range): written and sampled like make_grid's frames.
Grid key_grid(std::span<const float> keys, double start, double end, double shift = 0);

// Both grids' frames in one (key reduction's candidates: the frame grid and a track's own key
// times). Where a frame and a key are written as the same float, the key's sample time wins.
Grid merge_grids(const Grid& frames, const Grid& keys);

// The smallest common frame rate (24, 25, 30, 48, 50, 60, 90, 100, 120, 240) whose grid holds every
// key time within 1/100 of a frame (which absorbs float storage and exporters that round times to
// 4 decimals); 0 when none does or there are fewer than two keys.
int key_rate(std::span<const float> times);

// How far a LINEAR grid of a piecewise-linear source plays from it. Two such curves are furthest
// apart at a key of one of them, and at the grid's frames they agree, so the source's keys give
// the exact figure. Source key k is at key_times[k] (source timeline: written time + shift) with
// width floats at key_values[k * width]; the grid's frames are `times` (written, at least 2) with
// `values`, played LINEAR (slerp for rotations). Distance: Euclidean; Largest: the largest
// difference of one component (morph weights); Rotation: degrees, unit quaternions x, y, z, w.
enum class Miss { Distance, Largest, Rotation };
double grid_miss(std::span<const float> key_times, std::span<const float> key_values, int width, Miss kind, double shift,
                 std::span<const float> times, std::span<const float> values);

}  // namespace bake
