#pragma once
// Node transforms: glTF translation / rotation / scale and 4x4 matrices, on column vectors.
//   M = T * R * S, stored column-major as glTF node.matrix: translation in elements 12, 13, 14
//   (glm: m[3].xyz), the last row (elements 3, 7, 11, 15) is 0 0 0 1.
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace math {

struct Trs {
  glm::dvec3 translation{0.0};
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // glm order (w, x, y, z): the identity
  glm::dvec3 scale{1.0};
};

// glTF node fields as tinygltf holds them (doubles); a null pointer means the glTF default.
// rotation_xyzw is glTF's (x, y, z, w).
Trs trs_from_gltf(const double* translation, const double* rotation_xyzw, const double* scale);

// M = T * R * S. The rotation is normalized first (quat_to_matrix of q / |q|).
glm::dmat4 trs_to_matrix(const Trs& trs);
// Same, for render's float poses; computed in double so both give the same bits after rounding.
glm::mat4 trs_to_matrix(const glm::vec3& translation, const glm::quat& rotation, const glm::vec3& scale);

enum class Decompose {
  ok,          // out reproduces m
  sheared,     // columns not orthogonal within tolerance: out is the nearby TRS, not m
  not_affine,  // last row is not 0 0 0 1 within tolerance; out untouched
  degenerate,  // non-finite element, or a zero (or nearly zero) scale axis; out untouched
};
const char* decompose_name(Decompose d);  // "ok", "sheared", "not affine", "degenerate"

// m = T * R * S. scale = column lengths; when det(m) < 0 the x scale is made negative (and the
// rotation built from the flipped column), so any mirror comes out as scale.x < 0 with a proper
// rotation. tolerance: allowed |cos| between columns and allowed error of the last row.
Decompose matrix_to_trs(const glm::dmat4& m, Trs* out, double tolerance = 1e-5);

// glTF node.matrix: 16 numbers, column-major, as floats (accessors) or doubles (tinygltf's JSON).
glm::dmat4 matrix_from_gltf(const float* m16);
glm::dmat4 matrix_from_gltf(const double* m16);
void matrix_to_gltf(const glm::dmat4& m, float* m16);
void matrix_to_gltf(const glm::dmat4& m, double* m16);

}  // namespace math
