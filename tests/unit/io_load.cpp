// Loader and accessor decoding against hand-built files: each test writes the bytes it expects the
// loader to read, so the expected floats come from the spec's formulas, not from the loader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/document.h"
#include "io/error.h"
#include "files.h"

namespace fs = std::filesystem;
using io::Json;
using namespace testfiles;

namespace {

std::string error_of(const std::string& path, io::LoadOptions options = {}) {
  try {
    io::Document d = io::load(path, options);
    io::read_accessor_floats(d, 0);
  } catch (const io::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Accessor, NormalizedIntegersFollowTheSpecFormulas) {
  std::vector<uint8_t> bin;
  for (int8_t c : {int8_t(-128), int8_t(-127), int8_t(0), int8_t(64), int8_t(127)}) put(bin, c);  // 0..4
  while (bin.size() % 4) bin.push_back(0);
  size_t ubyte_at = bin.size();
  for (uint8_t c : {uint8_t(0), uint8_t(51), uint8_t(255)}) put(bin, c);
  while (bin.size() % 4) bin.push_back(0);
  size_t short_at = bin.size();
  for (int16_t c : {int16_t(-32768), int16_t(-32767), int16_t(16384), int16_t(32767)}) put(bin, c);
  size_t ushort_at = bin.size();
  for (uint16_t c : {uint16_t(0), uint16_t(13107), uint16_t(65535)}) put(bin, c);
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", bin.size()}}});
  j["accessors"] = Json::array({
      {{"bufferView", 0}, {"componentType", 5120}, {"normalized", true}, {"count", 5}, {"type", "SCALAR"}},
      {{"bufferView", 0}, {"byteOffset", ubyte_at}, {"componentType", 5121}, {"normalized", true}, {"count", 3}, {"type", "SCALAR"}},
      {{"bufferView", 0}, {"byteOffset", short_at}, {"componentType", 5122}, {"normalized", true}, {"count", 4}, {"type", "SCALAR"}},
      {{"bufferView", 0}, {"byteOffset", ushort_at}, {"componentType", 5123}, {"normalized", true}, {"count", 3}, {"type", "SCALAR"}},
  });
  io::Document d = io::load(write_gltf("normalized", j, bin));
  // max(c / 127, -1): both -128 and -127 give -1.
  EXPECT_EQ(io::read_accessor_floats(d, 0), (std::vector<float>{-1.0f, -1.0f, 0.0f, 64 / 127.0f, 1.0f}));
  EXPECT_EQ(io::read_accessor_floats(d, 1), (std::vector<float>{0.0f, 0.2f, 1.0f}));
  EXPECT_EQ(io::read_accessor_floats(d, 2), (std::vector<float>{-1.0f, -1.0f, 16384 / 32767.0f, 1.0f}));
  EXPECT_EQ(io::read_accessor_floats(d, 3), (std::vector<float>{0.0f, 0.2f, 1.0f}));
}

TEST(Accessor, StrideOffsetsAndSparse) {
  std::vector<uint8_t> bin;
  for (int i = 0; i < 16; ++i) put(bin, float(i));  // 64 bytes: 0, 1, ..., 15
  size_t idx_at = bin.size();
  put(bin, uint16_t(1));
  put(bin, uint16_t(3));
  size_t val_at = bin.size();
  for (float v : {100.f, 101.f, 102.f, 300.f, 301.f, 302.f}) put(bin, v);
  Json j;
  j["bufferViews"] = Json::array({
      {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 56}, {"byteStride", 16}},  // floats 2..15, 4 per row
      {{"buffer", 0}, {"byteOffset", idx_at}, {"byteLength", 4}},
      {{"buffer", 0}, {"byteOffset", val_at}, {"byteLength", 24}},
  });
  j["accessors"] = Json::array({
      // VEC3 rows at float 2+1, 6+1, 10+1 (accessor offset 4 inside the view, stride 16).
      {{"bufferView", 0}, {"byteOffset", 4}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
      // Sparse without a bufferView: zeros with rows 1 and 3 replaced.
      {{"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
       {"sparse", {{"count", 2}, {"indices", {{"bufferView", 1}, {"componentType", 5123}}}, {"values", {{"bufferView", 2}}}}}},
  });
  io::Document d = io::load(write_gltf("stride", j, bin));
  EXPECT_EQ(io::read_accessor_floats(d, 0), (std::vector<float>{3, 4, 5, 7, 8, 9, 11, 12, 13}));
  EXPECT_EQ(io::read_accessor_floats(d, 1), (std::vector<float>{0, 0, 0, 100, 101, 102, 0, 0, 0, 300, 301, 302}));
}

TEST(Accessor, RangeClaimsFailBeforeAllocating) {
  std::vector<uint8_t> bin(1024, 0);
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 1024}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 2147483647u}, {"type", "SCALAR"}}});
  std::string e = error_of(write_gltf("huge", j, bin));
  EXPECT_NE(e.find("accessors[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("bufferView has 1024"), std::string::npos) << e;
  j["accessors"][0]["count"] = 2147483648u;
  e = error_of(write_gltf("huger", j, bin));
  EXPECT_NE(e.find("accessors[0].count: 2147483648 is too large"), std::string::npos) << e;

  // Claims whose byte arithmetic would wrap around 64 bits.
  j["accessors"] = Json::array({{{"bufferView", 0}, {"byteOffset", 18446744073709551592ull}, {"componentType", 5126},
                                 {"count", 2}, {"type", "SCALAR"}}});
  e = error_of(write_gltf("wrap_offset", j, bin));
  EXPECT_NE(e.find("accessors[0]: 2 elements need more than 2^64 bytes"), std::string::npos) << e;
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "SCALAR"}}});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteOffset", 18446744072635809792ull}, {"byteLength", 1073741836}}});
  e = error_of(write_gltf("wrap_view", j, bin));
  EXPECT_NE(e.find("bufferViews[0]: bytes"), std::string::npos) << e;
  EXPECT_NE(e.find("run past the end of buffer 0"), std::string::npos) << e;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 1024}}});

  j["accessors"] = Json::array({{{"bufferView", 0}, {"byteOffset", 1020}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}}});
  e = error_of(write_gltf("past", j, bin));
  EXPECT_NE(e.find("2 elements need 1028 bytes"), std::string::npos) << e;

  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteOffset", 1000}, {"byteLength", 100}}});
  e = error_of(write_gltf("view_past", j, bin));
  EXPECT_NE(e.find("bufferViews[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("run past the end of buffer 0"), std::string::npos) << e;
}

TEST(Accessor, SparseIndicesAreChecked) {
  std::vector<uint8_t> bin;
  put(bin, uint8_t(5));
  put(bin, uint8_t(0));
  bin.resize(4);
  put(bin, 1.0f);
  put(bin, 2.0f);
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 2}}, {{"buffer", 0}, {"byteOffset", 4}, {"byteLength", 8}}});
  j["accessors"] = Json::array({{{"componentType", 5126}, {"count", 4}, {"type", "SCALAR"},
                                 {"sparse", {{"count", 2}, {"indices", {{"bufferView", 0}, {"componentType", 5121}}},
                                             {"values", {{"bufferView", 1}}}}}}});
  std::string e = error_of(write_gltf("sparse_range", j, bin));
  EXPECT_NE(e.find("index 5 at 0 is out of range"), std::string::npos) << e;
}

TEST(Load, GlbChunksAreChecked) {
  Json j = {{"asset", {{"version", "2.0"}}}, {"buffers", Json::array({{{"byteLength", 4}}})}};
  std::string text = j.dump();
  while (text.size() % 4) text += ' ';
  std::vector<uint8_t> glb;
  put(glb, uint32_t(0x46546C67));
  put(glb, uint32_t(2));
  put(glb, uint32_t(12 + 8 + text.size() + 8 + 4));
  put(glb, uint32_t(text.size()));
  put(glb, uint32_t(0x4E4F534A));
  glb.insert(glb.end(), text.begin(), text.end());
  put(glb, uint32_t(4));
  put(glb, uint32_t(0x004E4942));
  put(glb, 1.5f);
  fs::path good = temp_dir() / "good.glb";
  write_bytes(good, glb);
  io::Document d = io::load(good.string());
  ASSERT_EQ(d.buffers.size(), 1u);
  float f;
  std::memcpy(&f, d.buffers[0].data(), 4);
  EXPECT_EQ(f, 1.5f);

  for (size_t cut : {size_t(5), size_t(16), size_t(30), glb.size() - 2}) {
    std::vector<uint8_t> t(glb.begin(), glb.begin() + cut);
    fs::path p = temp_dir() / ("cut" + std::to_string(cut) + ".glb");
    write_bytes(p, t);
    std::string e = error_of(p.string());
    EXPECT_NE(e.find(p.string() + ": GLB"), std::string::npos) << cut << ": " << e;
  }
  std::vector<uint8_t> lie = glb;
  uint32_t big = 1000;
  std::memcpy(&lie[12 + 8 + text.size()], &big, 4);  // the BIN chunk claims 1000 bytes
  fs::path p = temp_dir() / "lie.glb";
  write_bytes(p, lie);
  std::string e = error_of(p.string());
  EXPECT_NE(e.find("length 1000 runs past the end"), std::string::npos) << e;
}

TEST(Load, BadJsonNamesLineAndColumn) {
  std::string p = write_text("bad.gltf", "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [,]\n}\n");
  std::string e = error_of(p);
  EXPECT_NE(e.find("JSON line 3 column"), std::string::npos) << e;
}

TEST(Load, UrisStayInTheAssetFolder) {
  fs::path dir = temp_dir() / "asset";
  fs::create_directories(dir);
  write_bytes(temp_dir() / "outside.bin", std::vector<uint8_t>(8, 0));
  write_bytes(dir / "my file é.bin", std::vector<uint8_t>(8, 0));
  auto doc_with = [&](const std::string& uri) {
    Json j = {{"asset", {{"version", "2.0"}}}, {"buffers", Json::array({{{"uri", uri}, {"byteLength", 8}}})}};
    fs::path p = dir / "a.gltf";
    std::ofstream(p) << j.dump();
    return p.string();
  };
  io::Document d = io::load(doc_with("my%20file%20%C3%A9.bin"));
  EXPECT_EQ(d.buffers[0].size(), 8u);
  EXPECT_EQ(d.dependencies.size(), 1u);

  std::string e = error_of(doc_with("../outside.bin"));
  EXPECT_NE(e.find("leaves the asset's folder"), std::string::npos) << e;
  e = error_of(doc_with((temp_dir() / "outside.bin").string()));
  EXPECT_NE(e.find("is an absolute path"), std::string::npos) << e;
  std::error_code ec;
  fs::remove(dir / "link.bin", ec);
  fs::create_symlink(temp_dir() / "outside.bin", dir / "link.bin");
  e = error_of(doc_with("link.bin"));
  EXPECT_NE(e.find("leaves the asset's folder"), std::string::npos) << e;

  io::LoadOptions allow;
  allow.allow_external_uris = true;
  EXPECT_EQ(io::load(doc_with("../outside.bin"), allow).buffers[0].size(), 8u);
  EXPECT_EQ(io::load(doc_with("link.bin"), allow).buffers[0].size(), 8u);
}

