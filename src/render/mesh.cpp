#include "render/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <tiny_gltf.h>

#include "io/error.h"

namespace render {

namespace {

std::string accessor_place(int a) { return "accessors[" + std::to_string(a) + "]"; }

// One component as float: normalized integers by the KHR_mesh_quantization / glTF formulas
// (e.g. max(c / 32767, -1) for signed shorts), plain integers as their value.
float component(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t v; std::memcpy(&v, p, 1); return normalized ? std::max(v / 127.0f, -1.0f) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: { uint8_t v = *p; return normalized ? v / 255.0f : v; }
    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t v; std::memcpy(&v, p, 2); return normalized ? std::max(v / 32767.0f, -1.0f) : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t v; std::memcpy(&v, p, 2); return normalized ? v / 65535.0f : v; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t v; std::memcpy(&v, p, 4); return normalized ? float(v / 4294967295.0) : float(v); }
    default: return 0.0f;
  }
}

// Reads count elements of `components` values each from a buffer view (or zeros without one),
// every byte range checked against the view and the buffer first.
void read_view(const tinygltf::Model& m, const std::string& file, const std::string& place, int view,
               size_t offset, int type, bool normalized, size_t count, int components, size_t stride,
               float* out) {
  const int size = tinygltf::GetComponentSizeInBytes(uint32_t(type));
  if (size <= 0) io::fail(file, place, "unknown componentType " + std::to_string(type));
  const size_t elem = size_t(size) * components;
  if (view < 0) {
    std::fill(out, out + count * components, 0.0f);
    return;
  }
  if (size_t(view) >= m.bufferViews.size()) io::fail(file, place, "bufferView " + std::to_string(view) + " does not exist");
  const tinygltf::BufferView& bv = m.bufferViews[view];
  if (stride == 0) stride = bv.byteStride ? bv.byteStride : elem;
  if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size()) io::fail(file, place, "buffer does not exist");
  const std::vector<unsigned char>& data = m.buffers[bv.buffer].data;
  if (bv.byteOffset + bv.byteLength > data.size()) io::fail(file, place, "bufferView runs past its buffer");
  if (count && offset + (count - 1) * stride + elem > bv.byteLength)
    io::fail(file, place, "data runs past its bufferView");
  const uint8_t* base = data.data() + bv.byteOffset + offset;
  for (size_t i = 0; i < count; ++i)
    for (int c = 0; c < components; ++c) out[i * components + c] = component(base + i * stride + c * size, type, normalized);
}

std::vector<float> read_floats(const tinygltf::Model& m, const std::string& file, int a, int* components_out) {
  const std::string place = accessor_place(a);
  if (a < 0 || size_t(a) >= m.accessors.size()) io::fail(file, place, "does not exist");
  const tinygltf::Accessor& acc = m.accessors[a];
  const int comps = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
  if (comps <= 0) io::fail(file, place, "unknown type");
  *components_out = comps;
  std::vector<float> out(acc.count * comps);
  // Matrices of byte/short components pad columns to 4 bytes; no mesh attribute uses them.
  read_view(m, file, place, acc.bufferView, acc.byteOffset, acc.componentType, acc.normalized, acc.count, comps, 0,
            out.data());
  if (acc.sparse.isSparse && acc.sparse.count > 0) {
    const size_t n = size_t(acc.sparse.count);
    std::vector<float> idx(n), val(n * comps);
    read_view(m, file, place + ".sparse.indices", acc.sparse.indices.bufferView, acc.sparse.indices.byteOffset,
              acc.sparse.indices.componentType, false, n, 1, 0, idx.data());
    read_view(m, file, place + ".sparse.values", acc.sparse.values.bufferView, acc.sparse.values.byteOffset,
              acc.componentType, acc.normalized, n, comps, 0, val.data());
    for (size_t i = 0; i < n; ++i) {
      if (!(idx[i] >= 0 && idx[i] < float(acc.count))) io::fail(file, place + ".sparse.indices", "index out of range");
      const size_t at = size_t(idx[i]);
      std::copy_n(val.data() + i * comps, comps, out.data() + at * comps);
    }
  }
  return out;
}

std::vector<float> read_attr(const tinygltf::Model& m, const std::string& file, int a, int want, int vertex_count,
                             const std::string& what) {
  int comps = 0;
  std::vector<float> v = read_floats(m, file, a, &comps);
  if (comps != want && !(want == 4 && comps == 3 && what == "COLOR_0"))
    io::fail(file, accessor_place(a), what + " must have " + std::to_string(want) + " components");
  if (int(v.size() / comps) != vertex_count)
    io::fail(file, accessor_place(a), what + " count differs from POSITION's");
  if (comps == 3 && want == 4) {  // COLOR_0 as VEC3: alpha 1
    std::vector<float> rgba(size_t(vertex_count) * 4, 1.0f);
    for (int i = 0; i < vertex_count; ++i) std::copy_n(v.data() + i * 3, 3, rgba.data() + i * 4);
    return rgba;
  }
  return v;
}

int find_attr(const std::map<std::string, int>& attrs, const char* name) {
  auto it = attrs.find(name);
  return it == attrs.end() ? -1 : it->second;
}

double value_number(const tinygltf::Value& v, const char* key, double fallback) {
  if (!v.IsObject() || !v.Has(key) || !v.Get(key).IsNumber()) return fallback;
  return v.Get(key).GetNumberAsDouble();
}

// A textureInfo's KHR_texture_transform (offset, scale, rotation, texCoord), identity without one.
UvTransform read_transform(const tinygltf::TextureInfo& info) {
  UvTransform t;
  t.tex_coord = info.texCoord;
  auto ext = info.extensions.find("KHR_texture_transform");
  if (ext == info.extensions.end()) return t;
  const tinygltf::Value& tt = ext->second;
  // Clamped before the conversion: a double past int's range converts to nothing defined.
  t.tex_coord = int(std::clamp(value_number(tt, "texCoord", t.tex_coord), -1.0, 1e6));
  t.rotation = float(value_number(tt, "rotation", 0));
  auto pair = [&](const char* key, glm::vec2* out) {
    if (tt.Has(key) && tt.Get(key).ArrayLen() == 2)
      *out = glm::vec2(float(tt.Get(key).Get(0).GetNumberAsDouble()), float(tt.Get(key).Get(1).GetNumberAsDouble()));
  };
  pair("offset", &t.offset);
  pair("scale", &t.scale);
  return t;
}

void read_material(const tinygltf::Material& src, Material* out) {
  const auto& pbr = src.pbrMetallicRoughness;
  if (pbr.baseColorFactor.size() == 4)
    out->base_color = glm::vec4(float(pbr.baseColorFactor[0]), float(pbr.baseColorFactor[1]),
                                float(pbr.baseColorFactor[2]), float(pbr.baseColorFactor[3]));
  out->texture = pbr.baseColorTexture.index;
  out->texture_transform = out->texture_baked = read_transform(pbr.baseColorTexture);
  out->metallic = float(pbr.metallicFactor);
  out->roughness = float(pbr.roughnessFactor);
  if (src.emissiveFactor.size() == 3)
    out->emissive = glm::vec3(float(src.emissiveFactor[0]), float(src.emissiveFactor[1]), float(src.emissiveFactor[2]));
  if (auto e = src.extensions.find("KHR_materials_emissive_strength"); e != src.extensions.end())
    out->emissive_strength = float(value_number(e->second, "emissiveStrength", 1));
  out->emissive_texture = src.emissiveTexture.index;
  out->emissive_transform = out->emissive_baked = read_transform(src.emissiveTexture);
  if (src.alphaMode == "MASK") out->alpha = AlphaMode::Mask;
  if (src.alphaMode == "BLEND") out->alpha = AlphaMode::Blend;
  out->cutoff = float(src.alphaCutoff);
  out->double_sided = src.doubleSided;
  out->unlit = src.extensions.count("KHR_materials_unlit") != 0;
}

Texture read_texture(const tinygltf::Model& m, const tinygltf::Texture& t) {
  Texture out;
  if (t.source < 0 || size_t(t.source) >= m.images.size()) return out;
  const tinygltf::Image& img = m.images[t.source];
  const int comps = img.component, bytes = img.bits / 8;
  if (img.width <= 0 || img.height <= 0 || comps < 1 || comps > 4 || (bytes != 1 && bytes != 2) ||
      img.image.size() < size_t(img.width) * img.height * comps * bytes)
    return out;
  out.width = img.width;
  out.height = img.height;
  out.rgba.resize(size_t(img.width) * img.height * 4);
  for (size_t i = 0, n = size_t(img.width) * img.height; i < n; ++i) {
    uint8_t c[4] = {0, 0, 0, 255};
    for (int k = 0; k < comps; ++k) c[k] = img.image[(i * comps + k) * bytes + (bytes - 1)];  // high byte of 16-bit
    if (comps <= 2) {  // grey (+ alpha)
      c[3] = comps == 2 ? c[1] : 255;
      c[1] = c[2] = c[0];
    }
    std::memcpy(out.rgba.data() + i * 4, c, 4);
  }
  if (t.sampler >= 0 && size_t(t.sampler) < m.samplers.size()) {
    out.wrap_s = m.samplers[t.sampler].wrapS;
    out.wrap_t = m.samplers[t.sampler].wrapT;
    out.nearest = m.samplers[t.sampler].magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
  }
  return out;
}

// Strips and fans become lists so that drawing knows one topology per family.
std::vector<uint32_t> to_list(int mode, const std::vector<uint32_t>& idx, Topology* topo) {
  std::vector<uint32_t> out;
  switch (mode) {
    case TINYGLTF_MODE_POINTS: *topo = Topology::Points; return idx;
    case TINYGLTF_MODE_LINE: *topo = Topology::Lines; return idx;
    case TINYGLTF_MODE_LINE_STRIP:
    case TINYGLTF_MODE_LINE_LOOP:
      *topo = Topology::Lines;
      for (size_t i = 1; i < idx.size(); ++i) out.insert(out.end(), {idx[i - 1], idx[i]});
      if (mode == TINYGLTF_MODE_LINE_LOOP && idx.size() > 2) out.insert(out.end(), {idx.back(), idx.front()});
      return out;
    case TINYGLTF_MODE_TRIANGLE_STRIP:
      *topo = Topology::Triangles;
      // glTF spec 3.7.2.1: triangle i is (i, i+1, i+2) with the winding of odd ones swapped.
      for (size_t i = 2; i < idx.size(); ++i) {
        if (i % 2 == 0) out.insert(out.end(), {idx[i - 2], idx[i - 1], idx[i]});
        else out.insert(out.end(), {idx[i - 1], idx[i - 2], idx[i]});
      }
      return out;
    case TINYGLTF_MODE_TRIANGLE_FAN:
      *topo = Topology::Triangles;
      for (size_t i = 2; i < idx.size(); ++i) out.insert(out.end(), {idx[0], idx[i - 1], idx[i]});
      return out;
    default:
      *topo = Topology::Triangles;
      out = idx;
      out.resize(out.size() / 3 * 3);
      return out;
  }
}

// Flat normals need a vertex per triangle corner: copy every per-vertex array through the index list.
void unweld(Primitive& p) {
  auto expand = [&](std::vector<float>& v, int width) {
    if (v.empty()) return;
    std::vector<float> out(p.indices.size() * width);
    for (size_t i = 0; i < p.indices.size(); ++i) std::copy_n(v.data() + size_t(p.indices[i]) * width, width, out.data() + i * width);
    v.swap(out);
  };
  auto expand_u = [&](std::vector<uint32_t>& v, int width) {
    if (v.empty()) return;
    std::vector<uint32_t> out(p.indices.size() * width);
    for (size_t i = 0; i < p.indices.size(); ++i) std::copy_n(v.data() + size_t(p.indices[i]) * width, width, out.data() + i * width);
    v.swap(out);
  };
  expand(p.positions, 3);
  expand(p.uv, 2);
  expand(p.emissive_uv, 2);
  expand(p.colors, 4);
  expand(p.weights, p.influences);
  expand_u(p.joints, p.influences);
  const size_t n = p.vertex_count;
  std::vector<float> tp(p.targets * p.indices.size() * 3);
  for (int t = 0; t < p.targets; ++t)
    for (size_t i = 0; i < p.indices.size(); ++i)
      std::copy_n(p.target_positions.data() + (t * n + p.indices[i]) * 3, 3, tp.data() + (t * p.indices.size() + i) * 3);
  p.target_positions.swap(tp);
  p.target_normals.clear();
  p.vertex_count = int(p.indices.size());
  for (size_t i = 0; i < p.indices.size(); ++i) p.indices[i] = uint32_t(i);
}

// KHR_texture_transform: uv' = T * R * S * uv, R = [cos sin; -sin cos].
void apply_transform(const UvTransform& t, std::vector<float>& uv) {
  const float c = std::cos(t.rotation), s = std::sin(t.rotation);
  for (size_t i = 0; i < uv.size(); i += 2) {
    const float u = uv[i] * t.scale.x, v = uv[i + 1] * t.scale.y;
    uv[i] = c * u + s * v + t.offset.x;
    uv[i + 1] = -s * u + c * v + t.offset.y;
  }
}

// The base colour and emissive textures' UV sets, static transforms applied; the emissive
// texture shares the base colour's when both read the same set through the same static transform.
void read_uv(const tinygltf::Model& m, const std::string& file, const tinygltf::Primitive& src, const Material& mat,
             Primitive& p) {
  auto read_set = [&](const UvTransform& t) {
    const std::string name = "TEXCOORD_" + std::to_string(t.tex_coord);
    const int a = find_attr(src.attributes, name.c_str());
    std::vector<float> uv;
    if (a < 0) return uv;
    uv = read_attr(m, file, a, 2, p.vertex_count, name);
    apply_transform(t, uv);
    return uv;
  };
  if (mat.texture >= 0) p.uv = read_set(mat.texture_baked);
  if (mat.emissive_texture < 0) return;
  if (mat.texture >= 0 && mat.texture_baked == mat.emissive_baked) {
    p.emissive_uv_source = p.uv.empty() ? Primitive::EmissiveUv::None : Primitive::EmissiveUv::Shared;
    return;
  }
  p.emissive_uv = read_set(mat.emissive_baked);
  p.emissive_uv_source = p.emissive_uv.empty() ? Primitive::EmissiveUv::None : Primitive::EmissiveUv::Own;
}

// A joint index as read (a float); NaN, negative and huge ones become one past any joint, skipped.
uint32_t joint_index(float f) { return f >= 0 && f < 16777216.0f ? uint32_t(f) : UINT32_MAX; }

// Skin influences: JOINTS_0/WEIGHTS_0, and JOINTS_1/WEIGHTS_1 for 8 per vertex.
void read_skin(const tinygltf::Model& m, const std::string& file, const tinygltf::Primitive& src, Primitive& p) {
  const int j0 = find_attr(src.attributes, "JOINTS_0"), w0 = find_attr(src.attributes, "WEIGHTS_0");
  const int j1 = find_attr(src.attributes, "JOINTS_1"), w1 = find_attr(src.attributes, "WEIGHTS_1");
  if (j0 < 0 || w0 < 0) return;
  p.influences = (j1 >= 0 && w1 >= 0) ? 8 : 4;
  std::vector<float> js[2], ws[2];
  js[0] = read_attr(m, file, j0, 4, p.vertex_count, "JOINTS_0");
  ws[0] = read_attr(m, file, w0, 4, p.vertex_count, "WEIGHTS_0");
  if (p.influences == 8) {
    js[1] = read_attr(m, file, j1, 4, p.vertex_count, "JOINTS_1");
    ws[1] = read_attr(m, file, w1, 4, p.vertex_count, "WEIGHTS_1");
  }
  p.joints.resize(size_t(p.vertex_count) * p.influences);
  p.weights.resize(size_t(p.vertex_count) * p.influences);
  for (int v = 0; v < p.vertex_count; ++v)
    for (int k = 0; k < p.influences; ++k) {
      p.joints[v * p.influences + k] = joint_index(js[k / 4][v * 4 + k % 4]);
      p.weights[v * p.influences + k] = ws[k / 4][v * 4 + k % 4];
    }
}

// Morph targets' position (and normal) deltas, zeros where a target has none.
void read_targets(const tinygltf::Model& m, const std::string& file, const tinygltf::Primitive& src, Primitive& p) {
  p.targets = int(src.targets.size());
  if (!p.targets) return;
  const size_t n = size_t(p.vertex_count) * 3;
  p.target_positions.assign(p.targets * n, 0.0f);
  bool any_normals = false;
  for (auto& t : src.targets) any_normals |= t.count("NORMAL") != 0;
  if (any_normals && !p.normals.empty()) p.target_normals.assign(p.targets * n, 0.0f);
  for (int t = 0; t < p.targets; ++t) {
    const auto& target = src.targets[t];
    if (int a = find_attr(target, "POSITION"); a >= 0) {
      std::vector<float> d = read_attr(m, file, a, 3, p.vertex_count, "target POSITION");
      std::copy(d.begin(), d.end(), p.target_positions.begin() + t * n);
    }
    if (int a = find_attr(target, "NORMAL"); a >= 0 && !p.target_normals.empty()) {
      std::vector<float> d = read_attr(m, file, a, 3, p.vertex_count, "target NORMAL");
      std::copy(d.begin(), d.end(), p.target_normals.begin() + t * n);
    }
  }
}

// Indices (0..n-1 when there are none), as lists of the primitive's topology.
void read_indices(const tinygltf::Model& m, const std::string& file, const tinygltf::Primitive& src, Primitive& p) {
  std::vector<uint32_t> idx;
  if (src.indices >= 0) {
    int comps = 0;
    std::vector<float> f = read_floats(m, file, src.indices, &comps);
    idx.resize(f.size());
    for (size_t i = 0; i < f.size(); ++i) {
      // Float holds every index below 2^24 exactly; larger meshes are out of scope.
      // Written as a negation so that NaN (indices of FLOAT, against the spec) fails it too.
      if (!(f[i] >= 0 && f[i] < float(p.vertex_count))) io::fail(file, accessor_place(src.indices), "index out of range");
      idx[i] = uint32_t(f[i]);
    }
  } else {
    idx.resize(p.vertex_count);
    for (int i = 0; i < p.vertex_count; ++i) idx[i] = uint32_t(i);
  }
  p.indices = to_list(src.mode < 0 ? TINYGLTF_MODE_TRIANGLES : src.mode, idx, &p.topology);
}

// One primitive with POSITION (pos, its accessor), in the steps above; unwelded for flat normals.
Primitive read_primitive(const tinygltf::Model& m, const std::string& file, const tinygltf::Primitive& src, int pos,
                         const std::vector<Material>& materials) {
  const int material_count = int(materials.size());
  Primitive p;
  int comps = 0;
  p.positions = read_floats(m, file, pos, &comps);
  if (comps != 3) io::fail(file, accessor_place(pos), "POSITION must be VEC3");
  p.vertex_count = int(p.positions.size() / 3);
  if (int a = find_attr(src.attributes, "NORMAL"); a >= 0) p.normals = read_attr(m, file, a, 3, p.vertex_count, "NORMAL");
  if (int a = find_attr(src.attributes, "COLOR_0"); a >= 0) p.colors = read_attr(m, file, a, 4, p.vertex_count, "COLOR_0");
  p.material = src.material >= 0 && src.material < material_count ? src.material : -1;
  if (p.material >= 0) read_uv(m, file, src, materials[p.material], p);
  read_skin(m, file, src, p);
  read_targets(m, file, src, p);
  read_indices(m, file, src, p);
  if (p.normals.empty() && p.topology == Topology::Triangles) unweld(p);
  p.min = glm::vec3(INFINITY);
  p.max = glm::vec3(-INFINITY);
  for (int v = 0; v < p.vertex_count; ++v) {
    const glm::vec3 q(p.positions[v * 3], p.positions[v * 3 + 1], p.positions[v * 3 + 2]);
    p.min = glm::min(p.min, q);
    p.max = glm::max(p.max, q);
  }
  return p;
}

// read_meshes' memory bound: 48 MiB + 7 x the bytes of the model's buffers, the document's own
// formula (io::Document::budget) over what its accessors can read. Every primitive's floats and
// indices, and every further copy of an image that several textures share, count against it before
// they are made, so accessors read over and over (many morph targets or primitives on one
// POSITION) or a small mesh unwelded through a long index list get an error, not gigabytes.
struct Budget {
  const std::string& file;
  double buffer_bytes = 0, left = 0;
  void spend(double bytes, const std::string& place, const char* what) {
    if (bytes <= left) {
      left -= bytes;
      return;
    }
    io::fail(file, place, std::string(what) + " would need " + std::to_string(uint64_t(bytes / (1 << 20)) + 1) +
                              " MiB, past the memory bound for " + std::to_string(uint64_t(buffer_bytes)) +
                              " bytes of buffers (48 MiB + 7 x their size)");
  }
};

// The most that reading one primitive allocates, from its accessors' counts before any is read:
// attributes (with the temporaries of colours and skins), morph targets, indices as lists, and
// the copies of every attribute through the index list when flat normals unweld it.
double primitive_bytes(const tinygltf::Model& m, const tinygltf::Primitive& src, int pos) {
  auto count = [&](int a) { return a >= 0 && size_t(a) < m.accessors.size() ? double(m.accessors[size_t(a)].count) : 0.0; };
  auto has = [&](const char* name) { return find_attr(src.attributes, name) >= 0; };
  const double v = count(pos), targets = double(src.targets.size());
  const double skin = has("JOINTS_0") && has("WEIGHTS_0") ? (has("JOINTS_1") && has("WEIGHTS_1") ? 8 : 4) : 0;
  double width = 3 + (has("COLOR_0") ? 4 : 0) + 2 * skin + 3 * targets;  // per vertex after reading
  for (const auto& [name, a] : src.attributes)
    if (name.rfind("TEXCOORD_", 0) == 0) width += 2;
  const bool normals = has("NORMAL");
  double per_vertex = width + (normals ? 3 + 3 * targets : 0) + 3 + 2 * skin;  // + one temporary read
  const double n = src.indices >= 0 ? count(src.indices) : v;
  double list = n;  // glTF 3.7.2.1: strips and fans become lists of up to 3 indices per vertex
  if (src.mode == TINYGLTF_MODE_TRIANGLE_STRIP || src.mode == TINYGLTF_MODE_TRIANGLE_FAN) list = 3 * std::max(0.0, n - 2);
  if (src.mode == TINYGLTF_MODE_LINE_STRIP || src.mode == TINYGLTF_MODE_LINE_LOOP) list = 2 * n;
  const bool triangles = src.mode < TINYGLTF_MODE_POINTS || src.mode > TINYGLTF_MODE_LINE_STRIP;  // as to_list reads it
  const double unwelded = !normals && triangles ? list * width : 0;
  return 4 * (v * per_vertex + 2 * n + list + unwelded);
}

}  // namespace

Meshes read_meshes(const tinygltf::Model& m, const std::string& file) {
  Budget budget{file};
  for (const tinygltf::Buffer& b : m.buffers) budget.buffer_bytes += double(b.data.size());
  budget.left = double(48 << 20) + 7 * budget.buffer_bytes;
  Meshes out;
  out.materials.resize(m.materials.size());
  for (size_t i = 0; i < m.materials.size(); ++i) read_material(m.materials[i], &out.materials[i]);
  out.textures.resize(m.textures.size());
  std::vector<char> image_read(m.images.size(), 0);
  for (size_t i = 0; i < m.textures.size(); ++i) {
    // The loader bounds the decoded images; a texture that shares one with another is one more copy.
    if (const int src = m.textures[i].source; src >= 0 && size_t(src) < m.images.size() && image_read[size_t(src)]++)
      budget.spend(4.0 * std::max(0, m.images[size_t(src)].width) * std::max(0, m.images[size_t(src)].height),
                   "textures[" + std::to_string(i) + "]",
                   "another copy of the image it shares");
    out.textures[i] = read_texture(m, m.textures[i]);
  }
  out.by_mesh.resize(m.meshes.size());
  for (size_t mi = 0; mi < m.meshes.size(); ++mi) {
    for (size_t pi = 0; pi < m.meshes[mi].primitives.size(); ++pi) {
      const tinygltf::Primitive& src = m.meshes[mi].primitives[pi];
      const int pos = find_attr(src.attributes, "POSITION");
      if (pos < 0) {
        const std::string place = "meshes[" + std::to_string(mi) + "].primitives[" + std::to_string(pi) + "]";
        out.warnings.push_back(io::where(file, place, "no POSITION, not drawn"));
        continue;
      }
      budget.spend(primitive_bytes(m, src, pos), "meshes[" + std::to_string(mi) + "].primitives[" + std::to_string(pi) + "]",
                   "its vertices, morph targets and indices");
      Primitive p = read_primitive(m, file, src, pos, out.materials);
      p.mesh = int(mi);
      p.index = int(pi);
      out.by_mesh[mi].push_back(int(out.primitives.size()));
      out.primitives.push_back(std::move(p));
    }
  }
  return out;
}

std::string DeformJob::validate() const {
  if (!primitive) return "no primitive";
  const size_t n = size_t(primitive->vertex_count) * 3;
  if (positions.size() < n || normals.size() < n) return "output spans shorter than vertex_count * 3";
  if (!joints.empty() && primitive->influences == 0) return "joints given for a primitive without skin attributes";
  return "";
}

namespace {

// glTF 3.7.2.2: p = p0 + sum_k w_k * dP_k (normals likewise).
void apply_morph(const Primitive& p, std::span<const float> weights, float* pos, float* nrm) {
  const size_t n = size_t(p.vertex_count) * 3;
  for (int t = 0; t < p.targets && size_t(t) < weights.size(); ++t) {
    const float w = weights[t];
    if (w == 0.0f) continue;
    const float* dp = p.target_positions.data() + t * n;
    for (size_t i = 0; i < n; ++i) pos[i] += w * dp[i];
    if (!p.target_normals.empty() && !p.normals.empty()) {
      const float* dn = p.target_normals.data() + t * n;
      for (size_t i = 0; i < n; ++i) nrm[i] += w * dn[i];
    }
  }
}

// Normals go through the cofactor matrix (det * inverse-transpose), signed so mirrors keep them
// outward: n' = sign(det M) * cof(M) n.
glm::mat3 signed_cofactor(const glm::mat3& a) {
  glm::mat3 c(glm::cross(a[1], a[2]), glm::cross(a[2], a[0]), glm::cross(a[0], a[1]));
  return glm::determinant(a) < 0 ? -c : c;
}

// Moves vertex v by m (w unused) and its normal by nm.
void place(const glm::mat4& m, const glm::mat3& nm, bool normals, size_t v, float* pos, float* nrm) {
  const glm::vec4 q = m * glm::vec4(pos[v * 3], pos[v * 3 + 1], pos[v * 3 + 2], 1.0f);
  pos[v * 3] = q.x;
  pos[v * 3 + 1] = q.y;
  pos[v * 3 + 2] = q.z;
  if (!normals) return;
  glm::vec3 r = nm * glm::vec3(nrm[v * 3], nrm[v * 3 + 1], nrm[v * 3 + 2]);
  const float len = glm::length(r);
  r = len > 0 ? r / len : glm::vec3(0, 1, 0);
  nrm[v * 3] = r.x;
  nrm[v * 3 + 1] = r.y;
  nrm[v * 3 + 2] = r.z;
}

// Same joints and weights as the n before (a zero weight equals a negative zero: both are skipped).
bool same_influences(const uint32_t* js, const float* ws, size_t n) {
  const uint32_t* js_before = js - n;  // ws[k - n] with k < n wraps the unsigned index (UB)
  const float* ws_before = ws - n;
  for (size_t k = 0; k < n; ++k)
    if (ws[k] != ws_before[k] || js[k] != js_before[k]) return false;
  return true;
}

// glTF 3.7.3.3: skin matrix = sum_i w_i * jointMatrix[j_i]. A vertex with the same influences
// as the one before it reuses its matrices: rigid parts and rings of a limb share them, and skin
// in a third of the time where they do.
void apply_skin(const Primitive& p, std::span<const glm::mat4> joints, float* pos, float* nrm) {
  const uint32_t joint_count = uint32_t(joints.size());
  const bool normals = !p.normals.empty();
  const size_t n = size_t(p.influences);
  glm::mat4 m(1.0f);
  glm::mat3 nm(1.0f);
  for (size_t v = 0; v < size_t(p.vertex_count); ++v) {
    const uint32_t* js = p.joints.data() + v * n;
    const float* ws = p.weights.data() + v * n;
    if (v == 0 || !same_influences(js, ws, n)) {
      m = glm::mat4(0.0f);
      float total = 0;
      for (size_t k = 0; k < n; ++k) {
        if (ws[k] == 0.0f || js[k] >= joint_count) continue;
        m += ws[k] * joints[js[k]];
        total += ws[k];
      }
      if (total == 0.0f) m = glm::mat4(1.0f);  // unweighted vertex: leave it where it was bound
      nm = signed_cofactor(glm::mat3(m));
    }
    place(m, nm, normals, v, pos, nrm);
  }
}

// Flat normals (glTF: clients compute them when NORMAL is absent) from the deformed corners.
void flat_normals(const Primitive& p, const float* pos, float* nrm) {
  const size_t n = size_t(p.vertex_count);
  std::fill(nrm, nrm + n * 3, 0.0f);
  if (p.topology != Topology::Triangles) {
    for (size_t v = 0; v < n; ++v) nrm[v * 3 + 1] = 1.0f;
    return;
  }
  for (size_t i = 0; i + 2 < p.indices.size(); i += 3) {
    const uint32_t a = p.indices[i], b = p.indices[i + 1], c = p.indices[i + 2];
    const glm::vec3 pa(pos[a * 3], pos[a * 3 + 1], pos[a * 3 + 2]);
    const glm::vec3 pb(pos[b * 3], pos[b * 3 + 1], pos[b * 3 + 2]);
    const glm::vec3 pc(pos[c * 3], pos[c * 3 + 1], pos[c * 3 + 2]);
    glm::vec3 f = glm::cross(pb - pa, pc - pa);
    const float len = glm::length(f);
    f = len > 0 ? f / len : glm::vec3(0, 1, 0);
    for (uint32_t k : {a, b, c}) {
      nrm[k * 3] = f.x;
      nrm[k * 3 + 1] = f.y;
      nrm[k * 3 + 2] = f.z;
    }
  }
}

}  // namespace

void DeformJob::run() const {
  const Primitive& p = *primitive;
  float* pos = positions.data();
  float* nrm = normals.data();
  std::copy(p.positions.begin(), p.positions.end(), pos);
  if (!p.normals.empty()) std::copy(p.normals.begin(), p.normals.end(), nrm);
  apply_morph(p, weights, pos, nrm);
  if (!joints.empty() && p.influences > 0) {
    apply_skin(p, joints, pos, nrm);
  } else {
    const glm::mat3 nm = signed_cofactor(glm::mat3(world));
    for (size_t v = 0; v < size_t(p.vertex_count); ++v) place(world, nm, !p.normals.empty(), v, pos, nrm);
  }
  if (p.normals.empty()) flat_normals(p, pos, nrm);
}

}  // namespace render
