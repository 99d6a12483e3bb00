// M = T * R * S layout checked against matrices written out by hand; decomposition round trips.
#include <gtest/gtest.h>

#include "math_rng.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include "math/quat.h"
#include "math/trs.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Rng : mtest::SplitMix {
  Rng() : SplitMix(0xD1B54A32D192ED03ull) {}
  glm::dquat rotation() {
    glm::dvec3 n;
    do n = glm::dvec3(next(-1, 1), next(-1, 1), next(-1, 1));
    while (glm::length(n) < 0.1 || glm::length(n) > 1);
    n = glm::normalize(n);
    double t = next(-kPi, kPi);
    return glm::dquat(std::cos(t / 2), std::sin(t / 2) * n.x, std::sin(t / 2) * n.y, std::sin(t / 2) * n.z);
  }
};

double max_diff(const glm::dmat4& a, const glm::dmat4& b) {
  double d = 0;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
  return d;
}

// T = (1, 2, 3), R = 90 degrees about z, S = (2, 3, 4). By hand: R S has columns
// R (2,0,0) = (0,2,0), R (0,3,0) = (-3,0,0), R (0,0,4) = (0,0,4); T is the fourth column.
const float kHandMatrix[16] = {0, 2, 0, 0, -3, 0, 0, 0, 0, 0, 4, 0, 1, 2, 3, 1};
const double kHalf = 0.70710678118654752440;

TEST(Trs, ComposeLayoutIsTRSColumnMajor) {
  math::Trs trs{{1, 2, 3}, glm::dquat(kHalf, 0, 0, kHalf), {2, 3, 4}};
  glm::dmat4 m = math::trs_to_matrix(trs);
  float out[16];
  math::matrix_to_gltf(m, out);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out[i], kHandMatrix[i], 1e-15) << "element " << i;
  // The point (1,1,1): S -> (2,3,4), R -> (-3,2,4), T -> (-2,4,7).
  glm::dvec4 p = m * glm::dvec4(1, 1, 1, 1);
  EXPECT_NEAR(p.x, -2, 1e-15);
  EXPECT_NEAR(p.y, 4, 1e-15);
  EXPECT_NEAR(p.z, 7, 1e-15);
  EXPECT_EQ(p.w, 1);

  glm::mat4 f = math::trs_to_matrix(glm::vec3(1, 2, 3), glm::quat(float(kHalf), 0, 0, float(kHalf)), glm::vec3(2, 3, 4));
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(f[i / 4][i % 4], kHandMatrix[i], 1e-6f) << "element " << i;
}

TEST(Trs, GltfMatrixIsColumnMajorWithTranslationAt12) {
  glm::dmat4 m = math::matrix_from_gltf(kHandMatrix);
  EXPECT_EQ(m[3][0], 1);  // elements 12, 13, 14: translation
  EXPECT_EQ(m[3][1], 2);
  EXPECT_EQ(m[3][2], 3);
  EXPECT_EQ(m[1][0], -3);  // element 4: column 1, row 0
  EXPECT_EQ(m[0][1], 2);   // element 1: column 0, row 1
  float f[16];
  math::matrix_to_gltf(m, f);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(f[i], kHandMatrix[i]);

  double d16[16], back16[16];
  for (int i = 0; i < 16; ++i) d16[i] = 0.1 * i + 1e-12;  // not representable in float
  math::matrix_to_gltf(math::matrix_from_gltf(d16), back16);
  for (int i = 0; i < 16; ++i) EXPECT_EQ(back16[i], d16[i]);
  EXPECT_EQ(math::matrix_from_gltf(d16)[3][2], d16[14]);
}

TEST(Trs, FromGltfNodeFields) {
  math::Trs def = math::trs_from_gltf(nullptr, nullptr, nullptr);
  EXPECT_EQ(def.translation, glm::dvec3(0));
  EXPECT_EQ(def.rotation, glm::dquat(1, 0, 0, 0));
  EXPECT_EQ(def.scale, glm::dvec3(1));
  const double t[3] = {1, 2, 3}, r[4] = {0, 0, kHalf, kHalf}, s[3] = {2, 3, 4};
  math::Trs trs = math::trs_from_gltf(t, r, s);
  EXPECT_EQ(trs.rotation.z, kHalf);
  EXPECT_EQ(trs.rotation.w, kHalf);
  float out[16];
  math::matrix_to_gltf(math::trs_to_matrix(trs), out);
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(out[i], kHandMatrix[i], 1e-15) << "element " << i;
}

TEST(Trs, DecomposeHandMatrix) {
  math::Trs trs;
  ASSERT_EQ(math::matrix_to_trs(math::matrix_from_gltf(kHandMatrix), &trs), math::Decompose::ok);
  EXPECT_EQ(trs.translation, glm::dvec3(1, 2, 3));
  EXPECT_NEAR(trs.scale.x, 2, 1e-15);
  EXPECT_NEAR(trs.scale.y, 3, 1e-15);
  EXPECT_NEAR(trs.scale.z, 4, 1e-15);
  EXPECT_LT(math::rotation_angle(trs.rotation, glm::dquat(kHalf, 0, 0, kHalf)), 1e-15);
}

TEST(Trs, ComposeDecomposeRoundTrip) {
  Rng rng;
  for (int i = 0; i < 500; ++i) {
    math::Trs in{{rng.next(-100, 100), rng.next(-100, 100), rng.next(-100, 100)},
                 rng.rotation(),
                 {rng.next(0.01, 10), rng.next(0.01, 10), rng.next(0.01, 10)}};
    if (i % 5 == 0) in.scale = glm::dvec3(rng.next(1e-4, 1e4));  // uniform, over a wide range
    glm::dmat4 m = math::trs_to_matrix(in);
    math::Trs out;
    ASSERT_EQ(math::matrix_to_trs(m, &out), math::Decompose::ok);
    EXPECT_EQ(out.translation, in.translation);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(out.scale[k], in.scale[k], 1e-14 * in.scale[k]);
    EXPECT_LT(math::rotation_angle(out.rotation, in.rotation), 1e-13);
    EXPECT_GE(out.rotation.w, 0);
    double size = std::max(1.0, std::max(in.scale.x, std::max(in.scale.y, in.scale.z)));
    EXPECT_LT(max_diff(math::trs_to_matrix(out), m), 1e-14 * size);
  }
}

TEST(Trs, FlattenedAxisIsNotDegenerate) {
  math::Trs in{{0, 0, 0}, glm::dquat(kHalf, kHalf, 0, 0), {1, 1, 1e-6}};
  math::Trs out;
  ASSERT_EQ(math::matrix_to_trs(math::trs_to_matrix(in), &out), math::Decompose::ok);
  EXPECT_NEAR(out.scale.z, 1e-6, 1e-20);
  EXPECT_LT(math::rotation_angle(out.rotation, in.rotation), 1e-12);
}

TEST(Trs, MirrorGoesToNegativeXScale) {
  Rng rng;
  const glm::dvec3 mirrored[] = {{-2, 3, 4}, {2, -3, 4}, {2, 3, -4}, {-1, -1, -1}, {-2, -3, 4}};
  for (glm::dvec3 s : mirrored) {
    math::Trs in{{5, 6, 7}, rng.rotation(), s};
    glm::dmat4 m = math::trs_to_matrix(in);
    math::Trs out;
    ASSERT_EQ(math::matrix_to_trs(m, &out), math::Decompose::ok);
    bool odd = ((s.x < 0) != (s.y < 0)) != (s.z < 0);
    EXPECT_EQ(out.scale.x < 0, odd) << s.x << " " << s.y << " " << s.z;
    EXPECT_GT(out.scale.y, 0);
    EXPECT_GT(out.scale.z, 0);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(std::abs(out.scale[k]), std::abs(s[k]), 1e-14);
    EXPECT_LT(max_diff(math::trs_to_matrix(out), m), 1e-13);  // the same matrix, whatever the split
    glm::dmat3 r = math::quat_to_matrix(out.rotation);
    EXPECT_NEAR(glm::determinant(r), 1.0, 1e-14);  // a proper rotation
  }
  // Where the mirror already is on x, the split is the original one.
  math::Trs in{{0, 0, 0}, glm::dquat(kHalf, 0, kHalf, 0), {-2, 3, 4}}, out;
  ASSERT_EQ(math::matrix_to_trs(math::trs_to_matrix(in), &out), math::Decompose::ok);
  EXPECT_NEAR(out.scale.x, -2, 1e-15);
  EXPECT_LT(math::rotation_angle(out.rotation, in.rotation), 1e-15);
}

TEST(Trs, DecomposeRefusals) {
  const math::Trs sentinel{{9, 9, 9}, glm::dquat(0, 1, 0, 0), {9, 9, 9}};
  glm::dmat4 base = math::matrix_from_gltf(kHandMatrix);

  glm::dmat4 projective = base;
  projective[2][3] = 0.5;  // element 11: a perspective row
  glm::dmat4 w2 = base;
  w2[3][3] = 2;
  for (const glm::dmat4& m : {projective, w2}) {
    math::Trs out = sentinel;
    EXPECT_EQ(math::matrix_to_trs(m, &out), math::Decompose::not_affine);
    EXPECT_EQ(out.translation, sentinel.translation);  // untouched
  }

  glm::dmat4 flat = base;
  flat[1] = glm::dvec4(0, 0, 0, 0);  // a zero scale axis: rotation unknowable
  glm::dmat4 nan = base;
  nan[3][1] = std::numeric_limits<double>::quiet_NaN();
  glm::dmat4 inf = base;
  inf[0][0] = std::numeric_limits<double>::infinity();
  glm::dmat4 zero(0.0);
  zero[3][3] = 1;
  for (const glm::dmat4& m : {flat, nan, inf, zero}) {
    math::Trs out = sentinel;
    EXPECT_EQ(math::matrix_to_trs(m, &out), math::Decompose::degenerate);
    EXPECT_EQ(out.scale, sentinel.scale);  // untouched
  }

  glm::dmat4 shear = base;
  shear[1] += 0.5 * shear[0];  // column 1 leans towards column 0
  math::Trs out;
  EXPECT_EQ(math::matrix_to_trs(shear, &out), math::Decompose::sheared);
  EXPECT_EQ(out.translation, glm::dvec3(1, 2, 3));
  EXPECT_NEAR(glm::length(out.rotation), 1.0, 1e-15);

  // Float rounding of an exporter's matrix is not shear.
  float rounded[16];
  math::matrix_to_gltf(math::trs_to_matrix({{1, 2, 3}, glm::normalize(glm::dquat(0.3, -0.4, 0.5, 0.7)), {2, 3, 4}}),
                       rounded);
  EXPECT_EQ(math::matrix_to_trs(math::matrix_from_gltf(rounded), &out), math::Decompose::ok);

  EXPECT_STREQ(math::decompose_name(math::Decompose::not_affine), "not affine");
  EXPECT_STREQ(math::decompose_name(math::Decompose::sheared), "sheared");
}

}  // namespace
