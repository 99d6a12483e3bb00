#pragma once
// Builds the animation model (anim::Clip, anim::Track) from a loaded document and checks it.
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "anim/track.h"
#include "io/document.h"

namespace anim {

struct Problem {
  bool error = true;     // false: a warning (e.g. rotation keys normalized)
  std::string message;   // one line: "FILE: animations[a] "name" channels[c]: problem"
};

struct Animations {
  std::vector<Clip> clips;        // one per glTF animation, same order
  std::vector<Problem> problems;  // every problem found; a track with an error is left out
};

Animations read_animations(const io::Document& doc);

// The (node, path) pairs and the other pointers an animation's channels drive, collected across
// read_track calls so that a second channel on the same target is found; and the last input
// accessor read with its checked times, since an animation's samplers usually share one timeline
// (exporters write a clip's times once), which is then decoded and checked once, not per channel.
struct Targets {
  std::set<std::pair<int, int>> nodes;
  std::set<std::string> pointers;
  int times_accessor = -1;   // the accessor `times` holds, checked; -1: none yet
  Floats times;
};

// One channel of one animation, for callers that stream a long clip channel by channel (bake)
// instead of holding every track. Returns true and fills *out when the channel reads; appends what
// read_animations would report for it to *problems. The animation and its channels array must
// exist (read_animations checks that).
bool read_track(const io::Document& doc, int animation, int channel, Targets* targets, Track* out,
                std::vector<Problem>* problems);

// An animation as the file lists it, before any key value is decoded: what a bake plans with and
// what it reports for channels it writes as they were.
struct ChannelOutline {
  std::string path;           // target.path as written ("pointer" for KHR_animation_pointer)
  int node = -1;              // target.node when it is a non-negative integer, else -1
  int sampler = -1;           // the channel's sampler, -1 when missing or out of range
  std::string interpolation;  // that sampler's interpolation as written, "LINEAR" when absent
};
struct ClipOutline {
  int index = -1;
  std::string name;
  std::vector<ChannelOutline> channels;  // empty when the animation has no channels array
  // Smallest and largest key time over the inputs of the channels that target something (a
  // node, or a pointer); has_times false when none has readable times.
  bool has_times = false;
  double start = 0, end = 0;
};

// One outline per glTF animation, in file order. Reads only the samplers' input accessors (each
// once). Throws io::Error when "animations" is not an array or an input accessor is malformed.
std::vector<ClipOutline> outline_animations(const io::Document& doc);

// Every command's rule for a file's animation problems: errors stop it (one io::Error naming the
// first ten), warnings come back for the caller to print. inspect alone lists them all instead.
std::vector<std::string> check_problems(const std::vector<Problem>& problems);
// One message for several errors: the first, then up to nine more on indented lines.
std::string error_list(const std::vector<std::string>& errors);

// The one animation selector of every command: each selector picks the animations of exactly that
// name, else the one of that index. No selectors: every animation. Throws io::UsageError naming
// the selector that matches nothing and listing what the file has.
std::vector<int> select_animations(const std::vector<std::string>& names, const std::vector<std::string>& selectors,
                                   const std::string& file);

// "animations[a]" or "animations[a] "name"": how messages name an animation.
std::string animation_place(int index, const std::string& name);

// KHR_animation_pointer "/nodes/<i>/<translation|rotation|scale|weights>": the node and path it
// drives (read_track resolves every pointer channel through this, once). False for any other
// pointer (materials, cameras, lights, other node properties).
bool parse_node_pointer(const std::string& pointer, int* node, Path* path);

// Morph target count of node's mesh (largest over its primitives), 0 if none.
int morph_target_count(const io::Document& doc, int node);

}  // namespace anim
