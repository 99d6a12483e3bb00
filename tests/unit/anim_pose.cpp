// Scene pose evaluation: hierarchy, M = T * R * S, skins, sampled tracks. Every expectation is
// worked out by hand from the glTF rules, not read back from the code.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "anim/pose.h"
#include "io/error.h"

namespace {

io::Document doc_from(const char* json) {
  io::Document d;
  d.path = "test.gltf";
  d.json = io::Json::parse(json);
  return d;
}

void expect_vec(const glm::vec3& a, const glm::vec3& b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}

// root: T (1, 0, 0); mid: R = 90 deg about z, S = 2; leaf: T (1, 0, 0).
const char* kChain = R"({
  "asset": {"version": "2.0"},
  "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [
    {"name": "root", "translation": [1, 0, 0], "children": [1]},
    {"name": "mid", "rotation": [0, 0, 0.70710678, 0.70710678], "scale": [2, 2, 2], "children": [2]},
    {"name": "leaf", "translation": [1, 0, 0]}
  ]})";

TEST(Pose, WorldMatricesFollowTheHierarchy) {
  io::Document d = doc_from(kChain);
  anim::Rig rig = anim::read_rig(d);
  ASSERT_EQ(rig.nodes.size(), 3u);
  EXPECT_EQ(rig.nodes[2].parent, 1);
  EXPECT_EQ(rig.order, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(rig.roots, (std::vector<int>{0}));
  anim::Pose p = anim::rest_pose(rig);
  // leaf origin = T_root + R_z(90) * (2 * (1, 0, 0)) = (1, 0, 0) + (0, 2, 0).
  expect_vec(glm::vec3(p.world[2][3]), {1, 2, 0});
  // leaf's x axis: R_z(90) * 2 * x = (0, 2, 0); y axis: (-2, 0, 0).
  expect_vec(glm::vec3(p.world[2][0]), {0, 2, 0});
  expect_vec(glm::vec3(p.world[2][1]), {-2, 0, 0});
}

TEST(Pose, MatrixNodesAreUsedAsGiven) {
  // Column-major: translation in elements 12..14.
  io::Document d = doc_from(R"({"nodes": [{"matrix": [1,0,0,0, 0,1,0,0, 0,0,1,0, 3,4,5,1], "children": [1]},
                                         {"translation": [0, 1, 0]}]})");
  anim::Rig rig = anim::read_rig(d);
  EXPECT_TRUE(rig.nodes[0].has_matrix);
  anim::Pose p = anim::rest_pose(rig);
  expect_vec(glm::vec3(p.world[1][3]), {3, 5, 5});
  // No scenes: every parentless node is a root.
  EXPECT_EQ(rig.roots, (std::vector<int>{0}));
}

TEST(Pose, RejectsCyclesAndSecondParents) {
  io::Document cycle = doc_from(R"({"nodes": [{"children": [1]}, {"children": [0]}]})");
  EXPECT_THROW(anim::read_rig(cycle), io::Error);
  io::Document two = doc_from(R"({"nodes": [{"children": [2]}, {"children": [2]}, {}]})");
  EXPECT_THROW(anim::read_rig(two), io::Error);
  io::Document self = doc_from(R"({"nodes": [{"children": [0]}]})");
  EXPECT_THROW(anim::read_rig(self), io::Error);
  io::Document range = doc_from(R"({"nodes": [{"mesh": 3}]})");
  EXPECT_THROW(anim::read_rig(range), io::Error);
}

TEST(Pose, RestWeightsComeFromNodeThenMesh) {
  io::Document d = doc_from(R"({
    "meshes": [{"primitives": [{"attributes": {}, "targets": [{}, {}, {}]}], "weights": [0.5, 0.25]}],
    "nodes": [{"mesh": 0}, {"mesh": 0, "weights": [1, 1, 1]}]})");
  anim::Rig rig = anim::read_rig(d);
  EXPECT_EQ(rig.nodes[0].weights, (std::vector<float>{0.5f, 0.25f, 0.0f}));  // missing ones are 0
  EXPECT_EQ(rig.nodes[1].weights, (std::vector<float>{1, 1, 1}));
}

TEST(Pose, JointMatricesAreWorldTimesInverseBind) {
  // Inverse bind matrices: translations by -1 and -2 along x (the joints' bind positions).
  float ibm[32] = {};
  for (int j = 0; j < 2; ++j) {
    float* m = ibm + 16 * j;
    m[0] = m[5] = m[10] = m[15] = 1;
    m[12] = -float(j + 1);
  }
  io::Document d = doc_from(R"({
    "buffers": [{"byteLength": 128}],
    "bufferViews": [{"buffer": 0, "byteLength": 128}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 2, "type": "MAT4"}],
    "skins": [{"joints": [1, 2], "inverseBindMatrices": 0}],
    "nodes": [{"children": [1]}, {"translation": [1, 0, 0], "children": [2]}, {"translation": [1, 0, 0]}]})");
  d.owned.emplace_back(reinterpret_cast<uint8_t*>(ibm), reinterpret_cast<uint8_t*>(ibm) + sizeof ibm);
  d.buffers.emplace_back(d.owned.back());
  anim::Rig rig = anim::read_rig(d);
  ASSERT_EQ(rig.skins.size(), 1u);
  anim::Pose p = anim::rest_pose(rig);
  // In the bind pose every joint matrix is the identity.
  for (int j = 0; j < 2; ++j)
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) EXPECT_NEAR(p.joints[0][j][c][r], c == r ? 1.0f : 0.0f, 1e-6f);
  // Bending the first joint 90 deg about z moves a vertex bound at (2, 0, 0) to (1, 1, 0).
  p.local[1].rotation = glm::angleAxis(float(M_PI / 2), glm::vec3(0, 0, 1));
  anim::update_world(rig, &p);
  expect_vec(glm::vec3(p.joints[0][1] * glm::vec4(2, 0, 0, 1)), {1, 1, 0});
}

anim::Track make_track(int node, anim::Path path, std::vector<float> times, std::vector<float> values, int width) {
  anim::Track t;
  t.animation = 0;
  t.channel = 0;
  t.sampler = 0;
  t.node = node;
  t.path = path;
  t.interpolation = anim::Interpolation::Linear;
  t.width = width;
  t.times = std::move(times);
  t.values = std::move(values);
  return t;
}

TEST(Pose, SampledTracksDriveLocalsAndWorld) {
  io::Document d = doc_from(kChain);
  anim::Rig rig = anim::read_rig(d);
  anim::Clip clip;
  clip.index = 0;
  // root.translation = (2 t, 0, 0) over t = 0..1, LINEAR.
  clip.tracks.push_back(make_track(0, anim::Path::Translation, {0, 1}, {0, 0, 0, 2, 0, 0}, 3));
  const double times[] = {0, 0.25, 1, 2};
  std::vector<anim::Sampled> s;
  ASSERT_EQ(anim::sample_clip(clip, {}, times, &s), "");
  ASSERT_EQ(s.size(), 1u);
  std::vector<anim::Pose> poses(4);
  anim::PoseJob job{&rig, s, poses};
  ASSERT_EQ(job.validate(), "");
  job.run();
  const float x[] = {0, 0.5f, 2, 2};  // clamped after the last key (glTF)
  for (int i = 0; i < 4; ++i) {
    expect_vec(poses[i].local[0].translation, {x[i], 0, 0});
    expect_vec(glm::vec3(poses[i].world[2][3]), {x[i], 2, 0});  // leaf rides along
  }
}

TEST(Pose, CurveSettingsChooseTheMode) {
  io::Document d = doc_from(kChain);
  anim::Rig rig = anim::read_rig(d);
  anim::Clip clip;
  clip.tracks.push_back(make_track(0, anim::Path::Translation, {0, 1}, {0, 0, 0, 2, 0, 0}, 3));
  anim::CurveSettings step;
  step.translation = interp::Mode::Step;
  const double times[] = {0.75};
  std::vector<anim::Sampled> s;
  ASSERT_EQ(anim::sample_clip(clip, step, times, &s), "");
  EXPECT_EQ(s[0].values[0], 0.0f);  // step holds the first key until t = 1
}

TEST(Pose, UnsortedTimesAreRefused) {
  anim::Clip clip;
  clip.tracks.push_back(make_track(0, anim::Path::Translation, {0, 1}, {0, 0, 0, 2, 0, 0}, 3));
  const double times[] = {0.5, 0.25};
  std::vector<anim::Sampled> s;
  EXPECT_NE(anim::sample_clip(clip, {}, times, &s), "");
}

TEST(Pose, WeightTracksSetMorphWeights) {
  io::Document d = doc_from(R"({"meshes": [{"primitives": [{"attributes": {}, "targets": [{}, {}]}]}],
                                "nodes": [{"mesh": 0}]})");
  anim::Rig rig = anim::read_rig(d);
  anim::Clip clip;
  clip.tracks.push_back(make_track(0, anim::Path::Weights, {0, 1}, {0, 1, 1, 0}, 2));
  const double times[] = {0.5};
  std::vector<anim::Sampled> s;
  ASSERT_EQ(anim::sample_clip(clip, {}, times, &s), "");
  std::vector<anim::Pose> poses(1);
  anim::PoseJob{&rig, s, poses}.run();
  EXPECT_NEAR(poses[0].weights[0][0], 0.5f, 1e-6f);
  EXPECT_NEAR(poses[0].weights[0][1], 0.5f, 1e-6f);
}

TEST(Pose, ValidateCatchesSizeMismatch) {
  io::Document d = doc_from(kChain);
  anim::Rig rig = anim::read_rig(d);
  anim::Track t = make_track(0, anim::Path::Translation, {0, 1}, {0, 0, 0, 2, 0, 0}, 3);
  anim::Sampled s{&t, std::vector<float>(3)};  // one sample
  std::vector<anim::Pose> poses(2);            // two poses
  anim::PoseJob job{&rig, std::span<const anim::Sampled>(&s, 1), poses};
  EXPECT_NE(job.validate(), "");
}

}  // namespace

// --loop auto loops a track that closes itself; in a longer clip a player still holds that
// track's last key after its range (glTF), so the pose does too instead of repeating it.
TEST(Pose, LoopedShortTrackHoldsAfterItsRange) {
  anim::Clip clip;
  clip.index = 0;
  clip.tracks.push_back(make_track(0, anim::Path::Translation, {0, 0.5f, 1}, {0, 0, 0, 1, 0, 0, 0, 0, 0}, 3));
  clip.tracks.push_back(make_track(1, anim::Path::Translation, {0, 2}, {0, 0, 0, 0, 4, 0}, 3));
  ASSERT_TRUE(anim::closes_loop(clip.tracks[0]));
  const double times[] = {0.25, 1.5, 2};
  std::vector<anim::Sampled> s;
  ASSERT_EQ(anim::sample_clip(clip, {}, times, &s), "");
  EXPECT_FLOAT_EQ(s[0].values[0], 0.5f);  // inside its range
  EXPECT_EQ(s[0].values[3], 0.0f);        // t = 1.5: held at the last key, not replayed (0.5 then 1)
  EXPECT_EQ(s[0].values[6], 0.0f);
  EXPECT_FLOAT_EQ(s[1].values[4], 3.0f);  // the long track runs on
}

// A rotation track closes a loop when its last key is the exact negation of the first.
TEST(Pose, RotationClosingOnMinusQClosesTheLoop) {
  anim::Track t = make_track(0, anim::Path::Rotation, {0, 1, 2}, {0, 0, 0, 1, 0, 1, 0, 0, -0.0f, -0.0f, -0.0f, -1}, 4);
  EXPECT_TRUE(anim::closes_loop(t));
  t.values.edit()[11] = -0.999f;
  EXPECT_FALSE(anim::closes_loop(t));
}

// A LINEAR KHR_animation_pointer track on a node's rotation is slerped like a rotation channel.
TEST(Pose, RotationPointersSlerp) {
  anim::Clip clip;
  // As read_track resolves it: the pointer drives node 0's rotation.
  anim::Track t = make_track(0, anim::Path::Rotation, {0, 1}, {0, 0, 0, 1, 0, 0, 1, 0}, 4);  // 0 to 180 deg about z
  t.pointer = "/nodes/0/rotation";
  clip.tracks.push_back(t);
  const double times[] = {0.5};
  std::vector<anim::Sampled> s;
  ASSERT_EQ(anim::sample_clip(clip, {}, times, &s), "");
  // Halfway along the great arc: 90 deg about z, (0, 0, sin 45, cos 45); a lerp would give the same
  // direction here, so also check a quarter of the way, where they differ.
  EXPECT_NEAR(s[0].values[2], std::sqrt(0.5), 1e-6);
  const double quarter[] = {0.25};
  ASSERT_EQ(anim::sample_clip(clip, {}, quarter, &s), "");
  EXPECT_NEAR(s[0].values[2], std::sin(M_PI / 8), 1e-6);  // slerp: 45 deg, not normalize(lerp)
  EXPECT_NEAR(s[0].values[3], std::cos(M_PI / 8), 1e-6);
}
