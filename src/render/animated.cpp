#include "render/animated.h"

#include <cstdlib>
#include <string>

#include "io/json_util.h"

namespace render {

namespace {

constexpr const char* kBaseColor = "/materials/{}/pbrMetallicRoughness/baseColorFactor";
constexpr const char* kCutoff = "/materials/{}/alphaCutoff";
constexpr const char* kVisible = "/nodes/{}/extensions/KHR_node_visibility/visible";

// The object index of "/materials/N/..." or "/nodes/N/...": the second token, -1 if not a number.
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

// One sampled value onto a look.
void apply(const anim::Track& t, const float* v, Look* look) {
  const int i = pointer_index(t.pointer);
  if (t.property.property == kVisible) {
    if (i >= 0 && size_t(i) < look->hidden.size()) look->hidden[i] = v[0] == 0;
    return;
  }
  if (i < 0 || size_t(i) >= look->materials.size()) return;
  Material& m = look->materials[i];
  if (t.property.property == kBaseColor) m.base_color = glm::vec4(v[0], v[1], v[2], v[3]);
  else if (t.property.property == kCutoff) m.cutoff = v[0];
}

}  // namespace

bool draws_property(const anim::Track& t) {
  if (!t.is_property() || !t.property.resolved) return false;
  const std::string& p = t.property.property;
  return p == kBaseColor || p == kCutoff || p == kVisible;
}

std::string sample_looks(const io::Document& doc, const anim::Rig& rig, const anim::Clip* clip,
                         const anim::CurveSettings& curves, std::span<const double> times, Looks* out) {
  out->hidden = static_hidden(doc, rig.nodes.size());
  out->drawn.tracks.clear();
  out->sampled.clear();
  // Only the drawn tracks are sampled: a property render ignores cannot fail a sheet.
  if (clip)
    for (const anim::Track& t : clip->tracks)
      if (draws_property(t)) out->drawn.tracks.push_back(t);
  out->any = out->materials = false;
  for (char h : out->hidden) out->any = out->any || h;
  out->any = out->any || !out->drawn.tracks.empty();
  if (out->drawn.tracks.empty()) return "";
  if (std::string e = anim::sample_clip(out->drawn, curves, times, &out->sampled, true); !e.empty()) return e;
  for (anim::Sampled& s : out->sampled) {
    // Clamped into the property's range as bake writes it (and sample prints it).
    anim::clamp_to_property(s.track->property, s.track->values, s.track->width, io::Interpolation::Linear, {}, s.values);
    out->materials = out->materials || s.track->property.property != kVisible;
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
  for (const anim::Sampled& s : looks.sampled) apply(*s.track, s.values.data() + i * size_t(s.track->width), out);
  hide_descendants(rig, &out->hidden);
}

}  // namespace render
