// Euler-angle curves, as DCC tools animate rotations: keys decomposed into angles of one order,
// unwrapped so each key lies nearest the previous one, the angles interpolated as scalars, the
// result turned back into quaternions exactly at every sample. Gimbal effects show as they would
// in those tools.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>

#include "interp/build.h"
#include "interp/euler_keys.h"
#include "math/euler.h"

namespace interp {

namespace {

glm::dvec4 to_xyzw(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }

// q times the axis quaternion (c, s e_m) on the right: w' = c w - s v_m,
// v' = c v + s w e_m + s v x e_m, where (v x e_m) has v_{m+2} at m + 1 and -v_{m+1} at m + 2.
inline void times_axis(double q[4], int m, double c, double s) {
  const int m1 = m == 2 ? 0 : m + 1, m2 = m == 0 ? 2 : m - 1;
  const double w = q[3], vm = q[m], v1 = q[m1], v2 = q[m2];
  q[3] = c * w - s * vm;
  q[m] = c * vm + s * w;
  q[m1] = c * v1 + s * v2;
  q[m2] = c * v2 - s * v1;
}
// The axis quaternion (c, s e_m) times q on the left: the same with e_m x v = -(v x e_m).
inline void axis_times(double q[4], int m, double c, double s) {
  const int m1 = m == 2 ? 0 : m + 1, m2 = m == 0 ? 2 : m - 1;
  const double w = q[3], vm = q[m], v1 = q[m1], v2 = q[m2];
  q[3] = c * w - s * vm;
  q[m] = c * vm + s * w;
  q[m1] = c * v1 - s * v2;
  q[m2] = c * v2 + s * v1;
}

// Turns (cos, sin) of half angles about the order's axes into the rotation (x, y, z, w), as
// math::euler_to_quat does from the angles: intrinsic q0 q1 q2, extrinsic q2 q1 q0 (so the
// product grows from q0 on the right, or on the left).
inline void compose(const math::EulerOrder& order, const double c[3], const double s[3], double q[4]) {
  q[0] = q[1] = q[2] = 0;
  q[3] = c[0];
  q[order.axes[0]] = s[0];
  if (order.intrinsic) {
    times_axis(q, order.axes[1], c[1], s[1]);
    times_axis(q, order.axes[2], c[2], s[2]);
  } else {
    axis_times(q, order.axes[1], c[1], s[1]);
    axis_times(q, order.axes[2], c[2], s[2]);
  }
}

}  // namespace

void build_euler(Curve* c) {
  const int n = key_count(*c);
  const math::EulerOrder& order = c->options.euler_order;
  euler_unwrap(c);  // keys 0, 1, n - 2 and n - 1 exact: the pads' and the end signs'
  double* a = c->angles.data();  // padded: key k at a + (k + 1) * 3
  if (c->loop) {
    double offset[3];
    for (int i = 0; i < 3; ++i) offset[i] = a[n * 3 + i] - a[3 + i];
    pad_cyclic(a + 6, a + (n - 1) * 3, 3, 1.0, offset, a, a + (n + 1) * 3);
  } else {
    pad_linear(a + 3, a + 6, a + (n - 1) * 3, a + n * 3, 3, a, a + (n + 1) * 3);
  }
  // The angles at each key give back the key's rotation; its sign on the curve decides whether
  // the key is output as authored or negated. The first and last are settled here (clamps and the
  // loop sign read them), the others where a sample lands on them (sample.cpp).
  for (int k : {0, n - 1}) {
    const double* e = a + (k + 1) * 3;
    const glm::dvec4 qe = to_xyzw(math::euler_to_quat(glm::dvec3(e[0], e[1], e[2]), order));
    if (glm::dot(qe, unit_key(*c, k)) < 0) {
      float* key = c->keys.edit().data() + size_t(k) * 4;
      for (int i = 0; i < 4; ++i) key[i] = -key[i];
    }
  }
}

// The exact curve's data of segment j (kEulerStride doubles).
static void euler_exact(const Curve& c, size_t j, double* out) {
  hermite_segment(c, c.options.euler_curve, j, out);  // [power][axis], 12 doubles
  double bound = 0;
  for (int i = 0; i < 3; ++i) {
    // Half angles: cos and sin where the segment starts; the largest turn of a half angle inside
    // it picks the series (or the library) for the rest.
    out[12 + 2 * i] = std::cos(out[i] / 2);
    out[13 + 2 * i] = std::sin(out[i] / 2);
    bound = std::max(bound, (std::abs(out[3 + i]) + std::abs(out[6 + i]) + std::abs(out[9 + i])) / 2);
  }
  out[18] = bound;
}

void euler_segment(const Curve& c, size_t j, Cache* out) {
  // The keys the angle curve reads (linear: the segment's two; Hermite: and their neighbours),
  // exact from here on.
  const int n = key_count(c), reach = c.options.euler_curve == Mode::Linear ? 0 : 1;
  for (int k = std::max(0, int(j) - reach); k <= std::min(n - 1, int(j) + 1 + reach); ++k) euler_key_angles(c, k);
  double e[kEulerStride];
  euler_exact(c, j, e);
  if (fit_per_sample(c, j)) {
    out->push_back(0);
    out->insert(out->end(), e, e + kEulerStride);
    return;
  }
  const math::EulerOrder& order = c.options.euler_order;
  const ExactRotation exact = [&](double u, glm::dvec4* derivative) {
    double q[4], d[4];
    euler_eval(e, order, u, q, derivative ? d : nullptr);
    if (derivative) *derivative = {d[0], d[1], d[2], d[3]};
    return glm::dvec4(q[0], q[1], q[2], q[3]);
  };
  glm::dvec4 d0, d1;
  const glm::dvec4 v0 = exact(0, &d0), v1 = exact(1, &d1);
  fit_segment(exact, true, v0, v1, d0, d1, out);
}

namespace {

// sin and cos of x to about 2e-9, for a sign test: x less whole quarter turns (pi/2 = hi + lo),
// the remainder within pi/4 by the series of build.h to x^9 and x^10 (the first omitted terms are
// below 2e-9 there), then turned back by the quadrant.
void rough_sin_cos(double x, double* s, double* c) {
  constexpr double kHalfPiHi = 1.5707963267948966, kHalfPiLo = 6.123233995736766e-17, kRound = 6755399441055744.0;
  const double turns = x * (2 / M_PI);
  if (!(std::fabs(turns) < 1e15)) {
    *s = std::sin(x), *c = std::cos(x);
    return;
  }
  const double k = (turns + kRound) - kRound;  // nearest integer: 1.5 * 2^52 pushes the fraction out
  const double r = (x - k * kHalfPiHi) - k * kHalfPiLo;
  double s0, c0;
  sin_cos(r, kShortArc, &s0, &c0);
  switch (int64_t(k) & 3) {
    case 0: *s = s0, *c = c0; break;
    case 1: *s = c0, *c = -s0; break;
    case 2: *s = -s0, *c = -c0; break;
    default: *s = -c0, *c = s0; break;
  }
}

}  // namespace

bool euler_angles_negate(const Curve& c, const double* e, int k) {
  double cs[3], sn[3], q[4];
  for (int i = 0; i < 3; ++i) rough_sin_cos(e[i] / 2, &sn[i], &cs[i]);
  compose(c.options.euler_order, cs, sn, q);
  const float* key = c.keys.data() + size_t(k) * 4;
  return q[0] * key[0] + q[1] * key[1] + q[2] * key[2] + q[3] * key[3] < 0;
}

void euler_at_key(const Curve& c, size_t k, float v[4]) {
  // The key with the sign of the angle curves there (what euler_eval composes at s = 0 of
  // segment k), so a bake whose frames sit on keys prepares no segment. That rotation is the
  // key's own, so the dot product is +-1 to rounding: rough sines decide it as well as exact
  // ones (and before the angles are computed, the unwrap's own record: euler_keys.h).
  const float* key = c.keys.data() + k * 4;
  bool negated;
  if (!euler_key_negated(c, int(k), &negated)) negated = euler_angles_negate(c, c.angles.data() + (k + 1) * 3, int(k));
  for (int i = 0; i < 4; ++i) v[i] = negated ? -key[i] : key[i];
}

void euler_eval(const double* a, const math::EulerOrder& order, double s, double q[4], double d[4]) {
  const double bound = a[18];
  double cs[3], sn[3], rate[3];
  for (int i = 0; i < 3; ++i) {
    // The half angle is h0 + delta with delta = (a1 s + a2 s^2 + a3 s^3) / 2, so
    // cos(h0 + delta) = cos h0 cos delta - sin h0 sin delta, sin(h0 + delta) = sin h0 cos delta + cos h0 sin delta.
    const double delta = 0.5 * (s * (a[3 + i] + s * (a[6 + i] + s * a[9 + i])));
    if (bound <= kQuarterTurn) {
      double sd, cd;
      sin_cos(delta, bound, &sd, &cd);
      const double c0 = a[12 + 2 * i], s0 = a[13 + 2 * i];
      cs[i] = c0 * cd - s0 * sd;
      sn[i] = s0 * cd + c0 * sd;
    } else {
      const double h = 0.5 * a[i] + delta;
      cs[i] = std::cos(h);
      sn[i] = std::sin(h);
    }
    rate[i] = 0.5 * (a[3 + i] + s * (2 * a[6 + i] + s * 3 * a[9 + i]));  // d(half angle) / ds
  }
  compose(order, cs, sn, q);
  if (!d) return;
  // Product rule over the three factors; d/ds (cos h, sin h axis) = h' (-sin h, cos h axis).
  for (int i = 0; i < 4; ++i) d[i] = 0;
  for (int k = 0; k < 3; ++k) {
    double c2[3] = {cs[0], cs[1], cs[2]}, s2[3] = {sn[0], sn[1], sn[2]}, p[4];
    c2[k] = -sn[k];
    s2[k] = cs[k];
    compose(order, c2, s2, p);
    for (int i = 0; i < 4; ++i) d[i] += rate[k] * p[i];
  }
}

}  // namespace interp
