// How far a bezier-sphere curve can stray from a glTF LINEAR (slerp) player of written keys, per
// written interval, from the control polygons alone: --report's deviation (bake/deviation.cpp)
// probes only the intervals whose bound can beat the worst it has measured.
//
// Angles here are on the unit sphere of quaternions (S^3, radians); a rotation's angle is twice
// the angle between its quaternion and the other's on the nearer hemisphere. For times in one
// source segment (s in [0, 1]) and one written interval, with c(s) the curve, E(s) the Euclidean
// cubic Bezier of the same control points, L(s) the lerp of the player's keys and p(s) its slerp:
//   angle(c, p) <= angle(c, E) + angle(E, L) + angle(L, p)      (the sphere's metric)
//   angle(E, L) <= asin(|E - L| / |L|)                          (E within |E - L| of L)
//   angle(L, p) <= kNlerp W_p^3                                 (nlerp against slerp, arc W_p)
//   angle(c, E) <= kCasteljau W^3                               (W: the polygon's widest arc)
// and E - L is a cubic with Bernstein coefficients ctrl_i - L(i / 3): along the chord's
// direction u a scalar cubic whose largest magnitude on the range is found exactly (the swing of
// the construction ahead of and behind a steady pace lies along it), across it within the
// largest of its coefficients (the Bernstein hull).
#include <algorithm>
#include <cmath>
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
double cubic_max_abs(const double b[4], double lo, double hi) {
  const double a0 = b[0], a1 = 3 * (b[1] - b[0]), a2 = 3 * (b[2] - 2 * b[1] + b[0]), a3 = b[3] - 3 * b[2] + 3 * b[1] - b[0];
  auto f = [&](double s) { return std::fabs(a0 + s * (a1 + s * (a2 + s * a3))); };
  double m = std::max(f(lo), f(hi));
  auto at = [&](double s) {
    if (s > lo && s < hi) m = std::max(m, f(s));
  };
  // f' = a1 + 2 a2 s + 3 a3 s^2
  const double qa = 3 * a3, qb = 2 * a2, qc = a1;
  if (qa == 0) {
    if (qb != 0) at(-qc / qb);
  } else {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc >= 0) {
      const double q = -0.5 * (qb + std::copysign(std::sqrt(disc), qb));  // no cancellation
      at(q / qa);
      if (q != 0) at(qc / q);
    }
  }
  // A root off by rounding reads the peak low by far less than this.
  return m + 1e-12 * (std::fabs(a0) + std::fabs(a1) + std::fabs(a2) + std::fabs(a3));
}

glm::dvec4 unit(const float* q) { return glm::normalize(glm::dvec4(q[0], q[1], q[2], q[3])); }

// The control points of one segment at a time, walking forward: each key normalized and each
// control A computed once, shared by the two segments that use them (bezier_controls' points).
struct Walk {
  const Curve& c;
  int n;
  size_t at = SIZE_MAX;  // the segment k holds
  glm::dvec4 q[4];       // padded keys at, at + 1, at + 2, at + 3
  glm::dvec4 a_next;     // A of padded key at + 2
  glm::dvec4 k[4];       // Q_j, A_j, B_{j+1}, Q_{j+1}

  explicit Walk(const Curve& curve) : c(curve), n(key_count(curve)) {}
  const glm::dvec4* segment(size_t j) {
    if (j == at) return k;
    if (at != SIZE_MAX && j == at + 1) {
      for (int i = 0; i < 3; ++i) q[i] = q[i + 1];
      q[3] = padded_quat(c, int(j) + 3);
      k[1] = a_next;
    } else {
      for (int i = 0; i < 4; ++i) q[i] = padded_quat(c, int(j) + i);
      k[1] = control_a(q[0], q[1], q[2], c.options.handle);
    }
    at = j;
    a_next = control_a(q[1], q[2], q[3], c.options.handle);
    k[0] = q[1], k[3] = q[2];
    k[2] = double_arc(a_next, q[2]);  // seed: B_j = DoubleArc(A_j, Q_j)
    if (c.zero_first && j == 0) k[1] = q[1];
    if (c.zero_last && int(j) + 2 == n) k[2] = q[2];
    return k;
  }
};

// What one source segment contributes to a written interval's bound.
struct Stray {
  double d2 = 0;      // the largest |E - L|^2
  double chord2 = 0;  // the widest chord of the polygon, squared
};

inline double dot4(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]; }

// Segment with control points k over s in [lo, hi], the player's lerp from l0 (s = 0) to l3 (s = 1).
Stray segment_stray(const glm::dvec4 k[4], const glm::dvec4& l0, const glm::dvec4& l3, double lo, double hi) {
  double d[4][4], u[4], w[3][4];
  for (int c = 0; c < 4; ++c) {
    const double step = (l3[c] - l0[c]) / 3;
    d[0][c] = k[0][c] - l0[c];
    d[1][c] = k[1][c] - (l0[c] + step);
    d[2][c] = k[2][c] - (l3[c] - step);
    d[3][c] = k[3][c] - l3[c];
    u[c] = k[3][c] - k[0][c];
    for (int i = 0; i < 3; ++i) w[i][c] = k[i + 1][c] - k[i][c];
  }
  const double u2 = dot4(u, u), inv = u2 > 0 ? 1 / std::sqrt(u2) : 0.0;
  double along[4], across = 0;
  for (int i = 0; i < 4; ++i) {
    along[i] = dot4(u, d[i]) * inv;
    across = std::max(across, dot4(d[i], d[i]) - along[i] * along[i]);
  }
  const double peak = cubic_max_abs(along, lo, hi);
  return {peak * peak + across * (1 + 1e-12), std::max({dot4(w[0], w[0]), dot4(w[1], w[1]), dot4(w[2], w[2])})};
}

// tan(asin(x) + tau), +inf when that is not below a quarter turn.
double tan_of_sum(double x, double tau) {
  if (!(x < 0.99) || !(tau < 0.5)) return INFINITY;
  const double t1 = x / std::sqrt(1 - x * x), t2 = tau + tau * tau * tau;  // tan(tau) <= tau + tau^3 below 0.5
  const double den = 1 - t1 * t2;
  return den > 0 ? (t1 + t2) / den : INFINITY;
}

}  // namespace

void slerp_player_bounds(const Curve& c, std::span<const float> times, std::span<const float> values, double shift,
                         std::span<double> out) {
  std::fill(out.begin(), out.end(), INFINITY);
  const size_t segments = c.knots.size() - 1;
  if (c.mode != Mode::BezierSphere || c.form != Form::Bezier || c.knots.size() < 2 || times.size() < 2 ||
      out.size() + 1 != times.size() || values.size() != times.size() * 4)
    return;
  Walk walk(c);
  const double* knot = c.knots.data();
  size_t j = 0;
  for (size_t k = 0; k + 1 < times.size(); ++k) {
    const double t0 = times[k] + shift, t1 = times[k + 1] + shift;
    if (!(t0 >= knot[0] && t1 <= knot[segments] && t1 > t0)) continue;
    // The player: slerp from key k along the shorter arc (glTF Appendix C).
    glm::dvec4 p0 = unit(&values[k * 4]), p1 = unit(&values[(k + 1) * 4]);
    if (glm::dot(p0, p1) < 0) p1 = -p1;
    const double dp = glm::length(p0 - p1);
    if (!(dp <= kWidestChord)) continue;
    const double wp = kArcPerChord * dp, lmin = std::sqrt(1 - dp * dp / 4);  // |L| >= cos(W_p / 2)
    const double inv = 1 / (t1 - t0);
    while (j + 1 < segments && knot[j + 1] <= t0) ++j;
    double d2 = 0, chord2 = 0;
    for (size_t g = j; g < segments && knot[g] < t1; ++g) {
      const double a = knot[g], h = knot[g + 1] - a;
      const glm::dvec4* q = walk.segment(g);
      const double sign = glm::dot(q[0] + q[3], p0 + p1) < 0 ? -1.0 : 1.0;  // the curve's hemisphere
      const glm::dvec4 l0 = sign * (p0 + ((a - t0) * inv) * (p1 - p0)), l3 = sign * (p0 + ((a + h - t0) * inv) * (p1 - p0));
      const Stray st = segment_stray(q, l0, l3, std::max(0.0, (t0 - a) / h), std::min(1.0, (t1 - a) / h));
      d2 = std::max(d2, st.d2);
      chord2 = std::max(chord2, st.chord2);
    }
    if (!(chord2 <= kWidestChord * kWidestChord)) continue;
    const double arc = kArcPerChord * std::sqrt(chord2);
    const double e = tan_of_sum(std::sqrt(d2) / lmin, kNlerp * wp * wp * wp + kCasteljau * arc * arc * arc);
    out[k] = e * (1 + kRounding) + kRounding;
  }
}

}  // namespace interp
