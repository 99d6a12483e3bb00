#pragma once
// Clip tools (issue 16), as track transforms and cut plans the bake calls in a few places:
//  - --split NAME=START:END: a split is a named --range of the selected animation; the bake runs
//    once per split (clip_cuts) and each run becomes one output animation named NAME.
//  - --loop-blend S: the track as the clip should play it, f(t) - w(t) D - h(t) D', where D is
//    the end-start difference of the chosen curve, D' that of its slope, w the smoothstep and h
//    the Hermite basis that moves only the end slope, both over the last S seconds (rotations: the
//    same on the sphere). It is written as a dense CUBICSPLINE track whose last key is the first
//    one bit for bit, so it closes and loops under --loop auto or on.
//  - --root-motion in-place|in-place-yaw: the root's horizontal travel (world ground plane, +Y up)
//    taken out of its translation keys (a linear map of the keys, exact for every curve mode) and,
//    for in-place-yaw, its turn about the world up axis (a dense track again); the removed motion
//    goes to the report and to --root-motion-out.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "anim/read.h"
#include "anim/track.h"
#include "io/document.h"

namespace bake {

struct Settings;
struct Plan;
struct Result;
struct ChannelReport;
struct Report;

// One --split: a named range on the source timeline (seconds, rounded to float, glTF's time type).
struct Split {
  std::string name;
  double start = 0, end = 0;
  std::string origin;  // how the user gave it, for messages: "--split run=1:2", "clips.csv:3"
};

enum class RootMotion { Keep, InPlace, InPlaceYaw };

struct ClipSettings {
  std::vector<Split> splits;
  bool keep_source = false;  // with splits: the source animation stays too
  double loop_blend = 0;     // seconds; 0: off
  RootMotion root_motion = RootMotion::Keep;
  std::string root;          // --root: a node name, else index; empty: the default root
};

// t rounded to float, glTF's time type: a cut there is exactly where the written clip starts or ends.
double float_time(double t);

// "NAME=START:END" in seconds or "NAME=F1-F2f" in frames of fps. Throws io::UsageError.
Split parse_split(const std::string& text, double fps);
// A CSV (name,start,end per line; '#' comments; an optional header) or JSON ([{"name", "start",
// "end"}] or {"clips": [...]}) file of splits; times in seconds or "Nf" frames. Throws io::UsageError
// naming the file and line.
std::vector<Split> read_split_file(const std::string& path, double fps);
// "" or the problem with the clip flags alone (names, ranges, combinations).
std::string validate_clip(const Settings& s);

// One output animation of a selected source animation: the source itself, or a split of it.
struct ClipCut {
  int clip = -1;            // index into the outlines
  std::string name;         // the output animation's name
  std::string split_of;     // a split: the source animation's name; empty for the source itself
  const Settings* settings = nullptr;
};
// The cuts to bake, in file order: per animation itself, or (with splits, for the one selected
// animation) its splits, after the source when --keep-source. Settings of the splits live in
// *storage. Throws io::UsageError for a split past the clip's end, a name another output animation
// has, or splits with several animations selected.
std::vector<ClipCut> clip_cuts(const io::Document& d, const std::vector<anim::ClipOutline>& clips,
                               const std::vector<char>& selected, const Settings& s, std::vector<Settings>* storage);

// Per animation, what the track transforms need: the root-motion node (--root, else the least deep
// joint of the first skin that the animation moves, else that skin's top joint, else the least
// deep animated node) and its parent's rest world matrix (linear part and rotation).
struct ClipPlan {
  int root = -1;
  glm::dmat3 parent{1.0};
  glm::dquat parent_rotation{1, 0, 0, 0};
  bool parent_animated = false;
};
ClipPlan plan_clip(const io::Document& d, const anim::ClipOutline& clip, const Settings& s);

// What a transform changed, for the channel's report: the source as the user knows it, the gap
// closed, the motion removed.
struct ClipEdit {
  bool dense = false;  // the track was replaced by its dense CUBICSPLINE (or STEP) samples
  std::string mode, source_interpolation;
  size_t source_keys = 0;
  double gap = -1, slope_gap = -1;  // --loop-blend: |D| (degrees for rotations) and |D'| per second
  std::string note;
  // --root-motion: the removed world motion at frames of the clip (written times).
  bool root = false;
  std::vector<float> times;
  std::vector<double> removed;  // translation: x, y, z per frame (y stays 0); rotation: yaw in degrees
};

// Applies the clip tools to one track of the plan's animation and returns the settings its bake
// continues with: s, or for a dense track (baked with its own CUBICSPLINE curve, loop period 0) a
// copy made in *own.
const Settings& clip_track(anim::Track* track, const Plan& plan, const Settings& s, const io::Document& d,
                           const std::string& cplace, ClipEdit* edit, std::optional<Settings>* own);
// The source's mode, interpolation and key count back into the channel's report, and the figures.
void finish_clip_report(const ClipEdit& edit, ChannelReport* cr, std::string* note);

// The writer names an output animation after its source: each split gets a copy of its source's
// JSON under the split's name appended to doc's animations (the writer replaces them all anyway).
void name_splits(io::Document* doc, Result* r);

// --loop-blend on dense samples of one track (ozz-style job). Vectors: f - w D - h D', with
// D = f(B) - f(A), D' = f'(B-) - f'(A+), u = (t - (B - S)) / S, w = 3u^2 - 2u^3 (smoothstep) and
// h = S (u^3 - u^2) (the Hermite basis h11, which moves only the end slope): f(B) becomes f(A) and
// f'(B-) becomes f'(A+), and both w and h have zero value and slope at u = 0, so the window joins
// the clip C1. Rotations: E(t) q with E = exp(h V) exp(w L), L = log(q(A) q(B)^-1) and V = half the
// angular velocity gap, the same construction on the sphere.
struct BlendJob {
  std::span<const double> times;  // ascending; front() = A, back() = B
  int width = 0;
  bool rotation = false, weights = false;
  double seconds = 0;
  std::span<float> values, in, out;  // per time width floats, changed in place
  double* gap = nullptr;             // out: |D| (rotations: degrees)
  double* slope_gap = nullptr;       // out: |D'| per second (rotations: degrees per second)

  bool validate() const;
  bool run() const;
  void run_vector(double t0, double S) const;    // run()'s two cases, over the window [t0, B]
  void run_rotation(double t0, double S) const;
};

// --root-motion-out: per animation the root, the frames and the removed motion; "" when none.
std::string root_motion_json(const Report& report);

}  // namespace bake
