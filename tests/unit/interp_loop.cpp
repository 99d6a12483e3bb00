// Loops: a looped curve is the middle period of the open curve through three copies of its
// keys; value and derivative match across the seam; the curve repeats outside one period.
#include "interp_util.h"

using namespace itest;

namespace {

// The keys laid end to end three times, each copy shifted by the period.
Track three_copies(const Track& t, double period) {
  Track r = t;
  r.times.clear();
  r.values.clear();
  r.in.clear();
  r.out.clear();
  for (int copy = 0; copy < 3; ++copy) {
    for (float x : t.times) r.times.push_back(float(x + copy * period));
    r.values.insert(r.values.end(), t.values.begin(), t.values.end());
    r.in.insert(r.in.end(), t.in.begin(), t.in.end());
    r.out.insert(r.out.end(), t.out.begin(), t.out.end());
  }
  return r;
}

double max_diff(const std::vector<float>& a, const std::vector<float>& b, int w, bool rotation) {
  double worst = 0;
  for (size_t i = 0; i < a.size() / w; ++i) {
    if (rotation) {
      worst = std::max(worst, rot_dist(q4(a, i), q4(b, i)));
    } else {
      for (int c = 0; c < w; ++c) worst = std::max(worst, double(std::abs(a[i * w + c] - b[i * w + c])));
    }
  }
  return worst;
}

// Times exactly representable after adding the period (period and times multiples of 1/64).
Track dyadic(Track t) {
  float x = 0.25f;
  for (size_t k = 0; k < t.count(); ++k) {
    t.times[k] = x;
    x += (k % 3 == 0) ? 0.5f : (k % 3 == 1) ? 0.25f : 0.875f;
  }
  return t;
}

void check_three_copies(const Track& t, Mode m, const Options& base, double tol) {
  const double period = double(t.times.back()) - t.times.front() + 0.625;
  Options loop = base;
  loop.loop = true;
  loop.period = period;
  interp::Curve looped = build(t, m, loop);
  interp::Curve open = build(three_copies(t, period), m, base);
  ASSERT_DOUBLE_EQ(interp::curve_end(looped) - interp::curve_start(looped), period);
  std::vector<double> g, g_shifted;
  for (double x = t.times.front(); x < t.times.front() + period; x += 0.0173) {
    g.push_back(x);
    g_shifted.push_back(x + period);
  }
  std::vector<float> dl, dopen;
  const std::vector<float> a = sample(looped, g, &dl), b = sample(open, g_shifted, &dopen);
  const bool rot = t.kind == Kind::Rotation;
  EXPECT_LT(max_diff(a, b, t.width, rot), tol) << interp::mode_name(m);
  if (!rot) {
    EXPECT_LT(max_diff(dl, dopen, t.width, false), 50 * tol) << interp::mode_name(m);
  }
}

}  // namespace

TEST(InterpLoop, LoopIsTheMiddleOfThreeCopies) {
  const Track v = dyadic(vector_track(7, 3, 51));
  for (Mode m : vector_modes()) check_three_copies(v, m, {}, 2e-6);
  Options kb;
  kb.tension = 0.2f;
  kb.continuity = 0.4f;
  kb.bias = -0.5f;
  check_three_copies(v, Mode::KochanekBartels, kb, 2e-6);
  Track cs = v;
  Rng r(5);
  for (size_t i = 0; i < v.values.size(); ++i) {
    cs.in.push_back(float(r.range(-1, 1)));
    cs.out.push_back(float(r.range(-1, 1)));
  }
  check_three_copies(cs, Mode::CubicSpline, {}, 2e-6);
  const Track w = dyadic(vector_track(6, 5, 52));  // a weights vector of 5 morph targets
  for (Mode m : vector_modes()) check_three_copies(w, m, {}, 2e-6);
}

TEST(InterpLoop, RotationLoopIsTheMiddleOfThreeCopies) {
  const Track q = dyadic(rotation_track(7, 53, 1.0));
  for (Mode m : rotation_modes()) check_three_copies(q, m, {}, 2e-6);
  Options o;
  o.euler_curve = Mode::CatmullRom;
  ASSERT_TRUE(math::parse_euler_order("ZYX", &o.euler_order));
  check_three_copies(q, Mode::Euler, o, 2e-6);
}

TEST(InterpLoop, SeamHasNoJumpInValueOrDerivative) {
  for (const Track& t : {dyadic(vector_track(6, 3, 61)), dyadic(rotation_track(6, 62, 1.3))}) {
    const bool rot = t.kind == Kind::Rotation;
    for (Mode m : {Mode::Linear, Mode::CatmullRom, Mode::FiniteDifference, Mode::KochanekBartels, Mode::BezierSphere, Mode::Euler}) {
      if (!rot && interp::mode_is_rotation_only(m)) continue;
      Options o;
      o.loop = true;
      // The closing segment lasts 0.5 s like the first one: bezier-sphere, whose construction
      // ignores key spacing, is C1 in time only between segments of equal duration.
      o.period = double(t.times.back()) - t.times.front() + 0.5;
      o.euler_curve = Mode::CatmullRom;
      interp::Curve c = build(t, m, o);
      const double s = interp::curve_start(c), e = interp::curve_end(c);
      std::vector<float> ds, de;
      const std::vector<float> vs = at(c, s, &ds), ve = at(c, e, &de);
      for (int i = 0; i < t.width; ++i) EXPECT_EQ(ve[i], c.loop_sign * vs[i]) << interp::mode_name(m);
      if (m == Mode::Linear) continue;  // linear has a corner at every key, the seam included
      for (int i = 0; i < t.width; ++i)
        EXPECT_NEAR(de[i], c.loop_sign * ds[i], 1e-4 * std::max(1.0f, std::abs(ds[i]))) << interp::mode_name(m);
      // The curve just after the end continues the start.
      const std::vector<float> after = at(c, e + 1e-3), start_plus = at(c, s + 1e-3);
      for (int i = 0; i < t.width; ++i) EXPECT_NEAR(after[i], c.loop_sign * start_plus[i], 1e-6);
    }
  }
}

TEST(InterpLoop, TrackThatClosesItselfNeedsNoPeriod) {
  Track t = dyadic(vector_track(6, 3, 71));
  std::copy(t.values.begin(), t.values.begin() + 3, t.values.end() - 3);  // last key = first key
  Options o;
  o.loop = true;
  interp::Curve c = build(t, Mode::CatmullRom, o);
  EXPECT_EQ(interp::curve_end(c), t.times.back());
  // Same as the loop over the keys without the closing one, closed by the period.
  Track open = t;
  open.times.pop_back();
  open.values.resize(open.values.size() - 3);
  o.period = double(t.times.back()) - t.times.front();
  interp::Curve c2 = build(open, Mode::CatmullRom, o);
  std::vector<double> g;
  for (double x = t.times.front(); x <= t.times.back(); x += 0.01) g.push_back(x);
  EXPECT_LT(max_diff(sample(c, g), sample(c2, g), 3, false), 1e-6);
}

TEST(InterpLoop, AGivenLongerPeriodWinsOverSelfClosing) {
  // A track that closes itself over 6 s, in a clip that loops every 6.5 s: it must repeat every
  // 6.5 s with the others, so the period adds a closing key; a period equal to the range up to
  // float rounding is the range itself.
  Track t;
  t.times = {0, 1, 1.5f, 3, 4, 5.5f, 6};
  t.values = {0, 2, 1, 1.2f, -0.5f, 0.5f, 0};
  Options o;
  o.loop = true;
  o.period = 6.5;
  interp::Curve c = build(t, Mode::CatmullRom, o);
  EXPECT_EQ(interp::curve_end(c), 6.5);
  EXPECT_EQ(at(c, 6.5)[0], 0.0f);
  EXPECT_EQ(at(c, 6.0)[0], 0.0f);
  EXPECT_EQ(at(c, 7.5)[0], 2.0f);  // one period after key 1
  EXPECT_EQ(at(c, 0.75)[0], at(c, 7.25)[0]);
  o.period = double(t.times.back()) * (1 + 1e-9);
  interp::Curve same = build(t, Mode::CatmullRom, o);
  EXPECT_EQ(interp::curve_end(same), 6.0);
  o.period = 5;
  interp::Curve bad;
  EXPECT_NE(interp::build_curve(t.keys(), Mode::CatmullRom, o, &bad), "");
}

TEST(InterpLoop, RepeatsOutsideThePeriod) {
  const Track t = dyadic(rotation_track(5, 81, 1.5));
  Options o;
  o.loop = true;
  o.period = double(t.times.back()) - t.times.front() + 0.75;
  for (Mode m : {Mode::Linear, Mode::CatmullRom, Mode::BezierSphere}) {
    interp::Curve c = build(t, m, o);
    const double s = interp::curve_start(c), p = interp::curve_period(c);
    std::vector<double> inside, shifted;
    for (double x = s + 0.01; x < s + p; x += 0.097) {
      inside.push_back(x);
      shifted.push_back(x);
    }
    for (int k : {-2, -1, 1, 2, 5}) {
      std::vector<double> g;
      for (double x : inside) g.push_back(x + k * p);
      const std::vector<float> a = sample(c, inside), b = sample(c, g);
      const float sign = (k % 2 != 0) ? c.loop_sign : 1.0f;
      for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(b[i], sign * a[i], 2e-6) << interp::mode_name(m) << " k " << k;
    }
  }
}

TEST(InterpLoop, QuaternionHemisphereHoldsAcrossTheSeam) {
  // A full turn about z in three keys: the quaternions close on the other hemisphere
  // (q(360 deg) = -q(0)), so the loop's sign is -1 and the curve stays continuous.
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  t.times = {0, 1, 2};
  for (int k = 0; k < 3; ++k) {
    const glm::dvec4 q = axis_angle({0, 0, 1}, k * 2 * M_PI / 3);
    for (int c = 0; c < 4; ++c) t.values.push_back(float(q[c]));
  }
  Options o;
  o.loop = true;
  o.period = 3;
  for (Mode m : {Mode::Linear, Mode::CatmullRom, Mode::BezierSphere}) {
    interp::Curve c = build(t, m, o);
    EXPECT_EQ(c.loop_sign, -1.0f);
    std::vector<double> g;
    for (double x = -1; x < 7; x += 0.01) g.push_back(x);
    const std::vector<float> v = sample(c, g);
    double jump = 0;
    for (size_t i = 1; i < g.size(); ++i) jump = std::max(jump, glm::length(q4(v, i) - q4(v, i - 1)));
    EXPECT_LT(jump, 0.05) << interp::mode_name(m);  // 0.01 * pi / 3 per step, 3x at keys for bezier
    // Uniform spin: slerp keeps the angle linear in time, across the seam too.
    if (m == Mode::Linear)
      for (double x : {0.3, 1.7, 2.4, 2.9}) {
        EXPECT_LT(rot_dist(q4(at(c, x)), axis_angle({0, 0, 1}, x * 2 * M_PI / 3)), 1e-6);
      }
  }
}

// A short track far from t = 0 loops with a period just longer than its range: the tolerance
// for "the same as the range" is float rounding of the times, not a fixed fraction of t.
TEST(InterpLoop, ShortTrackFarFromZeroAcceptsItsPeriod) {
  itest::Track t;
  t.times = {1000.0f, 1000.00048828125f};
  t.values = {0.0f, 1.0f};
  interp::Options o;
  o.loop = true;
  o.period = 0.0008;
  interp::Curve c;
  EXPECT_EQ(interp::build_curve(t.keys(), interp::Mode::Linear, o, &c), "");
  EXPECT_DOUBLE_EQ(interp::curve_end(c), 1000.0 + 0.0008);
}
