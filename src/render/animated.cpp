#include "render/animated.h"

#include <cstdlib>
#include <string>

#include "io/json_util.h"

namespace render {

namespace {

// The Object Model templates (anim/pointer.h PointerProperty::property) that render draws.
struct Entry {
  const char* property;
  Drawn field;
};
const Entry kDrawn[] = {
    {"/materials/{}/pbrMetallicRoughness/baseColorFactor", Drawn::BaseColor},
    {"/materials/{}/alphaCutoff", Drawn::Cutoff},
    {"/materials/{}/emissiveFactor", Drawn::Emissive},
    {"/materials/{}/extensions/KHR_materials_emissive_strength/emissiveStrength", Drawn::EmissiveStrength},
    {"/materials/{}/pbrMetallicRoughness/metallicFactor", Drawn::Metallic},
    {"/materials/{}/pbrMetallicRoughness/roughnessFactor", Drawn::Roughness},
    {"/materials/{}/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/offset", Drawn::BaseOffset},
    {"/materials/{}/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/scale", Drawn::BaseScale},
    {"/materials/{}/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/rotation", Drawn::BaseRotation},
    {"/materials/{}/emissiveTexture/extensions/KHR_texture_transform/offset", Drawn::EmissiveOffset},
    {"/materials/{}/emissiveTexture/extensions/KHR_texture_transform/scale", Drawn::EmissiveScale},
    {"/materials/{}/emissiveTexture/extensions/KHR_texture_transform/rotation", Drawn::EmissiveRotation},
    {"/nodes/{}/extensions/KHR_node_visibility/visible", Drawn::Visible},
    {"/cameras/{}/perspective/yfov", Drawn::Yfov},
    {"/cameras/{}/perspective/znear", Drawn::PerspectiveZnear},
    {"/cameras/{}/perspective/zfar", Drawn::PerspectiveZfar},
    {"/cameras/{}/orthographic/xmag", Drawn::Xmag},
    {"/cameras/{}/orthographic/ymag", Drawn::Ymag},
    {"/cameras/{}/orthographic/znear", Drawn::OrthographicZnear},
    {"/cameras/{}/orthographic/zfar", Drawn::OrthographicZfar},
};

bool is_camera(Drawn f) { return f >= Drawn::Yfov; }

// The object index of "/materials/N/...", "/nodes/N/..." or "/cameras/N/...": the second token,
// -1 if not a number.
int pointer_index(const std::string& pointer) {
  const size_t a = pointer.find('/', 1);
  if (a == std::string::npos) return -1;
  char* end = nullptr;
  const long n = std::strtol(pointer.c_str() + a + 1, &end, 10);
  return end != pointer.c_str() + a + 1 && *end == '/' && n >= 0 && n < (1L << 30) ? int(n) : -1;
}

// KHR_node_visibility's static `visible` (default true) per node.
std::vector<char> static_hidden(const io::Document& doc, size_t nodes) {
  std::vector<char> hidden(nodes, 0);
  const io::Json* list = io::member(doc.json, "nodes");
  if (!list || !list->is_array()) return hidden;
  for (size_t n = 0; n < nodes && n < list->size(); ++n) {
    const io::Json* ext = io::member((*list)[n], "extensions");
    const io::Json* vis = ext ? io::member(*ext, "KHR_node_visibility") : nullptr;
    const io::Json* v = vis ? io::member(*vis, "visible") : nullptr;
    hidden[n] = v && v->is_boolean() && !v->get<bool>();
  }
  return hidden;
}

// Hidden nodes hide their subtree (KHR_node_visibility): rig.order lists parents first.
void hide_descendants(const anim::Rig& rig, std::vector<char>* hidden) {
  for (int n : rig.order)
    if (rig.nodes[n].parent >= 0 && (*hidden)[rig.nodes[n].parent]) (*hidden)[n] = 1;
}

// One sampled material value onto a material.
void apply_material(Drawn field, const float* v, Material& m) {
  switch (field) {
    case Drawn::BaseColor: m.base_color = glm::vec4(v[0], v[1], v[2], v[3]); break;
    case Drawn::Cutoff: m.cutoff = v[0]; break;
    case Drawn::Emissive: m.emissive = glm::vec3(v[0], v[1], v[2]); break;
    case Drawn::EmissiveStrength: m.emissive_strength = v[0]; break;
    case Drawn::Metallic: m.metallic = v[0]; break;
    case Drawn::Roughness: m.roughness = v[0]; break;
    case Drawn::BaseOffset: m.texture_transform.offset = glm::vec2(v[0], v[1]); break;
    case Drawn::BaseScale: m.texture_transform.scale = glm::vec2(v[0], v[1]); break;
    case Drawn::BaseRotation: m.texture_transform.rotation = v[0]; break;
    case Drawn::EmissiveOffset: m.emissive_transform.offset = glm::vec2(v[0], v[1]); break;
    case Drawn::EmissiveScale: m.emissive_transform.scale = glm::vec2(v[0], v[1]); break;
    case Drawn::EmissiveRotation: m.emissive_transform.rotation = v[0]; break;
    default: break;
  }
}

}  // namespace

Drawn drawn_property(const anim::Track& t) {
  if (!t.is_property() || !t.property.resolved) return Drawn::None;
  for (const Entry& e : kDrawn)
    if (t.property.property == e.property) return e.field;
  return Drawn::None;
}

std::string sample_looks(const io::Document& doc, const anim::Rig& rig, const anim::Clip* clip,
                         const anim::CurveSettings& curves, std::span<const double> times, Looks* out) {
  out->hidden = static_hidden(doc, rig.nodes.size());
  out->drawn.tracks.clear();
  out->sampled.clear();
  out->fields.clear();
  // Only the drawn tracks are sampled: a property render ignores cannot fail a sheet.
  if (clip)
    for (const anim::Track& t : clip->tracks)
      if (draws_property(t)) out->drawn.tracks.push_back(t);
  out->any = out->materials = false;
  for (char h : out->hidden) out->any = out->any || h;
  if (out->drawn.tracks.empty()) return "";
  if (std::string e = anim::sample_clip(out->drawn, curves, times, &out->sampled, true); !e.empty()) return e;
  for (anim::Sampled& s : out->sampled) {
    // Clamped into the property's range as bake writes it (and sample prints it).
    anim::clamp_to_property(s.track->property, s.track->values, s.track->width, io::Interpolation::Linear, {}, s.values);
    const Drawn f = drawn_property(*s.track);
    out->fields.push_back(f);
    out->any = out->any || !is_camera(f);
    out->materials = out->materials || (f != Drawn::Visible && !is_camera(f));
  }
  return "";
}

void look_at(const Looks& looks, const anim::Rig& rig, const Meshes& meshes, size_t i, Look* out) {
  if (!looks.any) {
    out->materials.clear();
    out->hidden.clear();
    return;
  }
  // Each track rewrites its own field every tile and nothing else changes, so a look reused for
  // the next tile copies the materials once, not once per tile.
  if (!looks.materials) out->materials.clear();
  else if (out->materials.size() != meshes.materials.size()) out->materials = meshes.materials;
  out->hidden = looks.hidden;
  for (size_t k = 0; k < looks.sampled.size(); ++k) {
    const anim::Sampled& s = looks.sampled[k];
    const Drawn f = looks.fields[k];
    const float* v = s.values.data() + i * size_t(s.track->width);
    const int at = pointer_index(s.track->pointer);
    if (f == Drawn::Visible) {
      if (at >= 0 && size_t(at) < out->hidden.size()) out->hidden[at] = v[0] == 0;
    } else if (!is_camera(f) && at >= 0 && size_t(at) < out->materials.size()) {
      apply_material(f, v, out->materials[at]);
    }
  }
  hide_descendants(rig, &out->hidden);
}

Lens read_lens(const io::Json& doc, int camera) {
  Lens lens;
  const io::Json* cams = io::member(doc, "cameras");
  if (!cams || !cams->is_array() || camera < 0 || size_t(camera) >= cams->size()) return lens;
  const io::Json& cam = (*cams)[camera];
  auto num = [](const io::Json* o, const char* k, float d) {
    const io::Json* v = o ? io::member(*o, k) : nullptr;
    return v && v->is_number() ? v->get<float>() : d;
  };
  if (const io::Json* o = io::member(cam, "orthographic")) {
    lens.orthographic = true;
    lens.xmag = num(o, "xmag", 1);
    lens.ymag = num(o, "ymag", 1);
    lens.znear = num(o, "znear", 0.01f);
    lens.zfar = num(o, "zfar", 100);
  } else {
    const io::Json* p = io::member(cam, "perspective");
    lens.yfov = num(p, "yfov", 0.8f);
    lens.znear = num(p, "znear", 0.01f);
    lens.zfar = num(p, "zfar", 0);
  }
  return lens;
}

void lens_at(const Looks& looks, int camera, size_t i, Lens* lens) {
  for (size_t k = 0; k < looks.sampled.size(); ++k) {
    const Drawn f = looks.fields[k];
    if (!is_camera(f) || pointer_index(looks.sampled[k].track->pointer) != camera) continue;
    const float v = looks.sampled[k].values[i];  // every lens parameter is one float
    const bool ortho = f >= Drawn::Xmag;
    if (ortho != lens->orthographic) continue;  // the other type's object: not this camera's lens
    switch (f) {
      case Drawn::Yfov: lens->yfov = v; break;
      case Drawn::PerspectiveZnear: case Drawn::OrthographicZnear: lens->znear = v; break;
      case Drawn::PerspectiveZfar: case Drawn::OrthographicZfar: lens->zfar = v; break;
      case Drawn::Xmag: lens->xmag = v; break;
      case Drawn::Ymag: lens->ymag = v; break;
      default: break;
    }
  }
}

}  // namespace render
