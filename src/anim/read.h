#pragma once
// Builds the animation model (anim::Clip, anim::Track) from a loaded document and checks it.
#include <string>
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

// Morph target count of node's mesh (largest over its primitives), 0 if none.
int morph_target_count(const io::Document& doc, int node);

}  // namespace anim
