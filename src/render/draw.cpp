#include "render/draw.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "render/gl.h"

#include "render/context.h"

namespace render {

namespace {

const char* kVertex = R"(#version 330 core
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec2 a_uv;
layout(location = 3) in vec4 a_color;
uniform mat4 u_view_projection;
uniform float u_point_size;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_normal = a_normal;
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  gl_PointSize = u_point_size;
}
)";

const char* kFragment = R"(#version 330 core
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
uniform vec4 u_base_color;
uniform sampler2D u_texture;
uniform int u_alpha_mode;   // 0 opaque, 1 mask, 2 blend
uniform float u_cutoff;
uniform int u_lit;
uniform float u_shade;  // unlit points and lines: darkened on a light background so they show
uniform vec3 u_light;
out vec4 o_color;
// sRGB transfer function (IEC 61966-2-1).
vec3 to_srgb(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, c));
}
void main() {
  vec4 c = u_base_color * v_color * texture(u_texture, v_uv);
  if (u_alpha_mode == 1 && c.a < u_cutoff) discard;
  vec3 rgb = c.rgb;
  if (u_lit != 0) {
    vec3 n = normalize(v_normal);
    if (!gl_FrontFacing) n = -n;  // only double-sided back faces get here
    // Lambert key light plus a sky/ground ambient so that unlit sides still read as shape.
    float key = max(dot(n, u_light), 0.0);
    float sky = 0.5 + 0.5 * n.y;
    rgb *= 0.22 + 0.18 * sky + 0.7 * key;
  }
  o_color = vec4(to_srgb(rgb * u_shade), u_alpha_mode == 2 ? c.a : 1.0);
}
)";

std::string compile(GLenum kind, const char* source, GLuint* out) {
  GLuint s = glCreateShader(kind);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    return std::string("shader compile failed: ") + log;
  }
  *out = s;
  return "";
}

std::string gl_error(const char* where) {
  GLenum e = glGetError();
  if (e == GL_NO_ERROR) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "GL error 0x%04x in ", e);
  return buf + std::string(where);
}

GLint uniform(GLuint program, const char* name) { return glGetUniformLocation(program, name); }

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

void deform_instance(const anim::Rig& rig, const Meshes& meshes, const anim::Pose& pose, const Instance& instance,
                     std::vector<float>* positions, std::vector<float>* normals) {
  const Primitive& prim = meshes.primitives[instance.primitive];
  const anim::Rig::Node& node = rig.nodes[instance.node];
  positions->resize(size_t(prim.vertex_count) * 3);
  normals->resize(size_t(prim.vertex_count) * 3);
  DeformJob job;
  job.primitive = &prim;
  job.world = pose.world[instance.node];
  if (node.skin >= 0 && prim.influences > 0) job.joints = pose.joints[node.skin];
  job.weights = pose.weights[instance.node];
  job.positions = *positions;
  job.normals = *normals;
  job.run();  // sizes set just above, so validate() cannot fail
}

void grow_bounds(const anim::Rig& rig, const Meshes& meshes, std::span<const Instance> instances,
                 const anim::Pose& pose, glm::vec3* min, glm::vec3* max) {
  std::vector<float> pos, nrm;
  for (const Instance& inst : instances) {
    deform_instance(rig, meshes, pose, inst, &pos, &nrm);
    for (size_t i = 0; i + 2 < pos.size(); i += 3) {
      const glm::vec3 p(pos[i], pos[i + 1], pos[i + 2]);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      *min = glm::min(*min, p);
      *max = glm::max(*max, p);
    }
  }
}

std::string create_renderer(int width, int height, Renderer* r) {
  r->width = width;
  r->height = height;
  GLuint vs = 0, fs = 0;
  if (std::string e = compile(GL_VERTEX_SHADER, kVertex, &vs); !e.empty()) return e;
  if (std::string e = compile(GL_FRAGMENT_SHADER, kFragment, &fs); !e.empty()) return e;
  r->program = glCreateProgram();
  glAttachShader(r->program, vs);
  glAttachShader(r->program, fs);
  glLinkProgram(r->program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(r->program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048] = {};
    glGetProgramInfoLog(r->program, sizeof log, nullptr, log);
    return std::string("shader link failed: ") + log;
  }

  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  r->samples = std::min(r->samples, int(max_samples));

  glGenFramebuffers(1, &r->msaa_fbo);
  glGenRenderbuffers(1, &r->msaa_color);
  glGenRenderbuffers(1, &r->msaa_depth);
  glBindRenderbuffer(GL_RENDERBUFFER, r->msaa_color);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, r->samples, GL_RGBA8, width, height);
  glBindRenderbuffer(GL_RENDERBUFFER, r->msaa_depth);
  glRenderbufferStorageMultisample(GL_RENDERBUFFER, r->samples, GL_DEPTH_COMPONENT24, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, r->msaa_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->msaa_color);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, r->msaa_depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return "multisampled framebuffer incomplete";

  glGenFramebuffers(1, &r->resolve_fbo);
  glGenRenderbuffers(1, &r->resolve_color);
  glBindRenderbuffer(GL_RENDERBUFFER, r->resolve_color);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glBindFramebuffer(GL_FRAMEBUFFER, r->resolve_fbo);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, r->resolve_color);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) return "resolve framebuffer incomplete";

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
  glDeleteFramebuffers(1, &r.msaa_fbo);
  glDeleteFramebuffers(1, &r.resolve_fbo);
  GLuint rbs[3] = {r.msaa_color, r.msaa_depth, r.resolve_color};
  glDeleteRenderbuffers(3, rbs);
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
    GLuint bufs[3];
    glGenBuffers(3, bufs);
    g.dynamic_vbo = bufs[0];
    g.static_vbo = bufs[1];
    g.ebo = bufs[2];
    // Positions and normals change every tile (deformed on the CPU); UVs and colours never do.
    glBindBuffer(GL_ARRAY_BUFFER, g.dynamic_vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(p.vertex_count) * 6 * sizeof(float), nullptr, GL_STREAM_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), reinterpret_cast<void*>(3 * sizeof(float)));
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
    GLuint bufs[3] = {p.dynamic_vbo, p.static_vbo, p.ebo};
    glDeleteBuffers(3, bufs);
  }
  for (GLuint t : g.textures)
    if (t) glDeleteTextures(1, &t);
  g = GpuModel{};
}

std::string DrawJob::validate() const {
  if (!renderer || !rig || !meshes || !gpu || !pose) return "draw job incomplete";
  if (rgba.size() != size_t(renderer->width) * renderer->height * 4) return "output is not width * height * 4 bytes";
  if (gpu->prims.size() != meshes->primitives.size()) return "model not uploaded";
  if (pose->world.size() != rig->nodes.size()) return "pose does not match the rig";
  for (const Instance& i : instances)
    if (i.node < 0 || size_t(i.node) >= rig->nodes.size() || i.primitive < 0 ||
        size_t(i.primitive) >= meshes->primitives.size())
      return "instance out of range";
  return "";
}

std::string DrawJob::run() const {
  Renderer& r = *renderer;
  glBindFramebuffer(GL_FRAMEBUFFER, r.msaa_fbo);
  glViewport(0, 0, r.width, r.height);
  // Background in sRGB bytes as given: the clear bypasses the shader's encoding.
  glClearColor(background.r, background.g, background.b, background.a);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glEnable(GL_MULTISAMPLE);
  glUseProgram(r.program);
  const glm::mat4 vp = view.projection * view.view;
  glUniformMatrix4fv(uniform(r.program, "u_view_projection"), 1, GL_FALSE, &vp[0][0]);
  glUniform3fv(uniform(r.program, "u_light"), 1, &view.light[0]);
  glUniform1i(uniform(r.program, "u_texture"), 0);
  const GLint u_base = uniform(r.program, "u_base_color"), u_alpha = uniform(r.program, "u_alpha_mode"),
              u_cutoff = uniform(r.program, "u_cutoff"), u_lit = uniform(r.program, "u_lit"),
              u_shade = uniform(r.program, "u_shade");
  // Points and lines have no surface to light: a default white material would vanish on the
  // default white background, so they are drawn darker there, and points a few pixels wide.
  const float luma = 0.2126f * background.r + 0.7152f * background.g + 0.0722f * background.b;
  const float line_shade = luma > 0.5f ? 0.2f : 1.0f;
  glEnable(GL_PROGRAM_POINT_SIZE);
  glUniform1f(uniform(r.program, "u_point_size"), std::max(3.0f, float(r.height) / 96.0f));
  glUniform1f(u_shade, 1.0f);
  glActiveTexture(GL_TEXTURE0);

  // Lines: grid and trails, unlit, in the colour of each vertex.
  auto draw_lines = [&](const std::vector<float>& verts, GLenum mode) {
    if (verts.empty()) return;
    glUniform4f(u_base, 1, 1, 1, 1);
    glUniform1i(u_alpha, 2);
    glUniform1i(u_lit, 0);
    glUniform1f(u_shade, 1.0f);
    glBindTexture(GL_TEXTURE_2D, r.white_texture);
    glBindVertexArray(r.line_vao);
    glBindBuffer(GL_ARRAY_BUFFER, r.line_vbo);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(float)), verts.data(), GL_STREAM_DRAW);
    glDrawArrays(mode, 0, GLsizei(verts.size() / 7));
  };
  auto push = [](std::vector<float>& v, glm::vec3 p, glm::vec4 c) {
    v.insert(v.end(), {p.x, p.y, p.z, c.r, c.g, c.b, c.a});
  };

  glDisable(GL_BLEND);
  if (grid.on) {
    // Grid colour is already sRGB; the shader encodes, so decode it first (sRGB -> linear).
    auto lin = [](float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); };
    const glm::vec4 c(lin(grid.color.r), lin(grid.color.g), lin(grid.color.b), grid.color.a);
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
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    draw_lines(v, GL_LINES);
    glDisable(GL_BLEND);
  }

  // Deform every instance first: blended ones are sorted by depth before drawing.
  struct Item {
    Instance inst;
    float depth;
    bool blend;
  };
  std::vector<Item> items;
  items.reserve(instances.size());
  for (const Instance& inst : instances) {
    const Primitive& p = meshes->primitives[inst.primitive];
    const bool blend = p.material >= 0 && meshes->materials[p.material].alpha == AlphaMode::Blend;
    const glm::vec4 c = view.view * pose->world[inst.node] * glm::vec4(0.5f * (p.min + p.max), 1.0f);
    items.push_back({inst, c.z, blend});
  }
  // Opaque first in scene order, then blended far to near (view z is negative in front).
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) {
    if (a.blend != b.blend) return !a.blend;
    return a.blend && a.depth < b.depth;
  });

  static const Material kDefault{};
  for (const Item& item : items) {
    const Primitive& p = meshes->primitives[item.inst.primitive];
    const GpuModel::Prim& g = gpu->prims[item.inst.primitive];
    const Material& m = p.material >= 0 ? meshes->materials[p.material] : kDefault;
    deform_instance(*rig, *meshes, *pose, item.inst, &r.scratch_positions, &r.scratch_normals);
    r.scratch_interleaved.resize(size_t(p.vertex_count) * 6);
    for (int v = 0; v < p.vertex_count; ++v) {
      std::copy_n(r.scratch_positions.data() + size_t(v) * 3, 3, r.scratch_interleaved.data() + size_t(v) * 6);
      std::copy_n(r.scratch_normals.data() + size_t(v) * 3, 3, r.scratch_interleaved.data() + size_t(v) * 6 + 3);
    }
    glBindVertexArray(g.vao);
    glBindBuffer(GL_ARRAY_BUFFER, g.dynamic_vbo);
    glBufferSubData(GL_ARRAY_BUFFER, 0, GLsizeiptr(r.scratch_interleaved.size() * sizeof(float)),
                    r.scratch_interleaved.data());

    glUniform4fv(u_base, 1, &m.base_color[0]);
    glUniform1i(u_alpha, int(m.alpha));
    glUniform1f(u_cutoff, m.cutoff);
    glUniform1i(u_lit, m.unlit || p.topology != Topology::Triangles ? 0 : 1);
    glUniform1f(u_shade, p.topology == Topology::Triangles ? 1.0f : line_shade);
    const GLuint tex = m.texture >= 0 && size_t(m.texture) < gpu->textures.size() && gpu->textures[m.texture]
                           ? gpu->textures[m.texture]
                           : r.white_texture;
    glBindTexture(GL_TEXTURE_2D, p.uv.empty() ? r.white_texture : tex);

    // A mirroring world matrix flips the winding (glTF 3.7.4); skinned meshes keep CCW.
    const anim::Rig::Node& node = rig->nodes[item.inst.node];
    const bool skinned = node.skin >= 0 && p.influences > 0;
    glFrontFace(!skinned && glm::determinant(glm::mat3(pose->world[item.inst.node])) < 0 ? GL_CW : GL_CCW);
    if (m.double_sided) glDisable(GL_CULL_FACE);
    else {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
    }
    if (item.blend) {
      glEnable(GL_BLEND);
      glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
    } else {
      glDisable(GL_BLEND);
      glDepthMask(GL_TRUE);
    }
    const GLenum mode = p.topology == Topology::Triangles ? GL_TRIANGLES
                        : p.topology == Topology::Lines   ? GL_LINES
                                                          : GL_POINTS;
    glDrawElements(mode, GLsizei(p.indices.size()), GL_UNSIGNED_INT, nullptr);
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_CULL_FACE);
  glFrontFace(GL_CCW);

  // Trails over everything, so that a path behind the model still shows.
  if (!polylines.empty()) {
    glDisable(GL_DEPTH_TEST);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    auto lin = [](float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); };
    for (const Polyline& line : polylines) {
      const glm::vec4 c(lin(line.color.r), lin(line.color.g), lin(line.color.b), line.color.a);
      std::vector<float> v;
      for (const glm::vec3& p : line.points) push(v, p, c);
      draw_lines(v, GL_LINE_STRIP);
      if (line.marker >= 0 && size_t(line.marker) < line.points.size()) {
        // A small cross at the tile's time; point sizes are not portable in core profile.
        const glm::vec3 at = line.points[line.marker];
        const glm::mat4 inv = glm::inverse(view.view);
        const float dist = glm::length(glm::vec3(view.view * glm::vec4(at, 1.0f)));
        const float s = 0.02f * dist;
        const glm::vec3 right(inv[0]), up(inv[1]);
        std::vector<float> x;
        push(x, at - right * s, c);
        push(x, at + right * s, c);
        push(x, at - up * s, c);
        push(x, at + up * s, c);
        draw_lines(x, GL_LINES);
      }
    }
    glEnable(GL_DEPTH_TEST);
  }
  glDisable(GL_BLEND);
  glBindVertexArray(0);

  glBindFramebuffer(GL_READ_FRAMEBUFFER, r.msaa_fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, r.resolve_fbo);
  glBlitFramebuffer(0, 0, r.width, r.height, 0, 0, r.width, r.height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, r.resolve_fbo);
  read_pixels(0, 0, r.width, r.height, rgba.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  return gl_error("draw");
}

}  // namespace render
