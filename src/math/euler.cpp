#include "math/euler.h"

#include <array>
#include <cmath>
#include <utility>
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

// atan2 for the angles of a decomposition, within about 2 ulps of libm's and several times
// faster (three per key are most of an euler curve's build). The angle of z = min / max of |x|, |y|
// by the addition formula atan(z) = atan(c) + atan((z - c) / (1 + z c)) about the nearest
// c = i / 8, where |(z - c) / (1 + z c)| <= 1/16 and atan's Taylor series t - t^3/3 + ... to
// t^13 is off by less than 5e-17 of t; then pi/2 - r, pi - r and the sign by octant. Zeros,
// infinities and NaN go to libm.
const double kAtan[9] = {0, std::atan(0.125), std::atan(0.25), std::atan(0.375), std::atan(0.5),
                         std::atan(0.625), std::atan(0.75), std::atan(0.875), std::atan(1.0)};  // atan(i / 8)
inline double fast_atan2(double y, double x) {
  constexpr double kHalfPiHi = 1.5707963267948966, kHalfPiLo = 6.123233995736766e-17;  // pi/2 = hi + lo
  constexpr double kPiHi = 3.141592653589793, kPiLo = 1.2246467991473532e-16;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const double big = std::max(ax, ay), small = std::min(ax, ay);
  if (!(big > 0 && big <= std::numeric_limits<double>::max())) return std::atan2(y, x);
  const double z = small / big;  // in [0, 1]
  const int i = int(z * 8 + 0.5);
  const double c = i * 0.125;
  const double t = (z - c) / (1 + z * c);  // z - c is exact (Sterbenz) for i >= 1
  const double t2 = t * t;
  const double series = t + t * t2 * (-1.0 / 3 + t2 * (1.0 / 5 + t2 * (-1.0 / 7 + t2 * (1.0 / 9 + t2 * (-1.0 / 11 + t2 * (1.0 / 13))))));
  double r = kAtan[i] + series;
  if (ay > ax) r = (kHalfPiHi - r) + kHalfPiLo;
  if (x < 0) r = (kPiHi - r) + kPiLo;
  return std::copysign(r, y);
}

// x turned about `axis` by the angle of cosine c and sine s (the rows of axis_matrix).
inline void turn(int axis, double c, double sn, double x[3]) {
  static constexpr int kNext[3] = {1, 2, 0}, kAfter[3] = {2, 0, 1};
  const int p = kNext[axis], q = kAfter[axis];
  const double xp = x[p], xq = x[q];
  x[p] = c * xp - sn * xq;
  x[q] = sn * xp + c * xq;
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
// Inlined into one instance per axis triple (decompose_axes), so every index is a constant.
[[gnu::always_inline]] inline glm::dvec3 decompose(const glm::dmat3& r, int u, int v, int w, bool zero_first) {
  bool proper = u == w;
  int k = 3 - u - v;                        // the axis that is neither u nor v
  double e = v == (u + 1) % 3 ? 1.0 : -1.0;  // +1 when (u, v, k) is a cyclic order of (x, y, z)
  // a = atan2(ya, xa), b = atan2(yb, xb).
  double xa, ya, xb, yb, s;
  if (proper) {
    // R_u(a) R_v(b) R_u(c): r(u,u) = cos b, r(u,v) = sin b sin c, r(u,k) = e sin b cos c,
    // r(v,u) = sin a sin b, r(k,u) = -e cos a sin b.
    s = std::sqrt(at(r, u, v) * at(r, u, v) + at(r, u, k) * at(r, u, k));
    yb = s, xb = at(r, u, u);
    ya = at(r, v, u), xa = -e * at(r, k, u);
  } else {
    // R_u(a) R_v(b) R_k(c): r(u,k) = e sin b, r(u,u) = cos b cos c, r(u,v) = -e cos b sin c,
    // r(v,k) = -e sin a cos b, r(k,k) = cos a cos b.
    s = std::sqrt(at(r, u, u) * at(r, u, u) + at(r, u, v) * at(r, u, v));
    yb = e * at(r, u, k), xb = s;
    ya = -e * at(r, v, k), xa = at(r, k, k);
  }
  const double a = fast_atan2(ya, xa), b = fast_atan2(yb, xb);
  if (s < kGimbalLock) {
    // u and w line up: only a + c (or a - c) is defined. Give it all to one angle, read off
    // R_u(a) = R R_v(-b) or R_w(c) = R_v(-b) R.
    glm::dmat3 back = glm::transpose(axis_matrix(v, b));
    if (zero_first) return {0.0, b, axis_angle(back * r, w)};
    return {axis_angle(r * back, u), b, 0.0};
  }
  if (s >= 0.5) {
    // Far from lock (b within 60 degrees of the middle of its range) c is as well conditioned as a:
    // straight from the first row, r(u,u) = cos b cos c, r(u,v) = -e cos b sin c (Tait-Bryan), or
    // r(u,v) = sin b sin c, r(u,k) = e sin b cos c (proper).
    const double c = proper ? fast_atan2(at(r, u, v), e * at(r, u, k)) : fast_atan2(-e * at(r, u, v), at(r, u, u));
    return {wrap(a), b, wrap(c)};
  }
  // c from what a and b leave over, R_w(c) = R_v(-b) R_u(-a) R: near lock a is ill-conditioned and
  // this absorbs its error, so the three angles reproduce R to rounding. The cosines and sines of
  // a and b are the ratios atan2 took them from (away from lock both vectors are far from 0).
  // Only the four entries of rest = (R_u(a) R_v(b))^T R that axis_angle reads.
  const double ha = 1 / std::sqrt(xa * xa + ya * ya), hb = 1 / std::sqrt(xb * xb + yb * yb);
  const double ca = xa * ha, sa = ya * ha, cb = xb * hb, sb = yb * hb;
  const int p = (w + 1) % 3, q = (w + 2) % 3;
  // Columns p and q of R_u(a) R_v(b): the unit vectors e_p, e_q turned by R_v(b), then R_u(a).
  double mp[3] = {0, 0, 0}, mq[3] = {0, 0, 0};
  mp[p] = 1;
  mq[q] = 1;
  turn(v, cb, sb, mp);
  turn(u, ca, sa, mp);
  turn(v, cb, sb, mq);
  turn(u, ca, sa, mq);
  // rest[i][j] = sum_k M[j][k] r[i][k]; axis_angle reads rest(row, col) = rest[col][row].
  auto rest = [&](const double* col_j, int i) { return col_j[0] * r[i][0] + col_j[1] * r[i][1] + col_j[2] * r[i][2]; };
  return {wrap(a), b, wrap(fast_atan2(rest(mq, p) - rest(mp, q), rest(mp, p) + rest(mq, q)))};
}

template <int U, int V, int W>
glm::dvec3 decompose_fixed(const glm::dmat3& r, bool zero_first) {
  return decompose(r, U, V, W, zero_first);
}

template <size_t... I>
constexpr std::array<glm::dvec3 (*)(const glm::dmat3&, bool), sizeof...(I)> decompose_table(std::index_sequence<I...>) {
  return {&decompose_fixed<int(I / 9), int(I / 3 % 3), int(I % 3)>...};
}

// decompose for the axis triple (u, v, w), each in 0..2.
glm::dvec3 decompose_axes(const glm::dmat3& r, int u, int v, int w, bool zero_first) {
  static constexpr auto kTable = decompose_table(std::make_index_sequence<27>());
  return kTable[size_t(u * 9 + v * 3 + w)](r, zero_first);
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
  if (order.intrinsic) return decompose_axes(m, x[0], x[1], x[2], false);
  // Extrinsic R = R_x2(c) R_x1(b) R_x0(a): the product runs through the angles backwards, and the
  // angle zeroed at lock, angles[2], is the product's first.
  glm::dvec3 p = decompose_axes(m, x[2], x[1], x[0], true);
  return {p[2], p[1], p[0]};
}

glm::dvec3 quat_to_euler(const glm::dquat& q, const EulerOrder& order) {
  return matrix_to_euler(quat_to_matrix(q), order);
}

}  // namespace math
