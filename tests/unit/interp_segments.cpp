// Segments prepared on first use: what a time gives never depends on what was sampled before or
// in which batches; bezier-sphere and euler evaluated per sample (Options::sample_rate) match
// their exact curves and their fits.
#include <cstring>

#include <glm/gtc/quaternion.hpp>

#include "interp/build.h"  // bezier_exact and segment_data, to check the per-sample path itself
#include "interp_util.h"
#include "math/euler.h"

using namespace itest;

namespace {

// Values and derivatives, to compare as bytes.
struct Sampled {
  std::vector<float> v, d;
};

Sampled sample_all(const interp::Curve& c, const std::vector<double>& times) {
  Sampled s;
  s.v = sample(c, times, &s.d);
  return s;
}

bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
}

// Every time of the grid, then single times backwards and a sparse batch on a fresh curve, then
// the grid again: each curve must give the same bytes at every time whatever came before.
void expect_history_free(const Track& t, Mode m, const Options& o) {
  const interp::Curve fresh = build(t, m, o);
  interp::Curve used = build(t, m, o);
  std::vector<double> grid;
  for (double x = t.times.front() - 0.3; x < t.times.back() + 0.3; x += 0.0173) grid.push_back(x);
  for (float k : t.times) grid.push_back(k);
  std::sort(grid.begin(), grid.end());
  for (size_t i = grid.size(); i-- > 0;)
    if (i % 5 == 0) {
      std::vector<float> d;
      const std::vector<float> one = at(used, grid[i], &d);
      const Sampled want = sample_all(fresh, {grid[i]});
      EXPECT_TRUE(same_bytes(one, want.v) && same_bytes(d, want.d)) << interp::mode_name(m) << " t " << grid[i];
    }
  std::vector<double> sparse;
  for (size_t i = 0; i < grid.size(); i += 11) sparse.push_back(grid[i]);
  sample_all(used, sparse);
  const Sampled a = sample_all(fresh, grid), b = sample_all(used, grid);
  EXPECT_TRUE(same_bytes(a.v, b.v)) << interp::mode_name(m);
  EXPECT_TRUE(same_bytes(a.d, b.d)) << interp::mode_name(m);
}

// The keys bit for bit (or negated, the same rotation).
void expect_keys_exact(const Track& t, Mode m, const Options& o) {
  const interp::Curve c = build(t, m, o);
  const std::vector<float> v = sample(c, std::vector<double>(t.times.begin(), t.times.end()));
  for (size_t k = 0; k < t.count(); ++k) {
    bool same = true, negated = true;
    for (int i = 0; i < 4; ++i) {
      same = same && v[k * 4 + i] == t.values[k * 4 + i];
      negated = negated && v[k * 4 + i] == -t.values[k * 4 + i];
    }
    EXPECT_TRUE(same || negated) << interp::mode_name(m) << " key " << k;
  }
}

}  // namespace

TEST(InterpSegments, ValuesDoNotDependOnWhatWasSampledBefore) {
  const Track q = rotation_track(12, 7, 1.2), v = vector_track(12, 3, 8);
  for (double rate : {0.0, 1.0}) {
    Options o;
    o.sample_rate = rate;
    o.euler_curve = Mode::CatmullRom;
    for (Mode m : rotation_modes()) expect_history_free(q, m, o);
    for (Mode m : vector_modes()) expect_history_free(v, m, o);
    Options loop = o;
    loop.loop = true;
    loop.period = double(q.times.back()) - q.times.front() + 0.4;
    for (Mode m : {Mode::Linear, Mode::CatmullRom, Mode::BezierSphere, Mode::Euler}) expect_history_free(q, m, loop);
  }
}

TEST(InterpSegments, SampleRateMustBeAFiniteNumberAtLeastZero) {
  const Track t = rotation_track(4, 3);
  interp::Curve c;
  for (double bad : {-1.0, std::nan(""), double(INFINITY)}) {
    Options o;
    o.sample_rate = bad;
    EXPECT_EQ(interp::build_curve(t.keys(), Mode::BezierSphere, o, &c), "sample rate must be a finite number >= 0");
  }
}

TEST(InterpSegments, BadKeysAreNamed) {
  Track t = vector_track(5, 3, 4);
  interp::Curve c;
  Track nan_time = t;
  nan_time.times[3] = std::nanf("");
  EXPECT_EQ(interp::build_curve(nan_time.keys(), Mode::Linear, {}, &c), "key 3 has a non-finite time");
  Track inf_value = t;
  inf_value.values[7] = INFINITY;
  EXPECT_EQ(interp::build_curve(inf_value.keys(), Mode::Linear, {}, &c), "key 2 has a non-finite value or tangent");
  Track cs = t;
  cs.in.assign(cs.values.size(), 0.0f);
  cs.out.assign(cs.values.size(), 0.0f);
  cs.out[13] = std::nanf("");
  EXPECT_EQ(interp::build_curve(cs.keys(), Mode::CubicSpline, {}, &c), "key 4 has a non-finite value or tangent");
}

// The per-sample construction in double against the seed's, slerped in long double.
TEST(InterpSegments, BezierSeriesIsTheSeedsConstructionToRounding) {
  for (uint64_t seed : {201u, 202u, 203u})
    for (double step : {0.05, 0.3, 0.6}) {
      const Track t = rotation_track(7, seed, step);
      interp::Curve c = build(t, Mode::BezierSphere);
      const std::vector<glm::dvec4> q = padded_keys(t);
      for (size_t j = 0; j + 1 < t.count(); ++j) {
        glm::dvec4 k[4];
        interp::bezier_controls(c, j, k);
        double series[interp::kBezierExact];
        if (interp::bezier_exact_prepare(k, series) == 0) continue;  // too wide: always fitted
        for (int i = 0; i <= 40; ++i) {
          const double u = i / 40.0;
          double r[4], dr[4];
          interp::bezier_exact(series, u, r, dr);
          EXPECT_LT(glm::length(glm::dvec4(r[0], r[1], r[2], r[3]) - seed_bezier(q, int(j) + 1, u)), 2e-15)
              << "seed " << seed << " step " << step << " j " << j << " u " << u;
          // The derivative against a central difference of the long double construction.
          const double h = 1e-5;
          const glm::dvec4 fd = (seed_bezier(q, int(j) + 1, u + h) - seed_bezier(q, int(j) + 1, u - h)) / (2 * h);
          EXPECT_LT(glm::length(glm::dvec4(dr[0], dr[1], dr[2], dr[3]) - fd), 1e-8 * std::max(1.0, glm::length(fd)));
        }
      }
    }
}

// Per sample (a sample rate that sees each 0.2 to 1 s segment under 24 times) bezier-sphere is the
// construction rounded to float; fitted (no rate), within the fit's 1e-7.
TEST(InterpSegments, BezierPerSampleAndFittedBothMatchTheConstruction) {
  for (double h : {1.0, 1.0 / 3})
    for (double step : {0.2, 0.6}) {
      const Track t = rotation_track(9, 211, step);
      Options fit, exact;
      fit.handle = exact.handle = h;
      exact.sample_rate = 1;
      const interp::Curve cf = build(t, Mode::BezierSphere, fit), ce = build(t, Mode::BezierSphere, exact);
      const std::vector<glm::dvec4> q = padded_keys(t);
      double worst_fit = 0, worst_exact = 0;
      for (size_t j = 0; j + 1 < t.count(); ++j)
        for (int i = 1; i < 60; ++i) {
          const double u = (i + 0.37) / 61;
          const double time = t.times[j] + u * (double(t.times[j + 1]) - t.times[j]);
          const glm::dvec4 want = seed_bezier(q, int(j) + 1, u, h);
          worst_fit = std::max(worst_fit, rot_dist(q4(at(cf, time)), want));
          worst_exact = std::max(worst_exact, rot_dist(q4(at(ce, time)), want));
        }
      EXPECT_LT(worst_fit, 1.5e-7) << "handle " << h;
      EXPECT_LT(worst_exact, 6e-8) << "handle " << h;  // half a float ulp below 1, and the time's rounding
    }
}

// Euler per sample: a single-axis key set is that axis's angle curve exactly (to float), also at
// gimbal-heavy conventions, and the fitted curve agrees within the fit's tolerance.
TEST(InterpSegments, EulerPerSampleIsItsAngleCurve) {
  Rng r(31);
  for (const char* name : {"xyz", "ZYX", "YXZ", "zxz", "XYX"}) {
    math::EulerOrder order;
    ASSERT_TRUE(math::parse_euler_order(name, &order));
    const bool proper = order.axes[0] == order.axes[2];
    Track t;
    t.kind = Kind::Rotation;
    t.width = 4;
    std::vector<glm::dvec3> angles;
    glm::dvec3 a(0.3, proper ? 0.9 : 0.2, -0.4);
    for (int k = 0; k < 7; ++k) {
      angles.push_back(a);
      t.times.push_back(0.5f * k);
      const glm::dquat qk = math::euler_to_quat(a, order);
      for (double x : {qk.x, qk.y, qk.z, qk.w}) t.values.push_back(float(x));
      a += glm::dvec3(r.range(-0.3, 0.5), r.range(-0.2, 0.2), r.range(-0.3, 0.5));
    }
    Options fit, exact;
    fit.euler_order = exact.euler_order = order;
    exact.sample_rate = 1;
    const interp::Curve cf = build(t, Mode::Euler, fit), ce = build(t, Mode::Euler, exact);
    for (int k = 0; k + 1 < 7; ++k)
      for (double u : {0.1, 0.5, 0.77}) {
        // Linear angle curves: the angles at u are the keys' mixed by u.
        const glm::dquat m = math::euler_to_quat((1 - u) * angles[k] + u * angles[k + 1], order);
        const glm::dvec4 want(m.x, m.y, m.z, m.w);
        const double time = 0.5 * (k + u);
        EXPECT_LT(rot_dist(q4(at(ce, time)), want), 6e-8) << name << " key " << k << " u " << u;
        EXPECT_LT(rot_dist(q4(at(cf, time)), want), 1.5e-7) << name << " key " << k << " u " << u;
      }
  }
}

// Big turns inside one segment (a half angle over 90 degrees: the library's sin and cos rather
// than the series from the segment's start), per sample and fitted.
TEST(InterpSegments, EulerTurnsOfMoreThanHalfACircleInOneSegment) {
  const std::vector<double> deg = {0, 170, 340, 510, 600};
  const std::vector<float> times = {0, 1, 2, 3, 4};
  std::vector<double> rad;
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  t.times = times;
  for (double d : deg) {
    rad.push_back(d * M_PI / 180);
    const glm::dvec4 q = axis_angle({0, 1, 0}, rad.back());
    for (int c = 0; c < 4; ++c) t.values.push_back(float(q[c]));
  }
  for (double rate : {1.0, 0.0}) {
    Options o;
    o.sample_rate = rate;
    o.euler_curve = Mode::CatmullRom;
    ASSERT_TRUE(math::parse_euler_order("yxz", &o.euler_order));
    const interp::Curve c = build(t, Mode::Euler, o);
    for (double x = 0; x <= 4; x += 0.03125)
      EXPECT_LT(rot_dist(q4(at(c, x)), axis_angle({0, 1, 0}, ref_catmull_rom(times, rad, x))), rate > 0 ? 6e-8 : 1.5e-7)
          << "rate " << rate << " t " << x;
  }
}

// Which segments are fitted follows the rate: a segment that will see fewer samples than a fit
// costs is evaluated per sample, a long one is fitted, and the curve stays one curve across the
// boundary: keys exact, the direction of turning continuous (bezier-sphere's speed jumps where
// the key spacing does, as the seed's construction ignores time), euler's catmull-rom angle
// curves C1 in time.
TEST(InterpSegments, SampleRateChoosesPerSegment) {
  Track t = rotation_track(6, 41, 0.5);
  t.times = {0, 0.1f, 0.2f, 5.2f, 5.3f, 10.3f};
  for (Mode m : {Mode::BezierSphere, Mode::Euler}) {
    Options o;
    o.sample_rate = 10;  // 1 sample in 0.1 s, 50 in 5 s: fitted only from 24
    o.euler_curve = Mode::CatmullRom;
    interp::Curve c = build(t, m, o);
    expect_keys_exact(t, m, o);
    const bool fitted[] = {false, false, true, false, true};
    for (size_t j = 0; j < 5; ++j) EXPECT_EQ(interp::segment_data(c, j)[1] != 0, fitted[j]) << interp::mode_name(m) << " " << j;
    for (size_t k = 1; k + 1 < t.count(); ++k) {
      const double x = t.times[k];
      std::vector<float> dl, dr;
      at(c, std::nextafter(x, -1.0), &dl);
      at(c, x, &dr);
      const glm::dvec4 l = q4(dl), r = q4(dr);
      if (m == Mode::BezierSphere) EXPECT_GT(glm::dot(l, r) / (glm::length(l) * glm::length(r)), 0.9999) << "key " << k;
      else EXPECT_LT(glm::length(l - r), 1e-4 * std::max(1.0, glm::length(r))) << "key " << k;
    }
  }
}

// glTF LINEAR playback of rotations (Options::keep_key_signs): keys come out as authored, bit for
// bit, and each segment is the shorter-arc slerp from its first key (Appendix C); the same
// rotations as the hemisphere-aligned curve.
TEST(InterpSegments, LinearKeepingKeySignsIsGltfPlayback) {
  const Track t = rotation_track(14, 51, 1.4);  // random signs
  Options o;
  o.keep_key_signs = true;
  const interp::Curve c = build(t, Mode::Linear, o), aligned = build(t, Mode::Linear);
  const std::vector<float> keys = sample(c, std::vector<double>(t.times.begin(), t.times.end()));
  EXPECT_TRUE(same_bytes(keys, t.values));
  double worst = 0, worst_aligned = 0;
  for (size_t j = 0; j + 1 < t.count(); ++j)
    for (double u : {0.1, 0.35, 0.5, 0.8, 0.99}) {
      const double x = t.times[j] + u * (double(t.times[j + 1]) - t.times[j]);
      const glm::dvec4 want = ref_slerp(q4(t.values, j), q4(t.values, j + 1), u, true);
      const glm::dvec4 got = q4(at(c, x));
      worst = std::max(worst, glm::length(got - want));  // the same quaternion, not only the rotation
      worst_aligned = std::max(worst_aligned, rot_dist(got, q4(at(aligned, x))));
    }
  EXPECT_LT(worst, 2e-7);
  EXPECT_LT(worst_aligned, 1e-7);
}
