// Euler curves' key angles (src/interp/euler_keys.h): decided at build from cheap tests, computed
// exactly on demand. Pinned against the sequential unwrap written here from its description (each
// key decomposed by math::quat_to_euler, a lock slide nearest the previous key, then of the two
// angle triples the one nearest the previous key after whole turns), bit for bit, on adversarial
// tracks: steps near the 0.8 rad continuation bound and far beyond it, angles on and near +-pi,
// gimbal lock at and near 1e-3 of it, keys on both hemispheres, non-unit keys, loops, all 24 orders.
#include <cstring>
#include <functional>

#include <glm/gtc/quaternion.hpp>

#include "interp/build.h"
#include "interp/euler_keys.h"
#include "interp_util.h"
#include "math/euler.h"

using namespace itest;

namespace {

constexpr double kTwoPi = 2 * M_PI;

glm::dvec3 ref_nearest(glm::dvec3 a, const glm::dvec3& prev) {
  for (int i = 0; i < 3; ++i) {
    const double turns = (prev[i] - a[i]) * (1 / kTwoPi);
    a[i] += kTwoPi * double(int64_t(turns + (turns < 0 ? -0.5 : 0.5)));  // ties away from zero
  }
  return a;
}

double ref_dist2(const glm::dvec3& a, const glm::dvec3& b) { return glm::dot(a - b, a - b); }

// The sequential unwrap of keys (x, y, z, w floats); with loop the last key is the closing one.
std::vector<glm::dvec3> ref_unwrap(const std::vector<float>& keys, const math::EulerOrder& order, bool loop) {
  const bool proper = math::euler_order_proper(order);
  const size_t n = keys.size() / 4;
  std::vector<glm::dvec3> out;
  glm::dvec3 prev(0.0);
  for (size_t k = 0; k < n; ++k) {
    glm::dvec3 e;
    if (loop && k + 1 == n) {
      e = ref_nearest(out[0], prev);
    } else {
      const float* q = &keys[k * 4];
      e = math::quat_to_euler(glm::dquat(q[3], q[0], q[1], q[2]), order);
      if (k > 0) {
        const bool near = proper ? e[1] < 1e-3 || e[1] > M_PI - 1e-3 : std::abs(e[1]) > M_PI / 2 - 1e-3;
        if (near) {
          // The slide at lock: the direction (1, 0, +-1) along which the rotation stays put.
          const glm::dquat q0 = math::euler_to_quat(e, order);
          for (double sign : {1.0, -1.0}) {
            const glm::dvec3 d(1.0, 0.0, sign);
            if (std::abs(glm::dot(math::euler_to_quat(e + 0.25 * d, order), q0)) > 1 - 1e-12) {
              e += d * (glm::dot(ref_nearest(prev, e) - e, d) / glm::dot(d, d));
              break;
            }
          }
        }
        const glm::dvec3 other = {e[0] + M_PI, proper ? -e[1] : M_PI - e[1], e[2] + M_PI};
        const glm::dvec3 e1 = ref_nearest(e, prev), e2 = ref_nearest(other, prev);
        e = ref_dist2(e1, prev) <= ref_dist2(e2, prev) ? e1 : e2;
      }
    }
    out.push_back(e);
    prev = e;
  }
  return out;
}

std::vector<math::EulerOrder> every_order() {
  std::vector<math::EulerOrder> r;
  for (const char* name : {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx", "xyx", "xzx", "yxy", "yzy", "zxz", "zyz",
                           "XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX", "XYX", "XZX", "YXY", "YZY", "ZXZ", "ZYZ"}) {
    math::EulerOrder o;
    EXPECT_TRUE(math::parse_euler_order(name, &o));
    r.push_back(o);
  }
  return r;
}

void push_quat(Track* t, const glm::dquat& q, double scale = 1) {
  for (double c : {q.x, q.y, q.z, q.w}) t->values.push_back(float(scale * c));
}

Track rotation_keys(const std::function<glm::dquat(int, Rng&)>& key, int n, uint64_t seed) {
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  Rng r(seed);
  for (int k = 0; k < n; ++k) {
    t.times.push_back(float(k) / 8);
    const glm::dquat q = key(k, r);
    // Both hemispheres and a few non-unit keys: the decomposition reads q / |q| either way.
    push_quat(&t, q, (r.next() < 0.3 ? -1 : 1) * (r.next() < 0.1 ? 0.5 + 3 * r.next() : 1.0));
  }
  return t;
}

// The tracks: each a function of key index and numbers, in the angles of `order` (so they sit
// where its thresholds are) or as plain rotations.
std::vector<Track> adversarial_tracks(const math::EulerOrder& order) {
  const bool proper = math::euler_order_proper(order);
  const double lock = proper ? 0.0 : M_PI / 2;  // the middle angle at gimbal lock
  std::vector<Track> r;
  auto from_angles = [&](std::function<glm::dvec3(int, Rng&)> f) {
    return [f, &order](int k, Rng& g) { return math::euler_to_quat(f(k, g), order); };
  };
  // Random walks of rotations, small to huge steps per key.
  for (double step : {0.02, 0.3, 0.79, 1.5, 3.0}) {
    glm::dquat q(1, 0, 0, 0);
    r.push_back(rotation_keys([q, step](int, Rng& g) mutable {
      const glm::dvec3 axis = glm::normalize(glm::dvec3(g.next() - 0.5, g.next() - 0.5, g.next() - 0.5) + 1e-9);
      q = glm::normalize(glm::angleAxis(step * g.next(), axis) * q);
      return q;
    }, 200, uint64_t(step * 1000)));
  }
  // First and third angles spinning through +-pi, some keys on pi or within 1e-9 .. 1e-5 of it.
  r.push_back(rotation_keys(from_angles([](int k, Rng& g) {
    const double near[] = {0.0, 1e-9, -1e-9, 1e-7, -1e-7, 1e-6, -1e-6, 1e-5, -1e-5};
    const double a = k % 3 == 0 ? M_PI + near[size_t(g.next() * 9)] : 0.37 * k;
    const double c = k % 4 == 1 ? -M_PI + near[size_t(g.next() * 9)] : -0.41 * k;
    return glm::dvec3(a, 0.3 + 0.2 * g.next(), c);
  }), 160, 7));
  // Slowly along the cut: every key's first (or third) angle on pi or within 1e-9 .. 1e-5 of it.
  r.push_back(rotation_keys(from_angles([](int k, Rng& g) {
    const double near[] = {0.0, 1e-9, -1e-9, 1e-7, -1e-7, 1e-6, -1e-6, 1e-5, -1e-5, 1e-3, -1e-3};
    const double d = near[size_t(g.next() * 11)];
    return k < 40 ? glm::dvec3(M_PI + d, 0.3 + 0.01 * k, 0.02 * k) : glm::dvec3(0.02 * k, -0.3 - 0.01 * k, -M_PI + d);
  }), 80, 19));
  // A half turn about the first axis, a tiny w of either sign, then a turn about the third: the
  // first angle is pi, or -pi + a few 1e-30, which the decomposition rounds to pi too.
  const int first_axis = order.axes[0], third_axis = order.axes[2];
  const bool intrinsic = order.intrinsic;
  r.push_back(rotation_keys([=](int k, Rng& g) {
    glm::dquat half(((g.next() < 0.5) ? -1 : 1) * (k % 2 ? 1e-30 : 1e-9), 0, 0, 0);
    half[first_axis] = 1;  // glm::dquat's [0..2] are x, y, z
    glm::dvec3 axis(0.0);
    axis[third_axis] = 1;
    const glm::dquat turn = glm::angleAxis(0.3 + 0.01 * k, axis);
    return intrinsic ? half * turn : turn * half;
  }, 40, 29));
  // Slowly past gimbal lock, a few 1e-6 from it: the exact step slides those keys' angles.
  r.push_back(rotation_keys(from_angles([lock](int k, Rng& g) {
    const double d = (k % 5 == 0 ? 0.05 : 1e-6 * (1 + g.next())) * (g.next() < 0.5 ? -1 : 1);
    return glm::dvec3(0.3 + 0.05 * k, lock + d, 0.2 - 0.03 * k);
  }), 60, 23));
  // Steady spins of every angle at steps around the 0.8 rad bound.
  for (double step : {0.7999, 0.8001, 1.2}) {
    r.push_back(rotation_keys(from_angles([step](int k, Rng&) { return glm::dvec3(step * k, 0.1 + 0.01 * k, -step * k); }),
                              120, 11));
  }
  // The middle angle at, near and through gimbal lock: within 1e-3 +- 1e-6, 3e-5, exactly.
  r.push_back(rotation_keys(from_angles([lock](int k, Rng& g) {
    const double off[] = {0.0, 1e-12, 3e-5, 1e-3 - 2e-6, 1e-3 - 1e-7, 1e-3 + 1e-7, 1e-3 + 2e-6, 2e-3, 0.05};
    const double d = off[size_t(g.next() * 9)] * (g.next() < 0.5 ? -1 : 1);
    return glm::dvec3(0.2 * k, lock + d, 0.15 * k - 1);
  }), 200, 13));
  r.push_back(rotation_keys(from_angles([lock](int k, Rng&) { return glm::dvec3(0.05 * k, lock + 0.01 * (k - 30), -0.03 * k); }),
                            60, 17));
  // The shortest curves (a block of one or two keys after the first), and one key past a block.
  for (size_t n : {2, 3, 66}) {
    Track t = r[1];
    t.times.resize(n);
    t.values.resize(4 * n);
    r.push_back(t);
  }
  return r;
}

// Curve c's angles of every key, each made exact in the order given.
std::vector<glm::dvec3> curve_angles(const interp::Curve& c, const std::vector<int>& order_of_keys) {
  std::vector<glm::dvec3> out(order_of_keys.size());
  for (int k : order_of_keys) {
    const double* a = interp::euler_key_angles(c, k);
    out[size_t(k)] = {a[0], a[1], a[2]};
  }
  return out;
}

bool same_bits(const glm::dvec3& a, const glm::dvec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

// Every key's angles, asked for in ascending order and in a scrambled one, are the sequential
// unwrap's, bit for bit, for every order, open and looped.
TEST(InterpEulerKeys, AnglesAreTheSequentialUnwrapsBitForBit) {
  for (const math::EulerOrder& order : every_order())
    for (const Track& t : adversarial_tracks(order))
      for (bool loop : {false, true}) {
        Options o;
        o.euler_order = order;
        o.loop = loop;
        o.period = loop ? t.times.back() - t.times.front() + 0.5 : 0;
        const interp::Curve c = build(t, Mode::Euler, o);
        std::vector<float> keys = t.values;
        if (loop) keys.insert(keys.end(), t.values.begin(), t.values.begin() + 4);  // the closing key
        const std::vector<glm::dvec3> want = ref_unwrap(keys, order, loop);
        const int n = int(want.size());
        ASSERT_EQ(interp::key_count(c), n);
        std::vector<int> up, scrambled;  // 7919 is a prime above n: k -> 7919 k + 13 mod n permutes
        for (int k = 0; k < n; ++k) up.push_back(k), scrambled.push_back(int((k * 7919 + 13) % n));
        const interp::Curve copy = c;
        const std::vector<glm::dvec3> ascending = curve_angles(c, up), any = curve_angles(copy, scrambled);
        for (int k = 0; k < n; ++k) {
          ASSERT_TRUE(same_bits(ascending[size_t(k)], want[size_t(k)]))
              << math::euler_order_name(order) << (loop ? " loop" : "") << " key " << k << ": " << ascending[size_t(k)].x
              << " " << ascending[size_t(k)].y << " " << ascending[size_t(k)].z << " want " << want[size_t(k)].x << " "
              << want[size_t(k)].y << " " << want[size_t(k)].z;
          ASSERT_TRUE(same_bits(any[size_t(k)], want[size_t(k)])) << "scrambled, key " << k;
        }
      }
}

// A sample on a key gives the key with the sign of the rotation of its unwrapped angles, before
// any segment is prepared (the half-angle directions of keys not yet exact) and after.
TEST(InterpEulerKeys, KeySignsAreThoseOfTheUnwrappedAngles) {
  for (const math::EulerOrder& order : every_order())
    for (const Track& t : adversarial_tracks(order)) {
      Options o;
      o.euler_order = order;
      interp::Curve c = build(t, Mode::Euler, o);
      const std::vector<glm::dvec3> want = ref_unwrap(t.values, order, false);
      std::vector<double> at_keys(t.times.begin(), t.times.end());
      const std::vector<float> before = sample(c, at_keys);
      for (size_t k = 0; k < t.count(); ++k) {
        const glm::dquat q = math::euler_to_quat(want[k], order);
        const float* key = &t.values[k * 4];
        const double dot = q.x * key[0] + q.y * key[1] + q.z * key[2] + q.w * key[3];
        for (int i = 0; i < 4; ++i)
          ASSERT_EQ(before[k * 4 + i], dot < 0 ? -key[i] : key[i]) << math::euler_order_name(order) << " key " << k;
      }
      for (int k = 0; k < int(t.count()); ++k) interp::euler_key_angles(c, k);
      const std::vector<float> after = sample(c, at_keys);
      EXPECT_EQ(std::memcmp(before.data(), after.data(), before.size() * sizeof(float)), 0);
    }
}

// Sampling between keys prepares segments from lazily computed angles: the same bits as a curve
// whose every key was made exact first, for linear and Catmull-Rom angle curves.
TEST(InterpEulerKeys, LazyAnglesSampleLikeEagerOnes) {
  for (const math::EulerOrder& order : every_order())
    for (Mode curve : {Mode::Linear, Mode::CatmullRom}) {
      const Track t = adversarial_tracks(order)[1];
      Options o;
      o.euler_order = order;
      o.euler_curve = curve;
      const interp::Curve lazy = build(t, Mode::Euler, o);
      const interp::Curve eager = build(t, Mode::Euler, o);
      for (int k = 0; k < int(t.count()); ++k) interp::euler_key_angles(eager, k);
      std::vector<double> times;
      for (double x = 0.3; x < t.times.back(); x += 0.77) times.push_back(x);
      const std::vector<float> a = sample(lazy, times), b = sample(eager, times);
      EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0)
          << math::euler_order_name(order) << " " << interp::mode_name(curve);
    }
}
