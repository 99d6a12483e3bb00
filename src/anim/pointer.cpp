// The glTF Object Model's table of animatable properties (KhronosGroup/glTF
// specification/2.0/ObjectModel.adoc, and the extensions' own specs for the ranges), and the rules
// KHR_animation_pointer adds: accessor types per data type, STEP for bool.
#include "anim/pointer.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "io/json_util.h"

namespace anim {

namespace {

using io::Json;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kHalfPi = 1.57079632679489662f;

enum Flags : unsigned { kNone = 0, kDefault = 1, kOpenLo = 2, kQuat = 4 };

// "{}" stands for an array index. kDefault: the schema gives a default, so the property is defined
// whenever the object holding it is (KHR_animation_pointer "Operation").
struct Entry {
  const char* pattern;
  PointerType type;
  float lo, hi;
  unsigned flags;
};

// clang-format off
const Entry kTable[] = {
    // Core.
    {"/cameras/{}/orthographic/xmag", PointerType::Float, -kInf, kInf, kNone},
    {"/cameras/{}/orthographic/ymag", PointerType::Float, -kInf, kInf, kNone},
    {"/cameras/{}/orthographic/zfar", PointerType::Float, 0, kInf, kOpenLo},
    {"/cameras/{}/orthographic/znear", PointerType::Float, 0, kInf, kNone},
    {"/cameras/{}/perspective/aspectRatio", PointerType::Float, 0, kInf, kOpenLo},
    {"/cameras/{}/perspective/yfov", PointerType::Float, 0, kInf, kOpenLo},
    {"/cameras/{}/perspective/zfar", PointerType::Float, 0, kInf, kOpenLo},
    {"/cameras/{}/perspective/znear", PointerType::Float, 0, kInf, kOpenLo},
    {"/materials/{}/alphaCutoff", PointerType::Float, 0, kInf, kDefault},
    {"/materials/{}/emissiveFactor", PointerType::Float3, 0, 1, kDefault},
    {"/materials/{}/normalTexture/scale", PointerType::Float, -kInf, kInf, kDefault},
    {"/materials/{}/occlusionTexture/strength", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/pbrMetallicRoughness/baseColorFactor", PointerType::Float4, 0, 1, kDefault},
    {"/materials/{}/pbrMetallicRoughness/metallicFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/pbrMetallicRoughness/roughnessFactor", PointerType::Float, 0, 1, kDefault},
    {"/meshes/{}/weights", PointerType::FloatArray, -kInf, kInf, kDefault},
    {"/meshes/{}/weights/{}", PointerType::Float, -kInf, kInf, kDefault},
    {"/nodes/{}/weights/{}", PointerType::Float, -kInf, kInf, kDefault},
    // KHR_lights_punctual.
    {"/extensions/KHR_lights_punctual/lights/{}/color", PointerType::Float3, 0, 1, kDefault},
    {"/extensions/KHR_lights_punctual/lights/{}/intensity", PointerType::Float, 0, kInf, kDefault},
    {"/extensions/KHR_lights_punctual/lights/{}/range", PointerType::Float, 0, kInf, kOpenLo},
    {"/extensions/KHR_lights_punctual/lights/{}/spot/innerConeAngle", PointerType::Float, 0, kHalfPi, kDefault},
    {"/extensions/KHR_lights_punctual/lights/{}/spot/outerConeAngle", PointerType::Float, 0, kHalfPi, kDefault | kOpenLo},
    // KHR_materials_*.
    {"/materials/{}/extensions/KHR_materials_anisotropy/anisotropyStrength", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_anisotropy/anisotropyRotation", PointerType::Float, -kInf, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_clearcoat/clearcoatFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_clearcoat/clearcoatRoughnessFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_clearcoat/clearcoatNormalTexture/scale", PointerType::Float, -kInf, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_diffuse_transmission/diffuseTransmissionFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_diffuse_transmission/diffuseTransmissionColorFactor", PointerType::Float3, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_dispersion/dispersion", PointerType::Float, 0, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_emissive_strength/emissiveStrength", PointerType::Float, 0, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_ior/ior", PointerType::Float, 1, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceIor", PointerType::Float, 1, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceThicknessMinimum", PointerType::Float, 0, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_iridescence/iridescenceThicknessMaximum", PointerType::Float, 0, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_sheen/sheenColorFactor", PointerType::Float3, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_sheen/sheenRoughnessFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_specular/specularFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_specular/specularColorFactor", PointerType::Float3, 0, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_transmission/transmissionFactor", PointerType::Float, 0, 1, kDefault},
    {"/materials/{}/extensions/KHR_materials_volume/thicknessFactor", PointerType::Float, 0, kInf, kDefault},
    {"/materials/{}/extensions/KHR_materials_volume/attenuationDistance", PointerType::Float, 0, kInf, kDefault | kOpenLo},
    {"/materials/{}/extensions/KHR_materials_volume/attenuationColor", PointerType::Float3, 0, 1, kDefault},
    {"/materials/{}/extensions/ADOBE_materials_clearcoat_specular/clearcoatIor", PointerType::Float, -kInf, kInf, kDefault},
    {"/materials/{}/extensions/ADOBE_materials_clearcoat_specular/clearcoatSpecularFactor", PointerType::Float, -kInf, kInf, kDefault},
    {"/materials/{}/extensions/ADOBE_materials_clearcoat_tint/clearcoatTintFactor", PointerType::Float3, -kInf, kInf, kDefault},
    // Node extensions.
    {"/nodes/{}/extensions/KHR_node_visibility/visible", PointerType::Bool, -kInf, kInf, kDefault},
    {"/nodes/{}/extensions/KHR_node_selectability/selectable", PointerType::Bool, -kInf, kInf, kDefault},
    {"/nodes/{}/extensions/KHR_node_hoverability/hoverable", PointerType::Bool, -kInf, kInf, kDefault},
    {"/nodes/{}/extensions/EXT_lights_ies/multiplier", PointerType::Float, 0, kInf, kDefault},
    {"/nodes/{}/extensions/EXT_lights_ies/color", PointerType::Float3, 0, 1, kDefault},
    // EXT_lights_image_based.
    {"/extensions/EXT_lights_image_based/lights/{}/rotation", PointerType::Float4, -1, 1, kDefault | kQuat},
    {"/extensions/EXT_lights_image_based/lights/{}/intensity", PointerType::Float, 0, kInf, kDefault},
};
// clang-format on

// KHR_texture_transform on any textureInfo of a material (core or an extension's): "By
// definition, this extension applies to all properties of textureInfo type".
const Entry kTextureTransform[] = {
    {"offset", PointerType::Float2, -kInf, kInf, kDefault},
    {"rotation", PointerType::Float, -kInf, kInf, kDefault},
    {"scale", PointerType::Float2, -kInf, kInf, kDefault},
};

// RFC 6901: tokens split at '/', then "~1" -> "/" and "~0" -> "~". False for a malformed pointer.
bool split_pointer(const std::string& p, std::vector<std::string>* tokens) {
  if (p.empty() || p[0] != '/') return false;
  size_t at = 1;
  while (true) {
    const size_t end = p.find('/', at);
    const std::string raw = p.substr(at, end == std::string::npos ? std::string::npos : end - at);
    std::string t;
    for (size_t i = 0; i < raw.size(); ++i) {
      if (raw[i] != '~') {
        t += raw[i];
        continue;
      }
      if (i + 1 >= raw.size() || (raw[i + 1] != '0' && raw[i + 1] != '1')) return false;
      t += raw[++i] == '1' ? '/' : '~';
    }
    tokens->push_back(std::move(t));
    if (end == std::string::npos) return true;
    at = end + 1;
  }
}

// An array index as RFC 6901 writes it: "0", or digits without a leading zero.
bool is_index(const std::string& t) {
  if (t.empty() || t.size() > 9 || (t.size() > 1 && t[0] == '0')) return false;
  return std::all_of(t.begin(), t.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool matches(const char* pattern, const std::vector<std::string>& tokens) {
  std::vector<std::string> want;
  split_pointer(pattern, &want);
  if (want.size() != tokens.size()) return false;
  for (size_t i = 0; i < want.size(); ++i)
    if (want[i] == "{}" ? !is_index(tokens[i]) : want[i] != tokens[i]) return false;
  return true;
}

// The table entry for the tokens, or nullptr. *pattern gets the template it matched.
const Entry* find_entry(const std::vector<std::string>& tokens, std::string* pattern) {
  for (const Entry& e : kTable)
    if (matches(e.pattern, tokens)) {
      *pattern = e.pattern;
      return &e;
    }
  // /materials/{}/.../<name>Texture/extensions/KHR_texture_transform/<property>
  const size_t n = tokens.size();
  if (n >= 6 && tokens[0] == "materials" && is_index(tokens[1]) && tokens[n - 3] == "extensions" &&
      tokens[n - 2] == "KHR_texture_transform" && tokens[n - 4].size() > 7 &&
      tokens[n - 4].compare(tokens[n - 4].size() - 7, 7, "Texture") == 0)
    for (const Entry& e : kTextureTransform)
      if (tokens[n - 1] == e.pattern) {
        *pattern = "/materials/{}/";
        for (size_t i = 2; i + 1 < n; ++i) *pattern += tokens[i] + "/";
        *pattern += tokens[n - 1];
        return &e;
      }
  return nullptr;
}

int components_of(PointerType t) {
  switch (t) {
    case PointerType::Float2: return 2;
    case PointerType::Float3: return 3;
    case PointerType::Float4: return 4;
    default: return 1;
  }
}

// Whether a JSON value has the property's type.
bool json_fits(const Json& v, PointerType t) {
  if (t == PointerType::Bool) return v.is_boolean();
  if (t == PointerType::Float) return v.is_number();
  if (!v.is_array()) return false;
  if (t != PointerType::FloatArray && v.size() != size_t(components_of(t))) return false;
  return std::all_of(v.begin(), v.end(), [](const Json& x) { return x.is_number(); });
}

// Morph targets of a mesh: the largest count over its primitives.
int mesh_targets(const Json& mesh) {
  int count = 0;
  if (const Json* prims = io::member(mesh, "primitives"); prims && prims->is_array())
    for (const Json& p : *prims)
      if (const Json* t = io::member(p, "targets"); t && t->is_array()) count = std::max(count, int(t->size()));
  return count;
}

}  // namespace

const char* pointer_type_name(PointerType t) {
  switch (t) {
    case PointerType::Float: return "float";
    case PointerType::Float2: return "float2";
    case PointerType::Float3: return "float3";
    case PointerType::Float4: return "float4";
    case PointerType::FloatArray: return "float[]";
    case PointerType::Bool: return "bool";
  }
  return "?";
}

PointerProperty resolve_pointer(const Json& doc, const std::string& pointer) {
  PointerProperty p;
  std::vector<std::string> tokens;
  if (!split_pointer(pointer, &tokens)) return p.problem = "is not a JSON pointer (RFC 6901)", p;
  if (std::find(tokens.begin(), tokens.end(), "extras") != tokens.end())
    return p.problem = "targets extras, whose meaning is application specific", p;
  const Entry* e = find_entry(tokens, &p.property);
  if (!e) return p.problem = "is not an animatable property of the glTF Object Model", p;
  p.type = e->type;
  p.components = components_of(e->type);
  p.lo = e->lo, p.hi = e->hi;
  p.lo_open = e->flags & kOpenLo;
  p.quaternion = e->flags & kQuat;

  // Walk the document to the object that holds the property.
  const Json* at = &doc;
  std::string walked;
  for (size_t i = 0; i + 1 < tokens.size(); ++i) {
    const std::string& t = tokens[i];
    const Json* next = nullptr;
    if (at->is_array() && is_index(t) && std::stoul(t) < at->size()) next = &(*at)[std::stoul(t)];
    else if (at->is_object()) next = io::member(*at, t.c_str());
    walked += "/" + t;
    if (!next) return p.problem = "names " + walked + ", which the file does not have", p;
    if (at->is_array()) {
      p.target = walked.substr(1, walked.rfind('/') - 1) + "[" + t + "]";
      if (const std::string name = io::get_string(*next, "name"); !name.empty()) p.target += " \"" + name + "\"";
    }
    at = next;
  }
  const std::string& last = tokens.back();
  if (p.type == PointerType::FloatArray || (tokens.size() >= 2 && tokens[tokens.size() - 2] == "weights")) {
    // Weights: as long as the mesh's morph target count (a node's: its mesh's).
    const Json* owner = &doc.at(tokens[0]).at(std::stoul(tokens[1]));
    if (tokens[0] == "nodes") {
      const Json* m = io::member(*owner, "mesh");
      const Json* meshes = io::member(doc, "meshes");
      owner = m && m->is_number_unsigned() && meshes && meshes->is_array() && m->get<size_t>() < meshes->size()
                  ? &(*meshes)[m->get<size_t>()] : nullptr;
    }
    p.array_length = owner ? mesh_targets(*owner) : 0;
    if (p.array_length == 0) return p.problem = "targets morph weights of a mesh without morph targets", p;
    if (p.type == PointerType::Float && std::stoul(last) >= size_t(p.array_length))
      return p.problem = "names weight " + last + " of " + std::to_string(p.array_length) + " morph targets", p;
    p.resolved = true;
    return p;
  }
  const Json* value = io::member(*at, last.c_str());
  if (!value && !(e->flags & kDefault))
    return p.problem = "names " + pointer + ", which the file does not define (the property has no default)", p;
  if (value && !json_fits(*value, p.type))
    return p.problem = "names a value that is not a " + std::string(pointer_type_name(p.type)), p;
  p.resolved = true;
  return p;
}

std::string check_pointer_output(const PointerProperty& p, int component_type, bool normalized, int components, int width,
                                 io::Interpolation interpolation) {
  const std::string type = pointer_type_name(p.type);
  if (p.type == PointerType::Bool) {
    if (component_type != io::kUnsignedByte || normalized)
      return "bool output must be unsigned bytes, not normalized (KHR_animation_pointer)";
    if (interpolation != io::Interpolation::Step) return "bool output must use STEP interpolation";
  }
  if (components != p.components)
    return type + " needs " + std::to_string(p.components) + " component" + (p.components == 1 ? "" : "s") +
           " per element, the output accessor has " + std::to_string(components);
  const int want = p.type == PointerType::FloatArray ? p.array_length : p.components;
  if (width != want)
    return type + " needs " + std::to_string(want) + " values per key (the morph target count), the output has " +
           std::to_string(width);
  return "";
}

size_t clamp_to_property(const PointerProperty& p, std::span<const float> source_values, int width, io::Interpolation output,
                         std::span<const float> times, std::span<float> values) {
  if (!p.constrained() || p.quaternion || width <= 0) return 0;
  const size_t w = size_t(width);
  // The range, per component, widened to the source's own extremes.
  std::vector<float> lo(w, p.lo), hi(w, p.hi);
  for (size_t i = 0; i < source_values.size(); ++i) {
    lo[i % w] = std::min(lo[i % w], source_values[i]);
    hi[i % w] = std::max(hi[i % w], source_values[i]);
  }
  for (size_t c = 0; c < w; ++c)
    if (p.lo_open && lo[c] == p.lo) lo[c] = std::nextafter(p.lo, kInf);
  const bool cubic = output == io::Interpolation::CubicSpline;
  const size_t per = cubic ? 3 * w : w, keys = values.size() / per;
  size_t changed = 0;
  auto value = [&](size_t k, size_t c) -> float& { return values[k * per + (cubic ? w : 0) + c]; };
  for (size_t k = 0; k < keys; ++k)
    for (size_t c = 0; c < w; ++c) {
      float& v = value(k, c);
      const float legal = std::clamp(v, lo[c], hi[c]);
      changed += legal != v;
      v = legal;
    }
  if (!cubic || times.size() != keys) return changed;
  // Hermite on [0, 1]: p(s) = h00 p0 + h01 p1 + dt (h10 m0 + h11 m1). Against each bound the first
  // two terms keep a margin of h00 d0 + h01 d1 (d: a key's distance to that bound); h10 = s (1 - s)^2
  // >= 0 is at most h00 / 3 and -h11 = s^2 (1 - s) at most h01 / 3, so a tangent that points towards
  // a bound (m0 > 0 or m1 < 0 towards hi) keeps within range when dt |m| <= 1.5 d at its end. A key
  // on a bound gets a zero tangent on the side that would leave it; tangents pointing inwards stay.
  for (size_t k = 0; k + 1 < keys; ++k) {
    const double dt = double(times[k + 1]) - times[k];
    for (size_t c = 0; c < w; ++c) {
      float* m0 = &values[k * per + 2 * w + c];  // out-tangent of key k
      float* m1 = &values[(k + 1) * per + c];    // in-tangent of key k + 1
      const double a = value(k, c), b = value(k + 1, c);
      const double l0 = 1.5 * std::max(0.0, (*m0 > 0 ? hi[c] - a : a - lo[c])) / dt;
      const double l1 = 1.5 * std::max(0.0, (*m1 < 0 ? hi[c] - b : b - lo[c])) / dt;
      for (const auto& [m, limit] : {std::pair<float*, double>{m0, l0}, {m1, l1}}) {
        const float legal = float(std::clamp(double(*m), -limit, limit));
        changed += legal != *m;
        *m = legal;
      }
    }
  }
  return changed;
}

}  // namespace anim
