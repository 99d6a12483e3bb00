#pragma once
// What KHR_animation_pointer animates that a tile draws besides the pose: a material's
// baseColorFactor (its alpha too) and alphaCutoff, and KHR_node_visibility (a hidden node hides
// its descendants). Per tile time, from the same curves as bake, clamped as bake writes them.
// The shader has no emissive term, so emissiveFactor is not drawn.
#include <span>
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

// Whether render draws what this track animates (a resolved pointer to one of the properties above).
bool draws_property(const anim::Track& track);

// The looks at every time: static KHR_node_visibility from the document, then each drawn property
// track's clamped value at that time. clip may be null. Returns "" or the curve problem as
// sample_clip words it.
std::string tile_looks(const io::Document& doc, const anim::Rig& rig, const Meshes& meshes, const anim::Clip* clip,
                       const anim::CurveSettings& curves, std::span<const double> times, std::vector<Look>* out);

}  // namespace render
