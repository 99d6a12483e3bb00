#include "math/euler.h"

#include <cmath>
#include <limits>

#include "math/quat.h"

namespace math {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Row i, column j (glm is column-major: m[col][row]).
double at(const glm::dmat3& m, int i, int j) { return m[j][i]; }

// Right-handed rotation by a about one coordinate axis, for column vectors.
glm::dmat3 axis_matrix(int axis, double a) {
  int p = (axis + 1) % 3, q = (axis + 2) % 3;
  double c = std::cos(a), s = std::sin(a);
  glm::dmat3 m(1.0);
  m[p][p] = c; m[q][p] = -s;  // row p: cos, -sin
  m[p][q] = s; m[q][q] = c;   // row q: sin, cos
  return m;
}

glm::dquat axis_quat(int axis, double a) {
  double c = std::cos(a / 2), s = std::sin(a / 2);
  return glm::dquat(c, axis == 0 ? s : 0.0, axis == 1 ? s : 0.0, axis == 2 ? s : 0.0);
}

// atan2 returns -pi for a -0 sine; the documented range is (-pi, pi].
double wrap(double a) { return a <= -kPi ? a + 2 * kPi : a; }

// Angle of a rotation about `axis`, read from the block of m in the plane normal to the axis.
double axis_angle(const glm::dmat3& m, int axis) {
  int p = (axis + 1) % 3, q = (axis + 2) % 3;
  return wrap(std::atan2(at(m, q, p) - at(m, p, q), at(m, p, p) + at(m, q, q)));
}

// Angles (a, b, c) of R = R_u(a) * R_v(b) * R_w(c), with w == u for proper Euler orders. At gimbal
// lock the outer angle named by zero_first (a if true, c if false) is 0 and the other takes the rest.
glm::dvec3 decompose(const glm::dmat3& r, int u, int v, int w, bool zero_first) {
  bool proper = u == w;
  int k = 3 - u - v;                        // the axis that is neither u nor v
  double e = v == (u + 1) % 3 ? 1.0 : -1.0;  // +1 when (u, v, k) is a cyclic order of (x, y, z)
  double a, b, s;
  if (proper) {
    // R_u(a) R_v(b) R_u(c): r(u,u) = cos b, r(u,v) = sin b sin c, r(u,k) = e sin b cos c,
    // r(v,u) = sin a sin b, r(k,u) = -e cos a sin b.
    s = std::sqrt(at(r, u, v) * at(r, u, v) + at(r, u, k) * at(r, u, k));
    b = std::atan2(s, at(r, u, u));
    a = std::atan2(at(r, v, u), -e * at(r, k, u));
  } else {
    // R_u(a) R_v(b) R_k(c): r(u,k) = e sin b, r(u,u) = cos b cos c, r(u,v) = -e cos b sin c,
    // r(v,k) = -e sin a cos b, r(k,k) = cos a cos b.
    s = std::sqrt(at(r, u, u) * at(r, u, u) + at(r, u, v) * at(r, u, v));
    b = std::atan2(e * at(r, u, k), s);
    a = std::atan2(-e * at(r, v, k), at(r, k, k));
  }
  if (s < kGimbalLock) {
    // u and w line up: only a + c (or a - c) is defined. Give it all to one angle, read off
    // R_u(a) = R R_v(-b) or R_w(c) = R_v(-b) R.
    glm::dmat3 back = glm::transpose(axis_matrix(v, b));
    if (zero_first) return {0.0, b, axis_angle(back * r, w)};
    return {axis_angle(r * back, u), b, 0.0};
  }
  // c from what a and b leave over, R_w(c) = R_v(-b) R_u(-a) R: near lock a is ill-conditioned and
  // this absorbs its error, so the three angles reproduce R to rounding.
  // Only the four entries of rest = (R_u(a) R_v(b))^T R that axis_angle reads, each summed as
  // glm's matrix product sums it, so c is the same bits (a third of a euler curve's build).
  const glm::dmat3 ra = axis_matrix(u, a), rb = axis_matrix(v, b);
  const int p = (w + 1) % 3, q = (w + 2) % 3;
  double mp[3], mq[3];  // columns p and q of R_u(a) R_v(b)
  for (int k = 0; k < 3; ++k) {
    mp[k] = ra[0][k] * rb[p][0] + ra[1][k] * rb[p][1] + ra[2][k] * rb[p][2];
    mq[k] = ra[0][k] * rb[q][0] + ra[1][k] * rb[q][1] + ra[2][k] * rb[q][2];
  }
  // rest[i][j] = sum_k M[j][k] r[i][k]; axis_angle reads rest(row, col) = rest[col][row].
  auto rest = [&](const double* col_j, int i) { return col_j[0] * r[i][0] + col_j[1] * r[i][1] + col_j[2] * r[i][2]; };
  return {wrap(a), b, wrap(std::atan2(rest(mq, p) - rest(mp, q), rest(mp, p) + rest(mq, q)))};
}

}  // namespace

bool parse_euler_order(std::string_view text, EulerOrder* out) {
  if (text.size() != 3) return false;
  bool upper = text[0] >= 'X' && text[0] <= 'Z';
  EulerOrder order;
  order.intrinsic = upper;
  for (int i = 0; i < 3; ++i) {
    char base = upper ? 'X' : 'x';
    if (text[i] < base || text[i] > base + 2) return false;  // also rejects mixed case
    order.axes[i] = text[i] - base;
  }
  if (!euler_order_valid(order)) return false;
  *out = order;
  return true;
}

std::string euler_order_name(const EulerOrder& order) {
  std::string name(3, '?');
  char base = order.intrinsic ? 'X' : 'x';
  for (int i = 0; i < 3; ++i)
    if (order.axes[i] >= 0 && order.axes[i] < 3) name[i] = char(base + order.axes[i]);
  return name;
}

bool euler_order_valid(const EulerOrder& order) {
  for (int a : order.axes)
    if (a < 0 || a > 2) return false;
  return order.axes[0] != order.axes[1] && order.axes[1] != order.axes[2];
}

glm::dmat3 euler_to_matrix(const glm::dvec3& angles, const EulerOrder& order) {
  if (!euler_order_valid(order)) return glm::dmat3(kNaN);
  glm::dmat3 r0 = axis_matrix(order.axes[0], angles[0]);
  glm::dmat3 r1 = axis_matrix(order.axes[1], angles[1]);
  glm::dmat3 r2 = axis_matrix(order.axes[2], angles[2]);
  // Intrinsic turns compose on the right (each about the already-turned axes), extrinsic on the left.
  return order.intrinsic ? r0 * r1 * r2 : r2 * r1 * r0;
}

glm::dquat euler_to_quat(const glm::dvec3& angles, const EulerOrder& order) {
  if (!euler_order_valid(order)) return glm::dquat(kNaN, kNaN, kNaN, kNaN);
  glm::dquat q0 = axis_quat(order.axes[0], angles[0]);
  glm::dquat q1 = axis_quat(order.axes[1], angles[1]);
  glm::dquat q2 = axis_quat(order.axes[2], angles[2]);
  return order.intrinsic ? q0 * q1 * q2 : q2 * q1 * q0;
}

glm::dvec3 matrix_to_euler(const glm::dmat3& m, const EulerOrder& order) {
  if (!euler_order_valid(order)) return glm::dvec3(kNaN);
  const int* x = order.axes;
  if (order.intrinsic) return decompose(m, x[0], x[1], x[2], false);
  // Extrinsic R = R_x2(c) R_x1(b) R_x0(a): the product runs through the angles backwards, and the
  // angle zeroed at lock, angles[2], is the product's first.
  glm::dvec3 p = decompose(m, x[2], x[1], x[0], true);
  return {p[2], p[1], p[0]};
}

glm::dvec3 quat_to_euler(const glm::dquat& q, const EulerOrder& order) {
  return matrix_to_euler(quat_to_matrix(q), order);
}

}  // namespace math
