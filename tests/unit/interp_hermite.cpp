// Hermite modes against hand-computed expectations: lines reproduced, the tangent formulas'
// identities, continuity and corners, end conditions, glTF CUBICSPLINE by the spec's formula.
#include "interp_util.h"

using namespace itest;

namespace {

// Keys on v(t) = a + b t (per component) at uneven times.
Track line_track(int width, const std::vector<double>& a, const std::vector<double>& b) {
  Track t;
  t.width = width;
  t.times = {0.0f, 0.3f, 1.1f, 1.5f, 2.6f, 4.0f, 4.25f};
  for (float x : t.times)
    for (int c = 0; c < width; ++c) t.values.push_back(float(a[c] + b[c] * x));
  return t;
}

std::vector<double> grid(double lo, double hi, double step) {
  std::vector<double> g;
  for (double x = lo; x <= hi; x += step) g.push_back(x);
  return g;
}

// Second-order one-sided derivatives from values only (h = 1e-3).
double right_derivative(const interp::Curve& c, double t, int comp) {
  const double h = 1e-3;
  const std::vector<float> v = sample(c, {t, t + h, t + 2 * h});
  const int w = c.width;
  return (-3.0 * v[comp] + 4.0 * v[w + comp] - v[2 * w + comp]) / (2 * h);
}
double left_derivative(const interp::Curve& c, double t, int comp) {
  const double h = 1e-3;
  const std::vector<float> v = sample(c, {t - 2 * h, t - h, t});
  const int w = c.width;
  return (3.0 * v[2 * w + comp] - 4.0 * v[w + comp] + v[comp]) / (2 * h);
}

Track wave_track() {
  Track t;
  t.width = 2;
  t.times = {0.0f, 0.4f, 1.5f, 1.9f, 3.0f, 3.3f, 4.5f};
  for (float x : t.times) {
    t.values.push_back(std::sin(2 * x) + 0.3f * x);
    t.values.push_back(std::cos(1.3f * x) * 2);
  }
  return t;
}

}  // namespace

TEST(InterpHermite, CubicModesReproduceALineAtUnevenTimes) {
  const Track t = line_track(3, {1.0, -2.0, 0.5}, {0.75, 2.5, -1.25});
  Track cs = t;
  for (size_t k = 0; k < t.count(); ++k)
    for (double b : {0.75, 2.5, -1.25}) {
      cs.in.push_back(float(b));
      cs.out.push_back(float(b));
    }
  const std::vector<double> g = grid(t.times.front(), t.times.back(), 0.01);
  for (Mode m : {Mode::Linear, Mode::FiniteDifference, Mode::Cardinal, Mode::CatmullRom,
                 Mode::KochanekBartels, Mode::CubicSpline}) {
    interp::Curve c = build(m == Mode::CubicSpline ? cs : t, m);
    std::vector<float> d;
    const std::vector<float> v = sample(c, g, &d);
    for (size_t i = 0; i < g.size(); ++i) {
      EXPECT_NEAR(v[i * 3 + 0], 1.0 + 0.75 * g[i], 2e-6) << interp::mode_name(m) << " t " << g[i];
      EXPECT_NEAR(v[i * 3 + 1], -2.0 + 2.5 * g[i], 2e-6) << interp::mode_name(m);
      EXPECT_NEAR(v[i * 3 + 2], 0.5 - 1.25 * g[i], 2e-6) << interp::mode_name(m);
      EXPECT_NEAR(d[i * 3 + 0], 0.75, 1e-4) << interp::mode_name(m);
      EXPECT_NEAR(d[i * 3 + 1], 2.5, 1e-4) << interp::mode_name(m);
    }
  }
}

TEST(InterpHermite, CatmullRomIsCardinalWithZeroTension) {
  const Track t = wave_track();
  const std::vector<double> g = grid(-0.2, 4.7, 0.011);
  Options zero;
  EXPECT_EQ(sample(build(t, Mode::CatmullRom), g), sample(build(t, Mode::Cardinal, zero), g));
  Options half;
  half.tension = 0.5f;
  EXPECT_NE(sample(build(t, Mode::CatmullRom), g), sample(build(t, Mode::Cardinal, half), g));
}

TEST(InterpHermite, CardinalTangentIsScaledCentralSlope) {
  const Track t = wave_track();
  Options o;
  o.tension = 0.4f;
  interp::Curve c = build(t, Mode::Cardinal, o);
  for (size_t k = 1; k + 1 < t.count(); ++k) {
    std::vector<float> d;
    at(c, t.times[k], &d);
    for (int comp = 0; comp < 2; ++comp) {
      const double want = (1 - 0.4) * (double(t.values[(k + 1) * 2 + comp]) - t.values[(k - 1) * 2 + comp]) /
                          (double(t.times[k + 1]) - t.times[k - 1]);
      EXPECT_NEAR(d[comp], want, 1e-5);
    }
  }
}

TEST(InterpHermite, KochanekBartelsSpecialCases) {
  const Track t = wave_track();
  const std::vector<double> g = grid(-0.2, 4.7, 0.013);
  auto kb = [&](float T, float C, float B) {
    Options o;
    o.tension = T;
    o.continuity = C;
    o.bias = B;
    return sample(build(t, Mode::KochanekBartels, o), g);
  };
  const std::vector<float> fd = sample(build(t, Mode::FiniteDifference), g);
  const std::vector<float> lin = sample(build(t, Mode::Linear), g);
  const std::vector<float> k000 = kb(0, 0, 0), kc = kb(0, -1, 0);
  for (size_t i = 0; i < fd.size(); ++i) {
    EXPECT_NEAR(k000[i], fd[i], 2e-6);
    EXPECT_NEAR(kc[i], lin[i], 2e-6);
  }
  // T = 1: zero tangents, so each segment is v0 + (3 s^2 - 2 s^3)(v1 - v0).
  Options tight;
  tight.tension = 1;
  interp::Curve c = build(t, Mode::KochanekBartels, tight);
  for (size_t k = 0; k + 1 < t.count(); ++k)
    for (double s : {0.0, 0.2, 0.5, 0.85}) {
      const double t0 = t.times[k], t1 = t.times[k + 1];
      std::vector<float> d;
      const std::vector<float> v = at(c, t0 + s * (t1 - t0), &d);
      for (int comp = 0; comp < 2; ++comp) {
        const double v0 = t.values[k * 2 + comp], v1 = t.values[(k + 1) * 2 + comp];
        EXPECT_NEAR(v[comp], v0 + (3 * s * s - 2 * s * s * s) * (v1 - v0), 2e-6);
        if (s == 0) {
          EXPECT_NEAR(d[comp], 0.0, 1e-9);
        }
      }
    }
}

TEST(InterpHermite, KochanekBartelsTangentsFollowTheNotes) {
  // In and out tangents at an inner key, read from the curve's one-sided derivatives, against
  // seed-notes.md's formulas with d_prev, d_next the neighbouring chord slopes.
  const Track t = wave_track();
  const double T = 0.2, C = 0.5, B = -0.3;
  Options o;
  o.tension = float(T);
  o.continuity = float(C);
  o.bias = float(B);
  interp::Curve c = build(t, Mode::KochanekBartels, o);
  double max_corner = 0;
  for (size_t k = 1; k + 1 < t.count(); ++k)
    for (int comp = 0; comp < 2; ++comp) {
      const double vp = t.values[(k - 1) * 2 + comp], v = t.values[k * 2 + comp], vn = t.values[(k + 1) * 2 + comp];
      const double dp = (v - vp) / (double(t.times[k]) - t.times[k - 1]);
      const double dn = (vn - v) / (double(t.times[k + 1]) - t.times[k]);
      const double out = (1 - T) * (1 + B) * (1 + C) / 2 * dp + (1 - T) * (1 - B) * (1 - C) / 2 * dn;
      const double in = (1 - T) * (1 + B) * (1 - C) / 2 * dp + (1 - T) * (1 - B) * (1 + C) / 2 * dn;
      EXPECT_NEAR(right_derivative(c, t.times[k], comp), out, 2e-3 * std::max(1.0, std::abs(out)));
      EXPECT_NEAR(left_derivative(c, t.times[k], comp), in, 2e-3 * std::max(1.0, std::abs(in)));
      // The corner is real: the sides differ by (1 - T) C ((1 + B) d_prev - (1 - B) d_next).
      EXPECT_NEAR(out - in, (1 - T) * C * ((1 + B) * dp - (1 - B) * dn), 1e-9);
      max_corner = std::max(max_corner, std::abs(out - in));
    }
  EXPECT_GT(max_corner, 0.5);  // the data has corners big enough for the checks above to see
}

TEST(InterpHermite, C1ModesHaveNoCornerAtInnerKeys) {
  const Track t = wave_track();
  Options kb;
  kb.tension = -0.4f;
  kb.bias = 0.6f;  // C = 0: still C1
  for (auto [m, o] : std::vector<std::pair<Mode, Options>>{{Mode::FiniteDifference, {}},
                                                           {Mode::Cardinal, {}},
                                                           {Mode::CatmullRom, {}},
                                                           {Mode::KochanekBartels, kb}}) {
    interp::Curve c = build(t, m, o);
    for (size_t k = 1; k + 1 < t.count(); ++k)
      for (int comp = 0; comp < 2; ++comp) {
        const double l = left_derivative(c, t.times[k], comp), r = right_derivative(c, t.times[k], comp);
        EXPECT_NEAR(l, r, 3e-3 * std::max(1.0, std::abs(l))) << interp::mode_name(m) << " key " << k;
      }
  }
  // And linear does have corners there (the test can tell).
  interp::Curve lin = build(t, Mode::Linear);
  EXPECT_GT(std::abs(left_derivative(lin, t.times[1], 0) - right_derivative(lin, t.times[1], 0)), 0.1);
}

TEST(InterpHermite, EndTangentsExtrapolateOrFlatten) {
  const Track t = wave_track();
  const size_t n = t.count();
  const double slope_first = (double(t.values[2]) - t.values[0]) / (double(t.times[1]) - t.times[0]);
  const double slope_last = (double(t.values[(n - 1) * 2]) - t.values[(n - 2) * 2]) /
                            (double(t.times[n - 1]) - t.times[n - 2]);
  for (Mode m : {Mode::FiniteDifference, Mode::CatmullRom, Mode::KochanekBartels}) {
    interp::Curve c = build(t, m);
    std::vector<float> d0, d1;
    at(c, t.times.front(), &d0);
    at(c, t.times.back(), &d1);
    EXPECT_NEAR(d0[0], slope_first, 1e-5) << interp::mode_name(m);
    EXPECT_NEAR(d1[0], slope_last, 1e-5) << interp::mode_name(m);
    Options flat;
    flat.ends = interp::Ends::ZeroSlope;
    interp::Curve z = build(t, m, flat);
    at(z, t.times.front(), &d0);
    at(z, t.times.back(), &d1);
    EXPECT_EQ(d0[0], 0.0f);
    EXPECT_EQ(d1[0], 0.0f);
    EXPECT_NEAR(right_derivative(z, t.times.front(), 0), 0.0, 2e-3);
    // Outside the range the curve is flat and clamped.
    std::vector<float> dout;
    at(c, t.times.back() + 1, &dout);
    EXPECT_EQ(dout[0], 0.0f);
  }
}

TEST(InterpHermite, DerivativeOutputIsTheCurvesDerivative) {
  const Track t = wave_track();
  Options kb;
  kb.tension = 0.1f;
  kb.continuity = 0.3f;
  kb.bias = -0.2f;
  for (auto [m, o] : std::vector<std::pair<Mode, Options>>{{Mode::Linear, {}},
                                                           {Mode::FiniteDifference, {}},
                                                           {Mode::Cardinal, kb},
                                                           {Mode::KochanekBartels, kb}}) {
    interp::Curve c = build(t, m, o);
    for (double x = 0.05; x < 4.45; x += 0.0731) {
      const double h = 1e-3;
      std::vector<float> d;
      at(c, x, &d);
      const std::vector<float> v = sample(c, {x - h, x + h});
      for (int comp = 0; comp < 2; ++comp) {
        const double fd = (double(v[2 + comp]) - v[comp]) / (2 * h);
        bool near_key = false;
        for (float k : t.times) near_key = near_key || std::abs(k - x) < 2 * h;
        if (!near_key) {
          EXPECT_NEAR(d[comp], fd, 2e-3 * std::max(1.0, std::abs(fd))) << interp::mode_name(m) << " " << x;
        }
      }
    }
  }
}

TEST(InterpCubicSpline, MatchesTheSpecFormulaByHand) {
  // One scalar segment t in [1, 3], v 2 -> 5, out-tangent 1.5, in-tangent -0.5 (per second).
  // glTF Appendix C with h = 2: at s = 0.5, v = 0.5*2 + 0.125*2*1.5 + 0.5*5 - 0.125*2*(-0.5) = 4;
  // at s = 0.25 the basis is (0.84375, 0.140625, 0.15625, -0.046875), v = 2.9375, and
  // dv/dt = (-1.125*2 + 0.1875*2*1.5 + 1.125*5 - 0.3125*2*(-0.5)) / 2 = 2.125.
  Track t;
  t.times = {1, 3};
  t.values = {2, 5};
  t.in = {0, -0.5f};
  t.out = {1.5f, 0};
  interp::Curve c = build(t, Mode::CubicSpline);
  EXPECT_NEAR(at(c, 2.0)[0], 4.0, 1e-6);
  std::vector<float> d;
  EXPECT_NEAR(at(c, 1.5, &d)[0], 2.9375, 1e-6);
  EXPECT_NEAR(d[0], 2.125, 1e-6);
  // Tangents are per second: the same keys over twice the duration bend twice as far.
  Track slow = t;
  slow.times = {1, 5};
  interp::Curve cs = build(slow, Mode::CubicSpline);
  // s = 0.5, h = 4: 0.5*2 + 0.125*4*1.5 + 0.5*5 - 0.125*4*(-0.5) = 4.5
  EXPECT_NEAR(at(cs, 3.0)[0], 4.5, 1e-6);
}

TEST(InterpCubicSpline, RotationsAreNormalizedComponentwiseCubics) {
  // q0 = identity, q1 = 90 deg about z, out-tangent of q0 (0, 0, 0.4, 0), in-tangent of q1 zero,
  // keys 2 s apart. At s = 0.5: p = 0.5 q0 + 0.125*2*b0 + 0.5 q1, then p / |p| (glTF).
  const double r = std::sqrt(0.5);
  Track t;
  t.kind = Kind::Rotation;
  t.width = 4;
  t.times = {0, 2};
  t.values = {0, 0, 0, 1, 0, 0, float(r), float(r)};
  t.in = {0, 0, 0, 0, 0, 0, 0, 0};
  t.out = {0, 0, 0.4f, 0, 0, 0, 0, 0};
  interp::Curve c = build(t, Mode::CubicSpline);
  const glm::dvec4 p(0, 0, 0.5 * r + 0.25 * 0.4, 0.5 + 0.5 * r);
  const glm::dvec4 want = p / glm::length(p);
  const glm::dvec4 got = q4(at(c, 1.0));
  EXPECT_LT(glm::length(got - want), 1e-6);
  // Sign as authored: the keys are not flipped for cubicspline even when dot < 0.
  Track flip = t;
  for (int i = 4; i < 8; ++i) flip.values[i] = -flip.values[i];
  interp::Curve cf = build(flip, Mode::CubicSpline);
  EXPECT_EQ(at(cf, 2.0)[3], -float(r));
}
