// bezier-sphere against the seed's construction written out here, on great circles where its
// angle is a known polynomial, and its continuity; cubic rotation modes' derivatives.
#include <glm/gtc/quaternion.hpp>

#include "interp_util.h"

using namespace itest;

namespace {

// Keys on one great circle: rotations about one axis by k * step at uniform times.
Track circle_track(int n, double step, glm::dvec3 axis) {
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  for (int k = 0; k < n; ++k) {
    t.times.push_back(0.5f * k);
    const glm::dvec4 q = axis_angle(axis, k * step);
    for (int c = 0; c < 4; ++c) t.values.push_back(float(q[c]));
  }
  return t;
}

}  // namespace

TEST(InterpBezierSphere, DoubleArcProductFormEqualsReflection) {
  // seed-notes.md: DoubleArc(p, q) = 2 (p . q) q - p = q p^-1 q (the slide's middle form is wrong).
  Rng r(3);
  for (int i = 0; i < 20; ++i) {
    const glm::dvec4 p = axis_angle({r.range(-1, 1), r.range(-1, 1), r.range(-1, 1)}, r.range(-3, 3));
    const glm::dvec4 q = axis_angle({r.range(-1, 1), r.range(-1, 1), r.range(-1, 1)}, r.range(-3, 3));
    const glm::dvec4 reflect = 2 * glm::dot(p, q) * q - p;
    EXPECT_LT(glm::length(reflect - mul(mul(q, conj(p)), q)), 1e-12);
    EXPECT_GT(glm::length((2 * glm::dot(p, q) * p - q) - reflect), 1e-3);  // the slide's typo differs
  }
}

TEST(InterpBezierSphere, MatchesTheSeedsConstruction) {
  const Track t = rotation_track(9, 11, 1.0);
  interp::Curve c = build(t, Mode::BezierSphere);
  const std::vector<glm::dvec4> q = padded_keys(t);
  const size_t n = t.count();
  double worst = 0;
  for (size_t j = 0; j + 1 < n; ++j)
    for (int i = 1; i < 50; ++i) {
      const double u = i / 50.0;
      const double time = t.times[j] + u * (double(t.times[j + 1]) - t.times[j]);
      worst = std::max(worst, glm::length(q4(at(c, time)) - seed_bezier(q, int(j) + 1, u)));
    }
  EXPECT_LT(worst, 1e-6);
}

TEST(InterpBezierSphere, GreatCircleAngleIsTheBezierOfItsHandles) {
  // On a great circle at uniform spacing the control points sit at angles 0, h d, (1 - h) d, d
  // along the circle (d = one step), so the angle is the 1-D Bezier
  // d (3 h u (1-u)^2 + 3 (1 - h) u^2 (1 - u) + u^3): handle 1/3 is uniform slerp, the seed's
  // handle 1 overshoots to 3x the chord speed at the keys.
  const double step = 0.6;
  const glm::dvec3 axis(0.36, 0.48, 0.8);
  const Track t = circle_track(8, step, axis);
  for (double h : {1.0, 1.0 / 3, 0.6}) {
    Options o;
    o.handle = h;
    interp::Curve c = build(t, Mode::BezierSphere, o);
    for (size_t j = 0; j + 1 < t.count(); ++j)
      for (double u : {0.1, 0.25, 0.5, 0.7, 0.95}) {
        const glm::dvec4 got = q4(at(c, 0.5 * j + 0.5 * u));
        const double ang = step * (j + 3 * h * u * (1 - u) * (1 - u) + 3 * (1 - h) * u * u * (1 - u) + u * u * u);
        EXPECT_LT(rot_dist(got, axis_angle(axis, ang)), 1e-6) << "handle " << h << " j " << j << " u " << u;
        // On the circle: no component off the plane spanned by (axis, 0) and (0, 0, 0, 1).
        const glm::dvec3 v(got);
        EXPECT_LT(glm::length(v - glm::dot(v, axis) * axis), 1e-6);
      }
  }
}

TEST(InterpBezierSphere, TangentDirectionsAgreeAcrossKeys) {
  const Track t = rotation_track(10, 21, 1.0);
  for (double h : {1.0, 1.0 / 3}) {
    Options o;
    o.handle = h;
    interp::Curve c = build(t, Mode::BezierSphere, o);
    for (size_t k = 1; k + 1 < t.count(); ++k) {
      const double e = 1e-4;
      const std::vector<float> v = sample(c, {t.times[k] - e, double(t.times[k]), t.times[k] + e});
      const glm::dvec4 l = q4(v, 1) - q4(v, 0), r = q4(v, 2) - q4(v, 1);
      const double cosang = glm::dot(l, r) / (glm::length(l) * glm::length(r));
      EXPECT_GT(cosang, 0.999) << "key " << k;
      // With uneven key spacing the speed jumps at the key (the seed's construction ignores time).
      std::vector<float> dr;
      at(c, t.times[k], &dr);
      const glm::dvec4 d = q4(dr);
      EXPECT_GT(glm::dot(glm::normalize(d), glm::normalize(r)), 0.999);
    }
  }
}

TEST(InterpRotation, DerivativeIsThatOfTheNormalizedCurve) {
  const Track t = rotation_track(8, 31, 1.4);
  for (Mode m : rotation_modes()) {
    if (m == Mode::Step) continue;
    interp::Curve c = build(t, m);
    double worst = 0;
    for (double x = t.times.front() + 0.011; x < t.times.back(); x += 0.0573) {
      bool near_key = false;
      for (float k : t.times) near_key = near_key || std::abs(k - x) < 2e-3;
      if (near_key) continue;
      std::vector<float> d;
      at(c, x, &d);
      const double h = 1e-3;
      const std::vector<float> v = sample(c, {x - h, x + h});
      const glm::dvec4 fd = (q4(v, 1) - q4(v, 0)) / (2 * h);
      worst = std::max(worst, glm::length(q4(d) - fd) / std::max(1.0, glm::length(fd)));
      EXPECT_NEAR(glm::dot(q4(d), q4(at(c, x))), 0.0, 1e-5);  // unit length is kept
    }
    EXPECT_LT(worst, 2e-3) << interp::mode_name(m);
  }
}

TEST(InterpRotation, CubicModesAreC1AndEndTangentsUseDoubleArc) {
  // Uniform times so that every C1 mode is C1 in the quaternion itself.
  Track t = rotation_track(8, 41, 1.0);
  for (size_t k = 0; k < t.count(); ++k) t.times[k] = 0.4f * k;
  for (Mode m : {Mode::FiniteDifference, Mode::CatmullRom, Mode::BezierSphere}) {
    interp::Curve c = build(t, m);
    for (size_t k = 1; k + 1 < t.count(); ++k) {
      const double h = 1e-3, x = t.times[k];
      const std::vector<float> v = sample(c, {x - 2 * h, x - h, x, x + h, x + 2 * h});
      const glm::dvec4 l = (3.0 * q4(v, 2) - 4.0 * q4(v, 1) + q4(v, 0)) / (2 * h);
      const glm::dvec4 r = (-3.0 * q4(v, 2) + 4.0 * q4(v, 3) - q4(v, 4)) / (2 * h);
      EXPECT_LT(glm::length(l - r), 3e-3 * std::max(1.0, glm::length(l))) << interp::mode_name(m) << " key " << k;
    }
  }
  // Catmull-Rom at the first key with a DoubleArc virtual key: (q1 - q_virtual) / (2 h).
  interp::Curve c = build(t, Mode::CatmullRom);
  glm::dvec4 q0 = glm::normalize(q4(t.values, 0)), q1 = glm::normalize(q4(t.values, 1));
  if (glm::dot(q0, q1) < 0) q1 = -q1;
  const glm::dvec4 virt = 2 * glm::dot(q1, q0) * q0 - q1;
  const glm::dvec4 m0 = (q1 - virt) / (2 * 0.4);
  const glm::dvec4 want = m0 - q0 * glm::dot(q0, m0);  // derivative of the normalized curve
  std::vector<float> d;
  at(c, 0.0, &d);
  EXPECT_LT(glm::length(q4(d) - want), 1e-5);
}

TEST(InterpBezierSphere, FitStaysWithinItsMeasuredErrorOnWildTracks) {
  // Big turns per key (up to 2.5 rad) and every handle: the sampled curve, at points unrelated
  // to the fit's nodes, against the seed's construction evaluated exactly.
  for (uint64_t seed : {101u, 102u, 103u}) {
    const Track t = rotation_track(7, seed, 2.5);
    for (double h : {1.0, 0.5, 1.0 / 3}) {
      Options o;
      o.handle = h;
      interp::Curve c = build(t, Mode::BezierSphere, o);
      const std::vector<glm::dvec4> q = padded_keys(t);
      const size_t n = t.count();
      // The seed's control points with the handle: A = slerp(Q, A_seed, h), B = DoubleArc(A, Q).
      auto A = [&](int k) {
        const glm::dvec4 L = mul(mul(q[k], conj(q[k - 1])), q[k]);
        return ref_slerp(q[k], glm::normalize(L + q[k + 1]), h, false);
      };
      double worst = 0;
      for (size_t j = 0; j + 1 < n; ++j) {
        const glm::dvec4 a = A(int(j) + 1), a1 = A(int(j) + 2);
        const glm::dvec4 b = mul(mul(q[j + 2], conj(a1)), q[j + 2]);
        for (int i = 1; i < 97; ++i) {
          const double u = i / 97.0;
          auto s = [&](const glm::dvec4& x, const glm::dvec4& y) { return ref_slerp(x, y, u, false); };
          const glm::dvec4 p1 = s(q[j + 1], a), p2 = s(a, b), p3 = s(b, q[j + 2]);
          const glm::dvec4 want = s(s(p1, p2), s(p2, p3));
          const double time = t.times[j] + u * (double(t.times[j + 1]) - t.times[j]);
          worst = std::max(worst, glm::length(q4(at(c, time)) - want));
        }
      }
      EXPECT_LT(worst, 1e-6) << "seed " << seed << " handle " << h;
    }
  }
}
