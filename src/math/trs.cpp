#include "math/trs.h"

#include <algorithm>
#include <cmath>

#include "math/quat.h"

namespace math {

Trs trs_from_gltf(const double* translation, const double* rotation_xyzw, const double* scale) {
  Trs trs;
  if (translation) trs.translation = glm::dvec3(translation[0], translation[1], translation[2]);
  if (rotation_xyzw)
    trs.rotation = glm::dquat(rotation_xyzw[3], rotation_xyzw[0], rotation_xyzw[1], rotation_xyzw[2]);
  if (scale) trs.scale = glm::dvec3(scale[0], scale[1], scale[2]);
  return trs;
}

glm::dmat4 trs_to_matrix(const Trs& trs) {
  glm::dmat3 r = quat_to_matrix(trs.rotation);
  glm::dmat4 m(1.0);
  // Column i of R * S is column i of R times s_i; T adds the fourth column.
  for (int i = 0; i < 3; ++i) m[i] = glm::dvec4(r[i] * trs.scale[i], 0.0);
  m[3] = glm::dvec4(trs.translation, 1.0);
  return m;
}

glm::mat4 trs_to_matrix(const glm::vec3& translation, const glm::quat& rotation, const glm::vec3& scale) {
  Trs trs{glm::dvec3(translation), glm::dquat(rotation), glm::dvec3(scale)};
  return glm::mat4(trs_to_matrix(trs));
}

const char* decompose_name(Decompose d) {
  switch (d) {
    case Decompose::ok: return "ok";
    case Decompose::sheared: return "sheared";
    case Decompose::not_affine: return "not affine";
    case Decompose::degenerate: return "degenerate";
  }
  return "?";
}

Decompose matrix_to_trs(const glm::dmat4& m, Trs* out, double tolerance) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(m[c][r])) return Decompose::degenerate;
  if (std::abs(m[0][3]) > tolerance || std::abs(m[1][3]) > tolerance || std::abs(m[2][3]) > tolerance ||
      std::abs(m[3][3] - 1.0) > tolerance)
    return Decompose::not_affine;

  glm::dvec3 col[3] = {glm::dvec3(m[0]), glm::dvec3(m[1]), glm::dvec3(m[2])};
  glm::dvec3 s(glm::length(col[0]), glm::length(col[1]), glm::length(col[2]));
  double largest = std::max(s.x, std::max(s.y, s.z));
  // Relative to the largest axis: a flattened (1, 1, 1e-6) node is fine, an axis lost to rounding is not.
  if (!(std::min(s.x, std::min(s.y, s.z)) > 1e-12 * largest)) return Decompose::degenerate;
  for (int i = 0; i < 3; ++i) col[i] /= s[i];
  // A mirror cannot live in R: put it in the x scale, the documented choice (three.js does the same).
  if (glm::dot(glm::cross(col[0], col[1]), col[2]) < 0) {
    s.x = -s.x;
    col[0] = -col[0];
  }
  bool sheared = std::abs(glm::dot(col[0], col[1])) > tolerance || std::abs(glm::dot(col[0], col[2])) > tolerance ||
                 std::abs(glm::dot(col[1], col[2])) > tolerance;
  out->translation = glm::dvec3(m[3]);
  out->rotation = matrix_to_quat(glm::dmat3(col[0], col[1], col[2]));
  out->scale = s;
  return sheared ? Decompose::sheared : Decompose::ok;
}

glm::dmat4 matrix_from_gltf(const float* m16) {
  glm::dmat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = m16[4 * c + r];
  return m;
}

glm::dmat4 matrix_from_gltf(const double* m16) {
  glm::dmat4 m;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m[c][r] = m16[4 * c + r];
  return m;
}

void matrix_to_gltf(const glm::dmat4& m, float* m16) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m16[4 * c + r] = float(m[c][r]);
}

void matrix_to_gltf(const glm::dmat4& m, double* m16) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m16[4 * c + r] = m[c][r];
}

}  // namespace math
