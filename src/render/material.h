#pragma once
// The material half of a draw beyond base colour and alpha: emissive (factor, strength, texture),
// metallic/roughness for the key light's highlight, KHR_texture_transform applied per tile when
// animated, and the viewer the highlight is seen from. draw.cpp's shader reads these uniforms.
#include <glm/glm.hpp>

#include "render/mesh.h"

namespace render {

struct Renderer;
struct GpuModel;
struct View;

struct MaterialUniforms {
  int emissive = -1, emissive_texture = -1, emissive_uv = -1, metallic = -1, roughness = -1;
  int uv_base = -1, uv_emissive = -1, eye = -1;
};

void find_material_uniforms(unsigned program, MaterialUniforms* out);

// The rows of the 2x3 matrix that takes UVs baked through `baked` to UVs through `now`:
// M(now) * M(baked)^-1 with M = T * R * S (KHR_texture_transform). Exactly the identity when the
// two are equal (every static file) or when `baked` cannot be inverted (a zero scale: the UVs
// hold nothing to move).
struct UvRows {
  glm::vec3 u{1, 0, 0}, v{0, 1, 0};
};
UvRows uv_rows(const UvTransform& now, const UvTransform& baked);

// Emissive, metallic, roughness and the texture transforms of one primitive's draw; the emissive
// texture (or white) on texture unit 1. Leaves unit 0 active.
void set_material(const Renderer& r, const GpuModel& gpu, const Primitive& p, const Material& m);

// Per tile: where the highlight is seen from (the eye, or the direction towards an orthographic
// viewer) and the emissive sampler's unit.
void set_view_uniforms(const Renderer& r, const View& view);

// The emissive texture's own UV set (Primitive::EmissiveUv::Own) as attribute 4 of the bound
// vertex array; *vbo stays 0 otherwise.
void upload_emissive_uv(const Primitive& p, unsigned* vbo);

}  // namespace render
