#pragma once
// GL drawing of a model at a pose into an off-screen RGBA8 tile. Needs a current GL 3.3 core
// context (render/context.h) and nothing else of the backend.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "anim/pose.h"
#include "render/mesh.h"

namespace render {

// A mesh drawn by a node: what the scene shows.
struct Instance {
  int node = -1;
  int primitive = -1;  // into Meshes::primitives
};

// Every (node, primitive) under the rig's roots, in hierarchy order.
std::vector<Instance> scene_instances(const anim::Rig& rig, const Meshes& meshes);

// Puts one instance into world space at a pose (skin, morph weights); sizes the outputs.
void deform_instance(const anim::Rig& rig, const Meshes& meshes, const anim::Pose& pose, const Instance& instance,
                     std::vector<float>* positions, std::vector<float>* normals);

// World-space bounds of every instance at a pose, grown into min/max.
void grow_bounds(const anim::Rig& rig, const Meshes& meshes, std::span<const Instance> instances,
                 const anim::Pose& pose, glm::vec3* min, glm::vec3* max);

// A polyline drawn unlit over the scene (motion trails), with a dot at `marker` when >= 0.
struct Polyline {
  std::vector<glm::vec3> points;
  glm::vec4 color{1.0f};
  int marker = -1;
};

struct View {
  glm::mat4 view{1.0f}, projection{1.0f};
  glm::vec3 light{0.0f, 1.0f, 0.0f};  // towards the light, world space
};

struct Grid {
  bool on = false;
  float y = 0;                 // height of the ground plane
  glm::vec2 center{0.0f};      // x, z
  float half_extent = 1, step = 0.25f;
  glm::vec4 color{0.5f, 0.5f, 0.5f, 1.0f};
};

// The GL objects of one model (programs and tile target live in Renderer).
struct GpuModel {
  struct Prim {
    unsigned vao = 0, dynamic_vbo = 0, static_vbo = 0, ebo = 0;
  };
  std::vector<Prim> prims;       // parallel to Meshes::primitives
  std::vector<unsigned> textures;  // parallel to Meshes::textures, 0 when unusable
};

struct Renderer {
  int width = 0, height = 0, samples = 4;
  unsigned program = 0;
  unsigned msaa_fbo = 0, msaa_color = 0, msaa_depth = 0;
  unsigned resolve_fbo = 0, resolve_color = 0;
  unsigned line_vao = 0, line_vbo = 0;
  unsigned white_texture = 0;
  std::vector<float> scratch_positions, scratch_normals, scratch_interleaved;
};

// Compiles the program and makes the tile target. Returns "" or the GL problem.
std::string create_renderer(int width, int height, Renderer* out);
void destroy_renderer(Renderer& r);

std::string upload_model(const Meshes& meshes, GpuModel* out);
void destroy_model(GpuModel& g);

// One tile: clears to background, draws grid, opaque and masked primitives, then blended ones
// back to front, then polylines; reads the result into rgba (width * height * 4, top row first).
struct DrawJob {
  Renderer* renderer = nullptr;
  const anim::Rig* rig = nullptr;
  const Meshes* meshes = nullptr;
  const GpuModel* gpu = nullptr;
  std::span<const Instance> instances;
  const anim::Pose* pose = nullptr;
  View view;
  glm::vec4 background{1.0f};  // sRGB, alpha 0..1
  Grid grid;
  std::span<const Polyline> polylines;
  std::span<uint8_t> rgba;  // output

  std::string validate() const;
  std::string run() const;  // "" or a GL error
};

}  // namespace render
