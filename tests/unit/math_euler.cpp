// Euler conventions checked against rotations built here from the textbook single-axis matrices
// and from the words "about the world axes" / "about the turned axes", never from math/ itself.
#include <gtest/gtest.h>

#include "math_rng.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "math/euler.h"
#include "math/quat.h"

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

// Builds a glm matrix from rows as printed in a textbook (glm stores columns).
glm::dmat3 rows(double a, double b, double c, double d, double e, double f, double g, double h, double i) {
  return glm::transpose(glm::dmat3(a, b, c, d, e, f, g, h, i));
}

glm::dmat3 Rx(double t) { return rows(1, 0, 0, 0, std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t)); }
glm::dmat3 Ry(double t) { return rows(std::cos(t), 0, std::sin(t), 0, 1, 0, -std::sin(t), 0, std::cos(t)); }
glm::dmat3 Rz(double t) { return rows(std::cos(t), -std::sin(t), 0, std::sin(t), std::cos(t), 0, 0, 0, 1); }
glm::dmat3 R(int axis, double t) { return axis == 0 ? Rx(t) : axis == 1 ? Ry(t) : Rz(t); }

// Rodrigues: rotation by t about unit axis n.
glm::dmat3 rodrigues(glm::dvec3 n, double t) {
  glm::dmat3 k = rows(0, -n.z, n.y, n.z, 0, -n.x, -n.y, n.x, 0);
  return glm::dmat3(1.0) + std::sin(t) * k + (1 - std::cos(t)) * (k * k);
}

// The definitions in words: each turn is about a world axis (extrinsic) or about that axis as
// carried along by the turns so far (intrinsic); turns apply one after the other.
glm::dmat3 from_words(const math::EulerOrder& o, glm::dvec3 angles) {
  glm::dmat3 r(1.0);
  for (int n = 0; n < 3; ++n) {
    glm::dvec3 axis(0.0);
    axis[o.axes[n]] = 1;
    if (o.intrinsic) axis = r * axis;
    r = rodrigues(axis, angles[n]) * r;
  }
  return r;
}

double max_diff(const glm::dmat3& a, const glm::dmat3& b) {
  double d = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
  return d;
}

// Deterministic across standard libraries (std distributions are not).
struct Rng : mtest::SplitMix {
  Rng() : SplitMix(0x9E3779B97F4A7C15ull) {}
};

std::vector<math::EulerOrder> all_orders() {
  std::vector<math::EulerOrder> out;
  const char* names[] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"};
  for (const char* n : names)
    for (bool upper : {false, true}) {
      std::string s = n;
      if (upper)
        for (char& ch : s) ch = char(ch - 'a' + 'A');
      math::EulerOrder o;
      EXPECT_TRUE(math::parse_euler_order(s, &o)) << s;
      out.push_back(o);
    }
  return out;
}

bool proper(const math::EulerOrder& o) { return o.axes[0] == o.axes[2]; }

void expect_in_range(const glm::dvec3& e, const math::EulerOrder& o) {
  std::string name = math::euler_order_name(o);
  EXPECT_GT(e[0], -kPi) << name;
  EXPECT_LE(e[0], kPi) << name;
  EXPECT_GT(e[2], -kPi) << name;
  EXPECT_LE(e[2], kPi) << name;
  if (proper(o)) {
    EXPECT_GE(e[1], 0) << name;
    EXPECT_LE(e[1], kPi) << name;
  } else {
    EXPECT_GE(e[1], -kPi / 2) << name;
    EXPECT_LE(e[1], kPi / 2) << name;
  }
}

TEST(Euler, ParseAndName) {
  const char* good[] = {"xyz", "XYZ", "zyx", "ZYX", "xyx", "ZXZ", "yzy", "YXZ"};
  for (const char* g : good) {
    math::EulerOrder o;
    ASSERT_TRUE(math::parse_euler_order(g, &o)) << g;
    EXPECT_EQ(math::euler_order_name(o), g);
    EXPECT_EQ(o.intrinsic, g[0] < 'a');
  }
  math::EulerOrder yxz;
  ASSERT_TRUE(math::parse_euler_order("YXZ", &yxz));
  EXPECT_EQ(yxz.axes[0], 1);
  EXPECT_EQ(yxz.axes[1], 0);
  EXPECT_EQ(yxz.axes[2], 2);
  EXPECT_TRUE(yxz.intrinsic);

  const char* bad[] = {"", "xy", "xyzx", "xYz", "Xyz", "xxy", "xyy", "XXX", "abc", "xyw", "123"};
  for (const char* b : bad) {
    math::EulerOrder o;
    o.axes[0] = 2;  // untouched on failure
    EXPECT_FALSE(math::parse_euler_order(b, &o)) << b;
    EXPECT_EQ(o.axes[0], 2) << b;
  }
  EXPECT_EQ(all_orders().size(), 24u);
}

TEST(Euler, InvalidOrderGivesNaN) {
  math::EulerOrder o;
  o.axes[1] = 0;  // x x z
  EXPECT_FALSE(math::euler_order_valid(o));
  EXPECT_TRUE(std::isnan(math::matrix_to_euler(glm::dmat3(1.0), o)[0]));
  EXPECT_TRUE(std::isnan(math::euler_to_matrix(glm::dvec3(0.1), o)[0][0]));
  EXPECT_TRUE(std::isnan(math::euler_to_quat(glm::dvec3(0.1), o).w));
}

// scipy.spatial.transform.Rotation.from_euler: 'xyz' extrinsic, 'XYZ' intrinsic. Worked by hand:
//   Rz(90) Rx(90) = [[0,0,1],[1,0,0],[0,1,0]] (x -> y -> z -> x, 120 degrees about (1,1,1)),
//   Rx(90) Rz(90) = [[0,-1,0],[0,0,-1],[1,0,0]].
TEST(Euler, ScipyConventionHandComputed) {
  math::EulerOrder xyz, XYZ, zxz, ZXZ;
  ASSERT_TRUE(math::parse_euler_order("xyz", &xyz));
  ASSERT_TRUE(math::parse_euler_order("XYZ", &XYZ));
  ASSERT_TRUE(math::parse_euler_order("zxz", &zxz));
  ASSERT_TRUE(math::parse_euler_order("ZXZ", &ZXZ));
  glm::dmat3 cyclic = rows(0, 0, 1, 1, 0, 0, 0, 1, 0);
  glm::dmat3 other = rows(0, -1, 0, 0, 0, -1, 1, 0, 0);
  glm::dvec3 a(90 * kDeg, 0, 90 * kDeg);

  EXPECT_LT(max_diff(math::euler_to_matrix(a, xyz), cyclic), 1e-15);
  EXPECT_LT(max_diff(math::euler_to_matrix(a, XYZ), other), 1e-15);
  // The quaternion of the 120-degree turn about (1,1,1)/sqrt(3): (x,y,z,w) = (1/2, 1/2, 1/2, 1/2).
  glm::dquat q = math::euler_to_quat(a, xyz);
  if (q.w < 0) q = -q;
  EXPECT_NEAR(q.x, 0.5, 1e-15);
  EXPECT_NEAR(q.y, 0.5, 1e-15);
  EXPECT_NEAR(q.z, 0.5, 1e-15);
  EXPECT_NEAR(q.w, 0.5, 1e-15);

  glm::dvec3 back = math::matrix_to_euler(cyclic, xyz);
  EXPECT_NEAR(back[0], 90 * kDeg, 1e-15);
  EXPECT_NEAR(back[1], 0, 1e-15);
  EXPECT_NEAR(back[2], 90 * kDeg, 1e-15);
  back = math::matrix_to_euler(other, XYZ);
  EXPECT_NEAR(back[0], 90 * kDeg, 1e-15);
  EXPECT_NEAR(back[1], 0, 1e-15);
  EXPECT_NEAR(back[2], 90 * kDeg, 1e-15);

  // Proper Euler: intrinsic ZXZ (90, 90, 0) = Rz(90) Rx(90) = the cyclic matrix again, and
  // extrinsic zxz reads the same product backwards: Rz(c) Rx(b) Rz(a) with (a, b, c) = (0, 90, 90).
  back = math::matrix_to_euler(cyclic, ZXZ);
  EXPECT_NEAR(back[0], 90 * kDeg, 1e-15);
  EXPECT_NEAR(back[1], 90 * kDeg, 1e-15);
  EXPECT_NEAR(back[2], 0, 1e-15);
  back = math::matrix_to_euler(cyclic, zxz);
  EXPECT_NEAR(back[0], 0, 1e-15);
  EXPECT_NEAR(back[1], 90 * kDeg, 1e-15);
  EXPECT_NEAR(back[2], 90 * kDeg, 1e-15);

  // The seed's swapped formula (extrinsic = Rx Ry Rz) would give the other matrix.
  EXPECT_GT(max_diff(math::euler_to_matrix(a, xyz), other), 0.5);
}

TEST(Euler, AllConventionsRoundTripAgainstTextbookProducts) {
  Rng rng;
  for (const math::EulerOrder& o : all_orders()) {
    std::string name = math::euler_order_name(o);
    for (int i = 0; i < 300; ++i) {
      // Inside the documented ranges and at least 1e-3 away from gimbal lock, so the angles are unique.
      glm::dvec3 a(rng.next(-kPi, kPi), 0, rng.next(-kPi, kPi));
      a[1] = proper(o) ? rng.next(1e-3, kPi - 1e-3) : rng.next(-kPi / 2 + 1e-3, kPi / 2 - 1e-3);
      glm::dmat3 r0 = R(o.axes[0], a[0]), r1 = R(o.axes[1], a[1]), r2 = R(o.axes[2], a[2]);
      glm::dmat3 expected = o.intrinsic ? r0 * r1 * r2 : r2 * r1 * r0;
      ASSERT_LT(max_diff(from_words(o, a), expected), 1e-14) << name;  // the test's own two definitions agree

      glm::dmat3 m = math::euler_to_matrix(a, o);
      ASSERT_LT(max_diff(m, expected), 1e-14) << name;
      glm::dquat q = math::euler_to_quat(a, o);
      ASSERT_LT(max_diff(math::quat_to_matrix(q), expected), 1e-14) << name;
      ASSERT_NEAR(glm::length(q), 1.0, 1e-15) << name;

      glm::dvec3 b = math::matrix_to_euler(expected, o);
      glm::dvec3 c = math::quat_to_euler(q, o);
      for (int k = 0; k < 3; ++k) {
        ASSERT_NEAR(b[k], a[k], 1e-11) << name << " angle " << k;
        ASSERT_NEAR(c[k], a[k], 1e-11) << name << " angle " << k;
      }
    }
  }
}

TEST(Euler, AnyRotationComesBackInRangeAndReproduced) {
  Rng rng;
  for (const math::EulerOrder& o : all_orders()) {
    for (int i = 0; i < 300; ++i) {
      // Angles far outside the ranges, and arbitrary quaternions.
      glm::dvec3 wild(rng.next(-20, 20), rng.next(-20, 20), rng.next(-20, 20));
      glm::dmat3 m = R(o.axes[o.intrinsic ? 0 : 2], wild[o.intrinsic ? 0 : 2]) * R(o.axes[1], wild[1]) *
                     R(o.axes[o.intrinsic ? 2 : 0], wild[o.intrinsic ? 2 : 0]);
      glm::dvec3 e = math::matrix_to_euler(m, o);
      expect_in_range(e, o);
      ASSERT_LT(max_diff(math::euler_to_matrix(e, o), m), 1e-13) << math::euler_order_name(o);

      glm::dquat q = math::normalize_or_identity(
          glm::dquat(rng.next(-1, 1), rng.next(-1, 1), rng.next(-1, 1), rng.next(-1, 1)));
      e = math::quat_to_euler(q, o);
      expect_in_range(e, o);
      ASSERT_LT(math::rotation_angle(math::euler_to_quat(e, o), q), 1e-13) << math::euler_order_name(o);
    }
  }
}

// The middle angle that lines the first and third axes up: +-90 degrees (Tait-Bryan), 0 or 180 (proper).
std::vector<double> lock_angles(const math::EulerOrder& o) {
  if (proper(o)) return {0.0, kPi};
  return {kPi / 2, -kPi / 2};
}

TEST(Euler, ExactlyAtGimbalLockThirdAngleIsZeroAndRotationKept) {
  Rng rng;
  for (const math::EulerOrder& o : all_orders()) {
    std::string name = math::euler_order_name(o);
    for (double lock : lock_angles(o)) {
      for (int i = 0; i < 100; ++i) {
        glm::dvec3 a(rng.next(-kPi, kPi), lock, rng.next(-kPi, kPi));
        glm::dmat3 m = math::euler_to_matrix(a, o);
        glm::dvec3 e = math::matrix_to_euler(m, o);
        EXPECT_EQ(e[2], 0.0) << name;
        EXPECT_NEAR(e[1], lock, 1e-12) << name;
        expect_in_range(e, o);
        EXPECT_LT(max_diff(math::euler_to_matrix(e, o), m), 1e-13) << name;

        e = math::quat_to_euler(math::euler_to_quat(a, o), o);
        EXPECT_EQ(e[2], 0.0) << name;
        EXPECT_LT(max_diff(math::euler_to_matrix(e, o), m), 1e-13) << name;
      }
    }
  }
}

// By hand: Ry(90) takes z to x, so Ry(90) Rz(c) = Rx(c) Ry(90) and intrinsic XYZ (a, 90, c) is
// Rx(a + c) Ry(90): the first angle comes back as a + c. Ry(90) takes x to -z, so
// Rz(c) Ry(90) = Ry(90) Rx(-c) and extrinsic xyz (a, 90, c) is Ry(90) Rx(a - c): first angle a - c.
TEST(Euler, GimbalLockFirstAngleTakesTheRest) {
  math::EulerOrder XYZ, xyz;
  ASSERT_TRUE(math::parse_euler_order("XYZ", &XYZ));
  ASSERT_TRUE(math::parse_euler_order("xyz", &xyz));
  glm::dvec3 e = math::matrix_to_euler(Rx(0.3) * Ry(kPi / 2) * Rz(0.5), XYZ);
  EXPECT_NEAR(e[0], 0.8, 1e-14);
  EXPECT_NEAR(e[1], kPi / 2, 1e-14);
  EXPECT_EQ(e[2], 0.0);
  e = math::matrix_to_euler(Rz(0.5) * Ry(kPi / 2) * Rx(0.3), xyz);
  EXPECT_NEAR(e[0], 0.3 - 0.5, 1e-14);
  EXPECT_NEAR(e[1], kPi / 2, 1e-14);
  EXPECT_EQ(e[2], 0.0);
}

TEST(Euler, NearGimbalLockRotationIsReproduced) {
  Rng rng;
  // Above math::kGimbalLock the split is kept and exact; below it the third angle is snapped to 0,
  // which may move the rotation by at most ~pi times the distance to lock.
  const double offsets[] = {1e-3, 1e-6, 1e-8, 3e-9, 5e-10, 1e-11, 1e-14};
  for (const math::EulerOrder& o : all_orders()) {
    std::string name = math::euler_order_name(o);
    for (double lock : lock_angles(o)) {
      for (double d : offsets) {
        for (double sign : {-1.0, 1.0}) {
          glm::dvec3 a(rng.next(-kPi, kPi), lock + sign * d, rng.next(-kPi, kPi));
          // Through a quaternion, so the small entries carry absolute rounding as real data does.
          glm::dmat3 m = math::quat_to_matrix(math::euler_to_quat(a, o));
          glm::dvec3 e = math::matrix_to_euler(m, o);
          expect_in_range(e, o);
          double tol = d > math::kGimbalLock ? 1e-13 : 4 * d + 1e-13;
          EXPECT_LT(max_diff(math::euler_to_matrix(e, o), m), tol) << name << " offset " << d;
        }
      }
    }
  }
}

// A key exported at exactly 90 degrees of pitch (or 0 / 180 for proper orders) is stored as a
// float quaternion whose lock structure (pairs of equal or zero components) survives rounding, so
// it still reads as locked: third angle 0, no arbitrary split between first and third.
TEST(Euler, FloatRoundedLockIsStillDetected) {
  Rng rng;
  for (const math::EulerOrder& o : all_orders()) {
    for (double lock : lock_angles(o)) {
      for (int i = 0; i < 50; ++i) {
        glm::dvec3 a(rng.next(-kPi, kPi), lock, rng.next(-kPi, kPi));
        float f[4];
        math::dquat_to_gltf(math::euler_to_quat(a, o), f);
        glm::dquat q = math::dquat_from_gltf(f);
        glm::dvec3 e = math::quat_to_euler(q, o);
        EXPECT_EQ(e[2], 0.0) << math::euler_order_name(o) << " " << a[0] << " " << a[2];
        EXPECT_LT(math::rotation_angle(math::euler_to_quat(e, o), q), 1e-13) << math::euler_order_name(o);
      }
    }
  }
}

TEST(Euler, QuaternionIsProductOfAxisAngleQuaternions) {
  // glm::angleAxis is an independent construction of each factor; the product order is the
  // matrix product order (intrinsic left to right, extrinsic right to left).
  Rng rng;
  const glm::dvec3 axis[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const math::EulerOrder& o : all_orders()) {
    glm::dvec3 a(rng.next(-kPi, kPi), rng.next(-kPi, kPi), rng.next(-kPi, kPi));
    glm::dquat q0 = glm::angleAxis(a[0], axis[o.axes[0]]);
    glm::dquat q1 = glm::angleAxis(a[1], axis[o.axes[1]]);
    glm::dquat q2 = glm::angleAxis(a[2], axis[o.axes[2]]);
    glm::dquat expected = o.intrinsic ? q0 * q1 * q2 : q2 * q1 * q0;
    glm::dquat q = math::euler_to_quat(a, o);
    EXPECT_NEAR(q.w, expected.w, 1e-15);
    EXPECT_NEAR(q.x, expected.x, 1e-15);
    EXPECT_NEAR(q.y, expected.y, 1e-15);
    EXPECT_NEAR(q.z, expected.z, 1e-15);
  }
}

TEST(Euler, RangeEdgesAreHalfOpen) {
  // A turn of exactly 180 degrees about the first axis comes back as +pi, never -pi.
  for (const math::EulerOrder& o : all_orders()) {
    glm::dvec3 e = math::matrix_to_euler(R(o.axes[0], kPi), o);
    expect_in_range(e, o);
    e = math::matrix_to_euler(R(o.axes[0], -kPi), o);
    expect_in_range(e, o);
  }
}

}  // namespace
