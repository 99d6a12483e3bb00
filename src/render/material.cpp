#include "render/material.h"

#include <algorithm>
#include <cmath>

#include "render/draw.h"
#include "render/gl.h"

namespace render {

void find_material_uniforms(unsigned program, MaterialUniforms* out) {
  auto at = [&](const char* name) { return glGetUniformLocation(program, name); };
  out->emissive = at("u_emissive");
  out->emissive_texture = at("u_emissive_texture");
  out->emissive_uv = at("u_emissive_uv");
  out->metallic = at("u_metallic");
  out->roughness = at("u_roughness");
  out->uv_base = at("u_uv_base");
  out->uv_emissive = at("u_uv_emissive");
  out->eye = at("u_eye");
}

namespace {

// KHR_texture_transform: T * R * S with R = [cos sin; -sin cos], as mesh.cpp bakes static ones.
glm::mat3 uv_matrix(const UvTransform& t) {
  const float c = std::cos(t.rotation), s = std::sin(t.rotation);
  // glm is column-major: mat3(column 0, column 1, column 2).
  return glm::mat3(glm::vec3(c * t.scale.x, -s * t.scale.x, 0), glm::vec3(s * t.scale.y, c * t.scale.y, 0),
                   glm::vec3(t.offset.x, t.offset.y, 1));
}

}  // namespace

UvRows uv_rows(const UvTransform& now, const UvTransform& baked) {
  if (now == baked) return {};
  const glm::mat3 b = uv_matrix(baked);
  if (glm::determinant(b) == 0.0f) return {};
  const glm::mat3 m = uv_matrix(now) * glm::inverse(b);
  return {glm::vec3(m[0][0], m[1][0], m[2][0]), glm::vec3(m[0][1], m[1][1], m[2][1])};
}

namespace {

void set_rows(int location, const UvRows& r) {
  const float rows[6] = {r.u.x, r.u.y, r.u.z, r.v.x, r.v.y, r.v.z};
  glUniform3fv(location, 2, rows);
}

bool usable(const GpuModel& gpu, int texture) {
  return texture >= 0 && size_t(texture) < gpu.textures.size() && gpu.textures[texture];
}

}  // namespace

void set_material(const Renderer& r, const GpuModel& gpu, const Primitive& p, const Material& m) {
  const MaterialUniforms& u = r.mu;
  // KHR_materials_emissive_strength multiplies emissiveFactor (glTF: emissive = factor * texture).
  const glm::vec3 emissive = m.emissive * m.emissive_strength;
  glUniform3fv(u.emissive, 1, &emissive[0]);
  // Clamped as the schema bounds them, so a file out of range cannot make the diffuse negative.
  glUniform1f(u.metallic, std::clamp(m.metallic, 0.0f, 1.0f));
  glUniform1f(u.roughness, std::clamp(m.roughness, 0.0f, 1.0f));
  set_rows(u.uv_base, uv_rows(m.texture_transform, m.texture_baked));
  set_rows(u.uv_emissive, uv_rows(m.emissive_transform, m.emissive_baked));
  glUniform1i(u.emissive_uv, p.emissive_uv_source == Primitive::EmissiveUv::Own ? 1 : 0);
  const bool textured = p.emissive_uv_source != Primitive::EmissiveUv::None && usable(gpu, m.emissive_texture);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, textured ? gpu.textures[m.emissive_texture] : r.white_texture);
  glActiveTexture(GL_TEXTURE0);
}

void set_view_uniforms(const Renderer& r, const View& view) {
  const glm::mat4 inv = glm::inverse(view.view);
  // A perspective projection puts -z into w (row 3 of column 2); an orthographic one does not.
  const bool orthographic = view.projection[2][3] == 0.0f;
  const glm::vec4 eye = orthographic ? glm::vec4(glm::normalize(glm::vec3(inv[2])), 0.0f) : glm::vec4(glm::vec3(inv[3]), 1.0f);
  glUniform4fv(r.mu.eye, 1, &eye[0]);
  glUniform1i(r.mu.emissive_texture, 1);
}

void upload_emissive_uv(const Primitive& p, unsigned* vbo) {
  *vbo = 0;
  if (p.emissive_uv_source != Primitive::EmissiveUv::Own) return;
  GLuint b = 0;
  glGenBuffers(1, &b);
  glBindBuffer(GL_ARRAY_BUFFER, b);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(p.emissive_uv.size() * sizeof(float)), p.emissive_uv.data(), GL_STATIC_DRAW);
  glEnableVertexAttribArray(4);
  glVertexAttribPointer(4, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
  *vbo = b;
}

}  // namespace render
