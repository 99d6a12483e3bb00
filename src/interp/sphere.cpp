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

void slerp_segment(const Curve& c, size_t j, double* a) {
  const glm::dvec4 q0 = unit_key(c, int(j));
  glm::dvec4 q1 = unit_key(c, int(j) + 1);
  // Keys kept as authored: the shorter arc from this segment's first key (glTF Appendix C).
  if (c.options.keep_key_signs && glm::dot(q0, q1) < 0) q1 = -q1;
  // slerp as a rotation in the plane of q0 and q1: cos(s W) q0 + sin(s W) q_perp, where q_perp
  // is the unit vector of that plane orthogonal to q0 (Gram-Schmidt, fine for tiny W too).
  const double omega = arc_angle(q0, q1);
  const glm::dvec4 r = q1 - glm::dot(q0, q1) * q0;
  const double len = glm::length(r);
  const glm::dvec4 perp = len > 0 ? r / len : glm::dvec4(0.0);
  for (int k = 0; k < 4; ++k) {
    a[k] = q0[k];
    a[4 + k] = perp[k];
  }
  a[8] = len > 0 ? omega : 0.0;
}

// Control point A of a key q from the keys before and after it; B is A mirrored through the key.
glm::dvec4 control_a(const glm::dvec4& prev, const glm::dvec4& q, const glm::dvec4& next, double handle) {
  // seed: L_j = DoubleArc(Q_{j-1}, Q_j), A_j = BisectArc(L_j, Q_{j+1}) = (L_j + Q_{j+1}) / |..|
  const glm::dvec4 sum = double_arc(prev, q) + next;
  const double len = glm::length(sum);
  const glm::dvec4 seed_a = len > 1e-12 ? sum / len : q;  // prev and next both 90 deg off q
  return handle == 1.0 ? seed_a : slerp_arc(q, seed_a, handle);
}

void bezier_controls(const Curve& c, size_t j, glm::dvec4 out[4]) {
  const int i = int(j) + 1, n = key_count(c);
  const glm::dvec4 k[4] = {padded_quat(c, i - 1), padded_quat(c, i), padded_quat(c, i + 1), padded_quat(c, i + 2)};
  const double h = c.options.handle;
  out[0] = k[1];
  out[3] = k[2];
  out[1] = c.zero_first && j == 0 ? k[1] : control_a(k[0], k[1], k[2], h);
  // seed: B_j = DoubleArc(A_j, Q_j), A_j mirrored through Q_j
  out[2] = c.zero_last && i + 1 == n ? k[2] : double_arc(control_a(k[1], k[2], k[3], h), k[2]);
}

glm::dvec4 spherical_bezier(const glm::dvec4& q0, const glm::dvec4& a, const glm::dvec4& b,
                            const glm::dvec4& q1, double u) {
  // seed: de Casteljau on the sphere, three levels of slerp.
  const glm::dvec4 p1 = slerp_arc(q0, a, u), p2 = slerp_arc(a, b, u), p3 = slerp_arc(b, q1, u);
  const glm::dvec4 p4 = slerp_arc(p1, p2, u), p5 = slerp_arc(p2, p3, u);
  return slerp_arc(p4, p5, u);
}

}  // namespace interp

namespace interp {

namespace {

// slerp weights by series (Eberly, "A fast and accurate algorithm for computing SLERP", 2011):
// sin(t W) / sin W = sum_i c_i(t) (x - 1)^i with x = cos W, c_0 = t,
// c_i = c_{i-1} (t^2 - i^2) / (i (2 i + 1)). |c_i / c_{i-1}| < 1/2 and |x - 1| = 2 sin^2(W / 2),
// so term i is below r^i, r = sin^2(W / 2): no trigonometry, division or root per slerp.
constexpr int kMaxTerms = 16;
struct Inverses {
  double k[kMaxTerms + 1];
  constexpr Inverses() : k{} {
    for (int i = 1; i <= kMaxTerms; ++i) k[i] = 1.0 / (double(i) * (2 * i + 1));
  }
};
constexpr Inverses kInv;

// c_i(t) and, when D, dc_i/dt.
template <int N, bool D>
inline void series(double t, double* c, double* dc) {
  const double t2 = t * t;
  c[0] = t;
  if constexpr (D) dc[0] = 1;
  for (int i = 1; i < N; ++i) {
    const double g = (t2 - double(i * i)) * kInv.k[i];
    if constexpr (D) dc[i] = dc[i - 1] * g + c[i - 1] * (2 * t * kInv.k[i]);
    c[i] = c[i - 1] * g;
  }
}

template <int N>
inline double horner(const double* c, double y) {
  double r = c[N - 1];
  for (int i = N - 2; i >= 0; --i) r = r * y + c[i];
  return r;
}

// sum_i i c_i y^(i - 1), the derivative in y.
template <int N>
inline double horner_dy(const double* c, double y) {
  double r = (N - 1) * c[N - 1];
  for (int i = N - 2; i >= 1; --i) r = r * y + i * c[i];
  return r;
}

// The series of one u: weights of the arc's start (t = 1 - u) and end (t = u).
template <int N, bool D>
struct Weights {
  double c0[N], c1[N], d0[N], d1[N];
  explicit Weights(double u) {
    series<N, D>(1 - u, c0, d0);
    series<N, D>(u, c1, d1);
  }
};

// A point moving along the construction, and its derivative in u.
struct Moving {
  glm::dvec4 p, dp;
};

// slerp(a, b, u) = sin((1 - u) W) / sin W a + sin(u W) / sin W b for unit a, b; when D, the
// derivative in u with a and b moving too: the weights change with u and with x = a . b.
template <int N, bool D>
inline Moving slerp_series(const Weights<N, D>& w, const Moving& a, const Moving& b, double x) {
  const double y = x - 1;
  const double w0 = horner<N>(w.c0, y), w1 = horner<N>(w.c1, y);
  Moving r{w0 * a.p + w1 * b.p, glm::dvec4(0.0)};
  if constexpr (D) {
    const double dy = glm::dot(a.dp, b.p) + glm::dot(a.p, b.dp);
    const double dw0 = -horner<N>(w.d0, y) + horner_dy<N>(w.c0, y) * dy;
    const double dw1 = horner<N>(w.d1, y) + horner_dy<N>(w.c1, y) * dy;
    r.dp = dw0 * a.p + w0 * a.dp + dw1 * b.p + w1 * b.dp;
  }
  return r;
}

// seed: de Casteljau on the sphere, three levels of slerp, on the prepared segment
// {Q_j, A_j, B_{j+1}, Q_{j+1}, their three dots}.
template <int N, bool D>
void casteljau(const double* seg, double u, double* q, double* dq) {
  const Weights<N, D> w(u);
  Moving k[4];
  for (int i = 0; i < 4; ++i) k[i] = {glm::dvec4(seg[4 * i], seg[4 * i + 1], seg[4 * i + 2], seg[4 * i + 3]), glm::dvec4(0.0)};
  const Moving p1 = slerp_series<N, D>(w, k[0], k[1], seg[16]);
  const Moving p2 = slerp_series<N, D>(w, k[1], k[2], seg[17]);
  const Moving p3 = slerp_series<N, D>(w, k[2], k[3], seg[18]);
  const Moving p4 = slerp_series<N, D>(w, p1, p2, glm::dot(p1.p, p2.p));
  const Moving p5 = slerp_series<N, D>(w, p2, p3, glm::dot(p2.p, p3.p));
  const Moving p = slerp_series<N, D>(w, p4, p5, glm::dot(p4.p, p5.p));
  for (int i = 0; i < 4; ++i) q[i] = p.p[i];
  if constexpr (D)
    for (int i = 0; i < 4; ++i) dq[i] = p.dp[i];
}

template <bool D>
void casteljau_terms(const double* seg, double u, double* q, double* dq) {
  switch (int(seg[19])) {
    case 4: return casteljau<4, D>(seg, u, q, dq);
    case 6: return casteljau<6, D>(seg, u, q, dq);
    case 8: return casteljau<8, D>(seg, u, q, dq);
    case 11: return casteljau<11, D>(seg, u, q, dq);
    default: return casteljau<16, D>(seg, u, q, dq);
  }
}

}  // namespace

int bezier_exact_prepare(const glm::dvec4 q[4], double* seg) {
  // Every arc of the construction lies within the widest arc of the control polygon (the points
  // of a level sit on arcs between those of the level before), so that one sets the terms.
  double min_dot = 1;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) seg[4 * i + k] = q[i][k];
  for (int i = 0; i < 3; ++i) {
    seg[16 + i] = glm::dot(q[i], q[i + 1]);
    min_dot = std::min(min_dot, seg[16 + i]);
  }
  // Terms left out sum to below r^n / (1 - r), r = sin^2(W / 2) = (1 - cos W) / 2 of the widest
  // arc; the largest r for which that stays under 1e-16 with n terms.
  constexpr int kTerms[] = {4, 6, 8, 11, 16};
  constexpr double kWidest[] = {9.9e-5, 2.1e-3, 9.9e-3, 3.4e-2, 9.5e-2};
  const double r = (1 - min_dot) / 2;
  int terms = 0;
  for (int k = 0; k < 5 && !terms; ++k)
    if (r <= kWidest[k]) terms = kTerms[k];
  seg[19] = terms;
  return terms;
}

void bezier_exact(const double* seg, double u, double q[4], double dq[4]) {
  if (dq) casteljau_terms<true>(seg, u, q, dq);
  else casteljau_terms<false>(seg, u, q, nullptr);
}

}  // namespace interp
