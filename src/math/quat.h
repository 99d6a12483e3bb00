#pragma once
// The one place where glTF's quaternion layout (x, y, z, w) meets glm::quat, whose constructor
// takes (w, x, y, z). Everything else calls these.
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace math {

inline glm::quat quat_from_gltf(const float* xyzw) { return glm::quat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]); }
inline void quat_to_gltf(const glm::quat& q, float* xyzw) {
  xyzw[0] = q.x; xyzw[1] = q.y; xyzw[2] = q.z; xyzw[3] = q.w;
}
inline glm::dquat dquat_from_gltf(const float* xyzw) { return glm::dquat(xyzw[3], xyzw[0], xyzw[1], xyzw[2]); }

}  // namespace math
