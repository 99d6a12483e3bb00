#pragma once
// The one place where glTF's quaternion layout (x, y, z, w) meets glm::quat, whose constructor
// takes (w, x, y, z). Everything else calls these.
// Rotations act on column vectors: v' = q v q* = R v (docs/conventions.md).
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace math {

inline glm::quat quat_from_gltf(const float* xyzw) { return glm::quat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]); }
inline void quat_to_gltf(const glm::quat& q, float* xyzw) {
  xyzw[0] = q.x; xyzw[1] = q.y; xyzw[2] = q.z; xyzw[3] = q.w;
}
inline glm::dquat dquat_from_gltf(const float* xyzw) { return glm::dquat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]); }
inline void dquat_to_gltf(const glm::dquat& q, float* xyzw) {
  xyzw[0] = float(q.x); xyzw[1] = float(q.y); xyzw[2] = float(q.z); xyzw[3] = float(q.w);
}

// Unit quaternion in the direction of q. Zero, infinite or NaN input gives the identity (0, 0, 0, 1),
// so a broken key never poisons a whole curve; any other finite input, however tiny or huge, keeps
// its direction (it is scaled by its largest component before squaring).
glm::quat normalize_or_identity(const glm::quat& q);
glm::dquat normalize_or_identity(const glm::dquat& q);

// Rotation matrix of q (column vectors). q need not be unit: the matrix is that of q / |q|; the
// zero quaternion gives the identity.
glm::dmat3 quat_to_matrix(const glm::dquat& q);

// Quaternion of a rotation matrix by Shepperd's method (always divides by the largest of 4w^2, 4x^2,
// 4y^2, 4z^2, so 180-degree turns are as exact as small ones). Returned unit, with w >= 0; when w
// comes out exactly 0 the largest of x, y, z is positive. A slightly non-orthonormal m gives the
// nearby rotation; a non-finite m gives the identity.
glm::dquat matrix_to_quat(const glm::dmat3& m);

// Angle of the rotation that takes a to b, in [0, pi] radians / [0, 180] degrees: 2 acos(|a . b|)
// for unit inputs, computed as 2 atan2(|v|, |w|) of conj(a) * b so it stays exact near 0 and 180.
// q and -q are the same rotation (angle 0). Inputs need not be unit; NaN propagates.
double rotation_angle(const glm::dquat& a, const glm::dquat& b);
double rotation_angle_degrees(const glm::dquat& a, const glm::dquat& b);

// v' = q v q* for unit q.
glm::vec3 rotate(const glm::quat& q, const glm::vec3& v);
glm::dvec3 rotate(const glm::dquat& q, const glm::dvec3& v);

}  // namespace math
