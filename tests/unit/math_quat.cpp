// Quaternions against the textbook axis matrices, Rodrigues' formula and hand-worked turns.
#include <gtest/gtest.h>

#include "math_rng.h"

#include <cmath>
#include <cstdint>
#include <limits>

#include "math/quat.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

glm::dmat3 rows(double a, double b, double c, double d, double e, double f, double g, double h, double i) {
  return glm::transpose(glm::dmat3(a, b, c, d, e, f, g, h, i));
}

// Rodrigues: rotation by t about unit axis n.
glm::dmat3 rodrigues(glm::dvec3 n, double t) {
  glm::dmat3 k = rows(0, -n.z, n.y, n.z, 0, -n.x, -n.y, n.x, 0);
  return glm::dmat3(1.0) + std::sin(t) * k + (1 - std::cos(t)) * (k * k);
}

// q = (cos t/2, sin t/2 n), written out here rather than taken from glm.
glm::dquat axis_angle(glm::dvec3 n, double t) {
  n = glm::normalize(n);
  double s = std::sin(t / 2);
  return glm::dquat(std::cos(t / 2), s * n.x, s * n.y, s * n.z);
}

double max_diff(const glm::dmat3& a, const glm::dmat3& b) {
  double d = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) d = std::max(d, std::abs(a[c][r] - b[c][r]));
  return d;
}

// Same rotation: q and -q both count.
double quat_diff(const glm::dquat& a, const glm::dquat& b) {
  double plus = 0, minus = 0;
  for (int i = 0; i < 4; ++i) {
    plus = std::max(plus, std::abs(a[i] - b[i]));
    minus = std::max(minus, std::abs(a[i] + b[i]));
  }
  return std::min(plus, minus);
}

struct Rng : mtest::SplitMix {
  Rng() : SplitMix(0x2545F4914F6CDD1Dull) {}
  glm::dvec3 axis() {
    glm::dvec3 v;
    do v = glm::dvec3(next(-1, 1), next(-1, 1), next(-1, 1));
    while (glm::length(v) < 0.1 || glm::length(v) > 1);
    return glm::normalize(v);
  }
};

TEST(Quat, GltfLayoutIsXyzw) {
  const float xyzw[4] = {0.1f, 0.2f, 0.3f, 0.9f};
  glm::quat q = math::quat_from_gltf(xyzw);
  EXPECT_EQ(q.x, 0.1f);
  EXPECT_EQ(q.y, 0.2f);
  EXPECT_EQ(q.z, 0.3f);
  EXPECT_EQ(q.w, 0.9f);
  glm::dquat d = math::dquat_from_gltf(xyzw);
  EXPECT_EQ(d.w, double(0.9f));
  EXPECT_EQ(d.x, double(0.1f));
  float back[4] = {}, dback[4] = {};
  math::quat_to_gltf(q, back);
  math::dquat_to_gltf(d, dback);
  for (int i = 0; i < 4; ++i) {
    EXPECT_EQ(back[i], xyzw[i]);
    EXPECT_EQ(dback[i], xyzw[i]);
  }
}

TEST(Quat, MatrixOfAxisTurnsIsTextbook) {
  for (double t : {0.0, 0.3, kPi / 2, 2.0, kPi, -1.1}) {
    double c = std::cos(t), s = std::sin(t);
    EXPECT_LT(max_diff(math::quat_to_matrix(axis_angle({1, 0, 0}, t)), rows(1, 0, 0, 0, c, -s, 0, s, c)), 1e-15);
    EXPECT_LT(max_diff(math::quat_to_matrix(axis_angle({0, 1, 0}, t)), rows(c, 0, s, 0, 1, 0, -s, 0, c)), 1e-15);
    EXPECT_LT(max_diff(math::quat_to_matrix(axis_angle({0, 0, 1}, t)), rows(c, -s, 0, s, c, 0, 0, 0, 1)), 1e-15);
  }
  Rng rng;
  for (int i = 0; i < 200; ++i) {
    glm::dvec3 n = rng.axis();
    double t = rng.next(-kPi, kPi);
    EXPECT_LT(max_diff(math::quat_to_matrix(axis_angle(n, t)), rodrigues(n, t)), 1e-14);
  }
}

TEST(Quat, MatrixOfNonUnitQuaternionIsThatOfItsDirection) {
  glm::dquat q = axis_angle({1, 2, 3}, 0.7);
  EXPECT_LT(max_diff(math::quat_to_matrix(q * 3.0), math::quat_to_matrix(q)), 1e-15);
  EXPECT_LT(max_diff(math::quat_to_matrix(q * 1e-5), math::quat_to_matrix(q)), 1e-15);
  EXPECT_LT(max_diff(math::quat_to_matrix(-q), math::quat_to_matrix(q)), 1e-15);
  EXPECT_EQ(math::quat_to_matrix(glm::dquat(0, 0, 0, 0)), glm::dmat3(1.0));
}

TEST(Quat, HandWorkedMatrixToQuat) {
  // 90 degrees about z: x -> y, y -> -x. q = (0, 0, sin 45, cos 45).
  glm::dquat q = math::matrix_to_quat(rows(0, -1, 0, 1, 0, 0, 0, 0, 1));
  EXPECT_NEAR(q.x, 0, 1e-16);
  EXPECT_NEAR(q.y, 0, 1e-16);
  EXPECT_NEAR(q.z, std::sqrt(0.5), 2.3e-16);
  EXPECT_NEAR(q.w, std::sqrt(0.5), 2.3e-16);
  // 180 degrees about x, y, z: diag(1,-1,-1) etc. w is 0 and the axis component is +1.
  q = math::matrix_to_quat(rows(1, 0, 0, 0, -1, 0, 0, 0, -1));
  EXPECT_EQ(q, glm::dquat(0, 1, 0, 0));
  q = math::matrix_to_quat(rows(-1, 0, 0, 0, 1, 0, 0, 0, -1));
  EXPECT_EQ(q, glm::dquat(0, 0, 1, 0));
  q = math::matrix_to_quat(rows(-1, 0, 0, 0, -1, 0, 0, 0, 1));
  EXPECT_EQ(q, glm::dquat(0, 0, 0, 1));
  // The cyclic permutation x -> y -> z -> x: 120 degrees about (1,1,1), q = (1/2, 1/2, 1/2, 1/2).
  q = math::matrix_to_quat(rows(0, 0, 1, 1, 0, 0, 0, 1, 0));
  EXPECT_LT(quat_diff(q, glm::dquat(0.5, 0.5, 0.5, 0.5)), 1e-16);
  EXPECT_EQ(math::matrix_to_quat(glm::dmat3(1.0)), glm::dquat(1, 0, 0, 0));
}

TEST(Quat, MatrixRoundTripEverywhereIncludingHalfTurns) {
  Rng rng;
  std::vector<glm::dquat> cases;
  for (int i = 0; i < 500; ++i) cases.push_back(axis_angle(rng.axis(), rng.next(-kPi, kPi)));
  // w near 0 and exactly 0 (turns of nearly or exactly 180 degrees) about axes that make each of
  // x, y, z the largest component, and about diagonals where two tie.
  const glm::dvec3 axes[] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, -1, 1}, {1, 1, 1}, {-1, 2, -3}, {3, -2, 1}};
  for (glm::dvec3 n : axes)
    for (double off : {0.0, 1e-15, 1e-12, 1e-9, 1e-6, -1e-9})
      cases.push_back(axis_angle(n, kPi + off));
  for (const glm::dquat& q : cases) {
    glm::dmat3 m = math::quat_to_matrix(q);
    glm::dquat back = math::matrix_to_quat(m);
    EXPECT_LT(quat_diff(back, q), 1e-15) << q.w << " " << q.x << " " << q.y << " " << q.z;
    EXPECT_NEAR(glm::length(back), 1.0, 1e-15);
    EXPECT_GE(back.w, 0.0);
    EXPECT_LT(max_diff(math::quat_to_matrix(back), m), 1e-15);
  }
}

TEST(Quat, MatrixToQuatSignIsCanonical) {
  // q and -q give one matrix and so one answer, with w >= 0; at w == 0 the largest part is positive.
  glm::dquat q = axis_angle({-1, 2, -3}, 2.5);
  EXPECT_EQ(math::matrix_to_quat(math::quat_to_matrix(q)), math::matrix_to_quat(math::quat_to_matrix(-q)));
  // Half turn about (0.6, 0, -0.8): R = 2 n n^T - I, symmetric, so w is exactly 0; z is the
  // largest part, so the answer is (x, y, z) = (-0.6, 0, 0.8), not (0.6, 0, -0.8).
  glm::dquat half = math::matrix_to_quat(rows(-0.28, 0, -0.96, 0, -1, 0, -0.96, 0, 0.28));
  EXPECT_EQ(half.w, 0.0);
  EXPECT_NEAR(half.x, -0.6, 1e-15);
  EXPECT_NEAR(half.y, 0.0, 1e-15);
  EXPECT_NEAR(half.z, 0.8, 1e-15);
}

TEST(Quat, NormalizeHasADefinedAnswerForEveryInput) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const glm::dquat identity(1, 0, 0, 0);
  EXPECT_EQ(math::normalize_or_identity(glm::dquat(0, 0, 0, 0)), identity);
  EXPECT_EQ(math::normalize_or_identity(glm::dquat(-0.0, 0, -0.0, 0)), identity);
  EXPECT_EQ(math::normalize_or_identity(glm::dquat(nan, 0, 0, 0)), identity);
  EXPECT_EQ(math::normalize_or_identity(glm::dquat(0.5, 0.5, nan, 0.5)), identity);
  EXPECT_EQ(math::normalize_or_identity(glm::dquat(inf, 0, 0, 0)), identity);
  EXPECT_EQ(math::normalize_or_identity(glm::dquat(0, -inf, 0, 0)), identity);
  EXPECT_EQ(math::normalize_or_identity(glm::quat(0, 0, 0, 0)), glm::quat(1, 0, 0, 0));
  EXPECT_EQ(math::normalize_or_identity(glm::quat(std::nanf(""), 1, 0, 0)), glm::quat(1, 0, 0, 0));

  // Tiny and huge finite inputs keep their direction (squares would under- or overflow).
  for (double scale : {1e-300, 1e-170, 1.0, 1e170, 1e300}) {
    glm::dquat q = math::normalize_or_identity(glm::dquat(0, 3 * scale, 0, 4 * scale));
    EXPECT_NEAR(q.x, 0.6, 1e-15) << scale;
    EXPECT_NEAR(q.z, 0.8, 1e-15) << scale;
  }
  for (float scale : {1e-30f, 1.0f, 1e30f}) {
    glm::quat q = math::normalize_or_identity(glm::quat(0, 3 * scale, 0, 4 * scale));
    EXPECT_NEAR(q.x, 0.6f, 1e-7f) << scale;
    EXPECT_NEAR(q.z, 0.8f, 1e-7f) << scale;
  }
  Rng rng;
  for (int i = 0; i < 100; ++i) {
    glm::dquat q(rng.next(-2, 2), rng.next(-2, 2), rng.next(-2, 2), rng.next(-2, 2));
    glm::dquat n = math::normalize_or_identity(q);
    EXPECT_NEAR(glm::length(n), 1.0, 1e-15);
    EXPECT_NEAR(glm::dot(n, q), glm::length(q), 1e-14);  // same direction
  }
}

TEST(Quat, AngleBetweenRotations) {
  const glm::dquat id(1, 0, 0, 0);
  EXPECT_NEAR(math::rotation_angle_degrees(id, axis_angle({1, 0, 0}, kPi / 2)), 90.0, 1e-13);
  EXPECT_NEAR(math::rotation_angle_degrees(id, axis_angle({0, 1, 1}, kPi)), 180.0, 1e-13);
  EXPECT_NEAR(math::rotation_angle_degrees(axis_angle({0, 0, 1}, 0.25), axis_angle({0, 0, 1}, -0.5)), 0.75 * 180 / kPi,
              1e-13);

  Rng rng;
  for (int i = 0; i < 200; ++i) {
    glm::dquat a = axis_angle(rng.axis(), rng.next(-kPi, kPi));
    glm::dquat b = axis_angle(rng.axis(), rng.next(-kPi, kPi));
    // q and -q are the same rotation.
    EXPECT_EQ(math::rotation_angle(a, -a), 0.0);
    EXPECT_EQ(math::rotation_angle(-a, a), 0.0);
    EXPECT_LT(math::rotation_angle(a, a), 1e-15);
    EXPECT_NEAR(math::rotation_angle(a, b), math::rotation_angle(b, a), 1e-15);
    EXPECT_NEAR(math::rotation_angle(a, b), math::rotation_angle(a, -b), 1e-15);
    EXPECT_NEAR(math::rotation_angle(2.0 * a, 0.5 * b), math::rotation_angle(a, b), 1e-14);  // non-unit inputs
    // Independent: the angle of Ra^T Rb from its trace, cos t = (tr - 1) / 2.
    glm::dmat3 rel = glm::transpose(math::quat_to_matrix(a)) * math::quat_to_matrix(b);
    double tr = rel[0][0] + rel[1][1] + rel[2][2];
    double t = std::acos(std::clamp((tr - 1) / 2, -1.0, 1.0));
    if (t > 0.01 && t < kPi - 0.01) {
      EXPECT_NEAR(math::rotation_angle(a, b), t, 1e-12);
    }
  }
}

TEST(Quat, AngleIsAccurateForTinyDifferences) {
  // 2 acos(|dot|) cannot see below ~2e-8 rad in double; the diff report must.
  for (double t : {1e-6, 1e-9, 1e-12, 1e-15}) {
    glm::dquat a = axis_angle({1, 2, 3}, 0.4);
    glm::dquat b = a * axis_angle({-3, 1, 0}, t);
    EXPECT_NEAR(math::rotation_angle(a, b), t, t * 1e-6 + 1e-16) << t;
  }
  // And near 180 degrees.
  glm::dquat a = axis_angle({0, 1, 0}, 0.2);
  EXPECT_NEAR(math::rotation_angle(a, a * axis_angle({1, 0, 0}, kPi - 1e-9)), kPi - 1e-9, 1e-14);
}

TEST(Quat, RotateVector) {
  // The 120-degree turn about (1,1,1) cycles the axes: x -> y -> z -> x.
  glm::dquat c(0.5, 0.5, 0.5, 0.5);
  glm::dvec3 x = math::rotate(c, glm::dvec3(1, 0, 0)), y = math::rotate(c, glm::dvec3(0, 1, 0));
  EXPECT_NEAR(glm::distance(x, glm::dvec3(0, 1, 0)), 0, 1e-15);
  EXPECT_NEAR(glm::distance(y, glm::dvec3(0, 0, 1)), 0, 1e-15);
  glm::vec3 zf = math::rotate(glm::quat(c), glm::vec3(0, 0, 1));
  EXPECT_NEAR(glm::distance(zf, glm::vec3(1, 0, 0)), 0, 1e-7f);
  Rng rng;
  for (int i = 0; i < 200; ++i) {
    glm::dvec3 n = rng.axis();
    double t = rng.next(-kPi, kPi);
    glm::dvec3 v(rng.next(-5, 5), rng.next(-5, 5), rng.next(-5, 5));
    EXPECT_LT(glm::distance(math::rotate(axis_angle(n, t), v), rodrigues(n, t) * v), 1e-13);
  }
}

}  // namespace
