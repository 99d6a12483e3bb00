// The writer: only animations and their data change, one buffer, atomic replacement, same bytes
// for the same input.
#include <gtest/gtest.h>

#include <cmath>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <span>

#include "io/document.h"
#include "io/error.h"
#include "io/write.h"

namespace fs = std::filesystem;

namespace {

std::vector<uint8_t> read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

fs::path fresh_dir(const std::string& name) {
  fs::path d = fs::path(::testing::TempDir()) / ("gb_bake_write_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

template <class T>
void put(std::vector<uint8_t>& b, const std::vector<T>& v) {
  const uint8_t* p = reinterpret_cast<const uint8_t*>(v.data());
  b.insert(b.end(), p, p + v.size() * sizeof(T));
}

// A triangle node animated by one translation sampler; view 3 is referenced by nothing.
io::Document make_doc(const std::string& extra_extension = "") {
  io::Document doc;
  doc.path = "mem.glb";
  doc.base_dir = ".";
  doc.glb = true;
  auto bytes = std::make_shared<std::vector<uint8_t>>();
  std::vector<uint8_t>& b = *bytes;
  put(b, std::vector<float>{0, 0, 0, 1, 0, 0, 0, 1, 0});  // 0..35 positions
  put(b, std::vector<float>{0, 1});                       // 36..43 input
  put(b, std::vector<float>{0, 0, 0, 2, 0, 0});           // 44..67 output
  put(b, std::vector<uint8_t>{9, 8, 7, 6});               // 68..71 unreferenced
  doc.file_bytes = b;
  doc.storage.push_back(bytes);
  doc.buffers.push_back(std::span<const uint8_t>(b));
  doc.json = io::Json::parse(R"({
    "asset": {"version": "2.0", "generator": "hand"},
    "extras": {"keep": [1, 2]},
    "nodes": [{"name": "tri", "mesh": 0, "extras": {"x": 1}}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
    "accessors": [
      {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
      {"bufferView": 1, "componentType": 5126, "count": 2, "type": "SCALAR", "min": [0], "max": [1]},
      {"bufferView": 2, "componentType": 5126, "count": 2, "type": "VEC3"}],
    "bufferViews": [
      {"buffer": 0, "byteOffset": 0, "byteLength": 36, "target": 34962},
      {"buffer": 0, "byteOffset": 36, "byteLength": 8},
      {"buffer": 0, "byteOffset": 44, "byteLength": 24},
      {"buffer": 0, "byteOffset": 68, "byteLength": 4}],
    "buffers": [{"byteLength": 72}],
    "animations": [{"name": "move", "extras": {"take": 3},
      "channels": [{"sampler": 0, "target": {"node": 0, "path": "translation"}}],
      "samplers": [{"input": 1, "output": 2, "interpolation": "LINEAR"}]}]
  })");
  if (!extra_extension.empty()) doc.json["extensionsUsed"] = io::Json::array({extra_extension});
  return doc;
}

// Animation 0 written with this one sampler on its channel 0.
io::AnimationOut one_sampler(const io::SamplerOut& s) {
  io::AnimationOut a;
  a.source = 0;
  a.samplers.push_back(s);
  a.channels.push_back({0, 0});
  return a;
}

// A translation sampler (three floats a key) viewing times and values, which must outlive it.
io::SamplerOut translation(std::span<const float> times, std::span<const float> values) {
  io::SamplerOut s;
  s.times = times;
  s.values = values;
  s.width = 3;
  return s;
}

struct Baked {
  std::vector<float> times{0, 0.5f, 1};
  std::vector<float> values{0, 0, 0, 1, 0, 0, 2, 0, 0};
  std::vector<io::AnimationOut> anims{one_sampler(translation(times, values))};
};

io::WriteOptions glb_options() {
  io::WriteOptions o;
  o.generator = "gltf-bake test";
  return o;
}

TEST(Write, ReplacesOnlyTheAnimationAndItsData) {
  io::Document doc = make_doc();
  Baked baked;
  fs::path out = fresh_dir("replace") / "out.glb";
  io::WriteResult r = io::write(doc, baked.anims, out.string(), glb_options());
  EXPECT_EQ(r.removed_accessors, 2);
  EXPECT_EQ(r.removed_buffer_views, 2);

  io::Document back = io::load(out.string());
  const io::Json& j = back.json;
  EXPECT_EQ(j["asset"]["generator"], "gltf-bake test");
  EXPECT_EQ(j["extras"], doc.json["extras"]);
  EXPECT_EQ(j["nodes"], doc.json["nodes"]);
  EXPECT_EQ(j["meshes"], doc.json["meshes"]);
  ASSERT_EQ(j["buffers"].size(), 1u);
  // Mesh accessor and the unreferenced view stay; the old animation accessors and views go.
  ASSERT_EQ(j["accessors"].size(), 3u);
  EXPECT_EQ(j["accessors"][0]["min"], doc.json["accessors"][0]["min"]);
  ASSERT_EQ(j["bufferViews"].size(), 4u);
  EXPECT_EQ(j["bufferViews"][0]["target"], 34962);
  EXPECT_EQ(io::read_accessor_floats(back, 0), io::read_accessor_floats(doc, 0));
  size_t kept_off = j["bufferViews"][1].value("byteOffset", size_t(0));
  EXPECT_EQ(std::memcmp(back.buffers[0].data() + kept_off, doc.buffers[0].data() + 68, 4), 0);

  const io::Json& anim = j["animations"][0];
  EXPECT_EQ(anim["name"], "move");
  EXPECT_EQ(anim["extras"]["take"], 3);
  const io::Json& smp = anim["samplers"][0];
  EXPECT_EQ(smp["interpolation"], "LINEAR");
  const io::Json& in = j["accessors"][smp["input"].get<int>()];
  EXPECT_EQ(in["min"][0], 0.0);
  EXPECT_EQ(in["max"][0], 1.0);
  EXPECT_FALSE(j["bufferViews"][in["bufferView"].get<int>()].contains("byteStride"));
  EXPECT_EQ(io::read_accessor_floats(back, smp["input"].get<int>()), baked.times);
  EXPECT_EQ(io::read_accessor_floats(back, smp["output"].get<int>()), baked.values);
}

TEST(Write, SameInputSameBytes) {
  io::Document doc = make_doc();
  Baked baked;
  fs::path dir = fresh_dir("determinism");
  io::write(doc, baked.anims, (dir / "a.glb").string(), glb_options());
  io::write(doc, baked.anims, (dir / "b.glb").string(), glb_options());
  EXPECT_EQ(read_all(dir / "a.glb"), read_all(dir / "b.glb"));
  io::WriteOptions g = glb_options();
  g.container = io::Container::Gltf;
  io::write(doc, baked.anims, (dir / "a.gltf").string(), g);
  io::write(doc, baked.anims, (dir / "b.gltf").string(), g);
  EXPECT_EQ(read_all(dir / "a.bin"), read_all(dir / "b.bin"));
}

TEST(Write, GltfWritesItsBinBesideItOrEmbeds) {
  io::Document doc = make_doc();
  Baked baked;
  fs::path dir = fresh_dir("gltf");
  io::WriteOptions o = glb_options();
  o.container = io::Container::Gltf;
  io::write(doc, baked.anims, (dir / "scene.gltf").string(), o);
  ASSERT_TRUE(fs::exists(dir / "scene.bin"));
  io::Document back = io::load((dir / "scene.gltf").string());
  EXPECT_EQ(back.json["buffers"][0]["uri"], "scene.bin");
  EXPECT_EQ(io::read_accessor_floats(back, 0), io::read_accessor_floats(doc, 0));

  o.container = io::Container::GltfEmbedded;
  io::write(doc, baked.anims, (dir / "embedded.gltf").string(), o);
  EXPECT_FALSE(fs::exists(dir / "embedded.bin"));
  io::Document emb = io::load((dir / "embedded.gltf").string());
  EXPECT_EQ(emb.json["buffers"][0]["uri"].get<std::string>().rfind("data:application/octet-stream;base64,", 0), 0u);
  EXPECT_EQ(io::read_accessor_floats(emb, 0), io::read_accessor_floats(doc, 0));
}

TEST(Write, FailureLeavesTheOldFileAndNoTemporary) {
  io::Document doc = make_doc();
  Baked baked;
  fs::path dir = fresh_dir("atomic");
  fs::path out = dir / "out.glb";
  { std::ofstream(out) << "old"; }
  baked.times = {0, 1, 0.5f};  // not increasing: rejected before anything is written
  baked.anims[0].samplers[0].times = baked.times;
  EXPECT_THROW(io::write(doc, baked.anims, out.string(), glb_options()), io::Error);
  EXPECT_EQ(read_all(out), (std::vector<uint8_t>{'o', 'l', 'd'}));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  EXPECT_THROW(io::write(doc, Baked().anims, (dir / "missing" / "out.glb").string(), glb_options()), io::Error);
}

// A NaN or an infinity anywhere among the written values (in a block of sixteen, of four, or in
// the tail) is refused before anything is written.
TEST(Write, NonFiniteValuesAreRefusedWhereverTheyAre) {
  io::Document doc = make_doc();
  std::vector<float> times, values;
  for (int k = 0; k < 7; ++k) times.push_back(float(k));
  for (int i = 0; i < 21; ++i) values.push_back(float(i));
  for (size_t i : {size_t(0), size_t(15), size_t(17), size_t(20)})
    for (float bad : {NAN, INFINITY, -INFINITY}) {
      std::vector<float> v = values;
      v[i] = bad;
      const io::AnimationOut a = one_sampler(translation(times, v));
      EXPECT_EQ(io::validate(doc, std::vector<io::AnimationOut>{a}, glb_options()), "animation 0 sampler 0: output value is not finite")
          << i;
    }
  Baked baked;
  EXPECT_EQ(io::validate(doc, baked.anims, glb_options()), "");
}

TEST(Write, KeptSamplerKeepsItsAccessors) {
  io::Document doc = make_doc();
  io::SamplerOut keep;
  keep.keep = 0;
  std::vector<io::AnimationOut> anims{one_sampler(keep)};
  fs::path out = fresh_dir("keep") / "out.glb";
  io::WriteResult r = io::write(doc, anims, out.string(), glb_options());
  EXPECT_EQ(r.removed_accessors, 0);
  io::Document back = io::load(out.string());
  const io::Json& smp = back.json["animations"][0]["samplers"][0];
  EXPECT_EQ(io::read_accessor_floats(back, smp["output"].get<int>()), io::read_accessor_floats(doc, 2));
}

TEST(Write, UnknownExtensionMeansNothingIsRenumbered) {
  io::Document doc = make_doc("EXT_someone_elses");
  Baked baked;
  fs::path out = fresh_dir("cautious") / "out.glb";
  io::WriteResult r = io::write(doc, baked.anims, out.string(), glb_options());
  EXPECT_EQ(r.removed_accessors, 0);
  EXPECT_FALSE(r.notes.empty());
  io::Document back = io::load(out.string());
  EXPECT_EQ(back.json["accessors"].size(), 5u);
  EXPECT_EQ(io::read_accessor_floats(back, 2), io::read_accessor_floats(doc, 2));
}

TEST(Write, QuantizedRotationsAreNormalizedShorts) {
  io::Document doc = make_doc();
  doc.json["animations"][0]["channels"][0]["target"]["path"] = "rotation";
  std::vector<float> times{0, 1};
  std::vector<float> q{0, 0, 0, 1, 0, 0, 0.70710677f, 0.70710677f};
  io::SamplerOut s;
  s.times = times;
  s.values = q;
  s.width = 4;
  s.storage = io::Storage::Short;
  std::vector<io::AnimationOut> anims{one_sampler(s)};
  fs::path out = fresh_dir("quantize") / "out.glb";
  io::write(doc, anims, out.string(), glb_options());
  io::Document back = io::load(out.string());
  const io::Json& acc = back.json["accessors"][back.json["animations"][0]["samplers"][0]["output"].get<int>()];
  EXPECT_EQ(acc["componentType"], 5122);
  EXPECT_EQ(acc["normalized"], true);
  // glTF 2.0 3.11 allows normalized rotation outputs: no extension is declared for them.
  EXPECT_FALSE(back.json.contains("extensionsRequired"));
  EXPECT_FALSE(back.json.contains("extensionsUsed"));
  std::vector<float> decoded = io::read_accessor_floats(back, back.json["animations"][0]["samplers"][0]["output"].get<int>());
  for (size_t i = 0; i < q.size(); ++i) EXPECT_NEAR(decoded[i], q[i], 0.5 / 32767 + 1e-7);
}

TEST(Write, ContainerAndDepfileSpelling) {
  EXPECT_EQ(io::container_for("a/b.GLTF", false), io::Container::Gltf);
  EXPECT_EQ(io::container_for("a/b.gltf", true), io::Container::GltfEmbedded);
  EXPECT_EQ(io::container_for("a/b.glb", false), io::Container::Glb);
  EXPECT_EQ(io::container_for("-", false), io::Container::Glb);
  std::vector<std::string> deps{"in put.gltf", "tex$1.png"};
  EXPECT_EQ(io::depfile_rule("out.glb", deps), "out.glb: in\\ put.gltf tex$$1.png\n");
}

}  // namespace
