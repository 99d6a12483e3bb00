#pragma once
// The geometry and materials that render draws, read once from tinygltf's decoded model (Draco
// and images already decoded), and the CPU deformation (morph targets, then skin) that puts a
// primitive into world space at a pose. GL-free: bounds over all frames use the same deformation
// as the pixels.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace tinygltf { class Model; }

namespace render {

struct Texture {
  int width = 0, height = 0;
  std::vector<uint8_t> rgba;  // sRGB bytes, top row first
  int wrap_s = 0x2901, wrap_t = 0x2901;  // GL_REPEAT unless the sampler says otherwise
  bool nearest = false;                  // magFilter NEAREST
};

enum class AlphaMode { Opaque, Mask, Blend };

// KHR_texture_transform of one textureInfo: uv' = T * R * S * uv.
struct UvTransform {
  glm::vec2 offset{0.0f}, scale{1.0f};
  float rotation = 0;
  int tex_coord = 0;   // the TEXCOORD_n set (the extension's texCoord when it has one)
  bool operator==(const UvTransform&) const = default;
};

struct Material {
  glm::vec4 base_color{1.0f};  // linear
  int texture = -1;            // index into Meshes::textures
  glm::vec3 emissive{0.0f};     // emissiveFactor, linear
  float emissive_strength = 1;  // KHR_materials_emissive_strength
  int emissive_texture = -1;    // index into Meshes::textures
  // The textures' transforms now, and the static ones read_meshes applied to the primitives' UVs
  // (a file's own pictures as they always were); an animated transform differs from its baked one
  // and the shader moves the baked UVs by now * baked^-1 (render/material.h).
  UvTransform texture_transform, emissive_transform;
  UvTransform texture_baked, emissive_baked;
  float metallic = 1, roughness = 1;  // pbrMetallicRoughness factors (their textures are not read)
  AlphaMode alpha = AlphaMode::Opaque;
  float cutoff = 0.5f;
  bool double_sided = false;
  bool unlit = false;  // KHR_materials_unlit
};

// GL primitive topology after reading: strips and fans become triangle lists.
enum class Topology { Points, Lines, Triangles };

struct Primitive {
  int mesh = -1, index = -1;  // gltf meshes[mesh].primitives[index]
  Topology topology = Topology::Triangles;
  int vertex_count = 0;
  std::vector<float> positions;  // vertex_count * 3
  std::vector<float> normals;    // vertex_count * 3; empty: flat normals, computed after deforming
  std::vector<float> uv;         // vertex_count * 2, base colour texture's set, static texture transform applied
  // The emissive texture's UVs: Own, its set with its static transform applied (emissive_uv);
  // Shared, the same as `uv` (same set and static transform); None, no texture coordinates for it.
  enum class EmissiveUv { None, Shared, Own } emissive_uv_source = EmissiveUv::None;
  std::vector<float> emissive_uv;  // vertex_count * 2 when Own
  std::vector<float> colors;     // vertex_count * 4 (COLOR_0, alpha 1 for VEC3), empty if absent
  int influences = 0;            // 0, 4 (JOINTS_0) or 8 (JOINTS_0 and JOINTS_1)
  std::vector<uint32_t> joints;  // vertex_count * influences
  std::vector<float> weights;    // vertex_count * influences
  int targets = 0;
  std::vector<float> target_positions;  // targets * vertex_count * 3 (zeros where a target has none)
  std::vector<float> target_normals;    // targets * vertex_count * 3, empty if no target has normals
  std::vector<uint32_t> indices;        // always indexed (0..n-1 when the primitive was not)
  int material = -1;                    // into Meshes::materials, -1: the glTF default material
  glm::vec3 min{0.0f}, max{0.0f};       // rest-pose bounds of positions
};

struct Meshes {
  std::vector<Primitive> primitives;
  std::vector<std::vector<int>> by_mesh;  // gltf mesh -> indices into primitives
  std::vector<Material> materials;        // same order as gltf materials
  std::vector<Texture> textures;          // same order as gltf textures (empty when unusable)
  std::vector<std::string> warnings;      // parts skipped, e.g. a primitive without POSITION
};

// Reads every mesh, material and texture. Throws io::Error naming the accessor or primitive on
// out-of-range data.
Meshes read_meshes(const tinygltf::Model& model, const std::string& file);

// One primitive placed at a pose: morph weights blend the targets, then either the skin's joint
// matrices (world(joint) * inverseBind; the mesh node's own transform is ignored, per the spec)
// or the node's world matrix move it. Writes vertex_count * 3 positions and normals.
struct DeformJob {
  const Primitive* primitive = nullptr;
  glm::mat4 world{1.0f};                  // used when joints is empty
  std::span<const glm::mat4> joints;      // skinned when non-empty
  std::span<const float> weights;         // morph weights, missing ones count as 0
  std::span<float> positions, normals;    // outputs

  std::string validate() const;
  void run() const;
};

}  // namespace render
