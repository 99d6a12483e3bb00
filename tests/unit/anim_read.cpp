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
  const io::Document doc = io::load(path);  // the tracks read their keys in place: it outlives them
  anim::Animations a = anim::read_animations(doc);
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
  const io::Document doc = io::load(write_gltf("cubic_weights", j, bin));
  anim::Animations a = anim::read_animations(doc);
  ASSERT_TRUE(a.problems.empty()) << a.problems[0].message;
  const anim::Track& t = a.clips[0].tracks.at(0);
  EXPECT_EQ(t.width, 2);
  EXPECT_EQ(t.in_tangents, (std::vector<float>{10, 11, 30, 31}));
  EXPECT_EQ(t.values, (std::vector<float>{0, 0.5f, 1, 0.25f}));
  EXPECT_EQ(t.out_tangents, (std::vector<float>{20, 21, 40, 41}));
}

TEST(Animation, NodePointersAreParsedOnce) {
  int node = -1;
  anim::Path path = anim::Path::Pointer;
  ASSERT_TRUE(anim::parse_node_pointer("/nodes/12/translation", &node, &path));
  EXPECT_EQ(node, 12);
  EXPECT_EQ(path, anim::Path::Translation);
  ASSERT_TRUE(anim::parse_node_pointer("/nodes/3/scale", &node, &path));
  EXPECT_EQ(path, anim::Path::Scale);
  ASSERT_TRUE(anim::parse_node_pointer("/nodes/3/rotation", &node, &path));
  EXPECT_EQ(path, anim::Path::Rotation);
  ASSERT_TRUE(anim::parse_node_pointer("/nodes/0/weights", &node, &path));
  EXPECT_EQ(path, anim::Path::Weights);
  for (const char* bad : {"/materials/0/pbrMetallicRoughness/baseColorFactor", "/nodes/x/translation", "/nodes/1",
                          "/nodes/-1/rotation", "/nodes/1/extensions/KHR_x/y", "/nodes/1/rotationx"})
    EXPECT_FALSE(anim::parse_node_pointer(bad, &node, &path)) << bad;
}

// A pointer channel on a node's rotation reads as that node's rotation track (keys normalized and
// checked as a rotation), with its pointer kept; a material pointer drives no node.
TEST(Animation, PointerTracksCarryWhatTheyDrive) {
  std::vector<uint8_t> bin;
  for (float t : {0.0f, 1.0f}) put(bin, t);
  for (float v : {0.f, 0.f, 0.f, 2.f, 0.f, 0.f, 0.f, 1.f}) put(bin, v);  // (0,0,0,2) is not unit
  for (float v : {1.f, 0.f, 0.f, 1.f, 0.f, 1.f, 0.f, 1.f}) put(bin, v);
  Json ptr_rot = {{"sampler", 0}, {"target", {{"path", "pointer"},
                                               {"extensions", {{"KHR_animation_pointer", {{"pointer", "/nodes/1/rotation"}}}}}}}};
  Json ptr_mat = {{"sampler", 1}, {"target", {{"path", "pointer"},
                                               {"extensions", {{"KHR_animation_pointer",
                                                                {{"pointer", "/materials/0/pbrMetallicRoughness/baseColorFactor"}}}}}}}};
  Json j;
  j["extensionsUsed"] = {"KHR_animation_pointer"};
  j["nodes"] = Json::array({Json::object(), Json::object()});
  j["materials"] = Json::array({Json::object()});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 8}}, {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 32}},
                                  {{"buffer", 0}, {"byteOffset", 40}, {"byteLength", 32}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0}}, {"max", {1}}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}},
                                {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}}});
  j["animations"] = Json::array({{{"samplers", Json::array({{{"input", 0}, {"output", 1}}, {{"input", 0}, {"output", 2}}})},
                                  {"channels", Json::array({ptr_rot, ptr_mat})}}});
  const io::Document doc = io::load(write_gltf("pointers", j, bin));
  anim::Animations a = anim::read_animations(doc);
  for (const anim::Problem& p : a.problems) EXPECT_FALSE(p.error) << p.message;
  ASSERT_EQ(a.clips[0].tracks.size(), 2u);
  const anim::Track& rot = a.clips[0].tracks[0];
  EXPECT_EQ(rot.node, 1);
  EXPECT_EQ(rot.path, anim::Path::Rotation);
  EXPECT_EQ(rot.pointer, "/nodes/1/rotation");
  EXPECT_TRUE(rot.is_pointer());
  EXPECT_EQ(rot.values[3], 1.0f);  // (0, 0, 0, 2) normalized
  const anim::Track& mat = a.clips[0].tracks[1];
  EXPECT_EQ(mat.node, -1);
  EXPECT_EQ(mat.path, anim::Path::Pointer);
  EXPECT_EQ(mat.width, 4);
}

TEST(Animation, OneSelectorForEveryCommand) {
  const std::vector<std::string> names = {"Walk", "Run", "Walk", "7"};
  using V = std::vector<int>;
  EXPECT_EQ(anim::select_animations(names, {}, "f.glb"), (V{0, 1, 2, 3}));
  EXPECT_EQ(anim::select_animations(names, {"Walk"}, "f.glb"), (V{0, 2}));  // every animation of that name
  EXPECT_EQ(anim::select_animations(names, {"1"}, "f.glb"), (V{1}));        // else by index
  EXPECT_EQ(anim::select_animations(names, {"7"}, "f.glb"), (V{3}));        // a name wins over an index
  EXPECT_EQ(anim::select_animations(names, {"Run", "0"}, "f.glb"), (V{0, 1}));
  try {
    anim::select_animations(names, {"Jump"}, "f.glb");
    FAIL() << "no throw";
  } catch (const io::UsageError& e) {
    EXPECT_EQ(std::string(e.what()),
              "f.glb: --animation Jump: no animation has that name or index (the file has 0 \"Walk\", 1 \"Run\", 2 \"Walk\", 3 \"7\")");
  }
  EXPECT_THROW(anim::select_animations(names, {"4"}, "f.glb"), io::UsageError);
  EXPECT_THROW(anim::select_animations({}, {"0"}, "f.glb"), io::UsageError);
}

TEST(Animation, OutlineReadsTimesOnlyOncePerAccessor) {
  std::vector<uint8_t> bin;
  for (float t : {0.5f, 2.0f}) put(bin, t);
  for (float t : {0.25f, 1.0f}) put(bin, t);
  for (int i = 0; i < 6; ++i) put(bin, float(i));
  Json j;
  j["nodes"] = Json::array({Json::object()});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 8}}, {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 8}},
                                  {{"buffer", 0}, {"byteOffset", 16}, {"byteLength", 24}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                                {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}});
  // Channel 1 has no target node and no pointer: its times (from 0.25) do not count.
  j["animations"] = Json::array(
      {{{"name", "A"},
        {"samplers", Json::array({{{"input", 0}, {"output", 2}, {"interpolation", "STEP"}}, {{"input", 1}, {"output", 2}}})},
        {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                  {{"sampler", 1}, {"target", {{"path", "scale"}}}},
                                  {{"sampler", 9}, {"target", {{"node", 0}, {"path", "rotation"}}}}})}},
       {{"name", "empty"}}});
  std::vector<anim::ClipOutline> o = anim::outline_animations(io::load(write_gltf("outline", j, bin)));
  ASSERT_EQ(o.size(), 2u);
  EXPECT_EQ(o[0].name, "A");
  ASSERT_EQ(o[0].channels.size(), 3u);
  EXPECT_EQ(o[0].channels[0].interpolation, "STEP");
  EXPECT_EQ(o[0].channels[1].interpolation, "LINEAR");
  EXPECT_EQ(o[0].channels[1].node, -1);
  EXPECT_EQ(o[0].channels[2].sampler, -1);  // out of range
  EXPECT_TRUE(o[0].has_times);
  EXPECT_EQ(o[0].start, 0.5);
  EXPECT_EQ(o[0].end, 2.0);
  EXPECT_TRUE(o[1].channels.empty());
  EXPECT_FALSE(o[1].has_times);
}

// Channels whose samplers share one input accessor (a clip's timeline, as exporters write it)
// each get those times, decoded and checked once; a bad shared timeline is reported for every
// channel that uses it, as when each decoded its own.
TEST(Animation, SharedTimesReachEveryChannelAndTheirProblemsToo) {
  std::vector<uint8_t> bin;
  for (float t : {0.0f, 0.25f, 1.0f}) put(bin, t);                            // accessor 0: good times
  for (float t : {0.0f, std::nanf(""), 1.0f}) put(bin, t);                    // accessor 1: a NaN time
  for (int i = 0; i < 9; ++i) put(bin, float(i));                             // accessor 2: 3 vec3
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.6f, 0.f, 0.8f, 1.f, 0.f, 0.f, 0.f}) put(bin, v);  // accessor 3: 3 quats
  Json j;
  j["nodes"] = Json::array({Json::object(), Json::object(), Json::object()});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 12}}, {{"buffer", 0}, {"byteOffset", 12}, {"byteLength", 12}},
                                  {{"buffer", 0}, {"byteOffset", 24}, {"byteLength", 36}},
                                  {{"buffer", 0}, {"byteOffset", 60}, {"byteLength", 48}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 3}, {"type", "SCALAR"}},
                                {{"bufferView", 2}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"}},
                                {{"bufferView", 3}, {"componentType", 5126}, {"count", 3}, {"type", "VEC4"}}});
  j["animations"] = Json::array(
      {{{"samplers", Json::array({{{"input", 0}, {"output", 2}}, {{"input", 0}, {"output", 3}}, {{"input", 1}, {"output", 2}}})},
        {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                                  {{"sampler", 2}, {"target", {{"node", 1}, {"path", "translation"}}}},
                                  {{"sampler", 1}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                                  {{"sampler", 2}, {"target", {{"node", 2}, {"path", "scale"}}}},
                                  {{"sampler", 0}, {"target", {{"node", 1}, {"path", "scale"}}}}})}}});
  const io::Document doc = io::load(write_gltf("shared_times", j, bin));
  anim::Animations a = anim::read_animations(doc);
  ASSERT_EQ(a.problems.size(), 2u);
  EXPECT_NE(a.problems[0].message.find("channels[1]: key time 1 is not finite"), std::string::npos) << a.problems[0].message;
  EXPECT_NE(a.problems[1].message.find("channels[3]: key time 1 is not finite"), std::string::npos) << a.problems[1].message;
  const std::vector<anim::Track>& t = a.clips[0].tracks;
  ASSERT_EQ(t.size(), 3u);
  for (const anim::Track& track : t) EXPECT_EQ(track.times, (std::vector<float>{0.0f, 0.25f, 1.0f}));
  EXPECT_EQ(t[0].channel, 0);
  EXPECT_EQ(t[1].channel, 2);
  EXPECT_EQ(t[2].channel, 4);
  EXPECT_EQ(t[1].values, (std::vector<float>{0.f, 0.f, 0.f, 1.f, 0.f, 0.6f, 0.f, 0.8f, 1.f, 0.f, 0.f, 0.f}));
  EXPECT_EQ(t[2].values, (std::vector<float>{0, 1, 2, 3, 4, 5, 6, 7, 8}));
}

// Whether a track's array is the file's own floats, read in place.
bool in_file(const io::Document& doc, const anim::Floats& f) {
  const auto* p = reinterpret_cast<const uint8_t*>(f.data());
  return !doc.buffers.empty() && p >= doc.buffers[0].data() && p + f.size() * 4 <= doc.buffers[0].data() + doc.buffers[0].size();
}

// Plain packed floats are read in place; what needs decoding (a byteStride, normalized integers,
// a sparse accessor) or changing (rotations off unit length) is the track's own, same values.
TEST(Animation, KeysAreReadInPlaceUnlessTheyNeedDecoding) {
  std::vector<uint8_t> bin;
  for (float t : {0.0f, 1.0f}) put(bin, t);                                        // 0: times, at 0
  for (float v : {1.f, 2.f, 3.f, 9.f, 4.f, 5.f, 6.f, 9.f}) put(bin, v);            // 1: vec3, stride 16, at 8
  for (float v : {0.f, 0.f, 0.f, 2.f, 0.f, 0.6f, 0.f, 0.8f}) put(bin, v);          // 2: quats, one of length 2, at 40
  for (float v : {7.f, 8.f, 9.f, 10.f, 11.f, 12.f}) put(bin, v);                   // 3: vec3 packed, at 72
  for (int16_t c : {int16_t(0), int16_t(0), int16_t(0), int16_t(32767), int16_t(0), int16_t(0), int16_t(32767), int16_t(0)})
    bin.push_back(uint8_t(c & 0xFF)), bin.push_back(uint8_t(uint16_t(c) >> 8));   // 4: normalized short quats, at 96
  put(bin, uint32_t(1));                                                           // sparse index 1, at 112
  for (float v : {20.f, 21.f, 22.f}) put(bin, v);                                  // sparse value, at 116
  Json j;
  j["nodes"] = Json::array({Json::object(), Json::object(), Json::object()});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 8}},
                                  {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", 32}, {"byteStride", 16}},
                                  {{"buffer", 0}, {"byteOffset", 40}, {"byteLength", 32}},
                                  {{"buffer", 0}, {"byteOffset", 72}, {"byteLength", 24}},
                                  {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 16}},
                                  {{"buffer", 0}, {"byteOffset", 112}, {"byteLength", 4}},
                                  {{"buffer", 0}, {"byteOffset", 116}, {"byteLength", 12}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}},
                                {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC4"}},
                                {{"bufferView", 3}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}},
                                {{"bufferView", 4}, {"componentType", 5122}, {"normalized", true}, {"count", 2}, {"type", "VEC4"}},
                                {{"bufferView", 3}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"},
                                 {"sparse", {{"count", 1}, {"indices", {{"bufferView", 5}, {"componentType", 5125}}},
                                             {"values", {{"bufferView", 6}}}}}}});
  auto channel = [](int sampler, int node, const char* path) {
    return Json{{"sampler", sampler}, {"target", {{"node", node}, {"path", path}}}};
  };
  j["animations"] = Json::array(
      {{{"samplers", Json::array({{{"input", 0}, {"output", 1}}, {{"input", 0}, {"output", 2}}, {{"input", 0}, {"output", 3}},
                                  {{"input", 0}, {"output", 4}}, {{"input", 0}, {"output", 5}}})},
        {"channels", Json::array({channel(0, 0, "translation"), channel(1, 0, "rotation"), channel(2, 0, "scale"),
                                  channel(3, 1, "rotation"), channel(4, 1, "scale")})}}});
  const io::Document doc = io::load(write_gltf("in_place", j, bin));
  const anim::Animations a = anim::read_animations(doc);
  const std::vector<anim::Track>& t = a.clips.at(0).tracks;
  ASSERT_EQ(t.size(), 5u);
  for (const anim::Track& track : t) {
    EXPECT_TRUE(in_file(doc, track.times));
    EXPECT_EQ(track.times.data(), t[0].times.data());  // one timeline, shared
  }
  EXPECT_FALSE(in_file(doc, t[0].values));  // strided
  EXPECT_EQ(t[0].values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  EXPECT_FALSE(in_file(doc, t[1].values));  // normalized: key 0 of length 2 becomes (0, 0, 0, 1)
  EXPECT_EQ(t[1].values, (std::vector<float>{0, 0, 0, 1, 0, 0.6f, 0, 0.8f}));
  EXPECT_TRUE(in_file(doc, t[2].values));   // as stored
  EXPECT_EQ(t[2].values, (std::vector<float>{7, 8, 9, 10, 11, 12}));
  EXPECT_FALSE(in_file(doc, t[3].values));  // normalized shorts: c / 32767
  EXPECT_EQ(t[3].values, (std::vector<float>{0, 0, 0, 1, 0, 0, 1, 0}));
  EXPECT_FALSE(in_file(doc, t[4].values));  // sparse: element 1 substituted
  EXPECT_EQ(t[4].values, (std::vector<float>{7, 8, 9, 20, 21, 22}));
}

// A copy of a track owns what the original owns (its own buffer) and reads in place what the
// original reads in place; editing copies the file's floats out first and leaves the file alone.
TEST(Animation, FloatsCopyOwnedAndShareInPlace) {
  const float file[3] = {1, 2, 3};
  anim::Floats viewed = anim::Floats::in_place(file);
  anim::Floats owned = std::vector<float>{4, 5};
  const anim::Floats viewed_copy = viewed, owned_copy = owned;
  EXPECT_EQ(viewed_copy.data(), file);
  EXPECT_NE(owned_copy.data(), owned.data());
  EXPECT_EQ(owned_copy, (std::vector<float>{4, 5}));
  anim::Floats moved = std::move(owned);
  EXPECT_EQ(moved, (std::vector<float>{4, 5}));
  viewed.edit()[0] = 7;
  EXPECT_EQ(file[0], 1.f);
  EXPECT_EQ(viewed, (std::vector<float>{7, 2, 3}));
  EXPECT_EQ(viewed_copy, (std::vector<float>{1, 2, 3}));
  anim::Floats built;
  built.insert(built.end(), {1, 2});
  built.insert(built.end(), {3});
  EXPECT_EQ(built, (std::vector<float>{1, 2, 3}));
}
