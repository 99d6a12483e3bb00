#pragma once
// A scene at a time: every track of a clip evaluated into node-local TRS and morph weights, world
// matrices down the hierarchy (M = T * R * S, parents first), and skin joint matrices. GL-free, so
// that `render` and `sample` share it.
//
//   Rig rig = read_rig(doc);                                   // once per file
//   std::vector<Sampled> s; sample_clip(clip, settings, times, &s);  // one batch per track
//   std::vector<Pose> poses(times.size());
//   PoseJob job{&rig, s, poses}; job.validate(); job.run();
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "anim/curves.h"
#include "anim/track.h"
#include "io/document.h"

namespace anim {

struct Trs {
  glm::vec3 translation{0.0f};
  glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};  // glm order (w, x, y, z)
  glm::vec3 scale{1.0f};
};

struct Rig {
  struct Node {
    std::string name;
    int parent = -1;
    Trs rest;                  // from translation / rotation / scale
    bool has_matrix = false;   // node.matrix given: used as is, never animated (glTF forbids it)
    glm::mat4 matrix{1.0f};
    int mesh = -1, skin = -1, camera = -1;
    std::vector<float> weights;  // rest morph weights: node.weights, else mesh.weights, else zeros
  };
  struct Skin {
    std::vector<int> joints;
    std::vector<glm::mat4> inverse_bind;  // one per joint (identity when the accessor is absent)
  };
  std::vector<Node> nodes;
  std::vector<int> order;  // every node, each after its parent
  std::vector<int> roots;  // the drawn scene's roots: scene, else scenes[0], else every parentless node
  std::vector<Skin> skins;
  // Bytes of poses a PoseJob may fill: what the document's memory bound (io::spend) had left
  // when the rig was read. A rig made by hand has no bound.
  uint64_t pose_budget = UINT64_MAX;
};

// Reads the hierarchy, rest transforms and skins. Throws io::Error ("FILE: nodes[i]: ...") on
// out-of-range indices, a node with two parents, or a cycle.
Rig read_rig(const io::Document& doc);

struct Pose {
  std::vector<Trs> local;                      // per node
  std::vector<std::vector<float>> weights;     // per node, morph weights
  std::vector<glm::mat4> world;                // per node
  std::vector<std::vector<glm::mat4>> joints;  // per skin: world(joint) * inverseBind(joint)
};

// A track's values at every time of one batch: times.size() * track->width floats.
struct Sampled {
  const Track* track = nullptr;
  std::vector<float> values;
};

// Builds each track's curve through build_track_curve (the same curves as bake) and samples all
// times, sorted ascending, in one batch per track. Returns "" or the first problem as
// "animations[a] channels[c]: reason".
// With all_tracks, pointer tracks that drive no node (materials, cameras, lights) are sampled too.
std::string sample_clip(const Clip& clip, const CurveSettings& settings, std::span<const double> times,
                        std::vector<Sampled>* out, bool all_tracks = false);

// Applies sampled tracks on the rest pose, then computes world and joint matrices, for every time.
struct PoseJob {
  const Rig* rig = nullptr;
  std::span<const Sampled> tracks;  // each with poses.size() samples
  std::span<Pose> poses;            // outputs, one per time

  std::string validate() const;
  void run() const;
};

// The rest pose (no animation), with world and joint matrices.
Pose rest_pose(const Rig& rig);
// World and joint matrices from pose.local (and the rig's fixed matrices).
void update_world(const Rig& rig, Pose* pose);

// The scene's size at rest: the world-space box of every mesh's POSITION min/max (accessor
// bounds, which glTF requires), each transformed by the world matrix of every node that
// instantiates the mesh. False when no mesh has bounds; then the box of the nodes' origins.
bool rest_bounds(const io::Document& doc, const Rig& rig, glm::dvec3* lo, glm::dvec3* hi);

}  // namespace anim
