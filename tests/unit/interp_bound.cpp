// slerp_player_bounds against a dense probe of the curve and a glTF LINEAR player written out
// here: never below what some time shows, and close to it where the construction's swing is all
// there is.
#include <algorithm>
#include <cmath>

#include "interp_util.h"

using namespace itest;

namespace {

glm::dvec4 unit4(const float* q) { return glm::normalize(glm::dvec4(q[0], q[1], q[2], q[3])); }

// glTF Appendix C: slerp from a along the shorter arc to b.
glm::dvec4 player(const float* a, const float* b, double s) {
  const glm::dvec4 p = unit4(a);
  glm::dvec4 q = unit4(b);
  double d = glm::dot(p, q);
  if (d < 0) q = -q, d = -d;
  const double w = std::acos(std::min(d, 1.0));
  if (w < 1e-12) return p;
  return (std::sin((1 - s) * w) / std::sin(w)) * p + (std::sin(s * w) / std::sin(w)) * q;
}

// tan of half the rotation angle between unit quaternions (either sign).
double tan_half(const glm::dvec4& a, const glm::dvec4& b) {
  const double d = std::min(1.0, std::fabs(glm::dot(a, b)) / (glm::length(a) * glm::length(b)));
  return std::sqrt(std::max(0.0, 1 - d * d)) / d;
}

// The largest tan(angle / 2) between the curve and the player of (times, values) over interval k,
// at `per` + 1 uniform points and its end.
double dense(const interp::Curve& c, const std::vector<float>& times, const std::vector<float>& values, double shift,
             size_t k, int per) {
  std::vector<double> t;
  for (int i = 0; i <= per + 1; ++i) t.push_back(times[k] + (double(times[k + 1]) - times[k]) * i / (per + 1) + shift);
  const std::vector<float> v = sample(c, t);
  double worst = 0;
  for (size_t i = 0; i < t.size(); ++i) {
    const double s = double(i) / (per + 1);
    worst = std::max(worst, tan_half(player(&values[k * 4], &values[(k + 1) * 4], s), q4(v, i)));
  }
  return worst;
}

// A smooth turn (sums of sines, as the benchmark's) keyed at `rate` per second for `seconds`.
Track smooth_turn(double rate, double seconds, uint64_t seed, double speed) {
  Rng r(seed);
  double amp[3], hz[3], ph[3];
  for (int a = 0; a < 3; ++a) amp[a] = r.range(0.2, 1.2) * speed, hz[a] = r.range(0.05, 1.2), ph[a] = r.range(0, 6.283);
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  for (int k = 0; k <= int(rate * seconds); ++k) {
    const double x = k / rate;
    glm::dvec4 q(0, 0, 0, 1);
    for (int a = 0; a < 3; ++a) {
      glm::dvec3 axis(0.0);
      axis[a] = 1;
      const glm::dvec4 d = axis_angle(axis, amp[a] * std::sin(6.283185307 * hz[a] * x + ph[a]));
      const glm::dvec3 dv(d), qv(q);
      q = glm::dvec4(d.w * qv + q.w * dv + glm::cross(dv, qv), d.w * q.w - glm::dot(dv, qv));
    }
    t.times.push_back(float(x));
    for (int c = 0; c < 4; ++c) t.values.push_back(float(q[c]));
  }
  return t;
}

struct Written {
  std::vector<float> times, values;
};

// The curve's values at `fps` from `start` (written times; source time = time + shift), rounded to
// `steps` per unit when steps > 0 (a quantized sampler as a player decodes it).
Written write(const interp::Curve& c, double start, double end, double fps, double shift, double steps) {
  Written w;
  for (int f = 0; start + f / fps <= end; ++f) w.times.push_back(float(start + f / fps));
  std::vector<double> t;
  for (float x : w.times) t.push_back(x + shift);
  w.values = sample(c, t);
  if (steps > 0)
    for (float& v : w.values) v = float(std::round(v * steps) / steps);
  return w;
}

// Every interval's bound against its dense probe; returns the largest dense value over bound.
double check(const interp::Curve& c, const Written& w, double shift, size_t* bounded) {
  std::vector<double> b(w.times.size() - 1);
  interp::slerp_player_bounds(c, w.times, w.values, shift, b);
  double tight = 0;
  for (size_t k = 0; k < b.size(); ++k) {
    if (!std::isfinite(b[k])) continue;
    ++*bounded;
    const double d = dense(c, w.times, w.values, shift, k, 300);
    EXPECT_LE(d, b[k]) << "interval " << k;
    tight = std::max(tight, d / b[k]);
  }
  return tight;
}

}  // namespace

TEST(InterpBound, NeverBelowADenseProbe) {
  size_t bounded = 0, intervals = 0;
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    const Track t = smooth_turn(120, 3, seed, seed <= 3 ? 1.0 : 4.0);
    for (double handle : {1.0, 1.0 / 3}) {
      Options o;
      o.handle = handle;
      o.ends = seed % 2 ? interp::Ends::Extrapolate : interp::Ends::ZeroSlope;
      const interp::Curve c = build(t, Mode::BezierSphere, o);
      // Written on the source keys, off them (another rate, shifted), and quantized.
      const Written on = write(c, 0, 3, 30, 0, 0), off = write(c, 0.013, 2.9, 23, 0.05, 0),
                    coarse = write(c, 0, 3, 30, 0, 32767);
      for (const auto& [w, shift] : {std::pair{&on, 0.0}, {&off, 0.05}, {&coarse, 0.0}}) {
        check(c, *w, shift, &bounded);
        intervals += w->times.size() - 1;
      }
    }
  }
  EXPECT_GT(bounded, intervals * 9 / 10) << "the smooth turns are bounded nearly everywhere";
}

TEST(InterpBound, WanderingKeysWithFlippedSigns) {
  size_t bounded = 0;
  for (uint64_t seed = 11; seed <= 16; ++seed) {
    const Track t = rotation_track(40, seed, seed % 2 ? 0.3 : 0.9);
    const interp::Curve c = build(t, Mode::BezierSphere);
    const double end = t.times.back();
    check(c, write(c, t.times[0], end, 7, 0, 0), 0, &bounded);
    check(c, write(c, t.times[0] + 0.1, end - 0.2, 3, 0.1, 0), 0.1, &bounded);
  }
  EXPECT_GT(bounded, 50u);
}

TEST(InterpBound, CloseToTheSwingOfASteadyTurn) {
  // A steady turn keyed at 120/s written at 30/s: the player is the turn itself, the curve runs
  // ahead of it and behind in each source gap (by 2 s (1 - s)(1 - 2 s) of the gap's arc); the
  // bound is within a few percent of that.
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  for (int k = 0; k <= 240; ++k) {
    const glm::dvec4 q = axis_angle({1, 2, 3}, 0.04 * k);
    t.times.push_back(float(k / 120.0));
    for (int c = 0; c < 4; ++c) t.values.push_back(float(q[c]));
  }
  const interp::Curve c = build(t, Mode::BezierSphere);
  size_t bounded = 0;
  const double tight = check(c, write(c, 0, 2, 30, 0, 0), 0, &bounded);
  EXPECT_EQ(bounded, 60u);
  EXPECT_GT(tight, 0.95);
}

TEST(InterpBound, OtherModesAndWidePolygonsHaveNone) {
  const Track t = rotation_track(12, 5, 2.5);  // turns up to 2.5 rad a key: wide polygons
  for (Mode m : {Mode::Slerp, Mode::CatmullRom, Mode::BezierSphere}) {
    const interp::Curve c = build(t, m);
    const Written w = write(c, t.times[0], t.times.back(), 2, 0, 0);
    std::vector<double> b(w.times.size() - 1, 0.0);
    interp::slerp_player_bounds(c, w.times, w.values, 0, b);
    size_t finite = 0;
    for (double x : b) finite += std::isfinite(x);
    if (m != Mode::BezierSphere) EXPECT_EQ(finite, 0u) << interp::mode_name(m);
    else EXPECT_LT(finite, b.size() / 2);
  }
}
