// Animation model checks against hand-built files: each test writes the bytes it expects the
// loader to read, so the expected floats come from the spec's formulas, not from the loader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "anim/read.h"
#include "io/document.h"
#include "io/error.h"
#include "files.h"

namespace fs = std::filesystem;
using io::Json;
using namespace testfiles;


TEST(Animation, ChecksNameFileAnimationAndChannel) {
  std::vector<uint8_t> bin;
  for (float t : {0.0f, 0.5f, 0.5f}) put(bin, t);     // times: not increasing
  for (int i = 0; i < 9; ++i) put(bin, float(i));    // 3 vec3 values
  Json j;
  j["nodes"] = Json::array({{{"name", "Mover"}}, {{"name", "Fixed"}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}}}});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 12}}, {{"buffer", 0}, {"byteOffset", 12}, {"byteLength", 36}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}});
  j["animations"] = Json::array({{{"name", "Walk"},
                                  {"samplers", Json::array({{{"input", 0}, {"output", 1}}})},
                                  {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                                            {{"sampler", 0}, {"target", {{"node", 1}, {"path", "scale"}}}}})}}});
  std::string path = write_gltf("checks", j, bin);
  anim::Animations a = anim::read_animations(io::load(path));
  ASSERT_EQ(a.problems.size(), 2u);
  EXPECT_EQ(a.problems[0].message, path + ": animations[0] \"Walk\" channels[0]: key times must strictly increase: times[2] = 0.5 is not after times[1] = 0.5");
  EXPECT_NE(a.problems[1].message.find("channels[1]: targets node 1 \"Fixed\", which has a matrix"), std::string::npos)
      << a.problems[1].message;
  EXPECT_TRUE(a.clips[0].tracks.empty());
}

TEST(Animation, CubicSplineSplitsTangentsAndWeightsUseTargetCount) {
  std::vector<uint8_t> bin;
  for (float t : {0.0f, 1.0f}) put(bin, t);
  // Two keys x 2 morph targets, CUBICSPLINE: per key [in0 in1][v0 v1][out0 out1].
  for (float v : {10.f, 11.f, 0.f, 0.5f, 20.f, 21.f, 30.f, 31.f, 1.f, 0.25f, 40.f, 41.f}) put(bin, v);
  Json j;
  j["meshes"] = Json::array({{{"primitives", Json::array({{{"attributes", {{"POSITION", 2}}},
                                                           {"targets", Json::array({{{"POSITION", 2}}, {{"POSITION", 2}}})}}})}}});
  j["nodes"] = Json::array({{{"mesh", 0}}});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 8}}, {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 48}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 12}, {"type", "SCALAR"}},
                                {{"componentType", 5126}, {"count", 3}, {"type", "VEC3"}}});
  j["animations"] = Json::array({{{"samplers", Json::array({{{"input", 0}, {"output", 1}, {"interpolation", "CUBICSPLINE"}}})},
                                  {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}})}}});
  anim::Animations a = anim::read_animations(io::load(write_gltf("cubic_weights", j, bin)));
  ASSERT_TRUE(a.problems.empty()) << a.problems[0].message;
  const anim::Track& t = a.clips[0].tracks.at(0);
  EXPECT_EQ(t.width, 2);
  EXPECT_EQ(t.in_tangents, (std::vector<float>{10, 11, 30, 31}));
  EXPECT_EQ(t.values, (std::vector<float>{0, 0.5f, 1, 0.25f}));
  EXPECT_EQ(t.out_tangents, (std::vector<float>{20, 21, 40, 41}));
}
