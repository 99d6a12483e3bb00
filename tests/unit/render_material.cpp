// The material side of render: what read_meshes reads of a material (emissive, its strength,
// metallic/roughness, both textures' KHR_texture_transform and UV sets) and the UV matrix that
// moves load-baked UVs to an animated transform. Expectations are the glTF and
// KHR_texture_transform formulas worked by hand.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "render/material.h"
#include "render/mesh.h"

namespace {

using tinygltf::Value;

// KHR_texture_transform's object: offset, scale, rotation.
Value transform(double ox, double oy, double sx, double sy, double rotation) {
  Value::Object o;
  o["offset"] = Value(Value::Array{Value(ox), Value(oy)});
  o["scale"] = Value(Value::Array{Value(sx), Value(sy)});
  o["rotation"] = Value(rotation);
  return Value(o);
}

// One triangle with NORMAL, TEXCOORD_0 = (0,0) (1,0) (0,1) and TEXCOORD_1 = (0.25,0.5) (0.75,0.5)
// (0.25,1), drawn with material 0.
tinygltf::Model textured_triangle(const tinygltf::Material& material) {
  tinygltf::Model m;
  const float data[] = {0, 0, 0, 1, 0, 0, 0, 1, 0,  0, 0, 1, 0, 0, 1, 0, 0, 1,  0, 0, 1, 0, 0, 1,
                        0.25f, 0.5f, 0.75f, 0.5f, 0.25f, 1};
  tinygltf::Buffer b;
  b.data.resize(sizeof data);
  std::memcpy(b.data.data(), data, sizeof data);
  m.buffers.push_back(b);
  const size_t offsets[] = {0, 36, 72, 96}, lengths[] = {36, 36, 24, 24};
  const int types[] = {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC2, TINYGLTF_TYPE_VEC2};
  for (int i = 0; i < 4; ++i) {
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = offsets[i];
    v.byteLength = lengths[i];
    m.bufferViews.push_back(v);
    tinygltf::Accessor a;
    a.bufferView = i;
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = types[i];
    a.count = 3;
    m.accessors.push_back(a);
  }
  tinygltf::Primitive p;
  p.attributes = {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}, {"TEXCOORD_1", 3}};
  p.material = 0;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(p);
  m.meshes.push_back(mesh);
  m.materials.push_back(material);
  m.textures.resize(2);  // no images: unusable textures, their UVs are still read
  return m;
}

TEST(ReadMaterial, EmissiveStrengthMetallicRoughness) {
  tinygltf::Material mat;
  mat.emissiveFactor = {0.5, 0.25, 1};
  mat.extensions["KHR_materials_emissive_strength"] = Value(Value::Object{{"emissiveStrength", Value(4.0)}});
  mat.pbrMetallicRoughness.metallicFactor = 0.3;
  mat.pbrMetallicRoughness.roughnessFactor = 0.7;
  const render::Meshes ms = render::read_meshes(textured_triangle(mat), "t.gltf");
  const render::Material& m = ms.materials.at(0);
  EXPECT_EQ(m.emissive, glm::vec3(0.5f, 0.25f, 1.0f));
  EXPECT_EQ(m.emissive_strength, 4.0f);
  EXPECT_FLOAT_EQ(m.metallic, 0.3f);
  EXPECT_FLOAT_EQ(m.roughness, 0.7f);
  // The glTF defaults: no emission, metallic 1, roughness 1, strength 1.
  const render::Meshes plain = render::read_meshes(textured_triangle(tinygltf::Material{}), "t.gltf");
  EXPECT_EQ(plain.materials[0].emissive, glm::vec3(0.0f));
  EXPECT_EQ(plain.materials[0].emissive_strength, 1.0f);
  EXPECT_EQ(plain.materials[0].metallic, 1.0f);
  EXPECT_EQ(plain.materials[0].roughness, 1.0f);
}

TEST(ReadMaterial, EmissiveTextureOnItsOwnSetAndTransform) {
  tinygltf::Material mat;
  mat.pbrMetallicRoughness.baseColorTexture.index = 0;
  mat.pbrMetallicRoughness.baseColorTexture.extensions["KHR_texture_transform"] = transform(0.5, 0, 2, 1, 0);
  mat.emissiveTexture.index = 1;
  mat.emissiveTexture.texCoord = 1;
  const render::Meshes ms = render::read_meshes(textured_triangle(mat), "t.gltf");
  const render::Primitive& p = ms.primitives.at(0);
  // Base colour: TEXCOORD_0 through u' = 2 u + 0.5, v' = v.
  const std::vector<float> base = {0.5f, 0, 2.5f, 0, 0.5f, 1};
  EXPECT_EQ(p.uv, base);
  // Emissive: TEXCOORD_1 as it is, in its own stream.
  EXPECT_EQ(p.emissive_uv_source, render::Primitive::EmissiveUv::Own);
  const std::vector<float> emissive = {0.25f, 0.5f, 0.75f, 0.5f, 0.25f, 1};
  EXPECT_EQ(p.emissive_uv, emissive);
  EXPECT_EQ(ms.materials[0].texture_baked.offset, glm::vec2(0.5f, 0));
  EXPECT_EQ(ms.materials[0].texture_transform, ms.materials[0].texture_baked);
}

TEST(ReadMaterial, EmissiveTextureSharesTheBaseColourUvs) {
  tinygltf::Material mat;
  mat.pbrMetallicRoughness.baseColorTexture.index = 0;
  mat.emissiveTexture.index = 1;
  const render::Meshes ms = render::read_meshes(textured_triangle(mat), "t.gltf");
  EXPECT_EQ(ms.primitives[0].emissive_uv_source, render::Primitive::EmissiveUv::Shared);
  EXPECT_TRUE(ms.primitives[0].emissive_uv.empty());
  // The same set under another transform is its own stream.
  mat.emissiveTexture.extensions["KHR_texture_transform"] = transform(0, 0, 1, 1, 0.5);
  const render::Meshes turned = render::read_meshes(textured_triangle(mat), "t.gltf");
  EXPECT_EQ(turned.primitives[0].emissive_uv_source, render::Primitive::EmissiveUv::Own);
  // uv' = R uv with R = [cos sin; -sin cos]: (1, 0) goes to (cos 0.5, -sin 0.5).
  EXPECT_NEAR(turned.primitives[0].emissive_uv[2], std::cos(0.5), 1e-6);
  EXPECT_NEAR(turned.primitives[0].emissive_uv[3], -std::sin(0.5), 1e-6);
}

// u' = cos(r) sx u + sin(r) sy v + ox, v' = -sin(r) sx u + cos(r) sy v + oy.
glm::vec2 through(const render::UvTransform& t, glm::vec2 uv) {
  const double c = std::cos(t.rotation), s = std::sin(t.rotation);
  return glm::vec2(float(c * t.scale.x * uv.x + s * t.scale.y * uv.y + t.offset.x),
                   float(-s * t.scale.x * uv.x + c * t.scale.y * uv.y + t.offset.y));
}

TEST(UvRows, MoveBakedUvsToTheAnimatedTransform) {
  render::UvTransform baked;
  baked.offset = {0.25f, -0.5f};
  baked.scale = {2, 0.5f};
  baked.rotation = 0.3f;
  render::UvTransform now = baked;
  now.offset = {1, 0.125f};
  now.rotation = -1.1f;
  now.scale = {0.5f, 3};
  const render::UvRows rows = render::uv_rows(now, baked);
  for (glm::vec2 uv : {glm::vec2(0, 0), glm::vec2(1, 0), glm::vec2(0.3f, 0.9f), glm::vec2(-2, 5)}) {
    const glm::vec2 b = through(baked, uv), want = through(now, uv);
    const glm::vec3 h(b, 1);
    EXPECT_NEAR(glm::dot(rows.u, h), want.x, 1e-5f) << uv.x << "," << uv.y;
    EXPECT_NEAR(glm::dot(rows.v, h), want.y, 1e-5f) << uv.x << "," << uv.y;
  }
  // A static transform gives the identity exactly (static files draw as before, bit for bit).
  const render::UvRows same = render::uv_rows(baked, baked);
  EXPECT_EQ(same.u, glm::vec3(1, 0, 0));
  EXPECT_EQ(same.v, glm::vec3(0, 1, 0));
}

}  // namespace
