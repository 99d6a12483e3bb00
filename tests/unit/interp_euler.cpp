// The euler curve mode: single-axis keys follow that axis's angle curve, unwrapping across
// +-180 degrees, all 24 conventions, gimbal-honest interpolation.
#include <cstring>

#include <glm/gtc/quaternion.hpp>

#include "interp_util.h"
#include "math/euler.h"

using namespace itest;

namespace {

constexpr double kDeg = M_PI / 180;

Track axis_track(glm::dvec3 axis, const std::vector<double>& degrees, const std::vector<float>& times) {
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  t.times = times;
  for (double d : degrees) {
    const glm::dvec4 q = axis_angle(axis, d * kDeg);
    for (int c = 0; c < 4; ++c) t.values.push_back(float(q[c]));
  }
  return t;
}

std::vector<math::EulerOrder> all_orders() {
  std::vector<math::EulerOrder> r;
  for (const char* name : {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz"})
    for (bool upper : {false, true}) {
      std::string s = name;
      if (upper)
        for (char& ch : s) ch = char(ch - 'a' + 'A');
      math::EulerOrder o;
      EXPECT_TRUE(math::parse_euler_order(s, &o)) << s;
      r.push_back(o);
    }
  return r;
}

}  // namespace

TEST(InterpEuler, SingleAxisKeysFollowThatAngleAcross180) {
  // 0, 50, 170, 200 (= -160), 300 (= -60) degrees: the unwrapped angle keeps going forward, so
  // between 170 and 200 the curve turns 30 degrees through 180, not 330 back.
  const std::vector<double> deg = {0, 50, 170, 200, 300, 330};
  const std::vector<float> times = {0, 0.5f, 1.25f, 1.5f, 2.5f, 3};
  const std::vector<double> rad = [&] { std::vector<double> r; for (double d : deg) r.push_back(d * kDeg); return r; }();
  struct Case { const char* order; glm::dvec3 axis; };
  // y as first axis (plain 2 pi unwrap) and as middle axis (|angle| > 90 needs the other
  // solution of the decomposition), intrinsic and extrinsic, and a proper Euler order.
  for (Case cs : {Case{"yxz", {0, 1, 0}}, Case{"XYZ", {0, 1, 0}}, Case{"zyx", {0, 1, 0}}, Case{"ZXZ", {0, 0, 1}},
                  Case{"xzx", {1, 0, 0}}, Case{"YZY", {0, 0, 1}}}) {
    const Track t = axis_track(cs.axis, deg, times);
    for (Mode curve : {Mode::Linear, Mode::CatmullRom}) {
      Options o;
      ASSERT_TRUE(math::parse_euler_order(cs.order, &o.euler_order));
      o.euler_curve = curve;
      interp::Curve c = build(t, Mode::Euler, o);
      for (double x = 0; x <= 3; x += 0.0625) {
        double angle;
        if (curve == Mode::Linear) {
          size_t j = 0;
          while (j + 2 < times.size() && x >= times[j + 1]) ++j;
          const double s = (x - times[j]) / (times[j + 1] - times[j]);
          angle = rad[j] + s * (rad[j + 1] - rad[j]);
        } else {
          angle = ref_catmull_rom(times, rad, x);
        }
        EXPECT_LT(rot_dist(q4(at(c, x)), axis_angle(cs.axis, angle)), 1e-6)
            << cs.order << " " << interp::mode_name(curve) << " t " << x;
      }
    }
  }
}

TEST(InterpEuler, AllConventionsInterpolateTheirAngles) {
  // Keys made from angle triples that move a little per key; the curve's midpoints are the
  // rotations of the averaged angles, for each of the 24 conventions.
  Rng r(17);
  for (const math::EulerOrder& order : all_orders()) {
    const bool proper = order.axes[0] == order.axes[2];
    std::vector<glm::dvec3> angles;
    glm::dvec3 a(0.3, proper ? 0.9 : 0.2, -0.4);
    Track t;
    t.kind = Kind::Rotation;
    t.width = 4;
    for (int k = 0; k < 6; ++k) {
      angles.push_back(a);
      t.times.push_back(0.5f * k);
      const glm::dquat q = math::euler_to_quat(a, order);
      for (double x : {q.x, q.y, q.z, q.w}) t.values.push_back(float(x));
      a += glm::dvec3(r.range(-0.3, 0.5), r.range(-0.2, 0.2), r.range(-0.3, 0.5));
    }
    Options o;
    o.euler_order = order;
    interp::Curve c = build(t, Mode::Euler, o);
    for (int k = 0; k + 1 < 6; ++k) {
      const glm::dquat mid = math::euler_to_quat((angles[k] + angles[k + 1]) / 2.0, order);
      const glm::dvec4 want(mid.x, mid.y, mid.z, mid.w);
      EXPECT_LT(rot_dist(q4(at(c, 0.5 * k + 0.25)), want), 1e-6) << math::euler_order_name(order) << " key " << k;
    }
  }
}

TEST(InterpEuler, DiffersFromSlerpAwayFromOneAxis) {
  // Gimbal effects are honest: rotating about two axes at once, euler angles and slerp part ways.
  math::EulerOrder xyz;
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  t.times = {0, 1};
  for (const glm::dvec3& a : {glm::dvec3(0, 0, 0), glm::dvec3(1.5, 1.2, 0)}) {
    const glm::dquat q = math::euler_to_quat(a, xyz);
    for (double x : {q.x, q.y, q.z, q.w}) t.values.push_back(float(x));
  }
  Options o;
  interp::Curve e = build(t, Mode::Euler, o), s = build(t, Mode::Slerp, o);
  EXPECT_GT(rot_dist(q4(at(e, 0.5)), q4(at(s, 0.5))), 0.01);
  const glm::dquat want = math::euler_to_quat(glm::dvec3(0.75, 0.6, 0), xyz);
  EXPECT_LT(rot_dist(q4(at(e, 0.5)), glm::dvec4(want.x, want.y, want.z, want.w)), 1e-6);
}

TEST(InterpEuler, LoopUnwrapsAFullSpin) {
  // Keys 0, 120, 240 degrees about z with a period closing on 360: the angle climbs linearly
  // forever, so the loop spins the same way at the seam (the quaternions close on -q).
  const Track t = axis_track({0, 0, 1}, {0, 120, 240}, {0, 1, 2});
  Options o;
  o.loop = true;
  o.period = 3;
  ASSERT_TRUE(math::parse_euler_order("XYZ", &o.euler_order));
  for (Mode curve : {Mode::Linear, Mode::CatmullRom}) {
    o.euler_curve = curve;
    interp::Curve c = build(t, Mode::Euler, o);
    EXPECT_EQ(c.loop_sign, -1.0f);
    for (double x = -1; x < 6; x += 0.05)
      EXPECT_LT(rot_dist(q4(at(c, x)), axis_angle({0, 0, 1}, x * 120 * kDeg)), 1e-6) << x;
  }
}

TEST(InterpEuler, DerivativeAndUnitLength) {
  const Track t = rotation_track(7, 91, 1.0);
  Options o;
  o.euler_curve = Mode::KochanekBartels;
  o.tension = 0.3f;
  ASSERT_TRUE(math::parse_euler_order("ZXY", &o.euler_order));
  interp::Curve c = build(t, Mode::Euler, o);
  for (double x = t.times.front() + 0.01; x < t.times.back(); x += 0.071) {
    std::vector<float> d;
    const glm::dvec4 q = q4(at(c, x, &d));
    EXPECT_NEAR(glm::length(q), 1.0, 1e-6);
    const std::vector<float> v = sample(c, {x - 1e-3, x + 1e-3});
    bool near_key = false;
    for (float k : t.times) near_key = near_key || std::abs(k - x) < 2e-3;
    if (!near_key) {
      EXPECT_LT(glm::length(q4(d) - (q4(v, 1) - q4(v, 0)) / 2e-3), 3e-3);
    }
  }
}

// A key exactly at gimbal lock fixes only a + c (or a - c): its angles are the ones of that family
// nearest the previous key, so the angle curve does not swing (extrinsic xyz at b = 90 degrees
// keeps a - c; nearest to (0.3, 0.2, 0.1) with a - c = 0.1 is a = 0.25, c = 0.15).
TEST(InterpEuler, LockedKeysTakeTheNearestAngles) {
  math::EulerOrder xyz;
  ASSERT_TRUE(math::parse_euler_order("xyz", &xyz));
  const glm::dvec3 keys[] = {{0.3, 0.2, 0.1}, {0.5, M_PI / 2, 0.4}, {0.7, 0.2, 0.6}};
  itest::Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  t.times = {0, 1, 2};
  for (const glm::dvec3& k : keys) {
    glm::dquat q = math::euler_to_quat(k, xyz);
    for (double c : {q.x, q.y, q.z, q.w}) t.values.push_back(float(c));
  }
  Options o;
  o.euler_order = xyz;
  interp::Curve c = itest::build(t, Mode::Euler, o);
  // Halfway to the locked key the angles are halfway to (0.25, pi/2, 0.15).
  const glm::dvec3 mid = 0.5 * (keys[0] + glm::dvec3(0.25, M_PI / 2, 0.15));
  const glm::dquat want = math::euler_to_quat(mid, xyz);
  std::vector<float> v = itest::at(c, 0.5);
  const double dot = v[0] * want.x + v[1] * want.y + v[2] * want.z + v[3] * want.w;
  EXPECT_NEAR(std::abs(dot), 1.0, 1e-6);
}

// A sample on a key is the key, with the sign of the angle curves there. Values alone take a short
// path (no segment prepared); with derivatives the segment is prepared and evaluated at its start:
// both must give the same bits, for every order, fast and slow tracks, open and looped.
TEST(InterpEuler, KeysOnTheirOwnGiveTheSameBitsAsPreparedSegments) {
  for (double spin : {40.0, 150.0}) {
    const Track t = rotation_track(11, 23, spin / 90.0);
    std::vector<double> at_keys(t.times.begin(), t.times.end());
    for (const math::EulerOrder& order : all_orders())
      for (bool loop : {false, true}) {
        Options o;
        o.euler_order = order;
        o.euler_curve = Mode::CatmullRom;
        o.loop = loop;
        o.period = loop ? t.times.back() - t.times.front() + 0.5 : 0;
        interp::Curve c = build(t, Mode::Euler, o);
        std::vector<float> d;
        const std::vector<float> plain = sample(c, at_keys), prepared = sample(c, at_keys, &d);
        ASSERT_EQ(plain.size(), prepared.size());
        EXPECT_EQ(std::memcmp(plain.data(), prepared.data(), plain.size() * sizeof(float)), 0)
            << math::euler_order_name(order) << (loop ? " loop" : "");
        for (size_t k = 0; k < t.count(); ++k) {
          const float* v = &plain[k * 4];
          const float* q = &t.values[k * 4];
          const bool same = v[0] == q[0] && v[1] == q[1] && v[2] == q[2] && v[3] == q[3];
          const bool negated = v[0] == -q[0] && v[1] == -q[1] && v[2] == -q[2] && v[3] == -q[3];
          EXPECT_TRUE(same || negated) << k;
        }
      }
  }
}
