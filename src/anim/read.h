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

// The (node, path) pairs an animation's channels drive, collected across read_track calls so that
// a second channel on the same pair is found.
using Targets = std::set<std::pair<int, int>>;

// One channel of one animation, for callers that stream a long clip channel by channel (bake)
// instead of holding every track. Returns true and fills *out when the channel reads; appends what
// read_animations would report for it to *problems. The animation and its channels array must
// exist (read_animations checks that).
bool read_track(const io::Document& doc, int animation, int channel, Targets* targets, Track* out,
                std::vector<Problem>* problems);

// Morph target count of node's mesh (largest over its primitives), 0 if none.
int morph_target_count(const io::Document& doc, int node);

}  // namespace anim
