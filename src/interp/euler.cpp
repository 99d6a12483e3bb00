// Euler-angle curves, as DCC tools animate rotations: keys decomposed into angles of one order,
// unwrapped so each key lies nearest the previous one, the angles interpolated as scalars, the
// result turned back into quaternions exactly at every sample. Gimbal effects show as they would
// in those tools.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/gtc/quaternion.hpp>

#include "interp/build.h"
#include "math/euler.h"

namespace interp {

namespace {

constexpr double kTwoPi = 2 * M_PI;

// a plus the whole turns that bring each angle nearest prev's (ties away from zero).
[[gnu::always_inline]] inline glm::dvec3 nearest_turns(glm::dvec3 a, const glm::dvec3& prev) {
  constexpr double kTurnsPerRadian = 1 / kTwoPi;
  for (int i = 0; i < 3; ++i) {
    const double turns = (prev[i] - a[i]) * kTurnsPerRadian;  // far below 2^62 for any float angle
    a[i] += kTwoPi * double(int64_t(turns + (turns < 0 ? -0.5 : 0.5)));
  }
  return a;
}

double distance2(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = a - b;
  return glm::dot(d, d);
}

// The other angle triple of the same rotation: R_p(a + pi) R_q(pi - b) R_r(c + pi) for three
// distinct axes (Tait-Bryan), R_p(a + pi) R_q(-b) R_p(c + pi) for proper Euler orders (both follow
// from R_p(pi) R_q(x) R_p(pi)^-1 = R_q(-x) for perpendicular p and q).
glm::dvec3 other_solution(const glm::dvec3& a, const math::EulerOrder& order) {
  const bool proper = order.axes[0] == order.axes[2];
  return {a[0] + M_PI, proper ? -a[1] : M_PI - a[1], a[2] + M_PI};
}

glm::dvec4 to_xyzw(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }

// At gimbal lock the rotation fixes only the first angle plus or minus the third, so the angles
// may slide along (1, 0, +-1). Returns that direction, found by trying both (which sign depends
// on the order and flavour), or zero when the angles are not locked.
glm::dvec3 lock_direction(const glm::dvec3& e, const math::EulerOrder& order) {
  const glm::dquat q = math::euler_to_quat(e, order);
  for (double sign : {1.0, -1.0}) {
    const glm::dvec3 d(1.0, 0.0, sign);
    if (std::abs(glm::dot(math::euler_to_quat(e + 0.25 * d, order), q)) > 1 - 1e-12) return d;
  }
  return glm::dvec3(0.0);
}

// Near gimbal lock the middle angle's cosine (Tait-Bryan) or sine (proper) is small. lock_direction
// finds a slide only when that is below about 3e-5 (a slide by 0.25 then moves the rotation by
// less than its 1e-12 test), so keys farther than 1e-3 skip its three quaternion products.
bool near_lock(const glm::dvec3& e, const math::EulerOrder& order) {
  // quat_to_euler gives the middle angle in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper); near
  // the ends of that range |cos| or |sin| is about the distance to the end.
  constexpr double kHalfPi = M_PI / 2, kNear = 1e-3;
  return math::euler_order_proper(order) ? e[1] < kNear || e[1] > M_PI - kNear : std::abs(e[1]) > kHalfPi - kNear;
}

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
  const bool closed = c->loop;
  const math::EulerOrder& order = c->options.euler_order;
  c->angles.assign(size_t(n + 2) * 3, 0.0);
  double* a = c->angles.data();  // padded: key k at a + (k + 1) * 3
  glm::dvec3 prev(0.0);
  for (int k = 0; k < n; ++k) {
    glm::dvec3 e;
    if (closed && k == n - 1) {
      // The seam: the closing key repeats the first key's angles up to whole turns, so the
      // angle curves are periodic up to a constant and the tangents can wrap.
      e = nearest_turns(glm::dvec3(a[3], a[4], a[5]), prev);
    } else {
      // The key as authored: quat_to_euler's matrix is that of q / |q| (no normalizing first).
      const float* q = c->keys.data() + size_t(k) * 4;
      e = math::quat_to_euler(glm::dquat(q[3], q[0], q[1], q[2]), order);
      if (k > 0) {
        // Locked: of all the triples of this rotation, take the one nearest the previous key.
        if (near_lock(e, order))
          if (const glm::dvec3 d = lock_direction(e, order); d != glm::dvec3(0.0))
            e += d * (glm::dot(nearest_turns(prev, e) - e, d) / glm::dot(d, d));
        const glm::dvec3 e1 = nearest_turns(e, prev), e2 = nearest_turns(other_solution(e, order), prev);
        e = distance2(e1, prev) <= distance2(e2, prev) ? e1 : e2;
      }
    }
    for (int i = 0; i < 3; ++i) a[(k + 1) * 3 + i] = e[i];
    prev = e;
  }
  if (closed) {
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
    if (glm::dot(qe, unit_key(*c, k)) < 0)
      for (int i = 0; i < 4; ++i) c->keys[size_t(k) * 4 + i] = -c->keys[size_t(k) * 4 + i];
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

void euler_at_key(const Curve& c, size_t k, float v[4]) {
  // The key with the sign of the angle curves there (what euler_eval composes at s = 0 of
  // segment k), so a bake whose frames sit on keys prepares no segment. That rotation is the
  // key's own, so the dot product is +-1 to rounding: rough sines decide it as well as exact ones.
  const double* e = c.angles.data() + (k + 1) * 3;
  double cs[3], sn[3], q[4];
  for (int i = 0; i < 3; ++i) rough_sin_cos(e[i] / 2, &sn[i], &cs[i]);
  compose(c.options.euler_order, cs, sn, q);
  const float* key = c.keys.data() + k * 4;
  const double dot = q[0] * key[0] + q[1] * key[1] + q[2] * key[2] + q[3] * key[3];
  for (int i = 0; i < 4; ++i) v[i] = dot < 0 ? -key[i] : key[i];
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
