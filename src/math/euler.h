#pragma once
// Euler angles in all 12 axis orders, extrinsic and intrinsic, on column vectors.
// Conventions (see docs/conventions.md and ../shared/docs/seed-notes.md):
//   extrinsic "xyz" (world x by a, then world y by b, then world z by c): R = Rz(c) * Ry(b) * Rx(a)
//   intrinsic "XYZ" (local x by a, then local y' by b, then local z'' by c): R = Rx(a) * Ry(b) * Rz(c)
// angles[i] is always the angle about axes[i], in radians.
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

glm::dmat3 euler_to_matrix(const glm::dvec3& angles, const EulerOrder& order);
glm::dquat euler_to_quat(const glm::dvec3& angles, const EulerOrder& order);
// At gimbal lock the third angle is set to 0 and the first takes the whole remaining rotation
// (documented in docs/conventions.md); the result always reproduces the rotation.
glm::dvec3 matrix_to_euler(const glm::dmat3& m, const EulerOrder& order);
glm::dvec3 quat_to_euler(const glm::dquat& q, const EulerOrder& order);

}  // namespace math
