// The quaternion sphere: slerp segments and the seed's cubic Bezier (DoubleArc, BisectArc,
// spherical de Casteljau).
#include <algorithm>
#include <cmath>

#include "interp/build.h"

namespace interp {

// Angle between unit vectors a and b, accurate near 0 and pi (unlike acos of the dot product).
static double arc_angle(const glm::dvec4& a, const glm::dvec4& b) {
  return 2 * std::atan2(glm::length(a - b), glm::length(a + b));
}

glm::dvec4 slerp_arc(const glm::dvec4& a, const glm::dvec4& b, double u) {
  // seed: slerp(Q1, Q2, u) = sin((1-u) W) / sin W Q1 + sin(u W) / sin W Q2, written as the turn
  // cos(u W) a + sin(u W) p in the plane of a and b, p the unit vector of b orthogonal to a.
  // One acos and one sincos; acos's poor conditioning near 0 and pi moves the result by at
  // most u * 1e-8 (the turn depends on W only through u W).
  const double d = glm::dot(a, b);
  const glm::dvec4 r = b - d * a;
  const double len = glm::length(r);
  if (len < 1e-12) return glm::normalize(a + u * (b - a));  // equal or opposite: no plane
  const double omega = std::acos(std::clamp(d, -1.0, 1.0));
  return std::cos(u * omega) * a + std::sin(u * omega) / len * r;
}

// seed-notes.md: DoubleArc(p, q) = 2 (p . q) q - p = q p^-1 q.
glm::dvec4 double_arc(const glm::dvec4& p, const glm::dvec4& q) { return 2 * glm::dot(p, q) * q - p; }

void slerp_coefs(const Sequence& s, std::vector<double>* coefs) {
  const int n = s.count;
  coefs->assign(size_t(n - 1) * kSlerpStride, 0.0);
  for (int j = 0; j + 1 < n; ++j) {
    const glm::dvec4 q0 = s.quat(j + 1), q1 = s.quat(j + 2);
    // slerp as a rotation in the plane of q0 and q1: cos(s W) q0 + sin(s W) q_perp, where q_perp
    // is the unit vector of that plane orthogonal to q0 (Gram-Schmidt, fine for tiny W too).
    const double omega = arc_angle(q0, q1);
    const glm::dvec4 r = q1 - glm::dot(q0, q1) * q0;
    const double len = glm::length(r);
    const glm::dvec4 perp = len > 0 ? r / len : glm::dvec4(0.0);
    double* a = coefs->data() + size_t(j) * kSlerpStride;
    for (int c = 0; c < 4; ++c) {
      a[c] = q0[c];
      a[4 + c] = perp[c];
    }
    a[8] = len > 0 ? omega : 0.0;
  }
}

void bezier_sphere_controls(const Sequence& s, double handle, std::vector<glm::dvec4>* a,
                            std::vector<glm::dvec4>* b) {
  const int n = s.count;
  a->resize(n);
  b->resize(n);
  for (int k = 0; k < n; ++k) {
    const int i = k + 1;
    const glm::dvec4 prev = s.quat(i - 1), q = s.quat(i), next = s.quat(i + 1);
    // seed: L_j = DoubleArc(Q_{j-1}, Q_j), A_j = BisectArc(L_j, Q_{j+1}) = (L_j + Q_{j+1}) / |..|
    const glm::dvec4 sum = double_arc(prev, q) + next;
    const double len = glm::length(sum);
    const glm::dvec4 seed_a = len > 1e-12 ? sum / len : q;  // prev and next both 90 deg off q
    const glm::dvec4 ak = handle == 1.0 ? seed_a : slerp_arc(q, seed_a, handle);
    (*a)[k] = ak;
    (*b)[k] = double_arc(ak, q);  // seed: B_j = DoubleArc(A_j, Q_j), A_j mirrored through Q_j
  }
  if (s.zero_first) (*a)[0] = (*b)[0] = s.quat(1);
  if (s.zero_last) (*a)[n - 1] = (*b)[n - 1] = s.quat(n);
}

glm::dvec4 spherical_bezier(const glm::dvec4& q0, const glm::dvec4& a, const glm::dvec4& b,
                            const glm::dvec4& q1, double u) {
  // seed: de Casteljau on the sphere, three levels of slerp.
  const glm::dvec4 p1 = slerp_arc(q0, a, u), p2 = slerp_arc(a, b, u), p3 = slerp_arc(b, q1, u);
  const glm::dvec4 p4 = slerp_arc(p1, p2, u), p5 = slerp_arc(p2, p3, u);
  return slerp_arc(p4, p5, u);
}

}  // namespace interp
