// The document builder, meshes, animation channels and writers shared by every asset family.
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "gen.h"

namespace gen {

Asset new_asset() {
  Asset a;
  a.json["asset"] = {{"version", "2.0"}, {"generator", "gltf-bake-gen"}};
  return a;
}

size_t append_bytes(Asset& a, const void* data, size_t size) {
  while (a.bin.size() % 4 != 0) a.bin.push_back(0);
  size_t offset = a.bin.size();
  const auto* p = static_cast<const uint8_t*>(data);
  a.bin.insert(a.bin.end(), p, p + size);
  return offset;
}

int push(Asset& a, const char* array, Json item) {
  Json& arr = a.json[array];
  if (arr.is_null()) arr = Json::array();
  arr.push_back(std::move(item));
  return int(arr.size()) - 1;
}

int add_view(Asset& a, size_t offset, size_t length, int stride, int target) {
  Json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}};
  if (stride) v["byteStride"] = stride;
  if (target) v["target"] = target;
  return push(a, "bufferViews", std::move(v));
}

int type_components(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT4") return 16;
  throw std::logic_error("unknown accessor type " + type);
}

int component_size(int component_type) {
  switch (component_type) {
    case kByte: case kUByte: return 1;
    case kShort: case kUShort: return 2;
    default: return 4;
  }
}

static Json bound(const std::vector<float>& v, int components, bool lowest) {
  Json out = Json::array();
  for (int c = 0; c < components; ++c) {
    float b = v[c];
    for (size_t i = c; i < v.size(); i += components) b = lowest ? std::min(b, v[i]) : std::max(b, v[i]);
    out.push_back(double(b));
  }
  return out;
}
Json min_of(const std::vector<float>& v, int components) { return bound(v, components, true); }
Json max_of(const std::vector<float>& v, int components) { return bound(v, components, false); }

int add_floats(Asset& a, const std::vector<float>& v, const char* type, bool bounds, int target) {
  int n = type_components(type);
  int view = add_view_of(a, v, target);
  Json acc = {{"bufferView", view}, {"componentType", kFloat}, {"count", v.size() / n}, {"type", type}};
  if (bounds) {
    acc["min"] = min_of(v, n);
    acc["max"] = max_of(v, n);
  }
  return push(a, "accessors", std::move(acc));
}

void use_extension(Asset& a, const char* name, bool required) {
  auto add = [&](const char* key) {
    Json& list = a.json[key];
    if (list.is_null()) list = Json::array();
    if (std::find(list.begin(), list.end(), name) == list.end()) list.push_back(name);
  };
  add("extensionsUsed");
  if (required) add("extensionsRequired");
}

// ---------------------------------------------------------------------------------------------

MeshData make_box(float hx, float hy, float hz, float cx, float cy, float cz) {
  // Per face: outward normal n and edge directions u, v with u x v = n, so (0,1,2) (0,2,3) winds
  // counter-clockwise seen from outside.
  static const float faces[6][9] = {
      {1, 0, 0, 0, 1, 0, 0, 0, 1},  {-1, 0, 0, 0, 0, 1, 0, 1, 0}, {0, 1, 0, 0, 0, 1, 1, 0, 0},
      {0, -1, 0, 1, 0, 0, 0, 0, 1}, {0, 0, 1, 1, 0, 0, 0, 1, 0},  {0, 0, -1, 0, 1, 0, 1, 0, 0},
  };
  static const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  const float h[3] = {hx, hy, hz}, c[3] = {cx, cy, cz};
  MeshData m;
  for (const auto& f : faces) {
    uint16_t base = uint16_t(m.positions.size() / 3);
    for (const auto& k : corners) {
      for (int i = 0; i < 3; ++i) m.positions.push_back(c[i] + h[i] * (f[i] + k[0] * f[3 + i] + k[1] * f[6 + i]));
      for (int i = 0; i < 3; ++i) m.normals.push_back(f[i]);
    }
    for (int i : {0, 1, 2, 0, 2, 3}) m.indices.push_back(uint16_t(base + i));
  }
  return m;
}

MeshData make_sphere(float radius, int rings, int segments) {
  MeshData m;
  for (int i = 0; i <= rings; ++i) {
    double theta = kPi * i / rings;
    for (int j = 0; j <= segments; ++j) {
      double phi = 2 * kPi * j / segments;
      double n[3] = {std::sin(theta) * std::cos(phi), std::cos(theta), -std::sin(theta) * std::sin(phi)};
      for (double x : n) {
        m.positions.push_back(float(radius * x));
        m.normals.push_back(float(x));
      }
    }
  }
  auto vertex = [&](int i, int j) { return uint16_t(i * (segments + 1) + j); };
  auto triangle = [&](uint16_t a, uint16_t b, uint16_t c) {
    // Keep the winding counter-clockwise seen from outside: (b - a) x (c - a) along the normal at a.
    const float* p = m.positions.data();
    float e1[3], e2[3];
    for (int k = 0; k < 3; ++k) e1[k] = p[3 * b + k] - p[3 * a + k], e2[k] = p[3 * c + k] - p[3 * a + k];
    float cr[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    float centre[3];
    for (int k = 0; k < 3; ++k) centre[k] = p[3 * a + k] + p[3 * b + k] + p[3 * c + k];
    if (cr[0] * centre[0] + cr[1] * centre[1] + cr[2] * centre[2] < 0) std::swap(b, c);
    m.indices.insert(m.indices.end(), {a, b, c});
  };
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      uint16_t a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
      if (i != 0) triangle(a, b, d);             // the top ring's a and d coincide at the pole
      if (i != rings - 1) triangle(b, c, d);     // the bottom ring's b and c coincide
    }
  }
  return m;
}

void append_mesh(MeshData& to, const MeshData& from) {
  uint16_t base = uint16_t(to.positions.size() / 3);
  to.positions.insert(to.positions.end(), from.positions.begin(), from.positions.end());
  to.normals.insert(to.normals.end(), from.normals.begin(), from.normals.end());
  for (uint16_t i : from.indices) to.indices.push_back(uint16_t(base + i));
}

int add_material(Asset& a, const char* name, float r, float g, float b, bool double_sided) {
  Json m = {{"name", name},
            {"pbrMetallicRoughness",
             {{"baseColorFactor", {double(r), double(g), double(b), 1.0}}, {"metallicFactor", 0.0},
              {"roughnessFactor", 0.5}}}};
  if (double_sided) m["doubleSided"] = true;
  return push(a, "materials", std::move(m));
}

int add_mesh(Asset& a, const char* name, const MeshData& m, int material,
             const std::vector<std::vector<float>>& targets) {
  Json attributes = Json::object();
  attributes["POSITION"] = add_floats(a, m.positions, "VEC3", true, kArrayBuffer);
  attributes["NORMAL"] = add_floats(a, m.normals, "VEC3", false, kArrayBuffer);
  if (!m.joints.empty()) {
    int view = add_view_of(a, m.joints, kArrayBuffer);
    attributes["JOINTS_0"] = push(a, "accessors", {{"bufferView", view}, {"componentType", kUByte},
                                                   {"count", m.joints.size() / 4}, {"type", "VEC4"}});
    attributes["WEIGHTS_0"] = add_floats(a, m.weights, "VEC4", false, kArrayBuffer);
  }
  int view = add_view_of(a, m.indices, kElementArrayBuffer);
  int indices = push(a, "accessors", {{"bufferView", view}, {"componentType", kUShort},
                                      {"count", m.indices.size()}, {"type", "SCALAR"}});
  Json prim = {{"attributes", attributes}, {"indices", indices}, {"material", material}};
  Json mesh = {{"name", name}};
  if (!targets.empty()) {
    Json t = Json::array();
    for (const auto& d : targets) t.push_back({{"POSITION", add_floats(a, d, "VEC3", true, kArrayBuffer)}});
    prim["targets"] = t;
    mesh["weights"] = std::vector<double>(targets.size(), 0.0);
  }
  mesh["primitives"] = Json::array({prim});
  return push(a, "meshes", std::move(mesh));
}

int add_node(Asset& a, Json node) { return push(a, "nodes", std::move(node)); }

void set_scene(Asset& a, const std::vector<int>& roots) {
  a.json["scene"] = 0;
  a.json["scenes"] = Json::array({{{"nodes", roots}}});
}

int sparse_output(Asset& a, const std::vector<float>& dense, bool view, const std::vector<uint32_t>& indices,
                  const std::vector<float>& replaced, int index_type) {
  Json acc = Json::object();
  if (view) acc["bufferView"] = add_view_of(a, dense);
  acc["componentType"] = kFloat;
  acc["count"] = dense.size() / 3;
  acc["type"] = "VEC3";
  int index_view = -1;
  switch (index_type) {
    case kUByte: index_view = add_view_of(a, std::vector<uint8_t>(indices.begin(), indices.end())); break;
    case kUShort: index_view = add_view_of(a, std::vector<uint16_t>(indices.begin(), indices.end())); break;
    case kUInt: index_view = add_view_of(a, indices); break;
    default: throw std::logic_error("sparse index type");
  }
  int value_view = add_view_of(a, replaced);
  acc["sparse"] = {{"count", indices.size()},
                   {"indices", {{"bufferView", index_view}, {"componentType", index_type}}},
                   {"values", {{"bufferView", value_view}}}};
  return push(a, "accessors", std::move(acc));
}

// ---------------------------------------------------------------------------------------------

static double normalized_scale(int component_type) {
  switch (component_type) {
    case kByte: return 127.0;
    case kUByte: return 255.0;
    case kShort: return 32767.0;
    case kUShort: return 65535.0;
  }
  throw std::logic_error("not a normalized integer type");
}

float decode_normalized(int64_t c, int component_type) {
  // glTF 2.0 3.11: f = max(c / (2^(b-1) - 1), -1) for signed, f = c / (2^b - 1) for unsigned.
  float f = float(c) / float(normalized_scale(component_type));
  return std::max(f, -1.0f);
}

int64_t encode_normalized(float f, int component_type) {
  double s = normalized_scale(component_type);
  double lo = (component_type == kByte || component_type == kShort) ? -s : 0;
  return int64_t(std::lround(std::clamp(double(f) * s, lo, s)));
}

std::vector<float> output_floats(const ChannelSpec& s) {
  if (s.interpolation != "CUBICSPLINE") return s.keys.values;
  std::vector<float> out;
  size_t n = s.keys.times.size(), w = size_t(s.width);
  for (size_t k = 0; k < n; ++k) {
    out.insert(out.end(), s.keys.in_tangents.begin() + k * w, s.keys.in_tangents.begin() + (k + 1) * w);
    out.insert(out.end(), s.keys.values.begin() + k * w, s.keys.values.begin() + (k + 1) * w);
    out.insert(out.end(), s.keys.out_tangents.begin() + k * w, s.keys.out_tangents.begin() + (k + 1) * w);
  }
  return out;
}

ChannelSpec channel(int node, std::string path, std::string interpolation, int width) {
  ChannelSpec c;
  c.node = node;
  c.path = std::move(path);
  c.interpolation = std::move(interpolation);
  c.width = width;
  return c;
}

static const char* output_type(const ChannelSpec& s) {
  if (s.path == "weights") return "SCALAR";
  if (s.path == "rotation") return "VEC4";
  if (s.path == "translation" || s.path == "scale") return "VEC3";
  static const char* by_width[] = {"", "SCALAR", "VEC2", "VEC3", "VEC4"};
  return by_width[s.width];
}

// Replaces each float by the value its normalized integer code decodes to.
static void quantize(std::vector<float>& v, int component_type) {
  for (float& f : v) f = decode_normalized(encode_normalized(f, component_type), component_type);
}

template <class T>
static std::vector<T> narrow(const std::vector<int64_t>& codes) {
  return std::vector<T>(codes.begin(), codes.end());
}

int add_channel(Asset& a, AnimBuilder& anim, ChannelSpec spec) {
  int input = add_floats(a, spec.keys.times, "SCALAR", true);
  const char* type = output_type(spec);
  int output;
  if (spec.component == kFloat) {
    output = add_floats(a, output_floats(spec), type, false);
  } else {
    quantize(spec.keys.values, spec.component);
    quantize(spec.keys.in_tangents, spec.component);
    quantize(spec.keys.out_tangents, spec.component);
    // Decoded values encode back to the same codes, so the file holds exactly what the manifest says.
    std::vector<int64_t> codes;
    for (float f : output_floats(spec)) codes.push_back(encode_normalized(f, spec.component));
    int view = -1;
    switch (spec.component) {
      case kByte: view = add_view_of(a, narrow<int8_t>(codes)); break;
      case kUByte: view = add_view_of(a, narrow<uint8_t>(codes)); break;
      case kShort: view = add_view_of(a, narrow<int16_t>(codes)); break;
      case kUShort: view = add_view_of(a, narrow<uint16_t>(codes)); break;
    }
    output = push(a, "accessors", {{"bufferView", view}, {"componentType", spec.component}, {"normalized", true},
                                   {"count", codes.size() / type_components(type)}, {"type", type}});
  }
  Json form = {{"componentType", spec.component}, {"normalized", spec.component != kFloat}};
  return add_channel_accessors(a, anim, spec, input, output, form);
}

static Json floats_json(const std::vector<float>& v) {
  Json out = Json::array();
  for (float f : v) out.push_back(double(f));
  return out;
}

int add_channel_accessors(Asset& a, AnimBuilder& anim, const ChannelSpec& spec, int input, int output,
                          Json output_form, Json input_form) {
  int sampler = int(anim.samplers.size());
  anim.samplers.push_back({{"input", input}, {"interpolation", spec.interpolation}, {"output", output}});
  Json target;
  if (spec.path == "pointer") {
    use_extension(a, "KHR_animation_pointer", false);
    target = {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", spec.pointer}}}}}};
  } else {
    target = {{"node", spec.node}, {"path", spec.path}};
  }
  int channel = int(anim.channels.size());
  anim.channels.push_back({{"sampler", sampler}, {"target", target}});

  const Keys& k = spec.keys;
  Json in = {{"componentType", kFloat}};
  in.update(input_form);
  Json out = {{"componentType", kFloat}, {"normalized", false}, {"sparse", nullptr}, {"byteStride", nullptr}};
  out.update(output_form);
  Json r = {{"channel", channel}, {"sampler", sampler}};
  r["node"] = spec.path == "pointer" ? Json(nullptr) : Json(spec.node);
  r["path"] = spec.path;
  if (spec.path == "pointer") r["pointer"] = spec.pointer;
  r["interpolation"] = spec.interpolation;
  r["width"] = spec.width;
  r["keys"] = k.times.size();
  r["first_time"] = double(k.times.front());
  r["last_time"] = double(k.times.back());
  r["input_accessor"] = input;
  r["output_accessor"] = output;
  r["input"] = in;
  r["output"] = out;
  r["formula"] = spec.formula;
  r["times"] = floats_json(k.times);
  r["values"] = floats_json(k.values);
  if (spec.interpolation == "CUBICSPLINE") {
    r["in_tangents"] = floats_json(k.in_tangents);
    r["out_tangents"] = floats_json(k.out_tangents);
  }
  if (spec.path == "rotation") {
    // The keys as a reader that normalizes rotations holds them: q / |q| (in double, rounded to
    // float), keys already within 1e-6 of unit length kept bit for bit.
    std::vector<float> unit = k.values;
    for (size_t i = 0; i + 3 < unit.size(); i += 4) {
      double len = 0;
      for (int c = 0; c < 4; ++c) len += double(unit[i + c]) * unit[i + c];
      len = std::sqrt(len);
      if (std::fabs(len - 1) > 1e-6)
        for (int c = 0; c < 4; ++c) unit[i + c] = float(unit[i + c] / len);
    }
    r["unit_values"] = floats_json(unit);
  }
  r["output_floats"] = floats_json(output_floats(spec));
  anim.records.push_back(std::move(r));
  return channel;
}

void add_animation(Asset& a, AnimBuilder& anim, Json& anims) {
  int index = push(a, "animations", {{"name", anim.name}, {"channels", anim.channels}, {"samplers", anim.samplers}});
  double start = 1e30, end = -1e30;
  for (const Json& r : anim.records) {
    start = std::min(start, r["first_time"].get<double>());
    end = std::max(end, r["last_time"].get<double>());
  }
  anims.push_back({{"index", index}, {"name", anim.name}, {"start", start}, {"end", end}, {"channels", anim.records}});
}

// ---------------------------------------------------------------------------------------------

Quat axis_angle(double ax, double ay, double az, double radians) {
  double len = std::sqrt(ax * ax + ay * ay + az * az);
  double s = std::sin(radians / 2) / len;
  return {float(ax * s), float(ay * s), float(az * s), float(std::cos(radians / 2))};
}

void push_quat(std::vector<float>& v, Quat q) { v.insert(v.end(), {q.x, q.y, q.z, q.w}); }
void push3(std::vector<float>& v, float x, float y, float z) { v.insert(v.end(), {x, y, z}); }

std::vector<float> uniform_times(int n, double step, double start) {
  std::vector<float> t;
  for (int k = 0; k < n; ++k) t.push_back(float(start + k * step));
  return t;
}

std::string format(const char* fmt, ...) {
  char buf[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof buf, fmt, args);
  va_end(args);
  return buf;
}

// ---------------------------------------------------------------------------------------------

Json finished_json(const Asset& a, const std::string& uri, bool glb) {
  static const char* order[] = {"asset",  "extensionsUsed", "extensionsRequired", "scene",     "scenes",
                                "nodes",  "cameras",        "meshes",             "skins",     "materials",
                                "animations", "accessors",  "bufferViews",        "buffers"};
  Json body = a.json;
  if (!a.bin.empty()) {
    Json buffer = {{"byteLength", a.bin.size()}};
    if (!glb) buffer["uri"] = uri;
    body["buffers"] = Json::array({buffer});
  }
  Json out = Json::object();
  for (const char* key : order)
    if (body.contains(key)) out[key] = body[key];
  for (auto it = body.begin(); it != body.end(); ++it)
    if (!out.contains(it.key())) out[it.key()] = it.value();
  return out;
}

static void put_u32(std::vector<uint8_t>& b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(uint8_t(v >> (8 * i)));
}

std::vector<uint8_t> glb_bytes(const Json& json, const std::vector<uint8_t>& bin) {
  // GLB (glTF 2.0, 4.4): 12-byte header, JSON chunk padded with spaces, BIN chunk padded with zeros.
  std::string text = json.dump();
  while (text.size() % 4) text.push_back(' ');
  size_t bin_padded = (bin.size() + 3) / 4 * 4;
  size_t total = 12 + 8 + text.size() + (bin.empty() ? 0 : 8 + bin_padded);
  std::vector<uint8_t> out;
  out.reserve(total);
  put_u32(out, 0x46546C67);  // "glTF"
  put_u32(out, 2);
  put_u32(out, uint32_t(total));
  put_u32(out, uint32_t(text.size()));
  put_u32(out, 0x4E4F534A);  // "JSON"
  out.insert(out.end(), text.begin(), text.end());
  if (!bin.empty()) {
    put_u32(out, uint32_t(bin_padded));
    put_u32(out, 0x004E4942);  // "BIN\0"
    out.insert(out.end(), bin.begin(), bin.end());
    out.resize(total, 0);
  }
  return out;
}

std::string base64(const std::vector<uint8_t>& bytes) {
  // RFC 4648 section 4, with '=' padding.
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t v = uint32_t(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) v |= bytes[i + 2];
    out.push_back(abc[(v >> 18) & 63]);
    out.push_back(abc[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? abc[(v >> 6) & 63] : '=');
    out.push_back(i + 2 < bytes.size() ? abc[v & 63] : '=');
  }
  return out;
}

std::string percent_encode(const std::string& utf8) {
  // RFC 3986 2.3: unreserved characters stay, every other byte becomes %XX.
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : utf8) {
    bool alnum = (c >= '0' && c <= '9') || (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
    if (alnum || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out.push_back(char(c));
    } else {
      out += '%';
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

void write_bytes(const fs::path& path, const void* data, size_t size) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), std::streamsize(size));
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

void write_text(const fs::path& path, const std::string& text) { write_bytes(path, text.data(), text.size()); }

namespace {

uint32_t crc32(const uint8_t* p, size_t n) {  // ISO 3309, as PNG chunks use
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

void put_be32(std::vector<uint8_t>& b, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(uint8_t(v >> s));
}

void png_chunk(std::vector<uint8_t>& png, const char* type, const std::vector<uint8_t>& data) {
  put_be32(png, uint32_t(data.size()));
  std::vector<uint8_t> body(type, type + 4);
  body.insert(body.end(), data.begin(), data.end());
  png.insert(png.end(), body.begin(), body.end());
  put_be32(png, crc32(body.data(), body.size()));
}

}  // namespace

// A PNG of 8-bit RGB pixels (ISO/IEC 15948: signature, IHDR, IDAT holding a zlib stream of one
// stored block, IEND), made here so an image's bytes are known exactly: small test images only.
std::vector<uint8_t> rgb_png(int width, int height, const std::vector<uint8_t>& rgb) {
  std::vector<uint8_t> raw;  // per row: filter byte 0, then RGB
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);
    raw.insert(raw.end(), rgb.begin() + size_t(y) * width * 3, rgb.begin() + size_t(y + 1) * width * 3);
  }
  std::vector<uint8_t> z = {0x78, 0x01, 0x01};  // zlib header, one final stored block (< 64 KiB)
  z.insert(z.end(), {uint8_t(raw.size()), uint8_t(raw.size() >> 8), uint8_t(~raw.size()), uint8_t(~raw.size() >> 8)});
  z.insert(z.end(), raw.begin(), raw.end());
  uint32_t s1 = 1, s2 = 0;  // Adler-32 (RFC 1950)
  for (uint8_t c : raw) s1 = (s1 + c) % 65521, s2 = (s2 + s1) % 65521;
  put_be32(z, (s2 << 16) | s1);
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<uint8_t> ihdr;
  put_be32(ihdr, uint32_t(width));
  put_be32(ihdr, uint32_t(height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit RGB, deflate, adaptive filter, no interlace
  png_chunk(png, "IHDR", ihdr);
  png_chunk(png, "IDAT", z);
  png_chunk(png, "IEND", {});
  return png;
}

// Objects one key per line, arrays of plain values on one line: readable in a diff and far
// shorter than one number per line.
static void pretty_to(const Json& j, int depth, std::string& out) {
  auto indent = [&](int d) { out.append(size_t(d) * 2, ' '); };
  bool flat = !j.is_structured() || j.empty() ||
              (j.is_array() && std::none_of(j.begin(), j.end(), [](const Json& v) { return v.is_structured(); }));
  if (flat) {
    if (!j.is_array()) {
      out += j.dump();
      return;
    }
    out += '[';
    for (size_t i = 0; i < j.size(); ++i) out += (i ? ", " : "") + j[i].dump();
    out += ']';
    return;
  }
  bool object = j.is_object();
  out += object ? "{\n" : "[\n";
  size_t i = 0;
  for (auto it = j.begin(); it != j.end(); ++it, ++i) {
    indent(depth + 1);
    if (object) out += Json(it.key()).dump() + ": ";
    pretty_to(*it, depth + 1, out);
    out += i + 1 < j.size() ? ",\n" : "\n";
  }
  indent(depth);
  out += object ? "}" : "]";
}

std::string pretty(const Json& j) {
  std::string out;
  pretty_to(j, 0, out);
  return out + "\n";
}

void write_gltf(const fs::path& gltf, const Asset& a, const std::string& bin_name) {
  write_text(gltf, pretty(finished_json(a, percent_encode(bin_name), false)));
  write_bytes(gltf.parent_path() / bin_name, a.bin.data(), a.bin.size());  // UTF-8 bytes as they are
}

void write_embedded(const fs::path& gltf, const Asset& a) {
  write_text(gltf, pretty(finished_json(a, "data:application/octet-stream;base64," + base64(a.bin), false)));
}

void write_glb(const fs::path& glb, const Asset& a) {
  std::vector<uint8_t> bytes = glb_bytes(finished_json(a, "", true), a.bin);
  write_bytes(glb, bytes.data(), bytes.size());
}

Json file_entry(const std::string& file, bool valid, bool loads) {
  return {{"file", file}, {"valid", valid}, {"loads", loads}};
}

Json asset_entry(const std::string& file, bool valid, const char* purpose, const std::string& bin, Json anims) {
  Json e = file_entry(file, valid, true);
  e["purpose"] = purpose;
  e["dependencies"] = {bin};
  e["animations"] = std::move(anims);
  return e;
}

uint64_t Rng::next() {
  // splitmix64 (Steele, Lea, Flood 2014).
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double Rng::uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }

}  // namespace gen
