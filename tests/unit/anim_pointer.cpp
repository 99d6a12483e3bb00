// The Object Model table and the range guarantee of anim/pointer.h: pointers resolve (or say why
// not) by the rules of KHR_animation_pointer, and clamped CUBICSPLINE output never leaves the
// range when played as glTF Appendix C says (the Hermite evaluated here, apart from interp/).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "anim/pointer.h"
#include "math_rng.h"

namespace {

using io::Json;

Json document() {
  return Json::parse(R"({
    "materials": [{"name": "Red", "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}, "emissiveFactor": "bright",
                   "extensions": {"KHR_materials_clearcoat": {"clearcoatTexture": {"index": 0,
                                  "extensions": {"KHR_texture_transform": {}}}}}}],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    "nodes": [{"extensions": {"KHR_node_visibility": {"visible": true}, "a/b": {}}}],
    "meshes": [{"primitives": [{"attributes": {}, "targets": [{}, {}, {}]}], "weights": [0, 0, 0]}]
  })");
}

TEST(Pointer, ResolvesTheObjectModelTable) {
  const Json doc = document();
  anim::PointerProperty p = anim::resolve_pointer(doc, "/materials/0/pbrMetallicRoughness/baseColorFactor");
  ASSERT_TRUE(p.resolved) << p.problem;
  EXPECT_EQ(p.type, anim::PointerType::Float4);
  EXPECT_EQ(p.target, "materials[0] \"Red\"");
  EXPECT_EQ(p.lo, 0);
  EXPECT_EQ(p.hi, 1);
  // Defined by its default inside an object the file has.
  EXPECT_TRUE(anim::resolve_pointer(doc, "/materials/0/pbrMetallicRoughness/metallicFactor").resolved);
  EXPECT_TRUE(anim::resolve_pointer(doc, "/materials/0/alphaCutoff").resolved);
  // Any textureInfo, an extension's too, takes KHR_texture_transform.
  p = anim::resolve_pointer(doc, "/materials/0/extensions/KHR_materials_clearcoat/clearcoatTexture/extensions/KHR_texture_transform/offset");
  ASSERT_TRUE(p.resolved) << p.problem;
  EXPECT_EQ(p.type, anim::PointerType::Float2);
  p = anim::resolve_pointer(doc, "/cameras/0/perspective/yfov");
  ASSERT_TRUE(p.resolved);
  EXPECT_TRUE(p.lo_open);
  p = anim::resolve_pointer(doc, "/nodes/0/extensions/KHR_node_visibility/visible");
  ASSERT_TRUE(p.resolved);
  EXPECT_TRUE(p.step_only());
  p = anim::resolve_pointer(doc, "/meshes/0/weights");
  ASSERT_TRUE(p.resolved) << p.problem;
  EXPECT_EQ(p.array_length, 3);
}

TEST(Pointer, SaysWhyAPointerDoesNotResolve) {
  const Json doc = document();
  struct Case {
    const char* pointer;
    const char* says;
  } cases[] = {
      {"/materials/3/emissiveFactor", "names /materials/3, which the file does not have"},
      {"/materials/01/alphaCutoff", "not an animatable property"},  // RFC 6901 indices have no leading zero
      {"/materials/0/pbrMetallicRoughness/glow", "not an animatable property"},
      {"/materials/0/extras/glow", "extras"},
      {"/materials/0/emissiveFactor", "not a float3"},  // the file's value has another type
      {"/cameras/0/perspective/zfar", "has no default"},
      {"/materials/0~2/alphaCutoff", "not a JSON pointer"},
      {"materials/0/alphaCutoff", "not a JSON pointer"},
      {"/meshes/0/weights/3", "weight 3 of 3"},
      {"/nodes/0/extensions/a~1b/x", "not an animatable property"},  // "~1" is "/": decoded, not split
  };
  for (const Case& c : cases) {
    const anim::PointerProperty p = anim::resolve_pointer(doc, c.pointer);
    EXPECT_FALSE(p.resolved) << c.pointer;
    EXPECT_NE(p.problem.find(c.says), std::string::npos) << c.pointer << ": " << p.problem;
  }
}

TEST(Pointer, OutputMustFitTheType) {
  anim::PointerProperty p = anim::resolve_pointer(document(), "/nodes/0/extensions/KHR_node_visibility/visible");
  EXPECT_EQ(anim::check_pointer_output(p, io::kUnsignedByte, false, 1, 1, io::Interpolation::Step), "");
  EXPECT_NE(anim::check_pointer_output(p, io::kUnsignedByte, true, 1, 1, io::Interpolation::Step), "");
  EXPECT_NE(anim::check_pointer_output(p, io::kFloat, false, 1, 1, io::Interpolation::Step), "");
  EXPECT_NE(anim::check_pointer_output(p, io::kUnsignedByte, false, 1, 1, io::Interpolation::Linear), "");
  p = anim::resolve_pointer(document(), "/materials/0/pbrMetallicRoughness/baseColorFactor");
  EXPECT_EQ(anim::check_pointer_output(p, io::kUnsignedShort, true, 4, 4, io::Interpolation::Linear), "");  // decoded
  EXPECT_NE(anim::check_pointer_output(p, io::kFloat, false, 3, 3, io::Interpolation::Linear), "");
  p = anim::resolve_pointer(document(), "/meshes/0/weights");
  EXPECT_EQ(anim::check_pointer_output(p, io::kFloat, false, 1, 3, io::Interpolation::Linear), "");
  EXPECT_NE(anim::check_pointer_output(p, io::kFloat, false, 1, 2, io::Interpolation::Linear), "");
}

// glTF Appendix C's Hermite of one component on segment k of CUBICSPLINE output (a, v, b per key).
double hermite(const std::vector<float>& out, const std::vector<float>& t, size_t k, double s) {
  const double h = double(t[k + 1]) - t[k];
  const double p0 = out[3 * k + 1], m0 = out[3 * k + 2], p1 = out[3 * (k + 1) + 1], m1 = out[3 * (k + 1)];
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * p0 + h * (s3 - 2 * s2 + s) * m0 + (-2 * s3 + 3 * s2) * p1 + h * (s3 - s2) * m1;
}

TEST(Pointer, ClampedCubicOutputNeverLeavesTheRange) {
  const anim::PointerProperty p = anim::resolve_pointer(document(), "/materials/0/pbrMetallicRoughness/metallicFactor");
  ASSERT_TRUE(p.resolved);
  mtest::SplitMix rng(12);
  size_t changed_runs = 0;
  for (int run = 0; run < 200; ++run) {
    const size_t n = 2 + size_t(rng.next(0, 8));
    std::vector<float> times, source, out;
    double t = 0;
    for (size_t k = 0; k < n; ++k) {
      times.push_back(float(t));
      t += rng.next(0.01, 1.0);
      // Keys in range, a third of them on a bound; values and tangents of the bake overshoot.
      const double r = rng.next(0, 3);
      const float v = r < 0.5 ? 0.f : r < 1 ? 1.f : float(rng.next(0, 1));
      source.push_back(v);
      out.insert(out.end(), {float(rng.next(-20, 20)), float(v + rng.next(-0.3, 0.3)), float(rng.next(-20, 20))});
    }
    const size_t changed = anim::clamp_to_property(p, source, 1, io::Interpolation::CubicSpline, times, out);
    changed_runs += changed > 0;
    for (size_t k = 0; k + 1 < n; ++k)
      for (int i = 0; i <= 200; ++i) {
        const double x = hermite(out, times, k, i / 200.0);
        ASSERT_GE(x, -1e-6) << "run " << run << " segment " << k;
        ASSERT_LE(x, 1 + 1e-6) << "run " << run << " segment " << k;
      }
  }
  EXPECT_GT(changed_runs, 150u);
}

TEST(Pointer, TheRangeWidensToTheSourceKeysAndOpenBoundsStayOpen) {
  anim::PointerProperty p = anim::resolve_pointer(document(), "/materials/0/pbrMetallicRoughness/metallicFactor");
  // A file already out of range is not made worse, and its keys are not moved.
  std::vector<float> values = {1.2f, 1.5f, -0.1f};
  EXPECT_EQ(anim::clamp_to_property(p, std::vector<float>{0.f, 1.2f}, 1, io::Interpolation::Linear, {}, values), 2u);
  EXPECT_EQ(values, (std::vector<float>{1.2f, 1.2f, 0.f}));
  p = anim::resolve_pointer(document(), "/cameras/0/perspective/yfov");
  values = {-0.5f, 0.f, 0.3f};
  anim::clamp_to_property(p, std::vector<float>{0.1f, 0.8f}, 1, io::Interpolation::Linear, {}, values);
  EXPECT_GT(values[0], 0.f);
  EXPECT_GT(values[1], 0.f);
  EXPECT_EQ(values[2], 0.3f);
}

}  // namespace
