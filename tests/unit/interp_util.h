#pragma once
// Helpers shared by the interp tests: tracks as plain vectors, building and sampling, and small
// reference implementations written from the formulas (never from src/interp/).
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include "interp/curve.h"

namespace itest {

using interp::Kind;
using interp::Mode;
using interp::Options;

struct Track {
  std::vector<float> times, values, in, out;
  int width = 1;
  Kind kind = Kind::Vector;
  interp::Keys keys() const { return {times, values, in, out, width, kind}; }
  size_t count() const { return times.size(); }
};

inline interp::Curve build(const Track& t, Mode m, const Options& o = {}) {
  interp::Curve c;
  const std::string e = interp::build_curve(t.keys(), m, o, &c);
  EXPECT_EQ(e, "") << "mode " << interp::mode_name(m);
  return c;
}

inline std::vector<float> sample(const interp::Curve& c, const std::vector<double>& times,
                                 std::vector<float>* deriv = nullptr) {
  std::vector<float> v(times.size() * c.width);
  if (deriv) deriv->assign(v.size(), 0.0f);
  interp::SampleJob job;
  job.curve = &c;
  job.times = times;
  job.values = v;
  if (deriv) job.derivatives = *deriv;
  EXPECT_TRUE(job.run());
  return v;
}

inline std::vector<float> at(const interp::Curve& c, double t, std::vector<float>* deriv = nullptr) {
  return sample(c, {t}, deriv);
}

// Deterministic numbers in [0, 1) (a fixed LCG, so every platform sees the same tracks).
struct Rng {
  uint64_t s;
  explicit Rng(uint64_t seed) : s(seed * 6364136223846793005ull + 1442695040888963407ull) {}
  double next() {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) / double(1ull << 53);
  }
  double range(double lo, double hi) { return lo + (hi - lo) * next(); }
};

// Uneven increasing times starting at t0.
inline std::vector<float> uneven_times(int n, Rng& r, float t0 = 0.25f) {
  std::vector<float> t(n);
  double x = t0;
  for (int i = 0; i < n; ++i) {
    t[i] = float(x);
    x += r.range(0.2, 1.0);
  }
  return t;
}

// Unit quaternion (x, y, z, w) rotating by angle about a unit axis.
inline glm::dvec4 axis_angle(glm::dvec3 axis, double angle) {
  axis = glm::normalize(axis);
  return {axis * std::sin(angle / 2), std::cos(angle / 2)};
}

// A wandering rotation track: each key a moderate random turn away from the previous one, with
// random signs (so hemisphere alignment matters).
inline Track rotation_track(int n, uint64_t seed, double max_step = 1.2) {
  Rng r(seed);
  Track t;
  t.width = 4;
  t.kind = Kind::Rotation;
  t.times = uneven_times(n, r);
  glm::dvec4 q(0, 0, 0, 1);
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      const glm::dvec4 d = axis_angle({r.range(-1, 1), r.range(-1, 1), r.range(-1, 1)}, r.range(0.1, max_step));
      // Hamilton product d * q in (x, y, z, w)
      const glm::dvec3 dv(d), qv(q);
      const glm::dvec3 v = d.w * qv + q.w * dv + glm::cross(dv, qv);
      q = glm::normalize(glm::dvec4(v, d.w * q.w - glm::dot(dv, qv)));
    }
    const double sign = r.next() < 0.3 ? -1.0 : 1.0;
    for (int c = 0; c < 4; ++c) t.values.push_back(float(sign * q[c]));
  }
  return t;
}

inline Track vector_track(int n, int width, uint64_t seed) {
  Rng r(seed);
  Track t;
  t.width = width;
  t.times = uneven_times(n, r);
  for (int i = 0; i < n * width; ++i) t.values.push_back(float(r.range(-2, 2)));
  return t;
}

inline glm::dvec4 q4(const std::vector<float>& v, size_t i = 0) {
  return {v[i * 4], v[i * 4 + 1], v[i * 4 + 2], v[i * 4 + 3]};
}

// Distance between two quaternions as rotations (sign ignored), component-wise.
inline double rot_dist(const glm::dvec4& a, const glm::dvec4& b) {
  const glm::dvec4 d1 = glm::abs(a - b), d2 = glm::abs(a + b);
  return std::min(std::max({d1.x, d1.y, d1.z, d1.w}), std::max({d2.x, d2.y, d2.z, d2.w}));
}

// Reference slerp, written from the seed's formula in long double; b flipped to a's hemisphere
// when short is set.
inline glm::dvec4 ref_slerp(glm::dvec4 a, glm::dvec4 b, double u, bool shortest) {
  long double dot = 0;
  for (int i = 0; i < 4; ++i) dot += (long double)a[i] * b[i];
  if (shortest && dot < 0) {
    b = -b;
    dot = -dot;
  }
  if (dot > 1) dot = 1;
  const long double w = std::acos(dot);
  if (w < 1e-12L) return glm::normalize(a + u * (b - a));
  glm::dvec4 r;
  for (int i = 0; i < 4; ++i)
    r[i] = double((std::sin((1 - u) * w) * a[i] + std::sin(u * w) * b[i]) / std::sin(w));
  return r;
}

inline glm::dvec4 mul(const glm::dvec4& a, const glm::dvec4& b) {  // Hamilton product, (x, y, z, w)
  const glm::dvec3 av(a), bv(b);
  return {a.w * bv + b.w * av + glm::cross(av, bv), a.w * b.w - glm::dot(av, bv)};
}
inline glm::dvec4 conj(const glm::dvec4& a) { return {-a.x, -a.y, -a.z, a.w}; }

// The seed's spherical Bezier from q[j] to q[j + 1] of padded unit keys q (hemisphere-aligned,
// a virtual key at each end, so key k is q[k + 1]): L = Q_j Q_{j-1}^-1 Q_j (the product form of
// DoubleArc), A = slerp(Q_j, (L + Q_{j+1}) / |..|, handle), B_{j+1} = Q_{j+1} A_{j+1}^-1 Q_{j+1},
// de Casteljau by slerp (long double slerps).
inline glm::dvec4 seed_bezier(const std::vector<glm::dvec4>& q, int j, double u, double handle = 1.0) {
  auto A = [&](int k) {
    const glm::dvec4 L = mul(mul(q[k], conj(q[k - 1])), q[k]);
    const glm::dvec4 seed = glm::normalize(L + q[k + 1]);
    return handle == 1.0 ? seed : ref_slerp(q[k], seed, handle, false);
  };
  const glm::dvec4 a = A(j), a1 = A(j + 1);
  const glm::dvec4 b = mul(mul(q[j + 1], conj(a1)), q[j + 1]);
  auto s = [&](const glm::dvec4& x, const glm::dvec4& y) { return ref_slerp(x, y, u, false); };
  const glm::dvec4 p1 = s(q[j], a), p2 = s(a, b), p3 = s(b, q[j + 1]);
  return s(s(p1, p2), s(p2, p3));
}

// The keys as the seed's construction sees them: unit, hemisphere-aligned, with a virtual key
// beyond each end by DoubleArc (the reflection of the neighbour), q[0] and q[n + 1].
inline std::vector<glm::dvec4> padded_keys(const Track& t) {
  std::vector<glm::dvec4> q(t.count() + 2);
  for (size_t k = 0; k < t.count(); ++k) {
    glm::dvec4 x = glm::normalize(q4(t.values, k));
    if (k > 0 && glm::dot(x, q[k]) < 0) x = -x;
    q[k + 1] = x;
  }
  const size_t n = t.count();
  q[0] = 2 * glm::dot(q[2], q[1]) * q[1] - q[2];
  q[n + 1] = 2 * glm::dot(q[n - 1], q[n]) * q[n] - q[n - 1];
  return q;
}

// Catmull-Rom on scalars written from the formula, with linearly extrapolated end keys.
inline double ref_catmull_rom(const std::vector<float>& t, const std::vector<double>& v, double x) {
  const size_t n = t.size();
  size_t j = 0;
  while (j + 2 < n && x >= t[j + 1]) ++j;
  auto key_t = [&](long k) { return k < 0 ? 2.0 * t[0] - t[1] : k >= long(n) ? 2.0 * t[n - 1] - t[n - 2] : double(t[k]); };
  auto key_v = [&](long k) { return k < 0 ? 2 * v[0] - v[1] : k >= long(n) ? 2 * v[n - 1] - v[n - 2] : v[k]; };
  auto m = [&](long k) { return (key_v(k + 1) - key_v(k - 1)) / (key_t(k + 1) - key_t(k - 1)); };
  const double h = key_t(j + 1) - key_t(j), s = (x - key_t(j)) / h;
  return (2 * s * s * s - 3 * s * s + 1) * key_v(j) + (s * s * s - 2 * s * s + s) * h * m(j) +
         (-2 * s * s * s + 3 * s * s) * key_v(j + 1) + (s * s * s - s * s) * h * m(j + 1);
}

inline std::vector<Mode> vector_modes() {
  return {Mode::Step, Mode::Linear, Mode::FiniteDifference, Mode::Cardinal, Mode::CatmullRom,
          Mode::KochanekBartels};
}
inline std::vector<Mode> rotation_modes() {
  return {Mode::Step,       Mode::Linear,          Mode::Slerp,        Mode::FiniteDifference,
          Mode::Cardinal,   Mode::CatmullRom,      Mode::KochanekBartels, Mode::BezierSphere,
          Mode::Euler};
}

}  // namespace itest
