#pragma once
// What KHR_animation_pointer animates that a tile draws besides the pose: a material's
// baseColorFactor (its alpha too) and alphaCutoff, and KHR_node_visibility (a hidden node hides
// its descendants). Per tile time, from the same curves as bake, clamped as bake writes them.
// The shader has no emissive term, so emissiveFactor is not drawn.
//
//   Looks looks; sample_looks(doc, rig, meshes, clip, curves, times, &looks);  // once per subject
//   Look look; look_at(looks, rig, meshes, i, &look);                           // per tile
#include <span>
#include <string>
#include <vector>

#include "anim/curves.h"
#include "anim/pose.h"
#include "io/document.h"
#include "render/mesh.h"

namespace render {

// One tile's materials and node visibility. Empty vectors: the meshes' own materials, every node
// shown (a file with nothing of this animated or hidden draws exactly as without this).
struct Look {
  std::vector<Material> materials;  // parallel to Meshes::materials
  std::vector<char> hidden;         // per rig node
};

// The drawn property tracks sampled at every tile time, and the static visibility. A tile's Look
// is made when it is drawn, so the materials are held once, not once per tile.
struct Looks {
  anim::Clip drawn;                    // copies of the drawn tracks; `sampled` points into them
  std::vector<anim::Sampled> sampled;  // clamped into each property's range
  std::vector<char> hidden;            // static KHR_node_visibility per node
  bool any = false;                    // anything to apply at all
  bool materials = false;              // any material track

  Looks() = default;
  Looks(const Looks&) = delete;  // `sampled` points into `drawn`
  Looks& operator=(const Looks&) = delete;
};

// Whether render draws what this track animates (a resolved pointer to one of the properties above).
bool draws_property(const anim::Track& track);

// Samples the drawn tracks of clip (may be null) at times. Returns "" or the curve problem as
// sample_clip words it.
std::string sample_looks(const io::Document& doc, const anim::Rig& rig, const anim::Clip* clip,
                         const anim::CurveSettings& curves, std::span<const double> times, Looks* out);

// The look at time index i: the meshes' materials with that time's values, the static visibility
// with that time's values, hidden nodes' descendants hidden. Empty when nothing applies.
// *out may hold the look of another time of the same Looks (it is updated in place).
void look_at(const Looks& looks, const anim::Rig& rig, const Meshes& meshes, size_t i, Look* out);

}  // namespace render
