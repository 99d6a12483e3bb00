#pragma once
// Internal to src/interp/: how build_curve() lays out a curve and how a segment is prepared from
// it, shared by the files of the room.
#include <cstring>
#include <functional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "interp/curve.h"

namespace interp {

// ---- The keys as evaluated (curve.cpp, hermite.cpp) ----
// Padded key index i: 0 is the virtual key before the first, 1..count the keys, count + 1 the
// virtual key after the last. Rotations in double, normalized, with the hemisphere sign of
// Curve::keys (vectors are their float keys; euler curves their unwrapped angles, Curve::angles).
inline int key_count(const Curve& c) { return int(c.knots.size()); }
double padded_time(const Curve& c, int i);
glm::dvec4 padded_quat(const Curve& c, int i);              // rotations
glm::dvec4 unit_key(const Curve& c, int k);                 // key k (0-based), normalized

// Virtual keys of an open curve (count >= 2): the time one segment beyond each end; linear
// extrapolation of the values, or for unit quaternions DoubleArc (the second key reflected through
// the first). Of a loop: the keys next to the seam, where f(t + period) = sign * f(t) + offset.
// first and second are padded keys 1, 2; last and before_last are count, count - 1 (width each).
void pad_linear(const double* first, const double* second, const double* before_last, const double* last,
                int width, double* pad_before, double* pad_after);
void pad_cyclic(const double* second, const double* before_last, int width, double sign, const double* offset,
                double* pad_before, double* pad_after);
void pad_times(Curve* c);  // pad_times from the knots: one segment beyond (open) or across the seam

// ---- Per segment (segment.cpp): what a segment prepares on first use ----
// Segment j runs from key j to key j + 1. segment_data returns its prepared doubles, preparing and
// caching them on first use: 1 / duration, then by form
//   Slerp              q0 (4), q_perp (4), omega                       (kSlerpStride)
//   Hermite(Normalized) power basis [power][component], 4 * width (not cubicspline: its
//                       coefficients come from its keys per batch, see sample.cpp)
//   Bezier, Euler      P, then the exact data (P = 0) or P fitted pieces (fit.cpp)
const double* prepare_segment(const Curve& c, size_t j);
inline const double* segment_data(const Curve& c, size_t j) {
  const int64_t at = c.cache_at[j];
  return at >= 0 ? c.cache.data() + at : prepare_segment(c, j);
}
constexpr int kSlerpStride = 9;

// Every segment prepared at once (a batch that reaches most of them: a --report's probes, a
// dense first pass), the same data as segment by segment; only for an empty cache.
void prepare_all_segments(const Curve& c);

// Sampling runs bezier-sphere and euler compiled for AVX2 where the CPU has it (sample.cpp);
// false: the SSE2 build everywhere, which must give the same bits (tests compare the two).
extern bool sample_avx2;

// ---- Hermite modes (hermite.cpp) ----
bool is_hermite(Mode m);
// The coefficients of every segment of a Hermite-mode curve (not cubicspline), segment j's at
// cache + j * stride + 1, each the same bits as hermite_segment's.
void hermite_all(const Curve& c, double* cache, size_t stride);
// Power-basis coefficients in s of segment j of a Hermite mode or cubicspline curve, [power]
// [component] (4 * width doubles); angles: the euler angle curve of mode `curve`.
void hermite_segment(const Curve& c, Mode curve, size_t j, double* coefs);
// Hermite (glTF 2.0 Appendix C): (2s^3-3s^2+1) v0 + (s^3-2s^2+s) h m0 + (-2s^3+3s^2) v1
// + (s^3-s^2) h m1, collected by powers of s (coefficient k at a[k * w]).
inline void hermite_powers(double v0, double v1, double h, double m0, double m1, double* a, int w) {
  a[0] = v0;
  a[w] = h * m0;
  a[2 * w] = 3 * (v1 - v0) - 2 * h * m0 - h * m1;
  a[3 * w] = 2 * (v0 - v1) + h * m0 + h * m1;
}
// glTF CUBICSPLINE segment j: b_j (out of key j) and a_{j+1} (in of key j + 1), per second.
inline void cubicspline_segment(const Curve& c, size_t j, int w, double* a) {
  const double h = c.knots[j + 1] - c.knots[j];
  const float* v0 = c.keys.data() + j * w;
  const float* m0 = c.out_tangents.data() + j * w;
  const float* m1 = c.in_tangents.data() + (j + 1) * w;
  for (int k = 0; k < w; ++k) hermite_powers(v0[k], v0[w + k], h, m0[k], m1[k], a + k, w);
}

// ---- The quaternion sphere (sphere.cpp). Unit quaternions, glm::dvec4 in glTF order (x, y, z, w) ----
glm::dvec4 slerp_arc(const glm::dvec4& a, const glm::dvec4& b, double u);  // along the arc as given
glm::dvec4 double_arc(const glm::dvec4& p, const glm::dvec4& q);           // p reflected through q
void slerp_segment(const Curve& c, size_t j, double* out);                 // kSlerpStride doubles
// Control point A of key q from its neighbours (B is A mirrored through q, double_arc(A, q)).
glm::dvec4 control_a(const glm::dvec4& prev, const glm::dvec4& q, const glm::dvec4& next, double handle);
// Control points of segment j of the seed's Bezier on the sphere: Q_j, A_j, B_{j+1}, Q_{j+1}.
void bezier_controls(const Curve& c, size_t j, glm::dvec4 out[4]);
glm::dvec4 spherical_bezier(const glm::dvec4& q0, const glm::dvec4& a, const glm::dvec4& b,
                            const glm::dvec4& q1, double u);
// The same construction per sample without trigonometry (slerp weights by series), to 1e-16:
// bezier_exact_prepare lays out kBezierExact doubles {Q_j, A_j, B_{j+1}, Q_{j+1}, their dots,
// terms} and returns the series terms, 0 when the control polygon is too wide for the series
// (an arc over 0.6 rad); bezier_exact gives the rotation at u and, when dq is given, d/du.
constexpr int kBezierExact = 20;
int bezier_exact_prepare(const glm::dvec4 q[4], double* seg);
void bezier_exact(const double* seg, double u, double q[4], double dq[4]);

// sin and cos of x for |x| <= omega, omega <= pi/2, by their Taylor series, Horner in x^2, cut
// where the first omitted term is below 1e-11 on the whole range:
//   omega <= 1/16 (under 7 degrees of rotation per slerp segment): to x^5 and x^6 (7e-13, 6e-15)
//   omega <= 1/2  (under 57 degrees):                               to x^9 and x^10 (1.2e-11, 5e-13)
//   otherwise:                                                      to x^15 and x^16 (6e-12, 5e-13)
// Exactly 0 and 1 at x = 0.
constexpr double kSmallArc = 1.0 / 16, kShortArc = 0.5, kQuarterTurn = 1.5707963267948966;
inline void sin_cos(double x, double omega, double* s, double* c) {
  constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880,
                   s11 = -1.0 / 39916800, s13 = 1.0 / 6227020800, s15 = -1.0 / 1307674368000;
  constexpr double c2 = -1.0 / 2, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320, c10 = -1.0 / 3628800,
                   c12 = 1.0 / 479001600, c14 = -1.0 / 87178291200, c16 = 1.0 / 20922789888000;
  const double z = x * x;
  if (omega <= kSmallArc) {
    *s = x + x * z * (s3 + z * s5);
    *c = 1 + z * (c2 + z * (c4 + z * c6));
  } else if (omega <= kShortArc) {
    *s = x + x * z * (s3 + z * (s5 + z * (s7 + z * s9)));
    *c = 1 + z * (c2 + z * (c4 + z * (c6 + z * (c8 + z * c10))));
  } else {
    *s = x + x * z * (s3 + z * (s5 + z * (s7 + z * (s9 + z * (s11 + z * (s13 + z * s15))))));
    *c = 1 + z * (c2 + z * (c4 + z * (c6 + z * (c8 + z * (c10 + z * (c12 + z * (c14 + z * c16)))))));
  }
}

// ---- Fitted rotation segments (fit.cpp): bezier-sphere and euler ----
// Their segment data is P = 0 then the exact curve's own data (evaluated per sample), or P >= 1
// pieces of kFitPiece doubles (see fitted_value): polynomials of degree 6 in
// x = (s - s_lo) / (s_hi - s_lo) - 1/2, normalized, within kFitTolerance per component of the
// exact curve. A segment is evaluated per sample when Options::sample_rate says it will see fewer
// than kFitWorth samples; otherwise it is fitted.
constexpr int kFitDegree = 6;
constexpr double kFitTolerance = 1e-7;
constexpr double kFitCenter = 0.5;
constexpr double kFitWorth = 24;  // a fit costs about 20 (gentle) to 50 (fast segments) exact samples
constexpr int kFitPiece = 2 + 12 + 8;  // s_lo, 1 / length, a0..a2 (double), a3..a6 (float)
bool fit_per_sample(const Curve& c, size_t j);  // evaluate segment j per sample rather than fit it
// The exact curve at u in [0, 1] and, when derivative is given and the curve has them, d/du.
using ExactRotation = std::function<glm::dvec4(double u, glm::dvec4* derivative)>;
// Appends P and the pieces; v0, v1, d0, d1: values and d/du at u = 0 and 1.
void fit_segment(const ExactRotation& exact, bool derivatives, const glm::dvec4& v0, const glm::dvec4& v1,
                 const glm::dvec4& d0, const glm::dvec4& d1, Cache* out);
void bezier_segment(const Curve& c, size_t j, Cache* out);  // appends segment j's data

// r / |r| for r within about 1e-4 of the unit sphere: one Newton step for 1 / sqrt(|r|^2) from 1,
// off by 3/8 (|r|^2 - 1)^2 (below 1e-13 for a fit within 1e-7 of unit quaternions).
inline double near_unit_scale(double len2) { return 1.5 - 0.5 * len2; }

// A fitted piece is p(x) = (a0 + a1 x + a2 x^2) + x^3 (a3 + a4 x + a5 x^2 + a6 x^3), each a_k
// four components, |x| <= 1/2. The second group is below ~5e-3 in any piece the fit accepts (a
// piece turns less than ~0.6 rad), so float holds it to 1e-9; each group is evaluated four
// components at a time (GCC vector types: plain IEEE arithmetic, no fused multiply-add, so the
// same bits in 2 SSE or 1 AVX register per group). The fit's error is measured with this same
// evaluation.
using Float4 = float __attribute__((vector_size(16)));
using Double4 = double __attribute__((vector_size(32)));
template <class V>
inline void load(V* v, const void* p) {
  std::memcpy(v, p, sizeof *v);
}
// The float group t and the double coefficients a0, a1, a2 of a piece.
struct PieceCoefs {
  Float4 h[4];
  Double4 a[3];
};
inline void load_piece(const double* piece, PieceCoefs* c) {
  const char* h = reinterpret_cast<const char*>(piece + 14);
  for (int k = 0; k < 4; ++k) load(&c->h[k], h + 16 * k);
  for (int k = 0; k < 3; ++k) load(&c->a[k], piece + 2 + 4 * k);
}
inline void fitted_value(const double* piece, double x, Double4* r) {
  PieceCoefs c;
  load_piece(piece, &c);
  const float xf = float(x), x2f = xf * xf;
  const Float4 t = (c.h[0] + c.h[1] * xf) + x2f * (c.h[2] + c.h[3] * xf);
  const double x2 = x * x;
  *r = (c.a[0] + c.a[1] * x) + x2 * (c.a[2] + x * Double4{t[0], t[1], t[2], t[3]});
}
// fitted_value's operations on 128-bit halves, for code built without AVX: there GCC keeps a
// four-lane x used twice on the stack (two 8-byte stores read back as 16-byte loads, which store
// forwarding cannot serve), a stall in every sample's chain.
using Double2 = double __attribute__((vector_size(16)));
inline void fitted_value_sse2(const double* piece, double x, Double2 r[2]) {
  PieceCoefs c;
  load_piece(piece, &c);
  const float xf = float(x), x2f = xf * xf;
  const Float4 t = (c.h[0] + c.h[1] * xf) + x2f * (c.h[2] + c.h[3] * xf);
  const double x2 = x * x;
  Double2 a[3][2];
  for (int k = 0; k < 3; ++k)
    for (int h = 0; h < 2; ++h) load(&a[k][h], piece + 2 + 4 * k + 2 * h);
  for (int h = 0; h < 2; ++h) r[h] = (a[0][h] + a[1][h] * x) + x2 * (a[2][h] + x * Double2{t[2 * h], t[2 * h + 1]});
}
// p'(x) = (a1 + 2 a2 x) + x^2 (3 a3 + 4 a4 x + 5 a5 x^2 + 6 a6 x^3), in the same two groups.
inline void fitted_derivative(const double* piece, double x, Double4* q) {
  PieceCoefs c;
  load_piece(piece, &c);
  const float xf = float(x), x2f = xf * xf;
  const Float4 t = (3 * c.h[0] + 4 * c.h[1] * xf) + x2f * (5 * c.h[2] + 6 * c.h[3] * xf);
  const double x2 = x * x;
  *q = (c.a[1] + 2 * c.a[2] * x) + x2 * Double4{t[0], t[1], t[2], t[3]};
}
// Power-basis coefficients m ([power][component], degree 6) as a piece's a0..a6.
inline void store_fitted(const double m[28], double* piece) {
  std::memcpy(piece + 2, m, 12 * sizeof(double));
  float hi[16];
  for (int i = 0; i < 16; ++i) hi[i] = float(m[12 + i]);
  std::memcpy(piece + 14, hi, sizeof hi);
}

// ---- Euler curves (euler.cpp) ----
// Unwrapped angles of every key into c->angles (padded, 3 each; a key's exact on first use,
// euler_keys.h), from the normalized authored keys; the first and last key of c->keys take the
// sign of the curve there.
void build_euler(Curve* c);
constexpr int kEulerStride = 12 + 6 + 1;  // angle coefs [power][axis], cos and sin at s = 0, bound
void euler_segment(const Curve& c, size_t j, Cache* out);  // appends segment j's data
// The rotation (x, y, z, w) at s of the exact data, and its derivative in s when d is given.
void euler_eval(const double* seg, const math::EulerOrder& order, double s, double q[4], double d[4]);
// The curve's value at key k (not the last), what a sample landing on it gives: the key, with the
// sign of the angle curves there (the same bits as preparing segment k and evaluating s = 0).
void euler_at_key(const Curve& c, size_t k, float v[4]);

}  // namespace interp
