// How far a bezier-sphere curve can stray from a glTF LINEAR (slerp) player of written keys, per
// written interval, from the control polygons alone: --report's deviation (bake/deviation.cpp)
// probes only the intervals whose bound can beat the worst it has measured.
//
// Angles here are on the unit sphere of quaternions (S^3, radians); a rotation's angle is twice
// the angle between its quaternion and the other's on the nearer hemisphere. For times in one
// source segment (s in [0, 1]) and one written interval, with c(s) the curve, E(s) the Euclidean
// cubic Bezier of the same control points, L(s) the lerp of the player's keys lifted towards the
// sphere by a quadratic factor (lifted_lerp; the lerp's direction) and p(s) the player's slerp:
//   angle(c, p) <= angle(c, E) + angle(E, L) + angle(L, p)      (the sphere's metric)
//   angle(E, L) <= asin(|E - L| / |L|)                          (E within |E - L| of L)
//   angle(L, p) <= kNlerp W_p^3                                 (nlerp against slerp, arc W_p)
//   angle(c, E) <= kCasteljau W^3                               (W: the polygon's widest arc)
// and E - L is a cubic: along the chord's direction u a scalar cubic whose largest magnitude on
// the range is found exactly (the swing of the construction ahead of and behind a steady pace
// lies along it), across it within the largest of its Bernstein coefficients (the hull).
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "interp/build.h"

namespace interp {

namespace {

// The direction of (1 - s) a + s b against slerp(a, b, s) for unit a, b an arc W <= pi / 2
// apart: at most 0.0184 W^3 over s in [0, 1] (0.01604 W^3 for small W; measured on a fine grid
// of s for W up to pi / 2), rounded up.
constexpr double kNlerp = 0.02;
// The spherical de Casteljau against the Euclidean one of the same control points: three levels
// of slerp against lerp (3 kNlerp W^3) and the unequal lengths of each level's lerped points
// (under W^2 / 8 apart, shifting the next level's point by a quarter of that times its arc:
// 2 W^3 / 32), about 0.125 W^3 in all; taken four times over.
constexpr double kCasteljau = 0.5;
// Polygons and player arcs wider than this (chord of unit quaternions) get no bound.
constexpr double kWidestChord = 0.6;
// An arc of chord d <= kWidestChord is 2 asin(d / 2) <= 1.016 d.
constexpr double kArcPerChord = 1.02;
// The measured figure comes from float values: the curve within 1e-7 a component of its
// construction (fits, rounding), the player rounded to float; far below this.
constexpr double kRounding = 1e-6;

// The largest |f| on [lo, hi] of the cubic with Bernstein coefficients b on [0, 1]: at an end or
// where f' = 0.
[[gnu::always_inline]] inline double cubic_at(const double a[4], double s) {
  return std::fabs(a[0] + s * (a[1] + s * (a[2] + s * a[3])));
}
[[gnu::always_inline]] inline double cubic_max_abs(const double b[4], double lo, double hi) {
  const double a[4] = {b[0], 3 * (b[1] - b[0]), 3 * (b[2] - 2 * b[1] + b[0]), b[3] - 3 * b[2] + 3 * b[1] - b[0]};
  double m = std::max(cubic_at(a, lo), cubic_at(a, hi));
  // f' = a1 + 2 a2 s + 3 a3 s^2
  const double qa = 3 * a[3], qb = 2 * a[2], qc = a[1];
  double r[2] = {-1, -1};
  if (qa == 0) {
    if (qb != 0) r[0] = -qc / qb;
  } else {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));  // no cancellation
      r[0] = q / qa;
      if (q != 0) r[1] = qc / q;
    }
  }
  for (double x : r)
    if (x > lo && x < hi) m = std::max(m, cubic_at(a, x));
  const double a0 = a[0], a1 = a[1], a2 = a[2], a3 = a[3];
  // A root off by rounding reads the peak low by far less than this.
  return m + 1e-12 * (std::fabs(a0) + std::fabs(a1) + std::fabs(a2) + std::fabs(a3));
}

// Four components at a time (GCC vector types, as sample.cpp's fitted pieces).
using V = Double4;
[[gnu::always_inline]] inline double dot(const V& a, const V& b) {
  const V r = a * b;
  return (r[0] + r[1]) + (r[2] + r[3]);
}
// Four dot products at once into out: a0 . b0, a1 . b1, a2 . b2, a3 . b3.
[[gnu::always_inline]] inline void dots(const V& a0, const V& b0, const V& a1, const V& b1, const V& a2, const V& b2,
                                        const V& a3, const V& b3, V* out) {
  const V m0 = a0 * b0, m1 = a1 * b1, m2 = a2 * b2, m3 = a3 * b3;
  const V t0 = __builtin_shufflevector(m0, m1, 0, 4, 2, 6) + __builtin_shufflevector(m0, m1, 1, 5, 3, 7);
  const V t1 = __builtin_shufflevector(m2, m3, 0, 4, 2, 6) + __builtin_shufflevector(m2, m3, 1, 5, 3, 7);
  *out = __builtin_shufflevector(t0, t1, 0, 1, 4, 5) + __builtin_shufflevector(t0, t1, 2, 3, 6, 7);
}
[[gnu::always_inline]] inline void unit(const float* q, V* out) {
  const V v{q[0], q[1], q[2], q[3]};
  *out = v / std::sqrt(dot(v, v));
}

// The control points of one segment at a time, walking forward: each key normalized and each
// control A computed once, shared by the two segments that use them. The seed's construction as
// bezier_controls does it, in vector form (to rounding, which kRounding covers); other handles
// through control_a.
struct Walk {
  const Curve& c;
  int n;
  size_t at = SIZE_MAX;  // the segment k holds
  V q[4];                // padded keys at, at + 1, at + 2, at + 3
  V a_next;              // A of padded key at + 2
  V k[4];                // Q_j, A_j, B_{j+1}, Q_{j+1}

  explicit Walk(const Curve& curve) : c(curve), n(key_count(curve)) {}
  // Padded key i (padded_quat): a virtual key, or the key normalized with the curve's sign.
  [[gnu::always_inline]] void key(int i, V* out) const {
    if (i <= 0 || i > n) {
      load(out, &c.pads[i <= 0 ? 0 : 4]);
      return;
    }
    unit(&c.keys[size_t(i - 1) * 4], out);
  }
  [[gnu::always_inline]] void control(const V& prev, const V& key, const V& next, V* out) const {
    if (c.options.handle != 1.0) {
      glm::dvec4 p, k, x;
      std::memcpy(&p, &prev, sizeof p), std::memcpy(&k, &key, sizeof k), std::memcpy(&x, &next, sizeof x);
      const glm::dvec4 a = control_a(p, k, x, c.options.handle);
      load(out, &a);
      return;
    }
    // seed: L_j = DoubleArc(Q_{j-1}, Q_j), A_j = BisectArc(L_j, Q_{j+1})
    const V sum = (2 * dot(prev, key)) * key - prev + next;
    const double len = std::sqrt(dot(sum, sum));
    *out = len > 1e-12 ? sum / len : key;
  }
  [[gnu::always_inline]] const V* segment(size_t j) {
    if (j == at) return k;
    if (at != SIZE_MAX && j == at + 1) {
      for (int i = 0; i < 3; ++i) q[i] = q[i + 1];
      key(int(j) + 3, &q[3]);
      k[1] = a_next;
    } else {
      for (int i = 0; i < 4; ++i) key(int(j) + i, &q[i]);
      control(q[0], q[1], q[2], &k[1]);
    }
    at = j;
    control(q[1], q[2], q[3], &a_next);
    k[0] = q[1], k[3] = q[2];
    if (c.zero_first && j == 0) k[1] = k[0];
    // seed: B_j = DoubleArc(A_j, Q_j)
    k[2] = c.zero_last && int(j) + 2 == n ? k[3] : (2 * dot(a_next, q[2])) * q[2] - a_next;
    return k;
  }
};

// What one source segment contributes to a written interval's bound.
struct Stray {
  double d2 = 0;      // the largest |E - L|^2
  double chord2 = 0;  // the widest chord of the polygon, squared
};

// Segment with control points k over s in [lo, hi] against the player's direction as the cubic
// with Bernstein coefficients l (see lifted_lerp).
[[gnu::always_inline]] inline Stray segment_stray(const V k[4], const V l[4], double lo, double hi) {
  const V d[4] = {k[0] - l[0], k[1] - l[1], k[2] - l[2], k[3] - l[3]};
  const V u = k[3] - k[0];
  V w2, along, across;
  dots(u, u, k[1] - k[0], k[1] - k[0], k[2] - k[1], k[2] - k[1], k[3] - k[2], k[3] - k[2], &w2);
  const double u2 = w2[0], inv = u2 > 0 ? 1 / std::sqrt(u2) : 0.0;
  dots(u, d[0], u, d[1], u, d[2], u, d[3], &along);
  along *= inv;
  dots(d[0], d[0], d[1], d[1], d[2], d[2], d[3], d[3], &across);
  across -= along * along;
  const double a[4] = {along[0], along[1], along[2], along[3]};
  const double peak = cubic_max_abs(a, lo, hi);
  return {peak * peak + std::max(std::max(across[0], across[1]), std::max(across[2], across[3])) * (1 + 1e-12),
          std::max(std::max(w2[1], w2[2]), w2[3])};
}

// The player's lerp (1 - sigma) p0 + sigma p1 lifted towards the sphere, L (1 + sigma (1 - sigma)
// c^2 / 2) with c = |p1 - p0|: the same direction, a cubic in s (sigma = sigma0 + (sigma1 -
// sigma0) s over the segment), its Bernstein coefficients into l. |L|^2 = 1 - x for x = sigma (1 -
// sigma) c^2, so the lifted length is sqrt((1 - x)) (1 + x / 2), within 3 x^2 / 8 of 1 where the
// lerp is within x / 2: E - L then holds little but the curve's own stray.
[[gnu::always_inline]] inline void lifted_lerp(const V& p0, const V& dp, double c2, double sigma0, double sigma1, V l[4]) {
  const double delta = sigma1 - sigma0, k = c2 / 2;
  const double q0 = 1 + k * sigma0 * (1 - sigma0), q1 = k * (1 - 2 * sigma0) * delta, q2 = -k * delta * delta;
  const V a = p0 + sigma0 * dp, b = delta * dp;  // L = a + b s
  const V a0 = a * q0, a1 = a * q1 + b * q0, a2 = a * q2 + b * q1, a3 = b * q2;  // powers of s
  l[0] = a0;
  l[1] = a0 + a1 * (1.0 / 3);
  l[2] = a0 + (2 * a1 + a2) * (1.0 / 3);
  l[3] = a0 + a1 + a2 + a3;
}

// tan(asin(x) + tau), +inf when that is not below a quarter turn.
[[gnu::always_inline]] inline double tan_of_sum(double x, double tau) {
  if (!(x < 0.99) || !(tau < 0.5)) return INFINITY;
  const double t1 = x / std::sqrt(1 - x * x), t2 = tau + tau * tau * tau;  // tan(tau) <= tau + tau^3 below 0.5
  const double den = 1 - t1 * t2;
  return den > 0 ? (t1 + t2) / den : INFINITY;
}

// The bounds of every interval (out already +inf), for plain SSE2 or (Avx) once more for AVX2:
// one register per four-component group instead of two, the same IEEE operations in the same
// order (no fused multiply-add), so the same bits.
template <bool Avx>
[[gnu::always_inline]] inline void bounds(const Curve& c, std::span<const float> times, std::span<const float> values,
                                          double shift, std::span<double> out) {
  const size_t segments = c.knots.size() - 1;
  Walk walk(c);
  const double* knot = c.knots.data();
  size_t j = 0;
  for (size_t k = 0; k + 1 < times.size(); ++k) {
    const double t0 = times[k] + shift, t1 = times[k + 1] + shift;
    if (!(t0 >= knot[0] && t1 <= knot[segments] && t1 > t0)) continue;
    // The player: slerp from key k along the shorter arc (glTF Appendix C).
    V p0, p1;
    unit(&values[k * 4], &p0);
    unit(&values[(k + 1) * 4], &p1);
    if (dot(p0, p1) < 0) p1 = -p1;
    const V dp = p1 - p0;
    const double chord = std::sqrt(dot(dp, dp));
    if (!(chord <= kWidestChord)) continue;
    // |lifted L| = sqrt(1 - x) (1 + x / 2), decreasing in x <= c^2 / 4 (sigma in [0, 1])
    const double xm = chord * chord / 4, lmin = std::sqrt(1 - xm) * (1 + xm / 2);
    const double wp = kArcPerChord * chord;
    const double inv = 1 / (t1 - t0);
    while (j + 1 < segments && knot[j + 1] <= t0) ++j;
    double d2 = 0, chord2 = 0;
    for (size_t g = j; g < segments && knot[g] < t1; ++g) {
      const double a = knot[g], h = knot[g + 1] - a;
      const V* q = walk.segment(g);
      const bool flip = dot(q[0] + q[3], p0 + p1) < 0;  // the curve's hemisphere
      V l[4];
      lifted_lerp(flip ? -p0 : p0, flip ? -dp : dp, chord * chord, (a - t0) * inv, (a + h - t0) * inv, l);
      const Stray st = segment_stray(q, l, std::max(0.0, (t0 - a) / h), std::min(1.0, (t1 - a) / h));
      d2 = std::max(d2, st.d2);
      chord2 = std::max(chord2, st.chord2);
    }
    if (!(chord2 <= kWidestChord * kWidestChord)) continue;
    const double arc = kArcPerChord * std::sqrt(chord2);
    const double e = tan_of_sum(std::sqrt(d2) / lmin, kNlerp * wp * wp * wp + kCasteljau * arc * arc * arc);
    out[k] = e * (1 + kRounding) + kRounding;
  }
}

void bounds_sse2(const Curve& c, std::span<const float> times, std::span<const float> values, double shift,
                 std::span<double> out) {
  bounds<false>(c, times, values, shift, out);
}

[[gnu::target("avx2")]] void bounds_avx2(const Curve& c, std::span<const float> times, std::span<const float> values,
                                         double shift, std::span<double> out) {
  bounds<true>(c, times, values, shift, out);
}

bool avx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

}  // namespace

void slerp_player_bounds(const Curve& c, std::span<const float> times, std::span<const float> values, double shift,
                         std::span<double> out) {
  std::fill(out.begin(), out.end(), INFINITY);
  if (c.mode != Mode::BezierSphere || c.form != Form::Bezier || c.knots.size() < 2 || times.size() < 2 ||
      out.size() + 1 != times.size() || values.size() != times.size() * 4)
    return;
  if (avx2()) bounds_avx2(c, times, values, shift, out);
  else bounds_sse2(c, times, values, shift, out);
}

}  // namespace interp
