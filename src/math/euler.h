#pragma once
// Euler angles in all 12 axis orders, extrinsic and intrinsic, on column vectors.
// Conventions (see docs/conventions.md and ../shared/docs/seed-notes.md):
//   extrinsic "xyz" (world x by a, then world y by b, then world z by c): R = Rz(c) * Ry(b) * Rx(a)
//   intrinsic "XYZ" (local x by a, then local y' by b, then local z'' by c): R = Rx(a) * Ry(b) * Rz(c)
// angles[i] is always the angle about axes[i], in radians.
// Ranges of matrix_to_euler / quat_to_euler: angles[0] and angles[2] in (-pi, pi]; angles[1] in
// [-pi/2, pi/2] for Tait-Bryan orders (three different axes), [0, pi] for proper Euler orders (xyx ...).
#include <string>
#include <string_view>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace math {

struct EulerOrder {
  int axes[3] = {0, 1, 2};  // 0 = x, 1 = y, 2 = z; axes[0] != axes[1] != axes[2]
  bool intrinsic = false;
};

// "xyz" (lower case) is extrinsic, "XYZ" (upper case) intrinsic, as in scipy's from_euler.
bool parse_euler_order(std::string_view text, EulerOrder* out);
std::string euler_order_name(const EulerOrder& order);
// Axes in 0..2 and no axis twice in a row; for other orders the functions below return NaNs.
bool euler_order_valid(const EulerOrder& order);
inline bool euler_order_proper(const EulerOrder& order) { return order.axes[0] == order.axes[2]; }

// Gimbal lock: the middle angle's cosine (Tait-Bryan) or sine (proper) is below this, so the first
// and third axes coincide. Snapping there moves the rotation by at most ~pi * kGimbalLock radians.
constexpr double kGimbalLock = 1e-9;

glm::dmat3 euler_to_matrix(const glm::dvec3& angles, const EulerOrder& order);
// The plain product of the three axis quaternions (no sign canonicalization), so it is continuous
// in the angles: Euler curves sampled through it never flip sign.
glm::dquat euler_to_quat(const glm::dvec3& angles, const EulerOrder& order);
// At gimbal lock the third angle is set to 0 and the first takes the whole remaining rotation
// (documented in docs/conventions.md); the result always reproduces the rotation.
// m must be a rotation (orthonormal, det +1).
glm::dvec3 matrix_to_euler(const glm::dmat3& m, const EulerOrder& order);
glm::dvec3 quat_to_euler(const glm::dquat& q, const EulerOrder& order);

}  // namespace math
