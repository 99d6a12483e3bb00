// draco.gltf: a KHR_draco_mesh_compression box (POSITION, NORMAL, TEXCOORD_0) with an animation;
// draco_broken.gltf: the same file with the Draco bytes corrupted, which tinygltf alone would
// silently leave undecoded.
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <draco/compression/decode.h>
#include <draco/compression/encode.h>
#include <draco/mesh/mesh.h>

#include "gen.h"

namespace gen {

namespace {

struct DracoBox {
  std::vector<uint8_t> bytes;
  int position_id = -1, normal_id = -1, uv_id = -1;
  int points = 0, faces = 0;
  std::vector<float> min, max;  // decoded POSITION bounds (the quantized values a reader gets)
};

int add_attribute(draco::Mesh& mesh, draco::GeometryAttribute::Type type, int components,
                  const std::vector<float>& values) {
  draco::GeometryAttribute ga;
  ga.Init(type, nullptr, uint8_t(components), draco::DT_FLOAT32, false, sizeof(float) * components, 0);
  int id = mesh.AddAttribute(ga, true, mesh.num_points());
  draco::PointAttribute* att = mesh.attribute(id);
  for (uint32_t i = 0; i < mesh.num_points(); ++i)
    att->SetAttributeValue(draco::AttributeValueIndex(i), &values[size_t(i) * components]);
  return att->unique_id();
}

DracoBox encode_box() {
  MeshData box = make_box(0.5f, 0.5f, 0.5f);
  std::vector<float> uvs;
  for (int f = 0; f < 6; ++f) uvs.insert(uvs.end(), {0, 1, 1, 1, 1, 0, 0, 0});

  draco::Mesh mesh;
  mesh.set_num_points(uint32_t(box.positions.size() / 3));
  DracoBox out;
  out.position_id = add_attribute(mesh, draco::GeometryAttribute::POSITION, 3, box.positions);
  out.normal_id = add_attribute(mesh, draco::GeometryAttribute::NORMAL, 3, box.normals);
  out.uv_id = add_attribute(mesh, draco::GeometryAttribute::TEX_COORD, 2, uvs);
  for (size_t i = 0; i < box.indices.size(); i += 3)
    mesh.AddFace({draco::PointIndex(box.indices[i]), draco::PointIndex(box.indices[i + 1]),
                  draco::PointIndex(box.indices[i + 2])});

  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 14);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::NORMAL, 10);
  encoder.SetAttributeQuantization(draco::GeometryAttribute::TEX_COORD, 12);
  draco::EncoderBuffer buffer;
  draco::Status status = encoder.EncodeMeshToBuffer(mesh, &buffer);
  if (!status.ok()) throw std::runtime_error(std::string("draco encode: ") + status.error_msg());
  out.bytes.assign(buffer.data(), buffer.data() + buffer.size());

  // The accessors must describe the decoded mesh: Draco may reorder and merge points, and
  // quantization moves positions, so count and bounds come from decoding our own bytes.
  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(out.bytes.data()), out.bytes.size());
  draco::Decoder decoder;
  auto decoded = decoder.DecodeMeshFromBuffer(&in);
  if (!decoded.ok()) throw std::runtime_error("draco decode of our own box failed");
  const draco::Mesh& m = *decoded.value();
  out.points = int(m.num_points());
  out.faces = int(m.num_faces());
  const draco::PointAttribute* pos = m.GetAttributeByUniqueId(uint32_t(out.position_id));
  out.min.assign(3, 1e30f);
  out.max.assign(3, -1e30f);
  for (uint32_t i = 0; i < m.num_points(); ++i) {
    float p[3];
    pos->ConvertValue<float>(pos->mapped_index(draco::PointIndex(i)), 3, p);
    for (int c = 0; c < 3; ++c) out.min[c] = std::min(out.min[c], p[c]), out.max[c] = std::max(out.max[c], p[c]);
  }
  return out;
}

bool decodes(const std::vector<uint8_t>& bytes) {
  draco::DecoderBuffer in;
  in.Init(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  draco::Decoder decoder;
  return decoder.DecodeMeshFromBuffer(&in).ok();
}

Json floats(const std::vector<float>& v) {
  Json j = Json::array();
  for (float f : v) j.push_back(double(f));
  return j;
}

Asset draco_scene(const DracoBox& box, const std::vector<uint8_t>& bytes, Json& anims) {
  Asset a = new_asset();
  use_extension(a, "KHR_draco_mesh_compression", true);
  int material = add_material(a, "blue", 0.15f, 0.3f, 0.85f);
  int view = add_view(a, append(a, bytes), bytes.size());
  int pos = push(a, "accessors", {{"componentType", kFloat}, {"count", box.points}, {"type", "VEC3"},
                                  {"min", floats(box.min)}, {"max", floats(box.max)}});
  int nrm = push(a, "accessors", {{"componentType", kFloat}, {"count", box.points}, {"type", "VEC3"}});
  int uv = push(a, "accessors", {{"componentType", kFloat}, {"count", box.points}, {"type", "VEC2"}});
  int idx = push(a, "accessors", {{"componentType", kUShort}, {"count", box.faces * 3}, {"type", "SCALAR"}});
  Json prim = {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}},
               {"indices", idx},
               {"material", material},
               {"extensions",
                {{"KHR_draco_mesh_compression",
                  {{"bufferView", view},
                   {"attributes", {{"POSITION", box.position_id}, {"NORMAL", box.normal_id},
                                   {"TEXCOORD_0", box.uv_id}}}}}}}};
  int mesh = push(a, "meshes", {{"name", "draco_box"}, {"primitives", Json::array({prim})}});
  int node = add_node(a, {{"name", "draco_box"}, {"mesh", mesh}});
  set_scene(a, {node});

  AnimBuilder anim{"spin"};
  ChannelSpec r = channel(node, "rotation", "LINEAR", 4);
  r.keys.times = uniform_times(5, 0.5);
  for (float t : r.keys.times) push_quat(r.keys.values, axis_angle(0, 1, 0, kPi / 2 * t));
  r.formula = "rotation = axis y, angle (pi/2) t, t = 0, 0.5 .. 2";
  add_channel(a, anim, r);
  ChannelSpec t = channel(node, "translation", "LINEAR", 3);
  t.keys.times = uniform_times(3, 1.0);
  t.keys.values = {0, 0, 0, 0, 0.5f, 0, 0, 0, 0};
  t.formula = "translation listed (0,0,0) (0,0.5,0) (0,0,0) at t = 0, 1, 2";
  add_channel(a, anim, t);
  add_animation(a, anim, anims);
  return a;
}

}  // namespace

void write_draco_assets(Out& out) {
  DracoBox box = encode_box();
  Json anims = Json::array();
  Asset good = draco_scene(box, box.bytes, anims);
  write_gltf(out.dir / "draco.gltf", good, "draco.bin");

  // Corrupt the "DRACO" magic: a decoder rejects it at once (no reliance on how a damaged body
  // happens to decode), and the file is otherwise identical.
  std::vector<uint8_t> broken = box.bytes;
  std::memcpy(broken.data(), "XXXXX", 5);
  if (decodes(broken)) throw std::logic_error("corrupted Draco bytes still decode");
  Json unused = Json::array();
  Asset bad = draco_scene(box, broken, unused);
  write_gltf(out.dir / "draco_broken.gltf", bad, "draco_broken.bin");

  Json e = file_entry("draco.gltf", true, true);
  e["purpose"] = "Draco-compressed box (POSITION, NORMAL, TEXCOORD_0; quantized 14/10/12 bits) with an animation";
  e["dependencies"] = {"draco.bin"};
  e["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  e["draco"] = {{"vertex_count", box.points}, {"triangle_count", box.faces}, {"position_min", floats(box.min)},
                {"position_max", floats(box.max)}, {"source_box_half_extent", 0.5}};
  e["animations"] = anims;
  out.manifest.push_back(e);

  Json b = file_entry("draco_broken.gltf", true, false);
  b["purpose"] = "the Draco bytes are corrupted (magic overwritten); the validator does not decode Draco, "
                 "tinygltf skips the failed decode silently, our loader must report it";
  b["dependencies"] = {"draco_broken.bin"};
  b["problem"] = {{"code", "draco_decode_failed"},
                  {"message", "meshes[0].primitives[0] KHR_draco_mesh_compression data does not decode"},
                  {"stage", "meshes"}};
  b["animations"] = anims;
  out.manifest.push_back(b);
}

}  // namespace gen
