// The report's deviation figure against closed forms and against an independent dense probe of
// the same player and curve: never above what some time shows, and closer to the true peak than
// a comb of 9 uniform probes per interval.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "bake/deviation.h"
#include "math/quat.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

interp::Curve build(const interp::Keys& k, interp::Mode mode) {
  interp::Curve c;
  EXPECT_EQ(interp::build_curve(k, mode, interp::Options{}, &c), "");
  return c;
}

double deviation(const interp::Curve& c, const std::vector<float>& times, const std::vector<float>& values,
                 bake::Interpolation output, const std::vector<double>& extra = {}) {
  double dev = -1;
  bake::DeviationJob d;
  d.curve = &c;
  d.key_times = times;
  d.values = values;
  d.output = output;
  d.extra = extra;
  d.result = &dev;
  EXPECT_TRUE(d.run());
  return dev;
}

std::vector<float> sample(const interp::Curve& c, const std::vector<double>& t) {
  std::vector<float> v(t.size() * size_t(c.width));
  EXPECT_TRUE((interp::SampleJob{&c, t, v, {}}.run()));
  return v;
}

// glTF's LINEAR rotation player written out (Appendix C): slerp along the shorter arc.
glm::dquat slerp(const float* a, const float* b, double s) {
  glm::dquat p = math::dquat_from_gltf(a), q = math::dquat_from_gltf(b);
  double d = glm::dot(p, q);
  if (d < 0) q = -q, d = -d;
  const double w = std::acos(std::min(d, 1.0));
  if (w < 1e-12) return p;
  return (std::sin((1 - s) * w) / std::sin(w)) * p + (std::sin(s * w) / std::sin(w)) * q;
}

// The largest angle (degrees) between a LINEAR rotation player of keys (times, q) and the curve,
// at `per` uniform points inside every interval (and the keys).
double probe_rotation(const interp::Curve& c, const std::vector<float>& times, const std::vector<float>& q, int per) {
  std::vector<double> t;
  std::vector<glm::dquat> played;
  for (size_t k = 0; k + 1 < times.size(); ++k)
    for (int i = 0; i <= per; ++i) {
      const double s = double(i) / (per + 1);
      t.push_back(times[k] + (double(times[k + 1]) - times[k]) * s);
      played.push_back(slerp(&q[k * 4], &q[(k + 1) * 4], s));
    }
  const std::vector<float> v = sample(c, t);
  double worst = 0;
  for (size_t i = 0; i < t.size(); ++i)
    worst = std::max(worst, math::rotation_angle_degrees(played[i], math::dquat_from_gltf(&v[i * 4])));
  return worst;
}

TEST(Deviation, ChordPeakBetweenUniformProbesIsFoundInClosedForm) {
  // f(t) = t^3 on [0, 1] as a CUBICSPLINE segment (tangents 0 and 3), written as LINEAR keys at 0
  // and 1: the player shows t, the chord error t - t^3 peaks at t = 1 / sqrt(3) at 2 / (3 sqrt(3)),
  // between uniform probes (9 of them find at best 0.384 at t = 0.6).
  const std::vector<float> kt{0, 1}, kv{0, 1}, in{0, 3}, out{0, 3};
  interp::Keys k;
  k.times = kt, k.values = kv, k.in_tangents = in, k.out_tangents = out, k.width = 1;
  const interp::Curve c = build(k, interp::Mode::CubicSpline);
  const std::vector<float> written{0, 1};
  const double peak = 2 / (3 * std::sqrt(3.0));
  const double dev = deviation(c, kt, written, bake::Interpolation::Linear);
  EXPECT_LE(dev, peak + 1e-12) << "never above what a time shows";
  EXPECT_NEAR(dev, peak, 1e-7);
  EXPECT_GT(dev, 0.6 - 0.216) << "closer to the peak than 9 uniform probes";
}

TEST(Deviation, StepOutputIsWorstJustBeforeTheNextKey) {
  // The line 0 -> 3 on [0, 2] in three components, written as STEP keys at 0, 1, 2: the player
  // holds (0, 0, 0) on [0, 1), so the worst is the left limit at 1: |(1.5, 0, -1.5)| = 1.5 sqrt(2).
  const std::vector<float> kt{0, 2}, kv{0, 0, 0, 3, 0, -3};
  interp::Keys k;
  k.times = kt, k.values = kv, k.width = 3;
  const interp::Curve c = build(k, interp::Mode::Linear);
  const std::vector<float> times{0, 1, 2}, written{0, 0, 0, 1.5f, 0, -1.5f, 3, 0, -3};
  const double limit = 1.5 * std::sqrt(2.0);
  const double dev = deviation(c, times, written, bake::Interpolation::Step, {0, 2});
  EXPECT_LE(dev, limit);
  EXPECT_NEAR(dev, limit, 1e-9);
}

TEST(Deviation, LinearPairIsExactAtTheCurvesOwnKnots) {
  // Slerp through 0, 60, 90 degrees about z at t = 0, 0.5, 1 played from LINEAR keys at 0 and 1
  // (0 and 90 degrees): the two part most at the knot 0.5, by 60 - 45 = 15 degrees.
  auto quat = [](double deg) {
    const double h = deg * kPi / 360;
    return std::vector<float>{0, 0, float(std::sin(h)), float(std::cos(h))};
  };
  const std::vector<float> kt{0, 0.5f, 1};
  std::vector<float> kv;
  for (double d : {0.0, 60.0, 90.0}) {
    const std::vector<float> q = quat(d);
    kv.insert(kv.end(), q.begin(), q.end());
  }
  interp::Keys k;
  k.times = kt, k.values = kv, k.width = 4, k.kind = interp::Kind::Rotation;
  const interp::Curve c = build(k, interp::Mode::Linear);
  std::vector<float> written = quat(0), last = quat(90);
  written.insert(written.end(), last.begin(), last.end());
  EXPECT_NEAR(deviation(c, {0, 1}, written, bake::Interpolation::Linear, {0, 0.5, 1}), 15.0, 1e-4);
}

// Two piecewise-linear functions part most at a corner of one of them: the figure of a LINEAR
// vector player of a lerp curve is the largest distance at the curve's knots and the written
// keys, here by an independent lerp of both. Written keys off the knots (the curve sampled
// there), unshifted and shifted.
TEST(Deviation, LinearVectorPairIsItsLargestCornerGapWithKeysOffTheKnotsAndAShift) {
  const std::vector<float> knots{0, 0.3f, 0.7f, 1.1f, 1.6f, 2.0f};
  std::vector<float> kv;
  for (size_t i = 0; i < knots.size(); ++i)
    kv.insert(kv.end(), {float(std::sin(3.0 * i)), float(0.5 * i), float(std::cos(2.0 * i))});
  interp::Keys k;
  k.times = knots, k.values = kv, k.width = 3, k.kind = interp::Kind::Vector;
  const interp::Curve c = build(k, interp::Mode::Linear);
  auto lerp = [](const std::vector<float>& t, const std::vector<float>& v, double x, double out[3]) {
    size_t i = 0;
    while (i + 2 < t.size() && x >= t[i + 1]) ++i;
    const double s = std::clamp((x - t[i]) / (double(t[i + 1]) - t[i]), 0.0, 1.0);
    for (int d = 0; d < 3; ++d) out[d] = v[i * 3 + d] + (double(v[(i + 1) * 3 + d]) - v[i * 3 + d]) * s;
  };
  for (const double shift : {0.0, 0.1}) {
    const std::vector<float> written{float(0.05 - shift), float(0.5 - shift), float(0.9 - shift), float(1.5 - shift),
                                     float(1.95 - shift)};
    std::vector<float> wv;
    for (size_t i = 0; i < written.size(); ++i) wv.insert(wv.end(), {float(0.1 * i), float(std::sin(1.0 * i)), 0.25f});
    std::vector<double> probes(written.begin(), written.end());
    for (float x : knots)
      if (x - shift > written.front() && x - shift < written.back()) probes.push_back(x - shift);
    double expected = 0;
    for (double t : probes) {
      double p[3], q[3];
      lerp(written, wv, t, p);
      lerp(knots, kv, t + shift, q);
      expected = std::max(expected, std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                              (p[2] - q[2]) * (p[2] - q[2])));
    }
    double dev = -1;
    bake::DeviationJob d;
    d.curve = &c;
    d.key_times = written;
    d.values = wv;
    d.shift = shift;
    std::vector<double> extra(knots.begin(), knots.end());
    d.extra = extra;
    d.result = &dev;
    ASSERT_TRUE(d.run());
    EXPECT_GT(expected, 0.1);
    EXPECT_NEAR(dev, expected, 1e-5) << "shift " << shift;
  }
}

TEST(Deviation, BezierSphereSwingBetweenKeysIsMeasuredNearItsPeak) {
  // A steady turn about z, keys every 0.1 s at 10 degrees a step, on bezier-sphere: the seed's
  // construction leaves each key faster than the chord, so between two keys the curve runs
  // ahead and then behind a steady pace (an S-shaped swing, 0 at the keys and half-way). Written
  // as LINEAR keys every 0.2 s (every other key), the figure must sit between what 9 uniform
  // probes per interval see and what 400 do, and never above the latter by more than rounding.
  std::vector<float> kt, kv;
  for (int i = 0; i <= 20; ++i) {
    const double h = (10.0 * i + 0.02 * i * i * i) * kPi / 360;  // a little acceleration too
    kt.push_back(float(0.1 * i));
    kv.insert(kv.end(), {0, 0, float(std::sin(h)), float(std::cos(h))});
  }
  interp::Keys k;
  k.times = kt, k.values = kv, k.width = 4, k.kind = interp::Kind::Rotation;
  const interp::Curve c = build(k, interp::Mode::BezierSphere);
  std::vector<float> times, written;
  for (size_t i = 0; i < kt.size(); i += 2) {
    times.push_back(kt[i]);
    written.insert(written.end(), kv.begin() + long(i) * 4, kv.begin() + long(i) * 4 + 4);
  }
  const std::vector<double> extra(kt.begin(), kt.end());
  const double dev = deviation(c, times, written, bake::Interpolation::Linear, extra);
  const double comb = probe_rotation(c, times, written, 9), dense = probe_rotation(c, times, written, 400);
  EXPECT_GT(dense, 0.01) << "the swing is there to find";
  EXPECT_GE(dev, comb - 1e-9);
  EXPECT_LE(dev, dense * (1 + 1e-4) + 1e-9);
  EXPECT_GE(dev, dense * 0.995);
}

TEST(Deviation, SmoothVectorCurveAgainstADenseProbe) {
  // Catmull-Rom through uneven keys in three components, written as LINEAR frames that fall off
  // the keys: the figure is one the player shows at some time (at most the dense probe's maximum
  // plus rounding), at least the 9-probe comb's, and the same bits on a second run.
  std::vector<float> kt, kv;
  for (int i = 0; i <= 12; ++i) {
    kt.push_back(float(0.3 * i + 0.05 * (i % 3)));
    kv.insert(kv.end(), {float(std::sin(1.3 * i)), float(0.5 * i - std::cos(0.7 * i)), float((i % 4) * 0.25)});
  }
  interp::Keys k;
  k.times = kt, k.values = kv, k.width = 3;
  const interp::Curve c = build(k, interp::Mode::CatmullRom);
  std::vector<float> times;
  for (double t = kt.front(); t < kt.back(); t += 0.21) times.push_back(float(t));
  times.push_back(kt.back());
  std::vector<double> at(times.begin(), times.end());
  const std::vector<float> written = sample(c, at);
  const std::vector<double> extra(kt.begin(), kt.end());
  const double dev = deviation(c, times, written, bake::Interpolation::Linear, extra);
  auto probe = [&](int per) {
    double worst = 0;
    std::vector<double> t;
    for (size_t f = 0; f + 1 < times.size(); ++f)
      for (int i = 0; i <= per; ++i) t.push_back(times[f] + (double(times[f + 1]) - times[f]) * i / (per + 1));
    const std::vector<float> v = sample(c, t);
    size_t f = 0;
    for (size_t i = 0; i < t.size(); ++i) {
      while (f + 2 < times.size() && t[i] >= times[f + 1]) ++f;
      const double s = (t[i] - times[f]) / (double(times[f + 1]) - times[f]);
      double sq = 0;
      for (int comp = 0; comp < 3; ++comp) {
        const double p = written[f * 3 + comp] + (double(written[(f + 1) * 3 + comp]) - written[f * 3 + comp]) * s;
        sq += (p - v[i * 3 + comp]) * (p - v[i * 3 + comp]);
      }
      worst = std::max(worst, std::sqrt(sq));
    }
    return worst;
  };
  const double comb = probe(9), dense = probe(2000);
  EXPECT_GE(dev, comb * (1 - 1e-6));
  EXPECT_LE(dev, dense * (1 + 1e-5) + 1e-7);
  EXPECT_EQ(dev, deviation(c, times, written, bake::Interpolation::Linear, extra)) << "same bits";
}


TEST(Deviation, BezierSphereSmoothTurnsBestFirstAgainstADenseProbe) {
  // A smooth turn (sums of sines, as the benchmark's) keyed at 120/s on bezier-sphere, written as
  // LINEAR keys at 30/s on the source keys and at 25/s off them: probed best-first under
  // interp::slerp_player_bounds, the figure is within 1e-3 of what 200 uniform probes an interval
  // find (the probing of every interval alike read 9 % low at 25/s: 1.0725 against 1.1756), and
  // above it by no more than that comb's miss; the same bits on a second run and from a fresh
  // copy of the curve.
  std::vector<float> kt, kv;
  for (int i = 0; i <= 480; ++i) {
    const double x = i / 120.0;
    const double a[3] = {0.9 * std::sin(2 * kPi * 0.7 * x + 0.3), 0.6 * std::sin(2 * kPi * 1.1 * x + 2.0),
                         1.1 * std::sin(2 * kPi * 0.4 * x + 4.1)};
    glm::dquat q(1, 0, 0, 0);
    for (int axis = 0; axis < 3; ++axis) {
      glm::dvec3 v(0.0);
      v[axis] = 1;
      q = glm::angleAxis(a[axis], v) * q;
    }
    kt.push_back(float(x));
    kv.insert(kv.end(), {float(q.x), float(q.y), float(q.z), float(q.w)});
  }
  interp::Keys k;
  k.times = kt, k.values = kv, k.width = 4, k.kind = interp::Kind::Rotation;
  const interp::Curve c = build(k, interp::Mode::BezierSphere);
  const std::vector<double> extra(kt.begin(), kt.end());
  for (double fps : {30.0, 25.0}) {
    std::vector<float> times;
    for (int f = 0; f / fps <= 4.0; ++f) times.push_back(float(f / fps));
    const std::vector<double> at(times.begin(), times.end());
    const std::vector<float> written = sample(c, at);
    const double dev = deviation(c, times, written, bake::Interpolation::Linear, extra);
    const double dense = probe_rotation(c, times, written, 200);
    EXPECT_GT(dense, 0.05) << fps;
    EXPECT_GE(dev, dense * (1 - 1e-3)) << fps;
    EXPECT_LE(dev, dense * (1 + 1e-3)) << fps;
    const interp::Curve fresh = build(k, interp::Mode::BezierSphere);
    EXPECT_EQ(dev, deviation(c, times, written, bake::Interpolation::Linear, extra)) << "same bits";
    EXPECT_EQ(dev, deviation(fresh, times, written, bake::Interpolation::Linear, extra)) << "same bits";
  }
}

}  // namespace
