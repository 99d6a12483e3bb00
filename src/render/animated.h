#pragma once
// What KHR_animation_pointer animates that a tile draws besides the pose: a material's
// baseColorFactor (its alpha too), alphaCutoff, emissiveFactor and KHR_materials_emissive_strength,
// metallicFactor and roughnessFactor, the KHR_texture_transform offset, scale and rotation of its
// base colour and emissive textures; KHR_node_visibility (a hidden node hides its descendants);
// and the lens (yfov, znear, zfar; xmag, ymag) of the camera the sheet looks through. Per tile
// time, from the same curves as bake, clamped as bake writes them. Lights are not drawn: the
// shader lights every file with its own key light.
//
//   Looks looks; sample_looks(doc, rig, meshes, clip, curves, times, &looks);  // once per subject
//   Look look; look_at(looks, rig, meshes, i, &look);                           // per tile
//   Lens lens = read_lens(doc.json, camera); lens_at(looks, camera, i, &lens);  // --camera NODE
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

// Which drawn property a track animates (render/animated.cpp's table).
enum class Drawn : unsigned char {
  None, BaseColor, Cutoff, Emissive, EmissiveStrength, Metallic, Roughness,
  BaseOffset, BaseScale, BaseRotation, EmissiveOffset, EmissiveScale, EmissiveRotation,
  Visible, Yfov, PerspectiveZnear, PerspectiveZfar, Xmag, Ymag, OrthographicZnear, OrthographicZfar,
};

// The drawn property tracks sampled at every tile time, and the static visibility. A tile's Look
// is made when it is drawn, so the materials are held once, not once per tile.
struct Looks {
  anim::Clip drawn;                    // copies of the drawn tracks; `sampled` points into them
  std::vector<anim::Sampled> sampled;  // clamped into each property's range
  std::vector<Drawn> fields;           // parallel to sampled
  std::vector<char> hidden;            // static KHR_node_visibility per node
  bool any = false;                    // any material or visibility to apply at all
  bool materials = false;              // any material track

  Looks() = default;
  Looks(const Looks&) = delete;  // `sampled` points into `drawn`
  Looks& operator=(const Looks&) = delete;
};

// What render draws of this track (a resolved pointer to one of the properties above), or None.
Drawn drawn_property(const anim::Track& track);
inline bool draws_property(const anim::Track& track) { return drawn_property(track) != Drawn::None; }

// Samples the drawn tracks of clip (may be null) at times. Returns "" or the curve problem as
// sample_clip words it.
std::string sample_looks(const io::Document& doc, const anim::Rig& rig, const anim::Clip* clip,
                         const anim::CurveSettings& curves, std::span<const double> times, Looks* out);

// The look at time index i: the meshes' materials with that time's values, the static visibility
// with that time's values, hidden nodes' descendants hidden. Empty when nothing applies.
// *out may hold the look of another time of the same Looks (it is updated in place).
void look_at(const Looks& looks, const anim::Rig& rig, const Meshes& meshes, size_t i, Look* out);

// A glTF camera's projection parameters (glTF 5.12/5.13); zfar 0: infinite (perspective only).
struct Lens {
  bool orthographic = false;
  float yfov = 0.8f, znear = 0.01f, zfar = 0;
  float xmag = 1, ymag = 1;
};
// cameras[camera] as the file has it (defaults for what it lacks: orthographic zfar 100).
Lens read_lens(const io::Json& doc, int camera);
// The lens at time index i: each animated parameter of that camera replaced by its value then.
void lens_at(const Looks& looks, int camera, size_t i, Lens* lens);

}  // namespace render
