#include "render/draw.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/context.h"
#include "render/gl.h"

namespace render {

namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;
layout(location = 4) in vec2 a_uv_emissive;
uniform mat4 u_view_projection;
uniform float u_point_size;
uniform vec3 u_uv_base[2], u_uv_emissive[2];  // rows of KHR_texture_transform's T * R * S
uniform int u_emissive_uv;                     // 1: the emissive texture's own set, 0: a_uv
out vec3 v_position;
out vec3 v_normal;
out vec4 v_uvs;  // xy the base colour texture's UV, zw the emissive texture's
out vec4 v_color;
void main() {
  v_position = a_position;
  v_normal = a_normal;
  vec3 uv = vec3(a_uv, 1.0);
  vec3 ue = vec3(u_emissive_uv != 0 ? a_uv_emissive : a_uv, 1.0);
  v_uvs = vec4(dot(u_uv_base[0], uv), dot(u_uv_base[1], uv), dot(u_uv_emissive[0], ue), dot(u_uv_emissive[1], ue));
  v_color = a_color;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  gl_PointSize = u_point_size;
}
)";

const char* kFragment = R"(#version 330 core
in vec3 v_position;
in vec3 v_normal;
in vec4 v_uvs;
in vec4 v_color;
uniform vec4 u_base_color;
uniform sampler2D u_texture;
uniform sampler2D u_emissive_texture;
uniform vec3 u_emissive;  // emissiveFactor * emissiveStrength
uniform float u_metallic;
uniform float u_roughness;
uniform int u_alpha_mode;   // 0 opaque, 1 mask, 2 blend
uniform float u_cutoff;
uniform int u_lit;
uniform float u_shade;  // unlit points and lines: darkened on a light background so they show
uniform vec3 u_light;
uniform vec4 u_eye;     // the eye (w 1), or the direction towards an orthographic viewer (w 0)
out vec4 o_color;
// sRGB transfer function (IEC 61966-2-1).
vec3 to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
// What the key light reflects per unit of n.l: diffuse (1 - metallic) * base plus normalized
// Blinn-Phong F0 (e + 8) / 8 (n.h)^e (Real-Time Rendering 3rd ed. 7.6, with the 1/pi of both terms
// in the light), e = 2 / alpha^2 - 2 with alpha = roughness^2 (Walter et al. 2007), so e = 0 and
// the lobe is flat at roughness 1. F0 = mix(0.04 (1 - roughness), base, metallic): a metal's F0
// is its base colour, so a rough metal reflects the key light as the Lambert shading did; a
// dielectric's 4 % grows from nothing at roughness 1 (its flat lobe would only grey dark colours,
// the ambient stands in for it) to 4 % when smooth. So rough materials look as they always did.
vec3 key_reflection(vec3 base, vec3 n) {
  if (u_roughness >= 1.0) return base;  // e = 0: (1 - metallic) base + metallic base
  vec3 v = normalize(u_eye.w > 0.5 ? u_eye.xyz - v_position : u_eye.xyz);
  float r = max(u_roughness, 0.2);  // sharper highlights are narrower than a pixel of a tile
  float a = r * r;
  float e = 2.0 / (a * a) - 2.0;
  float nh = max(dot(n, normalize(u_light + v)), 1e-4);
  vec3 f0 = mix(vec3(0.04 * (1.0 - u_roughness)), base, u_metallic);
  return (1.0 - u_metallic) * base + f0 * ((e + 8.0) / 8.0) * pow(nh, e);
}
void main() {
  vec4 c = u_base_color * v_color * texture(u_texture, v_uvs.xy);
  if (u_alpha_mode == 1 && c.a < u_cutoff) discard;
  vec3 rgb = c.rgb;
  if (u_lit != 0) {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;  // only double-sided back faces get here
    // Key light plus a sky/ground ambient (the stand-in for an environment, which metals reflect
    // too) so that unlit sides still read as shape; then what the surface emits.
    float key = max(dot(n, u_light), 0.0);
    float sky = 0.5 + 0.5 * n.y;
    rgb = c.rgb * (0.22 + 0.18 * sky) + 0.7 * key * key_reflection(c.rgb, n);
    if (u_emissive != vec3(0.0)) rgb += u_emissive * texture(u_emissive_texture, v_uvs.zw).rgb;
  }
  o_color = vec4(to_srgb(rgb * u_shade), u_alpha_mode == 2 ? c.a : 1.0);
}
)";

std::string gl_error(const char* where) {
  GLenum e = glGetError();
  if (e == GL_NO_ERROR) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "GL error 0x%04x in ", e);
  return buf + std::string(where);
}


// Blending for the grid, trails and BLEND materials: straight alpha, the destination's alpha kept
// as coverage.
void blend_over() {
  glEnable(GL_BLEND);
  glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
}

// sRGB transfer function inverted (IEC 61966-2-1): the shader encodes, so given sRGB colours are
// decoded first.
float srgb_to_linear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }

glm::vec4 linear_color(glm::vec4 srgb) {
  return glm::vec4(srgb_to_linear(srgb.r), srgb_to_linear(srgb.g), srgb_to_linear(srgb.b), srgb.a);
}

void push(std::vector<float>& v, glm::vec3 p, glm::vec4 c) { v.insert(v.end(), {p.x, p.y, p.z, c.r, c.g, c.b, c.a}); }

// Lines (grid, trails) unlit, in the colour of each vertex: 7 floats per vertex.
void draw_lines(const Renderer& r, const std::vector<float>& verts, GLenum mode) {
  if (verts.empty()) return;
  glUniform4f(r.u.base_color, 1, 1, 1, 1);
  glUniform1i(r.u.alpha_mode, 2);
  glUniform1i(r.u.lit, 0);
  glUniform1f(r.u.shade, 1.0f);
  glBindTexture(GL_TEXTURE_2D, r.white_texture);
  glBindVertexArray(r.line_vao);
  glBindBuffer(GL_ARRAY_BUFFER, r.line_vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(float)), verts.data(), GL_STREAM_DRAW);
  glDrawArrays(mode, 0, GLsizei(verts.size() / 7));
}

void draw_grid(const Renderer& r, const Grid& grid) {
  const glm::vec4 c = linear_color(grid.color);
  std::vector<float> v;
  const int half = std::max(1, int(std::ceil(grid.half_extent / grid.step)));
  const float e = half * grid.step;
  for (int i = -half; i <= half; ++i) {
    const float o = i * grid.step;
    push(v, {grid.center.x + o, grid.y, grid.center.y - e}, c);
    push(v, {grid.center.x + o, grid.y, grid.center.y + e}, c);
    push(v, {grid.center.x - e, grid.y, grid.center.y + o}, c);
    push(v, {grid.center.x + e, grid.y, grid.center.y + o}, c);
  }
  blend_over();
  draw_lines(r, v, GL_LINES);
  glDisable(GL_BLEND);
}

// Trails over everything, so that a path behind the model still shows, each with a small cross at
// the tile's time (point sizes are not portable in core profile).
void draw_trails(const Renderer& r, const glm::mat4& view, std::span<const Polyline> polylines) {
  glDisable(GL_DEPTH_TEST);
  blend_over();
  const glm::mat4 inv = glm::inverse(view);
  const glm::vec3 right(inv[0]), up(inv[1]);
  for (const Polyline& line : polylines) {
    const glm::vec4 c = linear_color(line.color);
    std::vector<float> v;
    for (const glm::vec3& p : line.points) push(v, p, c);
    draw_lines(r, v, GL_LINE_STRIP);
    if (line.marker < 0 || size_t(line.marker) >= line.points.size()) continue;
    const glm::vec3 at = line.points[line.marker];
    const float s = 0.02f * glm::length(glm::vec3(view * glm::vec4(at, 1.0f)));
    std::vector<float> x;
    push(x, at - right * s, c);
    push(x, at + right * s, c);
    push(x, at - up * s, c);
    push(x, at + up * s, c);
    draw_lines(r, x, GL_LINES);
  }
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
}

bool is_blended(const Meshes& meshes, const Primitive& p) {
  return p.material >= 0 && meshes.materials[p.material].alpha == AlphaMode::Blend;
}

// Opaque instances first in scene order, then blended ones far to near by the view depth of their
// rest bounds' centre (view z is negative in front). Returns indices into instances.
std::vector<size_t> draw_order(const Meshes& meshes, std::span<const Instance> instances, const anim::Pose& pose,
                               const glm::mat4& view) {
  struct Item {
    size_t index;
    float depth;
    bool blend;
  };
  std::vector<Item> items;
  items.reserve(instances.size());
  for (size_t k = 0; k < instances.size(); ++k) {
    const Primitive& p = meshes.primitives[instances[k].primitive];
    const glm::vec4 c = view * pose.world[instances[k].node] * glm::vec4(0.5f * (p.min + p.max), 1.0f);
    items.push_back({k, c.z, is_blended(meshes, p)});
  }
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.blend != b.blend) return !a.blend;
    return a.blend && a.depth < b.depth;
  });
  std::vector<size_t> order(items.size());
  for (size_t k = 0; k < items.size(); ++k) order[k] = items[k].index;
  return order;
}

// Multisampled colour targets kept before their resolve, all of them together at most this (and
// always one): 16 tiles of 256x256 at 4 samples.
constexpr size_t kTargetBytes = size_t(32) << 20;

// The tiles' multisampled targets, and the atlas every tile is resolved into. Tiles are drawn at
// the origin of their own target (not at their place in one big one) so that a pose gives the
// same pixels wherever its tile sits: an offset viewport moves vertices by float rounding.
std::string make_framebuffers(Renderer* r) {
  const int width = r->columns * r->tile_width, height = r->rows * r->tile_height;
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  r->samples = std::min(r->samples, int(max_samples));
  const size_t target = size_t(r->tile_width) * r->tile_height * std::max(r->samples, 1) * 4;
  const size_t targets = std::clamp<size_t>(kTargetBytes / target, 1, size_t(r->columns) * r->rows);

  glGenRenderbuffers(1, &r->msaa_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, r->msaa_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, r->samples, GL_DEPTH_COMPONENT24, r->tile_width, r->tile_height);
  r->msaa_fbos.assign(targets, 0);
  r->msaa_colors.assign(targets, 0);
  glGenFramebuffers(GLsizei(targets), r->msaa_fbos.data());
  glGenTextures(GLsizei(targets), r->msaa_colors.data());
  for (size_t t = 0; t < targets; ++t) {
    glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, r->msaa_colors[t]);
    glTexImage2DMultisample(GL_TEXTURE_2D_MULTISAMPLE, r->samples, GL_RGBA8, r->tile_width, r->tile_height, GL_TRUE);
    glBindFramebuffer(GL_FRAMEBUFFER, r->msaa_fbos[t]);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D_MULTISAMPLE, r->msaa_colors[t], 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->msaa_depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return "multisampled framebuffer incomplete";
  }
  glBindTexture(GL_TEXTURE_2D_MULTISAMPLE, 0);

  glGenFramebuffers(1, &r->resolve_fbo);
  glGenRenderbuffers(1, &r->resolve_color);
  glBindRenderbuffer(GL_RENDERBUFFER, r->resolve_color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, r->resolve_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->resolve_color);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return "resolve framebuffer incomplete";
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return "";
}

std::string make_program(Renderer* r) {
  if (std::string e = link_program(kVertex, kFragment, &r->program); !e.empty()) return e;
  auto at = [&](const char* name) { return glGetUniformLocation(r->program, name); };
  r->u = {at("u_view_projection"), at("u_light"), at("u_texture"), at("u_point_size"), at("u_base_color"),
          at("u_alpha_mode"),      at("u_cutoff"), at("u_lit"),    at("u_shade")};
  find_material_uniforms(r->program, &r->mu);
  return "";
}

}  // namespace

std::vector<Instance> scene_instances(const anim::Rig& rig, const Meshes& meshes) {
  std::vector<Instance> out;
  std::vector<int> stack(rig.roots.rbegin(), rig.roots.rend());
  std::vector<std::vector<int>> kids(rig.nodes.size());
  for (size_t i = 0; i < rig.nodes.size(); ++i)
    if (rig.nodes[i].parent >= 0) kids[rig.nodes[i].parent].push_back(int(i));
  std::vector<char> seen(rig.nodes.size(), 0);
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    if (n < 0 || size_t(n) >= rig.nodes.size() || seen[n]) continue;
    seen[n] = 1;
    const int mesh = rig.nodes[n].mesh;
    if (mesh >= 0 && size_t(mesh) < meshes.by_mesh.size())
      for (int p : meshes.by_mesh[mesh]) out.push_back({n, p});
    for (auto it = kids[n].rbegin(); it != kids[n].rend(); ++it) stack.push_back(*it);
  }
  return out;
}

void pose_instances(const anim::Rig& rig, const Meshes& meshes, std::span<const Instance> instances,
                    const anim::Pose& pose, Posed* out) {
  out->resize(instances.size());
  for (size_t k = 0; k < instances.size(); ++k) {
    const Instance& instance = instances[k];
    const Primitive& prim = meshes.primitives[instance.primitive];
    const anim::Rig::Node& node = rig.nodes[instance.node];
    PosedInstance& o = (*out)[k];
    o.positions.resize(size_t(prim.vertex_count) * 3);
    o.normals.resize(size_t(prim.vertex_count) * 3);
    DeformJob job;
    job.primitive = &prim;
    job.world = pose.world[instance.node];
    if (node.skin >= 0 && prim.influences > 0) job.joints = pose.joints[node.skin];
    job.weights = pose.weights[instance.node];
    job.positions = o.positions;
    job.normals = o.normals;
    job.run();  // sizes set just above, so validate() cannot fail
  }
}

void grow_bounds(const Posed& posed, glm::vec3* min, glm::vec3* max) {
  for (const PosedInstance& o : posed) {
    const std::vector<float>& pos = o.positions;
    for (size_t i = 0; i + 2 < pos.size(); i += 3) {
      const glm::vec3 p(pos[i], pos[i + 1], pos[i + 2]);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      *min = glm::min(*min, p);
      *max = glm::max(*max, p);
    }
  }
}

void grow_bounds(const anim::Rig& rig, const Meshes& meshes, std::span<const Instance> instances,
                 const anim::Pose& pose, glm::vec3* min, glm::vec3* max) {
  Posed posed;
  pose_instances(rig, meshes, instances, pose, &posed);
  grow_bounds(posed, min, max);
}

std::string create_renderer(int tile_width, int tile_height, int columns, int rows, Renderer* r) {
  r->tile_width = tile_width;
  r->tile_height = tile_height;
  r->columns = columns;
  r->rows = rows;
  if (std::string e = make_program(r); !e.empty()) return e;
  if (std::string e = make_framebuffers(r); !e.empty()) return e;
  if (std::string e = make_resolve(r->samples, &r->resolve); !e.empty()) return e;

  glGenVertexArrays(1, &r->line_vao);
  glGenBuffers(1, &r->line_vbo);
  glBindVertexArray(r->line_vao);
  glBindBuffer(GL_ARRAY_BUFFER, r->line_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 7 * sizeof(float), nullptr);
  glEnableVertexAttribArray(3);
  glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 7 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
  glBindVertexArray(0);

  // Untextured materials sample a 1x1 white texture, so the shader has no branch for it.
  const uint8_t white[4] = {255, 255, 255, 255};
  glGenTextures(1, &r->white_texture);
  glBindTexture(GL_TEXTURE_2D, r->white_texture);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return gl_error("create_renderer");
}

void destroy_renderer(Renderer& r) {
  glDeleteProgram(r.program);
  glDeleteFramebuffers(GLsizei(r.msaa_fbos.size()), r.msaa_fbos.data());
  glDeleteFramebuffers(1, &r.resolve_fbo);
  GLuint rbs[2] = {r.msaa_depth, r.resolve_color};
  glDeleteRenderbuffers(2, rbs);
  glDeleteTextures(GLsizei(r.msaa_colors.size()), r.msaa_colors.data());
  destroy_resolve(r.resolve);
  glDeleteVertexArrays(1, &r.line_vao);
  glDeleteBuffers(1, &r.line_vbo);
  glDeleteTextures(1, &r.white_texture);
  r = Renderer{};
}

std::string upload_model(const Meshes& meshes, GpuModel* out) {
  out->textures.assign(meshes.textures.size(), 0);
  for (size_t i = 0; i < meshes.textures.size(); ++i) {
    const Texture& t = meshes.textures[i];
    if (t.width <= 0) continue;
    GLuint tex = 0;
    glGenTextures(1, &tex);
    glBindTexture(GL_TEXTURE_2D, tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // glTF UV (0, 0) is the image's first (top) row, which is also GL's t = 0 row when uploaded as is.
    glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, t.width, t.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, t.rgba.data());
    glGenerateMipmap(GL_TEXTURE_2D);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, t.nearest ? GL_NEAREST : GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, t.wrap_s);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, t.wrap_t);
    out->textures[i] = tex;
  }
  out->prims.resize(meshes.primitives.size());
  std::vector<float> statics;
  for (size_t i = 0; i < meshes.primitives.size(); ++i) {
    const Primitive& p = meshes.primitives[i];
    GpuModel::Prim& g = out->prims[i];
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    GLuint bufs[4];
    glGenBuffers(4, bufs);
    g.position_vbo = bufs[0];
    g.normal_vbo = bufs[1];
    g.static_vbo = bufs[2];
    g.ebo = bufs[3];
    // Positions and normals change every tile (deformed on the CPU, upload_posed); UVs and colours never do.
    glBindBuffer(GL_ARRAY_BUFFER, g.position_vbo);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, g.normal_vbo);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
    statics.assign(size_t(p.vertex_count) * 6, 0.0f);
    for (int v = 0; v < p.vertex_count; ++v) {
      float* s = statics.data() + size_t(v) * 6;
      if (!p.uv.empty()) std::copy_n(p.uv.data() + size_t(v) * 2, 2, s);
      if (!p.colors.empty()) std::copy_n(p.colors.data() + size_t(v) * 4, 4, s + 2);
      else std::fill(s + 2, s + 6, 1.0f);
    }
    glBindBuffer(GL_ARRAY_BUFFER, g.static_vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(statics.size() * sizeof(float)), statics.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(2 * sizeof(float)));
    upload_emissive_uv(p, &g.emissive_uv_vbo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(p.indices.size() * sizeof(uint32_t)), p.indices.data(),
                 GL_STATIC_DRAW);
    glBindVertexArray(0);
  }
  return gl_error("upload_model");
}

void destroy_model(GpuModel& g) {
  for (auto& p : g.prims) {
    glDeleteVertexArrays(1, &p.vao);
    GLuint bufs[5] = {p.position_vbo, p.normal_vbo, p.static_vbo, p.ebo, p.emissive_uv_vbo};
    glDeleteBuffers(5, bufs);
  }
  for (GLuint t : g.textures)
    if (t) glDeleteTextures(1, &t);
  g = GpuModel{};
}

std::string read_atlas(const Renderer& r, int rows, Image* out) {
  // GL's rows run bottom-up: the atlas's first row of tiles is at the top of the framebuffer.
  const int width = r.columns * r.tile_width, height = rows * r.tile_height, top = r.rows * r.tile_height;
  glBindFramebuffer(GL_READ_FRAMEBUFFER, r.resolve_fbo);
  out->width = width;
  out->height = height;
  out->rgba.resize(size_t(width) * height * 4);
  read_pixels(0, top - height, width, height, out->rgba.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return gl_error("read_atlas");
}

void begin_tile(const Renderer& r, const View& view, glm::vec4 background, int slot) {
  glBindFramebuffer(GL_FRAMEBUFFER, r.msaa_fbos[size_t(slot) % r.msaa_fbos.size()]);
  glViewport(0, 0, r.tile_width, r.tile_height);
  // Background in sRGB bytes as given: the clear bypasses the shader's encoding.
  glClearColor(background.r, background.g, background.b, background.a);
  glClearDepth(1.0);
  glDepthMask(GL_TRUE);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  // The same for every tile (GL skips what is already set).
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_MULTISAMPLE);
  glEnable(GL_PROGRAM_POINT_SIZE);
  glUseProgram(r.program);
  glUniform1i(r.u.texture, 0);
  glActiveTexture(GL_TEXTURE0);
  // Points a few pixels wide, growing with the tile.
  glUniform1f(r.u.point_size, std::max(3.0f, float(r.tile_height) / 96.0f));
  const glm::mat4 vp = view.projection * view.view;
  glUniformMatrix4fv(r.u.view_projection, 1, GL_FALSE, &vp[0][0]);
  glUniform3fv(r.u.light, 1, &view.light[0]);
  set_view_uniforms(r, view);
}

void end_tile(const Renderer&, int) {
  // llvmpipe rasterizes what is flushed on its own threads while this one prepares the next tile.
  glFlush();
}

void resolve_tiles(const Renderer& r, int first, int count) {
  for (int slot = first; slot < first + count; ++slot) {
    const int x = slot % r.columns * r.tile_width, y = (r.rows - 1 - slot / r.columns) * r.tile_height;
    resolve_tile(r.resolve, r.msaa_colors[size_t(slot) % r.msaa_colors.size()], r.resolve_fbo, x, y, r.tile_width,
                 r.tile_height);
  }
  glFlush();
}

void upload_posed(const GpuModel::Prim& g, const PosedInstance& posed) {
  glBindBuffer(GL_ARRAY_BUFFER, g.position_vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(posed.positions.size() * sizeof(float)), posed.positions.data(),
               GL_STREAM_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, g.normal_vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(posed.normals.size() * sizeof(float)), posed.normals.data(), GL_STREAM_DRAW);
}

void draw_primitive(const Renderer& r, const Meshes& meshes, const GpuModel& gpu, int primitive, bool mirrored,
                    float line_shade, const Material* material) {
  static const Material kDefault{};
  const Primitive& p = meshes.primitives[primitive];
  const Material& m = material ? *material : p.material >= 0 ? meshes.materials[p.material] : kDefault;
  glBindVertexArray(gpu.prims[primitive].vao);
  glUniform4fv(r.u.base_color, 1, &m.base_color[0]);
  glUniform1i(r.u.alpha_mode, int(m.alpha));
  glUniform1f(r.u.cutoff, m.cutoff);
  glUniform1i(r.u.lit, m.unlit || p.topology != Topology::Triangles ? 0 : 1);
  glUniform1f(r.u.shade, p.topology == Topology::Triangles ? 1.0f : line_shade);
  set_material(r, gpu, p, m);
  const bool textured = !p.uv.empty() && m.texture >= 0 && size_t(m.texture) < gpu.textures.size() && gpu.textures[m.texture];
  glBindTexture(GL_TEXTURE_2D, textured ? gpu.textures[m.texture] : r.white_texture);
  glFrontFace(mirrored ? GL_CW : GL_CCW);
  if (m.double_sided) glDisable(GL_CULL_FACE);
  else {
    glEnable(GL_CULL_FACE);
    glCullFace(GL_BACK);
  }
  if (m.alpha == AlphaMode::Blend) {
    blend_over();
    glDepthMask(GL_FALSE);
  } else {
    glDisable(GL_BLEND);
    glDepthMask(GL_TRUE);
  }
  const GLenum mode = p.topology == Topology::Triangles ? GL_TRIANGLES : p.topology == Topology::Lines ? GL_LINES : GL_POINTS;
  glDrawElements(mode, GLsizei(p.indices.size()), GL_UNSIGNED_INT, nullptr);
}

std::string DrawJob::validate() const {
  if (!renderer || !rig || !meshes || !gpu || !pose || !posed) return "draw job incomplete";
  if (slot < 0 || slot >= renderer->columns * renderer->rows) return "tile outside the atlas";
  if (gpu->prims.size() != meshes->primitives.size()) return "model not uploaded";
  if (pose->world.size() != rig->nodes.size()) return "pose does not match the rig";
  if (posed->size() != instances.size()) return "posed vertices do not match the instances";
  if (!materials.empty() && materials.size() != meshes->materials.size()) return "tile materials do not match the model";
  if (!hidden.empty() && hidden.size() != rig->nodes.size()) return "tile visibility does not match the rig";
  for (size_t k = 0; k < instances.size(); ++k) {
    const Instance& i = instances[k];
    if (i.node < 0 || size_t(i.node) >= rig->nodes.size() || i.primitive < 0 ||
        size_t(i.primitive) >= meshes->primitives.size())
      return "instance out of range";
    const size_t n = size_t(meshes->primitives[i.primitive].vertex_count) * 3;
    if ((*posed)[k].positions.size() != n || (*posed)[k].normals.size() != n) return "posed vertices do not match the instances";
  }
  return "";
}

std::string DrawJob::run() const {
  const Renderer& r = *renderer;
  begin_tile(r, view, background, slot);
  if (grid.on) draw_grid(r, grid);
  // Points and lines have no surface to light: a default white material would vanish on the
  // default white background, so they are drawn darker there.
  const float luma = 0.2126f * background.r + 0.7152f * background.g + 0.0722f * background.b;
  const float line_shade = luma > 0.5f ? 0.2f : 1.0f;
  for (size_t k : draw_order(*meshes, instances, *pose, view.view)) {
    const Instance& inst = instances[k];
    if (!hidden.empty() && hidden[inst.node]) continue;  // KHR_node_visibility
    // A mirroring world matrix flips the winding (glTF 3.7.4); skinned meshes keep CCW.
    const bool skinned = rig->nodes[inst.node].skin >= 0 && meshes->primitives[inst.primitive].influences > 0;
    const bool mirrored = !skinned && glm::determinant(glm::mat3(pose->world[inst.node])) < 0;
    upload_posed(gpu->prims[inst.primitive], (*posed)[k]);
    const int mat = meshes->primitives[inst.primitive].material;
    draw_primitive(r, *meshes, *gpu, inst.primitive, mirrored, line_shade,
                   mat >= 0 && !materials.empty() ? &materials[mat] : nullptr);
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glFrontFace(GL_CCW);
  if (!polylines.empty()) draw_trails(r, view.view, polylines);
  glBindVertexArray(0);
  end_tile(r, slot);
  return gl_error("draw");
}

}  // namespace render
