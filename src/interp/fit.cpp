// Rotation curves without a cheap closed form per sample: bezier-sphere (six slerps; sphere.cpp
// does them by series, ~200 flops) and euler (three sines and cosines and two products). A
// segment sampled often enough becomes, on first use, a normalized polynomial whose error is
// measured against the exact curve, and then costs a degree-6 polynomial per sample.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>

#include "interp/build.h"

namespace interp {

namespace {

constexpr int kD = kFitDegree;
constexpr int kMaxDepth = 12;  // at most 4096 pieces per key segment
using Coefs = std::array<double, (kD + 1) * 4>;
using Piece = std::array<double, kFitPiece>;

// The piece of coefficients a on [lo, hi] as sampling sees it.
Piece make_piece(const Coefs& a, double lo, double hi) {
  Piece p{};
  p[0] = lo;
  p[1] = 1 / (hi - lo);
  store_fitted(a.data(), p.data());
  return p;
}

// (This file is built for SSE2: fitted_value_sse2, the same operations as sampling's.)
glm::dvec4 eval(const Piece& p, double s) {
  Double2 r[2];
  fitted_value_sse2(p.data(), (s - p[0]) * p[1] - kFitCenter, r);
  return {r[0][0], r[0][1], r[1][0], r[1][1]};
}

glm::dvec4 near_unit(const glm::dvec4& r) { return r * near_unit_scale(glm::dot(r, r)); }

double max_abs(const glm::dvec4& d) { return std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z), std::abs(d.w)}); }

// Newton divided differences over nodes z (repeated nodes take the derivative in f), then the
// Newton form p = a_0 + (s - z_0)(a_1 + (s - z_1)(a_2 + ...)) expanded into powers of
// y = s - 1/2, innermost factor first: P <- P (y + 1/2 - z_k) + a_k.
Coefs interpolate(const std::array<double, kD + 1>& z, const std::array<glm::dvec4, kD + 1>& f,
                  const std::array<glm::dvec4, kD + 1>& derivative) {
  std::array<glm::dvec4, kD + 1> a = f;
  for (int k = 1; k <= kD; ++k)
    for (int i = kD; i >= k; --i)
      a[i] = z[i] == z[i - k] ? derivative[i] : (a[i] - a[i - 1]) / (z[i] - z[i - k]);
  Coefs m{};
  for (int comp = 0; comp < 4; ++comp) m[comp] = a[kD][comp];
  for (int k = kD - 1; k >= 0; --k) {
    const double c = kFitCenter - z[k];
    for (int i = kD - k; i >= 0; --i)
      for (int comp = 0; comp < 4; ++comp) m[i * 4 + comp] = (i > 0 ? m[(i - 1) * 4 + comp] : 0.0) + c * m[i * 4 + comp];
    for (int comp = 0; comp < 4; ++comp) m[comp] += a[k][comp];
  }
  return m;
}

// Fits one segment of a rotation curve (u in [0, 1]) into pieces appended to *out.
struct Fitter {
  const ExactRotation& exact;
  bool derivatives;  // exact() gives derivatives (in u) too
  Cache* out;
  int pieces = 0;

  double error(const Piece& p, double u) const { return max_abs(near_unit(eval(p, u)) - exact(u, nullptr)); }

  void push(const Piece& p) {
    out->insert(out->end(), p.begin(), p.end());
    ++pieces;
  }

  // The piece [lo, hi] from its ends (values and derivatives in u) and its quarter points v[1..3];
  // the error of this interpolant peaks near the odd eighths of the piece.
  static Coefs hermite(double lo, double hi, const glm::dvec4 v[5], const glm::dvec4& d_lo, const glm::dvec4& d_hi) {
    const std::array<double, kD + 1> z = {0, 0, 0.25, 0.5, 0.75, 1, 1};
    const std::array<glm::dvec4, kD + 1> f = {v[0], v[0], v[1], v[2], v[3], v[4], v[4]};
    std::array<glm::dvec4, kD + 1> d{};
    d[1] = (hi - lo) * d_lo;
    d[6] = (hi - lo) * d_hi;
    return interpolate(z, f, d);
  }

  // One piece when it is within the tolerance at the odd eighths (with a margin for the points
  // between); else two halves, which reuse those eighths as their quarter points and take the
  // derivative at u = 1/2 from exact().
  bool hermite_pieces(const glm::dvec4& v0, const glm::dvec4& v1, const glm::dvec4& d0, const glm::dvec4& d1) {
    glm::dvec4 v[9];
    v[0] = v0;
    v[8] = v1;
    for (int k = 1; k < 8; ++k) v[k] = exact(k / 8.0, nullptr);
    const glm::dvec4 whole[5] = {v[0], v[2], v[4], v[6], v[8]};
    const Piece a = make_piece(hermite(0, 1, whole, d0, d1), 0, 1);
    double err = 0;
    for (int k = 1; k < 8; k += 2) err = std::max(err, max_abs(near_unit(eval(a, k / 8.0)) - v[k]));
    if (err <= kFitTolerance / 2) {
      push(a);
      return true;
    }
    if (!derivatives) return false;
    glm::dvec4 dm;
    exact(0.5, &dm);
    const Piece left = make_piece(hermite(0, 0.5, v, d0, dm), 0, 0.5);
    const Piece right = make_piece(hermite(0.5, 1, v + 4, dm, d1), 0.5, 1);
    err = 0;
    for (double u : {1 / 16.0, 5 / 16.0}) err = std::max(err, error(left, u));
    for (double u : {9 / 16.0, 13 / 16.0}) err = std::max(err, error(right, u));
    if (!(err <= kFitTolerance / 2)) return false;
    push(left);
    push(right);
    return true;
  }

  // Chebyshev-Lobatto points of [lo, hi], halved until within kFitTolerance at the points
  // between the nodes.
  void piece(double lo, double hi, int depth) {
    std::array<double, kD + 1> x;
    std::array<glm::dvec4, kD + 1> f, none{};
    for (int i = 0; i <= kD; ++i) {
      // Chebyshev-Lobatto points mapped to [0, 1]: x_i = (1 - cos(i pi / D)) / 2
      x[i] = i == 0 ? 0.0 : i == kD ? 1.0 : (1 - std::cos(i * M_PI / kD)) / 2;
      f[i] = exact(lo + (hi - lo) * x[i], nullptr);
    }
    const Piece a = make_piece(interpolate(x, f, none), lo, hi);
    double err = 0;
    for (int i = 0; i < kD; ++i) err = std::max(err, error(a, lo + (hi - lo) * (x[i] + x[i + 1]) / 2));
    if (!(err <= kFitTolerance) && depth < kMaxDepth) {
      const double mid = (lo + hi) / 2;
      piece(lo, mid, depth + 1);
      piece(mid, hi, depth + 1);
      return;
    }
    push(a);
  }
};

// The tangent at a pointing to b, as long as the arc: log_a(b).
glm::dvec4 log_map(const glm::dvec4& a, const glm::dvec4& b) {
  const double d = glm::dot(a, b);
  const glm::dvec4 r = b - d * a;
  const double len = glm::length(r);
  return len > 0 ? r * (std::atan2(len, d) / len) : glm::dvec4(0.0);
}

}  // namespace

bool fit_per_sample(const Curve& c, size_t j) {
  const double rate = c.options.sample_rate, duration = c.knots[j + 1] - c.knots[j];
  return rate > 0 && rate * duration < kFitWorth;
}

void fit_segment(const ExactRotation& exact, bool derivatives, const glm::dvec4& v0, const glm::dvec4& v1,
                 const glm::dvec4& d0, const glm::dvec4& d1, Cache* out) {
  const size_t head = out->size();
  out->push_back(1);
  Fitter f{exact, derivatives, out};
  if (!f.hermite_pieces(v0, v1, d0, d1)) {
    f.piece(0.0, 0.5, 1);
    f.piece(0.5, 1.0, 1);
  }
  (*out)[head] = f.pieces;
}

void bezier_segment(const Curve& c, size_t j, Cache* out) {
  glm::dvec4 q[4];
  bezier_controls(c, j, q);
  double series[kBezierExact];
  const bool narrow = bezier_exact_prepare(q, series) > 0;
  // The series needs a narrow control polygon, so wider ones are always fitted.
  if (narrow && fit_per_sample(c, j)) {
    out->push_back(0);
    out->insert(out->end(), series, series + kBezierExact);
    return;
  }
  const ExactRotation exact = [&](double u, glm::dvec4* derivative) {
    if (!narrow) return spherical_bezier(q[0], q[1], q[2], q[3], u);
    double r[4], d[4];
    bezier_exact(series, u, r, derivative ? d : nullptr);
    if (derivative) *derivative = {d[0], d[1], d[2], d[3]};
    return glm::dvec4(r[0], r[1], r[2], r[3]);
  };
  // The construction leaves Q_j along 3 log_Qj(A_j) per unit of u and reaches Q_{j+1} along
  // -3 log_Qj+1(B_j+1).
  fit_segment(exact, narrow, q[0], q[3], 3.0 * log_map(q[0], q[1]), -3.0 * log_map(q[3], q[2]), out);
}

}  // namespace interp
