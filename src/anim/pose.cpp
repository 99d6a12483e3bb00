#include "anim/pose.h"

#include <algorithm>
#include <cstring>

#include <glm/gtc/type_ptr.hpp>

#include "interp/curve.h"
#include "io/error.h"
#include "io/json_util.h"
#include "math/quat.h"
#include "math/trs.h"

namespace anim {

namespace {

bool read_numbers(const io::Json& obj, const char* key, float* out, size_t n) {
  const io::Json* v = io::member(obj, key);
  if (!v || !v->is_array() || v->size() != n) return false;
  for (size_t i = 0; i < n; ++i) {
    if (!(*v)[i].is_number()) return false;
    out[i] = (*v)[i].get<float>();
  }
  return true;
}

int index_member(const io::Json& obj, const char* key, size_t limit, const std::string& file, const std::string& place) {
  if (!io::member(obj, key)) return -1;
  const uint64_t i = io::get_uint(obj, key, file, place, false);
  if (i >= limit) io::fail(file, place + "." + key, "index " + std::to_string(i) + " out of range");
  return int(i);
}

// M = T * R * S (glTF 2.0, 3.5.3: node transforms), rotation normalized first.
glm::mat4 trs_matrix(const Trs& t) { return math::trs_to_matrix(t.translation, t.rotation, t.scale); }

// The arrays a rig is read from; an absent one is empty, a present one must be an array.
struct RigSource {
  const io::Document& doc;
  std::string file;
  const io::Json& array(const char* key) const {
    static const io::Json kEmpty = io::Json::array();
    const io::Json* a = io::member(doc.json, key);
    if (!a) return kEmpty;
    io::array_size(*a, file, key);
    return *a;
  }
};

// Rest TRS, matrix, mesh, skin, camera and rest morph weights of every node.
void read_nodes(const RigSource& src, Rig* rig) {
  const io::Json& nodes = src.array("nodes");
  const io::Json& meshes = src.array("meshes");
  // Morph target count per mesh: the largest over its primitives.
  std::vector<size_t> targets(meshes.size(), 0);
  std::vector<std::vector<float>> mesh_weights(meshes.size());
  for (size_t m = 0; m < meshes.size(); ++m) {
    if (const io::Json* prims = io::member(meshes[m], "primitives"); prims && prims->is_array())
      for (const auto& p : *prims)
        if (const io::Json* t = io::member(p, "targets"); t && t->is_array()) targets[m] = std::max(targets[m], t->size());
    if (const io::Json* w = io::member(meshes[m], "weights"); w && w->is_array())
      for (const auto& x : *w) mesh_weights[m].push_back(x.is_number() ? x.get<float>() : 0.0f);
  }
  rig->nodes.resize(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i) {
    const io::Json& n = nodes[i];
    const std::string place = "nodes[" + std::to_string(i) + "]";
    Rig::Node& node = rig->nodes[i];
    node.name = io::get_string(n, "name");
    read_numbers(n, "translation", &node.rest.translation.x, 3);
    float q[4];
    if (read_numbers(n, "rotation", q, 4)) node.rest.rotation = math::quat_from_gltf(q);
    read_numbers(n, "scale", &node.rest.scale.x, 3);
    float m[16];
    if (read_numbers(n, "matrix", m, 16)) {
      node.has_matrix = true;
      node.matrix = glm::make_mat4(m);  // column-major, as glTF stores it
    }
    node.mesh = index_member(n, "mesh", meshes.size(), src.file, place);
    node.skin = index_member(n, "skin", src.array("skins").size(), src.file, place);
    node.camera = index_member(n, "camera", src.array("cameras").size(), src.file, place);
    if (node.mesh >= 0) {
      // Every node on a mesh holds its morph weights, and so does every pose: many nodes on a mesh
      // of many targets count against the document's bound before they are made.
      if (!io::spend(src.doc, targets[node.mesh] * sizeof(float)))
        io::fail(src.file, place, "the morph weights of its mesh's " + std::to_string(targets[node.mesh]) +
                                      " targets, held by every node on it, pass the memory bound for a file of " +
                                      std::to_string(src.doc.input_bytes) + " bytes (48 MiB + 7 x its size)");
      node.weights.assign(targets[node.mesh], 0.0f);
      const std::vector<float>& mw = mesh_weights[node.mesh];
      std::copy_n(mw.begin(), std::min(mw.size(), node.weights.size()), node.weights.begin());
      if (const io::Json* w = io::member(n, "weights"); w && w->is_array())
        for (size_t k = 0; k < w->size() && k < node.weights.size(); ++k)
          node.weights[k] = (*w)[k].is_number() ? (*w)[k].get<float>() : 0.0f;
    }
  }
}

// Parents from children lists, then every node ordered after its parent; a node never reached
// from a parentless one is on a cycle.
void read_hierarchy(const RigSource& src, Rig* rig) {
  const io::Json& nodes = src.array("nodes");
  for (size_t i = 0; i < nodes.size(); ++i) {
    const io::Json* children = io::member(nodes[i], "children");
    if (!children) continue;
    const std::string place = "nodes[" + std::to_string(i) + "].children";
    io::array_size(*children, src.file, place);
    for (const auto& c : *children) {
      if (!c.is_number_unsigned() || c.get<uint64_t>() >= nodes.size()) io::fail(src.file, place, "child index out of range");
      const size_t ci = c.get<uint64_t>();
      if (rig->nodes[ci].parent >= 0 || ci == i)
        io::fail(src.file, place, "node " + std::to_string(ci) + " has more than one parent");
      rig->nodes[ci].parent = int(i);
    }
  }
  std::vector<std::vector<int>> kids(nodes.size());
  for (size_t i = 0; i < nodes.size(); ++i)
    if (rig->nodes[i].parent >= 0) kids[rig->nodes[i].parent].push_back(int(i));
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (rig->nodes[i].parent >= 0) continue;
    size_t head = rig->order.size();
    rig->order.push_back(int(i));
    while (head < rig->order.size()) {
      for (int k : kids[rig->order[head]]) rig->order.push_back(k);
      ++head;
    }
  }
  if (rig->order.size() != nodes.size()) {
    std::vector<char> seen(nodes.size(), 0);
    for (int n : rig->order) seen[n] = 1;
    const size_t bad = std::find(seen.begin(), seen.end(), 0) - seen.begin();
    io::fail(src.file, "nodes[" + std::to_string(bad) + "]", "is part of a cycle in the node hierarchy");
  }
}

// Roots of the scene drawn: "scene", else scenes[0], else every parentless node.
void read_roots(const RigSource& src, Rig* rig) {
  const io::Json& scenes = src.array("scenes");
  const size_t node_count = rig->nodes.size();
  int scene = -1;
  if (io::member(src.doc.json, "scene")) scene = index_member(src.doc.json, "scene", scenes.size(), src.file, "");
  else if (!scenes.empty()) scene = 0;
  if (scene < 0) {
    for (size_t i = 0; i < node_count; ++i)
      if (rig->nodes[i].parent < 0) rig->roots.push_back(int(i));
    return;
  }
  const std::string place = "scenes[" + std::to_string(scene) + "]";
  if (const io::Json* sn = io::member(scenes[scene], "nodes")) {
    io::array_size(*sn, src.file, place + ".nodes");
    for (const auto& r : *sn) {
      if (!r.is_number_unsigned() || r.get<uint64_t>() >= node_count) io::fail(src.file, place + ".nodes", "index out of range");
      rig->roots.push_back(int(r.get<uint64_t>()));
    }
  }
}

// Joints and inverse bind matrices (identity when the accessor is absent).
void read_skins(const RigSource& src, Rig* rig) {
  const io::Json& skins = src.array("skins");
  const size_t node_count = rig->nodes.size();
  rig->skins.resize(skins.size());
  for (size_t s = 0; s < skins.size(); ++s) {
    const std::string place = "skins[" + std::to_string(s) + "]";
    const io::Json* joints = io::member(skins[s], "joints");
    if (!joints) io::fail(src.file, place + ".joints", "missing");
    io::array_size(*joints, src.file, place + ".joints");
    Rig::Skin& skin = rig->skins[s];
    for (const auto& j : *joints) {
      if (!j.is_number_unsigned() || j.get<uint64_t>() >= node_count) io::fail(src.file, place + ".joints", "index out of range");
      skin.joints.push_back(int(j.get<uint64_t>()));
    }
    skin.inverse_bind.assign(skin.joints.size(), glm::mat4(1.0f));
    const int ibm = index_member(skins[s], "inverseBindMatrices", src.array("accessors").size(), src.file, place);
    if (ibm >= 0) {
      const std::vector<float> m = io::read_accessor_floats(src.doc, ibm);
      if (m.size() < skin.joints.size() * 16)
        io::fail(src.file, place + ".inverseBindMatrices", "has fewer matrices than the skin has joints");
      for (size_t j = 0; j < skin.joints.size(); ++j) skin.inverse_bind[j] = glm::make_mat4(m.data() + j * 16);
    }
  }
}

}  // namespace

Rig read_rig(const io::Document& doc) {
  const RigSource src{doc, io::display_name(doc)};
  Rig rig;
  read_nodes(src, &rig);
  read_hierarchy(src, &rig);
  read_roots(src, &rig);
  read_skins(src, &rig);
  rig.pose_budget = doc.budget() - std::min(doc.budget(), doc.spent);
  return rig;
}

std::string sample_clip(const Clip& clip, const CurveSettings& settings, std::span<const double> times,
                        std::vector<Sampled>* out, bool all_tracks) {
  out->clear();
  for (size_t i = 1; i < times.size(); ++i)
    if (times[i] < times[i - 1]) return "sample times are not sorted";
  for (const Track& track : clip.tracks) {
    if (track.path == Path::Pointer && !all_tracks) continue;  // material or camera pointers: nothing to pose
    const std::string at = "animations[" + std::to_string(track.animation) + "] channels[" + std::to_string(track.channel) + "]";
    interp::Curve curve;
    if (std::string why = build_track_curve(track, settings, &curve); !why.empty()) return at + ": " + why;
    Sampled s;
    s.track = &track;
    s.values.resize(times.size() * track.width);
    const std::vector<double> held = held_times(curve, times);
    interp::SampleJob job;
    job.curve = &curve;
    job.times = held;
    job.values = s.values;
    if (!job.run()) return at + ": curve and sample sizes disagree";
    out->push_back(std::move(s));
  }
  return "";
}

bool rest_bounds(const io::Document& doc, const Rig& rig, glm::dvec3* lo, glm::dvec3* hi) {
  const Pose rest = rest_pose(rig);
  const io::Json* meshes = io::member(doc.json, "meshes");
  const io::Json* accessors = io::member(doc.json, "accessors");
  bool any = false;
  auto add = [&](const glm::dvec3& p) {
    *lo = any ? glm::min(*lo, p) : p;
    *hi = any ? glm::max(*hi, p) : p;
    any = true;
  };
  for (size_t n = 0; n < rig.nodes.size(); ++n) {
    const int m = rig.nodes[n].mesh;
    if (m < 0 || !meshes || !accessors || !accessors->is_array()) continue;
    const io::Json* prims = io::member((*meshes)[size_t(m)], "primitives");
    if (!prims || !prims->is_array()) continue;
    for (const io::Json& prim : *prims) {
      const io::Json* attrs = io::member(prim, "attributes");
      const io::Json* pos = attrs ? io::member(*attrs, "POSITION") : nullptr;
      if (!pos || !pos->is_number_unsigned() || pos->get<uint64_t>() >= accessors->size()) continue;
      const io::Json& acc = (*accessors)[pos->get<size_t>()];
      float mn[3], mx[3];
      if (!read_numbers(acc, "min", mn, 3) || !read_numbers(acc, "max", mx, 3)) continue;
      const glm::dmat4 w(rest.world[n]);
      for (int corner = 0; corner < 8; ++corner)
        add(glm::dvec3(w * glm::dvec4(corner & 1 ? mx[0] : mn[0], corner & 2 ? mx[1] : mn[1], corner & 4 ? mx[2] : mn[2], 1)));
    }
  }
  if (any) return true;
  for (size_t n = 0; n < rig.nodes.size(); ++n) add(glm::dvec3(rest.world[n][3]));
  if (!any) *lo = *hi = glm::dvec3(0);
  return false;
}

Pose rest_pose(const Rig& rig) {
  Pose pose;
  pose.local.resize(rig.nodes.size());
  pose.weights.resize(rig.nodes.size());
  for (size_t i = 0; i < rig.nodes.size(); ++i) {
    pose.local[i] = rig.nodes[i].rest;
    pose.weights[i] = rig.nodes[i].weights;
  }
  update_world(rig, &pose);
  return pose;
}

void update_world(const Rig& rig, Pose* pose) {
  pose->world.resize(rig.nodes.size());
  for (int n : rig.order) {
    const Rig::Node& node = rig.nodes[n];
    const glm::mat4 local = node.has_matrix ? node.matrix : trs_matrix(pose->local[n]);
    pose->world[n] = node.parent >= 0 ? pose->world[node.parent] * local : local;
  }
  pose->joints.resize(rig.skins.size());
  for (size_t s = 0; s < rig.skins.size(); ++s) {
    const Rig::Skin& skin = rig.skins[s];
    pose->joints[s].resize(skin.joints.size());
    // glTF 3.7.3.3: jointMatrix = globalTransform(joint) * inverseBindMatrix(joint).
    for (size_t j = 0; j < skin.joints.size(); ++j) pose->joints[s][j] = pose->world[skin.joints[j]] * skin.inverse_bind[j];
  }
}

namespace {

// What one Pose of the rig holds once PoseJob has filled it (vectors' own storage included).
double pose_bytes(const Rig& rig) {
  double bytes = sizeof(Pose) + double(rig.nodes.size()) * (sizeof(Trs) + sizeof(std::vector<float>) + sizeof(glm::mat4));
  for (const Rig::Node& n : rig.nodes) bytes += double(n.weights.size()) * sizeof(float);
  for (const Rig::Skin& s : rig.skins) bytes += sizeof(std::vector<glm::mat4>) + double(s.joints.size()) * sizeof(glm::mat4);
  return bytes;
}

}  // namespace

std::string PoseJob::validate() const {
  if (!rig) return "no rig";
  // Poses at every time of every node: a deep hierarchy sampled at many times is refused before
  // anything is filled, within what the document's memory bound had left for it.
  if (const double need = double(poses.size() + 1) * pose_bytes(*rig); need > double(rig->pose_budget))
    return std::to_string(poses.size()) + " poses of " + std::to_string(rig->nodes.size()) + " nodes would need " +
           std::to_string(uint64_t(need / (1 << 20)) + 1) +
           " MiB, past the memory bound for this file (48 MiB + 7 x its size): sample fewer times";
  for (const Sampled& s : tracks) {
    if (!s.track) return "a sampled track without its track";
    if (s.values.size() != poses.size() * size_t(s.track->width)) return "sampled values do not match the pose count";
  }
  return "";
}

void PoseJob::run() const {
  const Pose rest = rest_pose(*rig);
  for (Pose& p : poses) {
    p.local = rest.local;
    p.weights = rest.weights;
  }
  const int node_count = int(rig->nodes.size());
  for (const Sampled& s : tracks) {
    const int node = s.track->node;
    const Path path = s.track->path;
    if (path == Path::Pointer || node < 0 || node >= node_count || rig->nodes[node].has_matrix) continue;
    const int w = s.track->width;
    for (size_t i = 0; i < poses.size(); ++i) {
      const float* v = s.values.data() + i * w;
      Trs& t = poses[i].local[node];
      switch (path) {
        case Path::Translation: t.translation = glm::vec3(v[0], v[1], v[2]); break;
        case Path::Rotation: t.rotation = math::quat_from_gltf(v); break;
        case Path::Scale: t.scale = glm::vec3(v[0], v[1], v[2]); break;
        case Path::Weights: {
          std::vector<float>& weights = poses[i].weights[node];
          std::copy_n(v, std::min<size_t>(w, weights.size()), weights.begin());
          break;
        }
        case Path::Pointer: break;
      }
    }
  }
  for (Pose& p : poses) update_world(*rig, &p);
}

}  // namespace anim
