// CPU deformation and mesh reading: morph targets, skins, normals, topology. Expectations are
// worked out by hand (glTF 3.7.2 morph formula, 3.7.3 skinning, 3.7.2.1 topologies).
#include <cmath>
#include <cstring>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "io/error.h"
#include "render/mesh.h"

namespace {

// One triangle in the z = 0 plane, normal +z.
render::Primitive triangle() {
  render::Primitive p;
  p.vertex_count = 3;
  p.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  p.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  p.indices = {0, 1, 2};
  return p;
}

struct Out {
  std::vector<float> pos, nrm;
  explicit Out(int n) : pos(n * 3), nrm(n * 3) {}
};

TEST(Deform, MorphTargetsAddWeightedDeltas) {
  render::Primitive p = triangle();
  p.targets = 2;
  p.target_positions.assign(2 * 9, 0.0f);
  p.target_positions[0 * 9 + 3] = 1.0f;  // target 0 moves vertex 1 by +1 in x
  p.target_positions[1 * 9 + 7] = 2.0f;  // target 1 moves vertex 2 by +2 in y
  const float w[] = {0.5f, 0.25f};
  Out o(3);
  render::DeformJob job{&p, glm::mat4(1.0f), {}, w, o.pos, o.nrm};
  ASSERT_EQ(job.validate(), "");
  job.run();
  EXPECT_FLOAT_EQ(o.pos[3], 1.5f);  // 1 + 0.5 * 1
  EXPECT_FLOAT_EQ(o.pos[7], 1.5f);  // 1 + 0.25 * 2
  EXPECT_FLOAT_EQ(o.pos[0], 0.0f);
}

TEST(Deform, MissingWeightsCountAsZero) {
  render::Primitive p = triangle();
  p.targets = 1;
  p.target_positions.assign(9, 1.0f);
  Out o(3);
  render::DeformJob{&p, glm::mat4(1.0f), {}, {}, o.pos, o.nrm}.run();
  EXPECT_EQ(std::vector<float>(o.pos), p.positions);
}

TEST(Deform, SkinBlendsJointMatrices) {
  render::Primitive p = triangle();
  p.influences = 4;
  p.joints = {0, 1, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0};
  p.weights = {0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0};  // vertex 2 unweighted
  const glm::mat4 joints[] = {glm::mat4(1.0f), glm::translate(glm::mat4(1.0f), glm::vec3(0, 0, 2))};
  Out o(3);
  // The node's own matrix must be ignored for a skinned mesh.
  render::DeformJob job{&p, glm::translate(glm::mat4(1.0f), glm::vec3(100, 0, 0)), joints, {}, o.pos, o.nrm};
  ASSERT_EQ(job.validate(), "");
  job.run();
  EXPECT_FLOAT_EQ(o.pos[2], 1.0f);  // vertex 0: half of +2 in z
  EXPECT_FLOAT_EQ(o.pos[5], 2.0f);  // vertex 1: all of it
  EXPECT_FLOAT_EQ(o.pos[6], 0.0f);  // vertex 2 stays where it was bound
  EXPECT_FLOAT_EQ(o.pos[0], 0.0f);
}

TEST(Deform, NormalsStayPerpendicularUnderNonUniformScale) {
  // A slanted triangle; scale x by 3. The true normal of the scaled triangle is the normalized
  // cross product of its scaled edges.
  render::Primitive p;
  p.vertex_count = 3;
  p.positions = {0, 0, 0, 1, 0, 1, 0, 1, 0};
  const glm::vec3 n0 = glm::normalize(glm::cross(glm::vec3(1, 0, 1), glm::vec3(0, 1, 0)));
  p.normals = {n0.x, n0.y, n0.z, n0.x, n0.y, n0.z, n0.x, n0.y, n0.z};
  p.indices = {0, 1, 2};
  Out o(3);
  render::DeformJob{&p, glm::scale(glm::mat4(1.0f), glm::vec3(3, 1, 1)), {}, {}, o.pos, o.nrm}.run();
  const glm::vec3 want = glm::normalize(glm::cross(glm::vec3(3, 0, 1), glm::vec3(0, 1, 0)));
  EXPECT_NEAR(o.nrm[0], want.x, 1e-6f);
  EXPECT_NEAR(o.nrm[1], want.y, 1e-6f);
  EXPECT_NEAR(o.nrm[2], want.z, 1e-6f);
  EXPECT_NEAR(glm::length(glm::vec3(o.nrm[3], o.nrm[4], o.nrm[5])), 1.0f, 1e-6f);
}

TEST(Deform, MirrorKeepsNormalsOutward) {
  // Mirroring z flips the +z normal to -z (the surface faces the other way in world space).
  render::Primitive p = triangle();
  Out o(3);
  render::DeformJob{&p, glm::scale(glm::mat4(1.0f), glm::vec3(1, 1, -1)), {}, {}, o.pos, o.nrm}.run();
  EXPECT_NEAR(o.nrm[2], -1.0f, 1e-6f);
}

TEST(Deform, FlatNormalsFromDeformedCorners) {
  render::Primitive p = triangle();
  p.normals.clear();
  Out o(3);
  // R_x(90) maps y to z: corners (0,0,0), (1,0,0), (0,0,1), so cross(e1, e2) = (0, -1, 0).
  render::DeformJob{&p, glm::rotate(glm::mat4(1.0f), float(M_PI / 2), glm::vec3(1, 0, 0)), {}, {}, o.pos, o.nrm}.run();
  for (int v = 0; v < 3; ++v) {
    EXPECT_NEAR(o.nrm[v * 3 + 0], 0.0f, 1e-6f);
    EXPECT_NEAR(o.nrm[v * 3 + 1], -1.0f, 1e-6f);
    EXPECT_NEAR(o.nrm[v * 3 + 2], 0.0f, 1e-6f);
  }
}

// Eight influences per vertex against the skinning formula written out per vertex (glTF 3.7.3.3:
// S = sum w_i J_i, p' = S p, n' = normalize(inverse-transpose(S) n), flipped for a mirroring S):
// zero weights, joints past the list, unweighted vertices, mirroring joints and runs of vertices
// with the same influences included.
TEST(Deform, SkinMatchesTheFormulaOnRandomData) {
  uint64_t state = 0x9e3779b97f4a7c15ull;
  auto uniform = [&](float lo, float hi) {  // splitmix64, top 24 bits
    uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return lo + (hi - lo) * float((z ^ (z >> 31)) >> 40) / float(1 << 24);
  };
  std::vector<glm::mat4> joints;
  for (int j = 0; j < 6; ++j) {
    glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(uniform(-2, 2), uniform(-2, 2), uniform(-2, 2)));
    m = glm::rotate(m, uniform(-3, 3), glm::normalize(glm::vec3(uniform(-1, 1), uniform(-1, 1), 1)));
    joints.push_back(glm::scale(m, glm::vec3(uniform(0.5f, 2), j == 4 ? -1.0f : uniform(0.5f, 2), uniform(0.5f, 2))));
  }
  render::Primitive p;
  p.vertex_count = 200;
  p.influences = 8;
  for (int v = 0; v < p.vertex_count; ++v) {
    const glm::vec3 n = glm::normalize(glm::vec3(uniform(-1, 1), uniform(-1, 1), uniform(0.1f, 1)));
    p.positions.insert(p.positions.end(), {uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)});
    p.normals.insert(p.normals.end(), {n.x, n.y, n.z});
    for (int k = 0; k < 8; ++k) {
      p.joints.push_back(uint32_t(uniform(0, 7.99f)));  // 6 and 7 are past the list: ignored
      p.weights.push_back(v % 17 == 0 || uniform(0, 1) < 0.4f ? 0.0f : uniform(0, 1));
    }
    // Runs of equal influences, as on rigid parts (the skin matrix is reused), and neighbours that
    // share only the joints or only the weights (it is not).
    if (v > 0 && v % 4 != 0) {
      if (v % 4 != 3) std::copy_n(p.joints.end() - 16, 8, p.joints.end() - 8);
      if (v % 4 != 2) std::copy_n(p.weights.end() - 16, 8, p.weights.end() - 8);
    }
  }
  Out o(p.vertex_count);
  render::DeformJob job{&p, glm::mat4(1.0f), joints, {}, o.pos, o.nrm};
  ASSERT_EQ(job.validate(), "");
  job.run();
  for (int v = 0; v < p.vertex_count; ++v) {
    glm::mat4 s(0.0f);
    float total = 0;
    for (int k = 0; k < 8; ++k) {
      const uint32_t j = p.joints[v * 8 + k];
      if (j < joints.size()) s += p.weights[v * 8 + k] * joints[j], total += p.weights[v * 8 + k];
    }
    if (total == 0) s = glm::mat4(1.0f);  // unweighted: where it was bound
    const glm::vec4 want = s * glm::vec4(p.positions[v * 3], p.positions[v * 3 + 1], p.positions[v * 3 + 2], 1);
    const glm::mat3 it = glm::transpose(glm::inverse(glm::mat3(s)));
    glm::vec3 n = it * glm::vec3(p.normals[v * 3], p.normals[v * 3 + 1], p.normals[v * 3 + 2]);
    n = glm::normalize(n);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(o.pos[v * 3 + c], want[c], 1e-5f * (1 + std::abs(want[c]))) << "vertex " << v;
      EXPECT_NEAR(o.nrm[v * 3 + c], n[c], 2e-4f) << "vertex " << v;
    }
  }
}

TEST(Deform, ValidateRefusesShortOutputs) {
  render::Primitive p = triangle();
  std::vector<float> small(3);
  EXPECT_NE((render::DeformJob{&p, glm::mat4(1.0f), {}, {}, small, small}.validate()), "");
  EXPECT_NE((render::DeformJob{}.validate()), "");
}

// A tinygltf model with one primitive over four vertices, built by hand.
tinygltf::Model quad_model(int mode, std::vector<uint16_t> indices) {
  tinygltf::Model m;
  tinygltf::Buffer b;
  const float pos[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  b.data.resize(sizeof pos + indices.size() * 2);
  std::memcpy(b.data.data(), pos, sizeof pos);
  std::memcpy(b.data.data() + sizeof pos, indices.data(), indices.size() * 2);
  m.buffers.push_back(b);
  tinygltf::BufferView v0, v1;
  v0.buffer = 0;
  v0.byteLength = sizeof pos;
  v1.buffer = 0;
  v1.byteOffset = sizeof pos;
  v1.byteLength = indices.size() * 2;
  m.bufferViews = {v0, v1};
  tinygltf::Accessor a0, a1;
  a0.bufferView = 0;
  a0.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  a0.type = TINYGLTF_TYPE_VEC3;
  a0.count = 4;
  a1.bufferView = 1;
  a1.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  a1.type = TINYGLTF_TYPE_SCALAR;
  a1.count = indices.size();
  m.accessors = {a0, a1};
  tinygltf::Primitive p;
  p.attributes["POSITION"] = 0;
  p.indices = 1;
  p.mode = mode;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(p);
  m.meshes.push_back(mesh);
  return m;
}

TEST(ReadMeshes, StripsBecomeListsWithConsistentWinding) {
  // Strip 0 1 2 3: triangles (0 1 2) and (2 1 3) (the odd one swapped), both facing +z.
  render::Meshes ms = render::read_meshes(quad_model(TINYGLTF_MODE_TRIANGLE_STRIP, {0, 1, 2, 3}), "t.gltf");
  ASSERT_EQ(ms.primitives.size(), 1u);
  const render::Primitive& p = ms.primitives[0];
  // No NORMAL: unwelded for flat normals, so every corner is its own vertex.
  ASSERT_EQ(p.vertex_count, 6);
  for (int t = 0; t < 2; ++t) {
    const float* a = &p.positions[t * 9];
    const glm::vec3 e1(a[3] - a[0], a[4] - a[1], a[5] - a[2]), e2(a[6] - a[0], a[7] - a[1], a[8] - a[2]);
    EXPECT_GT(glm::cross(e1, e2).z, 0.0f) << "triangle " << t;
  }
}

TEST(ReadMeshes, FansShareTheFirstVertex) {
  render::Meshes ms = render::read_meshes(quad_model(TINYGLTF_MODE_TRIANGLE_FAN, {0, 1, 3, 2}), "t.gltf");
  const render::Primitive& p = ms.primitives[0];
  ASSERT_EQ(p.vertex_count, 6);  // (0 1 3), (0 3 2)
  EXPECT_EQ(p.positions[0], p.positions[9]);
  EXPECT_EQ(p.positions[1], p.positions[10]);
  EXPECT_EQ(p.positions[9 + 3], 1.0f);  // second fan triangle's middle corner is vertex 3 (1, 1)
  EXPECT_EQ(p.positions[9 + 4], 1.0f);
}

TEST(ReadMeshes, IndexOutOfRangeIsAnInputError) {
  EXPECT_THROW(render::read_meshes(quad_model(TINYGLTF_MODE_TRIANGLES, {0, 1, 9}), "t.gltf"), io::Error);
}

TEST(ReadMeshes, AccessorPastItsViewIsAnInputError) {
  tinygltf::Model m = quad_model(TINYGLTF_MODE_TRIANGLES, {0, 1, 2});
  m.accessors[0].count = 40;
  EXPECT_THROW(render::read_meshes(m, "t.gltf"), io::Error);
}

TEST(ReadMeshes, BoundsAndMissingPosition) {
  tinygltf::Model m = quad_model(TINYGLTF_MODE_TRIANGLES, {0, 1, 2, 2, 1, 3});
  tinygltf::Primitive empty;
  m.meshes[0].primitives.push_back(empty);
  render::Meshes ms = render::read_meshes(m, "t.gltf");
  ASSERT_EQ(ms.primitives.size(), 1u);  // the one without POSITION is skipped, with a warning
  EXPECT_EQ(ms.warnings.size(), 1u);
  EXPECT_EQ(ms.primitives[0].min, glm::vec3(0, 0, 0));
  EXPECT_EQ(ms.primitives[0].max, glm::vec3(1, 1, 0));
}

}  // namespace
