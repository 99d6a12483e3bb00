// The loader's bounds against hostile files (tests/fuzz/README.md): JSON depth, duplicate keys,
// the memory budget of the JSON tree and of decoded accessors, and what tinygltf gets to see.
// Each file is built here, so what it claims and what it holds are plain.
#include <gtest/gtest.h>

#include <tiny_gltf.h>

#include <string>

#include "files.h"
#include "io/document.h"
#include "io/error.h"

using io::Json;
using namespace testfiles;

namespace {

std::string load_error(const std::string& path, io::LoadOptions options = {}) {
  try {
    io::load(path, options);
  } catch (const io::Error& e) {
    return e.what();
  }
  return "";
}

std::string nested(int depth, const std::string& inner = "") {
  return std::string(size_t(depth), '[') + inner + std::string(size_t(depth), ']');
}

std::string doc_with_extras(const std::string& extras) {
  return R"({"asset":{"version":"2.0"},"extras":)" + extras + "}";
}

// Two keys at t = 0 and 1 (floats), translations (0,0,0) and (1,1,1), as buffer bytes.
std::vector<uint8_t> two_keys() {
  std::vector<uint8_t> b;
  for (float v : {0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f}) put(b, v);
  return b;
}

}  // namespace

TEST(JsonBounds, DepthIsCountedOutsideStringsOnly) {
  // The document itself is 2 levels (the top object and "extras"); 510 more reach the limit.
  EXPECT_EQ(load_error(write_text("depth_512.gltf", doc_with_extras(nested(511)))), "");
  std::string e = load_error(write_text("depth_513.gltf", doc_with_extras(nested(512))));
  EXPECT_NE(e.find("depth_513.gltf: JSON: nests deeper than 512 levels (at line 1 column 548)"), std::string::npos) << e;

  // Brackets in strings, escaped quotes and escaped backslashes are text, not nesting.
  std::string text(1, '"');  // GCC 12 warns falsely (-Wrestrict) on "literal" + std::string
  text.append(2000, '[');
  text += "\\\" [[[ \\\\\"";
  EXPECT_EQ(load_error(write_text("depth_string.gltf", doc_with_extras("[" + text + "]"))), "");
  // After a string ending in an escaped backslash the brackets count again.
  e = load_error(write_text("depth_after_string.gltf", doc_with_extras("[\"\\\\\"," + nested(600) + "]")));
  EXPECT_NE(e.find("nests deeper than 512 levels"), std::string::npos) << e;
}

TEST(JsonBounds, DeepDocumentsAreRefusedInGlbToo) {
  std::string json = doc_with_extras(nested(100000));
  json.resize((json.size() + 3) / 4 * 4, ' ');
  std::vector<uint8_t> b;
  put(b, uint32_t(0x46546C67));
  put(b, uint32_t(2));
  put(b, uint32_t(20 + json.size()));
  put(b, uint32_t(json.size()));
  put(b, uint32_t(0x4E4F534A));
  b.insert(b.end(), json.begin(), json.end());
  const std::string path = (temp_dir() / "deep.glb").string();
  write_bytes(path, b);
  std::string e = load_error(path);
  EXPECT_NE(e.find("deep.glb: JSON: nests deeper than 512 levels"), std::string::npos) << e;
}

TEST(JsonBounds, ObjectsKeepTheirOrderAndRefuseDuplicateKeys) {
  // 20000 keys in one object: appended in order (nlohmann's ordered_map alone searched every
  // earlier key for each one).
  std::string members;
  for (int i = 0; i < 20000; ++i) {
    members += i ? ",\"k" : "\"k";
    members += std::to_string(19999 - i);
    members += "\":";
    members += std::to_string(i);
  }
  io::Document d = io::load(write_text("wide.gltf", doc_with_extras("{" + members + "}")));
  const Json& extras = d.json["extras"];
  ASSERT_EQ(extras.size(), 20000u);
  size_t i = 0;
  for (auto it = extras.begin(); it != extras.end(); ++it, ++i) {
    EXPECT_EQ(it.key().substr(1), std::to_string(19999 - i));
    EXPECT_EQ(it.value().get<int>(), int(i));
  }
  EXPECT_EQ(d.json.begin().key(), "asset");  // the top level keeps file order too

  std::string e = load_error(write_text("dup_small.gltf", R"({"asset":{"version":"2.0"},"extras":{"a":1,"b":2,"a":3}})"));
  EXPECT_NE(e.find("dup_small.gltf: JSON: an object has the key \"a\" twice"), std::string::npos) << e;
  std::string twice(1, '{');
  twice += members;
  twice += ",\"k7\":0}";
  e = load_error(write_text("dup_large.gltf", doc_with_extras(twice)));
  EXPECT_NE(e.find("the key \"k7\" twice"), std::string::npos) << e;
}

TEST(JsonBounds, SyntaxErrorsStillNameLineAndColumn) {
  std::string e = load_error(write_text("syntax.gltf", "{\"asset\":\n  {\"version\" \"2.0\"}}"));
  EXPECT_NE(e.find("syntax.gltf: JSON line 2 column 18: syntax error"), std::string::npos) << e;
  e = load_error(write_text("overflow.gltf", R"({"asset":{"version":"2.0"},"extras":1e999})"));
  EXPECT_NE(e.find("overflow.gltf: JSON: "), std::string::npos) << e;
  EXPECT_NE(e.find("number overflow"), std::string::npos) << e;
}

TEST(JsonBounds, TreeLargerThanTheBudgetStopsWhileBuilt) {
  // 1.5M empty arrays: 4.5 MB of text that nlohmann would hold in about 75 MiB. The budget is
  // 48 MiB + 7 x 4.5 MB = 78 MiB for everything, and the tree counts 80 bytes per container
  // plus 16 per slot, so it stops at about 80% of the text.
  std::string arrays = "[";
  for (int i = 0; i < 1500000; ++i) arrays += i ? ",[]" : "[]";
  arrays += "]";
  std::string e = load_error(write_text("empties.gltf", doc_with_extras(arrays)));
  EXPECT_NE(e.find("empties.gltf: JSON: the document would take more than 78 MiB in memory"), std::string::npos) << e;
  // A real document of the same size loads: a string of 4.5 MB is one value.
  std::string long_string(1, '"');
  long_string.append(arrays.size(), 'x');
  long_string += '"';
  EXPECT_EQ(load_error(write_text("long_string.gltf", doc_with_extras(long_string))), "");
}

TEST(AccessorBounds, DecodingTheSameBytesOverAndOverStopsAtTheBudget) {
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 32}}});
  // 1 MiB of floats behind one accessor, read again and again: the budget is 48 MiB + 7 x the
  // input's size (a few KiB here), so reading 49 times passes it and the 49th read fails.
  std::vector<uint8_t> bin(1 << 20, 0);
  j["bufferViews"][0]["byteLength"] = bin.size();
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 1 << 18}, {"type", "SCALAR"}}});
  io::Document d = io::load(write_gltf("alias", j, bin));
  const uint64_t budget = (uint64_t(48) << 20) + 7 * d.input_bytes;
  EXPECT_EQ(d.budget(), budget);
  EXPECT_EQ(d.input_bytes, bin.size() + std::filesystem::file_size(temp_dir() / "alias.gltf"));
  size_t reads = 0;
  try {
    for (; reads < 100; ++reads) io::read_accessor_floats(d, 0);
  } catch (const io::Error& e) {
    EXPECT_NE(std::string(e.what()).find("alias.gltf: accessors[0]: reading it would bring what this file takes in memory past"),
              std::string::npos)
        << e.what();
  }
  // Each read is 1 MiB; the tree took a little before the first.
  EXPECT_EQ(reads, size_t((budget - (d.spent - reads * (1 << 20))) >> 20));
  EXPECT_LE(d.spent, budget);
}

TEST(AccessorBounds, ZerosWithoutBytesAreCheckedBeforeTinygltf) {
  // A POSITION accessor of 2^31 - 1 vertices that no bufferView backs (zeros and one sparse
  // value): refused when meshes are read, before tinygltf or render could allocate for it.
  std::vector<uint8_t> bin = two_keys();
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 8}}, {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 24}}});
  j["accessors"] = Json::array({{{"componentType", 5126}, {"count", 2147483647}, {"type", "VEC3"},
                                 {"sparse", {{"count", 1}, {"indices", {{"bufferView", 0}, {"componentType", 5125}}},
                                             {"values", {{"bufferView", 1}}}}}}});
  j["meshes"] = Json::array({{{"primitives", Json::array({{{"attributes", {{"POSITION", 0}}}}})}}});
  io::LoadOptions meshes;
  meshes.meshes = true;
  std::string e = load_error(write_gltf("vertices", j, bin), meshes);
  EXPECT_NE(e.find("vertices.gltf: accessors[0]: count 2147483647 without a bufferView is implausibly large"), std::string::npos) << e;
}

TEST(TinygltfInput, SeesOnlyTheMeshPartsWithoutExtras) {
  std::vector<uint8_t> bin;
  for (float v : {0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}) put(bin, v);
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 36}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                                 {"min", {0, 0, 0}}, {"max", {1, 1, 0}}, {"extras", {{"a", 1}}}}});
  j["meshes"] = Json::array({{{"primitives", Json::array({{{"attributes", {{"POSITION", 0}}}}})},
                              {"extras", Json::array({1, 2, 3})},
                              {"extensions", {{"EXT_unknown", {{"x", 1}}}}}}});
  j["materials"] = Json::array({{{"extensions", {{"KHR_materials_unlit", Json::object()}, {"KHR_materials_other", Json::object()}}}}});
  j["nodes"] = Json::array({{{"mesh", 0}, {"extras", "node"}}});
  io::LoadOptions meshes;
  meshes.meshes = true;
  io::Document d = io::load(write_gltf("parts", j, bin), meshes);
  const tinygltf::Model& m = *d.model;
  ASSERT_EQ(m.meshes.size(), 1u);
  EXPECT_EQ(m.meshes[0].primitives[0].attributes.at("POSITION"), 0);
  EXPECT_FALSE(m.meshes[0].extras.IsArray());
  EXPECT_TRUE(m.meshes[0].extensions.empty());
  EXPECT_FALSE(m.accessors[0].extras.IsObject());
  EXPECT_EQ(m.materials[0].extensions.count("KHR_materials_unlit"), 1u);
  EXPECT_EQ(m.materials[0].extensions.count("KHR_materials_other"), 0u);
  EXPECT_TRUE(m.nodes.empty());  // the rig is read from our JSON, not tinygltf's
  // The buffer reaches tinygltf as the bytes the loader read.
  ASSERT_EQ(m.buffers.size(), 1u);
  EXPECT_EQ(m.buffers[0].data, bin);
  // Our document keeps everything.
  EXPECT_EQ(d.json["meshes"][0]["extras"], Json::array({1, 2, 3}));
}

TEST(ImageBounds, AnImageTooLargeForTheFileIsLeftOutWithAWarning) {
  // A PNG header claiming 16000 x 16000 pixels (976 MiB as RGBA; stb_image itself refuses 1 GiB): stb_image reads the size from
  // the header alone, and the loader refuses to decode it for a file of a few hundred bytes.
  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
  for (uint32_t v : {16000u, 16000u}) {
    for (int s = 24; s >= 0; s -= 8) png.push_back(uint8_t(v >> s));
  }
  png.insert(png.end(), {8, 6, 0, 0, 0, 0, 0, 0, 0});  // 8-bit RGBA, then a CRC stb_image does not check
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", png.size()}}});
  j["images"] = Json::array({{{"bufferView", 0}, {"mimeType", "image/png"}}});
  j["textures"] = Json::array({{{"source", 0}}});
  io::LoadOptions opt;
  opt.meshes = true;
  opt.images = true;
  io::Document d = io::load(write_gltf("bomb", j, png), opt);
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_NE(d.warnings[0].find("bomb.gltf: images[0]: 16000x16000 pixels would take 976 MiB decoded"), std::string::npos)
      << d.warnings[0];
  ASSERT_EQ(d.model->images.size(), 1u);
  EXPECT_TRUE(d.model->images[0].image.empty());
}
