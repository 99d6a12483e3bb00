#pragma once
// GL drawing of a model at a pose into one tile, resolved into an off-screen atlas of tiles that is
// read back once: nothing waits for a tile, so llvmpipe rasterizes earlier tiles while the CPU
// prepares the next. Needs a current GL 3.3 core context (render/context.h) and
// nothing else of the backend.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "anim/pose.h"
#include "render/material.h"
#include "render/mesh.h"
#include "render/resolve.h"
#include "render/sheet.h"

namespace render {

// A mesh drawn by a node: what the scene shows.
struct Instance {
  int node = -1;
  int primitive = -1;  // into Meshes::primitives
};

// Every (node, primitive) under the rig's roots, in hierarchy order.
std::vector<Instance> scene_instances(const anim::Rig& rig, const Meshes& meshes);

// One instance's vertices at one pose, as drawn: morphed and skinned on the CPU (DeformJob), once
// per frame, then used both for the bounds the camera frames and for the pixels.
struct PosedInstance {
  std::vector<float> positions, normals;  // vertex_count * 3 each, world space
};
using Posed = std::vector<PosedInstance>;  // parallel to the instances

void pose_instances(const anim::Rig& rig, const Meshes& meshes, std::span<const Instance> instances,
                    const anim::Pose& pose, Posed* out);
// World-space bounds of posed vertices (non-finite ones skipped), grown into min/max.
void grow_bounds(const Posed& posed, glm::vec3* min, glm::vec3* max);
// The same for callers that keep no vertices: pose_instances, then grow_bounds.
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

// The GL objects of one model (programs and the atlas live in Renderer).
struct GpuModel {
  struct Prim {
    unsigned vao = 0, position_vbo = 0, normal_vbo = 0, static_vbo = 0, ebo = 0;
    unsigned emissive_uv_vbo = 0;  // the emissive texture's own UV set, when it has one
  };
  std::vector<Prim> prims;         // parallel to Meshes::primitives
  std::vector<unsigned> textures;  // parallel to Meshes::textures, 0 when unusable
};

struct Uniforms {
  int view_projection = -1, light = -1, texture = -1, point_size = -1;
  int base_color = -1, alpha_mode = -1, cutoff = -1, lit = -1, shade = -1;
};

// The program, multisampled targets of one tile each, and the atlas of columns x rows resolved
// tiles that read_atlas reads. Slot k of the atlas is drawn in target k % targets and stays there
// until resolve_tiles: resolving each tile before the next one is drawn would leave llvmpipe's
// rasterizer threads idle while this thread shades and bins the next tile.
struct Renderer {
  int tile_width = 0, tile_height = 0;
  int columns = 1, rows = 1;
  int samples = 4;
  unsigned program = 0;
  Uniforms u;
  MaterialUniforms mu;  // render/material.h
  std::vector<unsigned> msaa_fbos, msaa_colors;  // per target; colours are multisample textures
  unsigned msaa_depth = 0;                       // shared: no tile needs its depth after it is drawn
  unsigned resolve_fbo = 0, resolve_color = 0;
  Resolve resolve;
  unsigned line_vao = 0, line_vbo = 0;
  unsigned white_texture = 0;
};

// Compiles the program and makes the atlas. Returns "" or the GL problem.
std::string create_renderer(int tile_width, int tile_height, int columns, int rows, Renderer* out);
void destroy_renderer(Renderer& r);

std::string upload_model(const Meshes& meshes, GpuModel* out);
void destroy_model(GpuModel& g);

// Reads the first `rows` rows of tiles of the atlas into *out (columns * tile_width by
// rows * tile_height, top row first). Returns "" or a GL error.
std::string read_atlas(const Renderer& r, int rows, Image* out);

// The steps of a tile, public so that bench_render times the bare draw in the same GL state.
// begin_tile: the target of atlas slot `slot` cleared to the background (sRGB bytes as given,
// alpha 0..1), the shared state and the view's uniforms.
void begin_tile(const Renderer& r, const View& view, glm::vec4 background, int slot = 0);
// end_tile: flushes the tile to llvmpipe's rasterizer threads, without waiting.
void end_tile(const Renderer& r, int slot);
// Resolves slots first .. first + count - 1 (drawn since their targets were last resolved, at
// most `targets` of them) into the atlas, row by row, and flushes.
void resolve_tiles(const Renderer& r, int first, int count);
// Copies an instance's posed vertices into its primitive's buffers, in new storage each time, so
// GL never waits for an earlier tile that still draws from the old.
void upload_posed(const GpuModel::Prim& g, const PosedInstance& posed);
// One uploaded primitive with its material's state. `mirrored`: the world matrix flips winding;
// `line_shade` darkens points and lines (see DrawJob::run).
// `material`: drawn instead of the primitive's own (an animated one, render/animated.h) when given.
void draw_primitive(const Renderer& r, const Meshes& meshes, const GpuModel& gpu, int primitive, bool mirrored,
                    float line_shade, const Material* material = nullptr);

// One tile: cleared to the background, the grid, opaque and masked primitives, then blended ones
// back to front, then polylines, in the target of atlas slot `slot` (resolve_tiles puts it into
// the atlas). Nothing is read back here: read_atlas does that once for many tiles.
struct DrawJob {
  const Renderer* renderer = nullptr;
  const anim::Rig* rig = nullptr;
  const Meshes* meshes = nullptr;
  const GpuModel* gpu = nullptr;
  std::span<const Instance> instances;
  const anim::Pose* pose = nullptr;
  const Posed* posed = nullptr;  // the instances' vertices at `pose` (pose_instances)
  View view;
  glm::vec4 background{1.0f};  // sRGB, alpha 0..1
  Grid grid;
  std::span<const Polyline> polylines;
  int slot = 0;
  // The tile's animated materials and hidden nodes (render/animated.h Look); empty: the meshes'
  // own materials, every node drawn.
  std::span<const Material> materials;
  std::span<const char> hidden;

  std::string validate() const;
  std::string run() const;  // "" or a GL error
};

}  // namespace render
