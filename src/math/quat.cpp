#include "math/quat.h"

#include <algorithm>
#include <cmath>

namespace math {

namespace {

template <typename T>
glm::qua<T, glm::defaultp> normalized(const glm::qua<T, glm::defaultp>& q) {
  using Q = glm::qua<T, glm::defaultp>;
  // std::max would drop a NaN, so test every component.
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w))
    return Q(T(1), T(0), T(0), T(0));
  T big = std::max(std::max(std::abs(q.x), std::abs(q.y)), std::max(std::abs(q.z), std::abs(q.w)));
  if (big == T(0)) return Q(T(1), T(0), T(0), T(0));
  // Dividing by the largest component first keeps the squares away from underflow and overflow.
  Q s(q.w / big, q.x / big, q.y / big, q.z / big);
  T len = std::sqrt(s.w * s.w + s.x * s.x + s.y * s.y + s.z * s.z);
  return Q(s.w / len, s.x / len, s.y / len, s.z / len);
}

template <typename T>
glm::vec<3, T, glm::defaultp> rotated(const glm::qua<T, glm::defaultp>& q, const glm::vec<3, T, glm::defaultp>& v) {
  // q v q* expanded: v + w t + u x t with u = (x, y, z), t = 2 u x v.
  glm::vec<3, T, glm::defaultp> u(q.x, q.y, q.z);
  glm::vec<3, T, glm::defaultp> t = T(2) * glm::cross(u, v);
  return v + q.w * t + glm::cross(u, t);
}

}  // namespace

glm::quat normalize_or_identity(const glm::quat& q) { return normalized(q); }
glm::dquat normalize_or_identity(const glm::dquat& q) { return normalized(q); }

glm::dmat3 quat_to_matrix(const glm::dquat& q) {
  double n = q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z;
  if (!(n > 0)) return glm::dmat3(1.0);
  double s = 2.0 / n;  // 2 / |q|^2 makes the formula exact for non-unit q
  double x = q.x, y = q.y, z = q.z, w = q.w;
  // Shoemake 1985, "Animating rotation with quaternion curves"; glm is column-major: m[col][row].
  glm::dmat3 m;
  m[0][0] = 1 - s * (y * y + z * z); m[1][0] = s * (x * y - w * z);     m[2][0] = s * (x * z + w * y);
  m[0][1] = s * (x * y + w * z);     m[1][1] = 1 - s * (x * x + z * z); m[2][1] = s * (y * z - w * x);
  m[0][2] = s * (x * z - w * y);     m[1][2] = s * (y * z + w * x);     m[2][2] = 1 - s * (x * x + y * y);
  return m;
}

glm::dquat matrix_to_quat(const glm::dmat3& m) {
  // r(i, j) is row i, column j.
  auto r = [&m](int i, int j) { return m[j][i]; };
  double trace = r(0, 0) + r(1, 1) + r(2, 2);
  double x, y, z, w;
  // Shepperd 1978, "Quaternion from rotation matrix": 4w^2 = 1 + trace, 4x^2 = 1 + 2 r00 - trace, ...
  // pick the largest so the division below is by at least 1/2.
  if (trace >= r(0, 0) && trace >= r(1, 1) && trace >= r(2, 2)) {
    double f = 2 * std::sqrt(1 + trace);  // 4w
    w = f / 4; x = (r(2, 1) - r(1, 2)) / f; y = (r(0, 2) - r(2, 0)) / f; z = (r(1, 0) - r(0, 1)) / f;
  } else if (r(0, 0) >= r(1, 1) && r(0, 0) >= r(2, 2)) {
    double f = 2 * std::sqrt(1 + r(0, 0) - r(1, 1) - r(2, 2));  // 4x
    x = f / 4; w = (r(2, 1) - r(1, 2)) / f; y = (r(0, 1) + r(1, 0)) / f; z = (r(0, 2) + r(2, 0)) / f;
  } else if (r(1, 1) >= r(2, 2)) {
    double f = 2 * std::sqrt(1 - r(0, 0) + r(1, 1) - r(2, 2));  // 4y
    y = f / 4; w = (r(0, 2) - r(2, 0)) / f; x = (r(0, 1) + r(1, 0)) / f; z = (r(1, 2) + r(2, 1)) / f;
  } else {
    double f = 2 * std::sqrt(1 - r(0, 0) - r(1, 1) + r(2, 2));  // 4z
    z = f / 4; w = (r(1, 0) - r(0, 1)) / f; x = (r(0, 2) + r(2, 0)) / f; y = (r(1, 2) + r(2, 1)) / f;
  }
  glm::dquat q = normalized(glm::dquat(w, x, y, z));
  // One sign for one rotation, so equal matrices give equal bytes.
  if (q.w < 0) q = glm::dquat(-q.w, -q.x, -q.y, -q.z);
  return q;
}

double rotation_angle(const glm::dquat& a, const glm::dquat& b) {
  glm::dquat d = glm::conjugate(a) * b;
  // 2 acos(|w| / |d|) loses half the digits near 0; the atan2 form does not.
  double v = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
  return 2 * std::atan2(v, std::abs(d.w));
}

double rotation_angle_degrees(const glm::dquat& a, const glm::dquat& b) {
  return rotation_angle(a, b) * (180.0 / 3.14159265358979323846);
}

glm::vec3 rotate(const glm::quat& q, const glm::vec3& v) { return rotated(q, v); }
glm::dvec3 rotate(const glm::dquat& q, const glm::dvec3& v) { return rotated(q, v); }

}  // namespace math
