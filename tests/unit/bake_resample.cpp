// Resampling curves as glTF output, checked against closed forms and glTF's own playback rules.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "anim/curves.h"
#include "bake/grid.h"
#include "bake/resample.h"
#include "math/quat.h"

namespace {

constexpr double kPi = 3.14159265358979323846;

interp::Curve curve_of(const std::vector<float>& times, const std::vector<float>& values, int width,
                       interp::Mode mode, bool rotation = false, bool loop = false) {
  interp::Keys k;
  k.times = times;
  k.values = values;
  k.width = width;
  k.kind = rotation ? interp::Kind::Rotation : interp::Kind::Vector;
  interp::Options o;
  o.loop = loop;
  interp::Curve c;
  std::string why = interp::build_curve(k, mode, o, &c);
  EXPECT_EQ(why, "");
  return c;
}

std::vector<float> quat_z(const std::vector<double>& degrees) {
  std::vector<float> q;
  for (double d : degrees) {
    double h = d * kPi / 360;
    q.insert(q.end(), {0.f, 0.f, float(std::sin(h)), float(std::cos(h))});
  }
  return q;
}

// The deviation of the written frames (g.times) from curve c, probes per interval.
double deviation(const interp::Curve& c, const bake::Grid& g, std::span<const float> out, bake::Interpolation output,
                 int probes) {
  double dev = -1;
  bake::DeviationJob d;
  d.curve = &c;
  d.key_times = g.times;
  d.values = out;
  d.output = output;
  d.probes = probes;
  d.result = &dev;
  EXPECT_TRUE(d.run());
  return dev;
}

TEST(Resample, LinearVectorMatchesLerpAndHitsKeysExactly) {
  std::vector<float> t{0, 0.5f, 2};
  std::vector<float> v{0, 0, 0, 1, 2, 3, -1, 0, 4};
  interp::Curve c = curve_of(t, v, 3, interp::Mode::Linear);
  bake::Grid g = bake::make_grid(0, 2, 4);  // frames every 0.25 s: 0.5 is a frame
  std::vector<float> out(g.samples.size() * 3);
  bake::ResampleJob job{&c, g.samples, bake::Interpolation::Linear, false, false, out};
  ASSERT_TRUE(job.run());
  ASSERT_EQ(g.samples.size(), 9u);
  EXPECT_EQ(std::memcmp(&out[2 * 3], &v[3], 12), 0) << "frame at t = 0.5 must be the key bit for bit";
  EXPECT_EQ(std::memcmp(&out[8 * 3], &v[6], 12), 0);
  // t = 1.25: halfway between keys 1 and 2 -> (1 + -1) / 2, (2 + 0) / 2, (3 + 4) / 2.
  EXPECT_NEAR(out[5 * 3 + 0], 0.0, 1e-6);
  EXPECT_NEAR(out[5 * 3 + 1], 1.0, 1e-6);
  EXPECT_NEAR(out[5 * 3 + 2], 3.5, 1e-6);
}

TEST(Resample, SlerpFramesAreUnitAndEvenlySpacedInAngle) {
  std::vector<float> t{0, 1};
  interp::Curve c = curve_of(t, quat_z({0, 90}), 4, interp::Mode::Linear, true);
  bake::Grid g = bake::make_grid(0, 1, 10);
  std::vector<float> out(g.samples.size() * 4);
  bake::ResampleJob job{&c, g.samples, bake::Interpolation::Linear, false, false, out};
  ASSERT_TRUE(job.run());
  for (size_t k = 0; k < g.samples.size(); ++k) {
    const float* q = &out[k * 4];
    EXPECT_NEAR(std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]), 1.0, 1e-6);
    double angle = 2 * std::atan2(q[2], q[3]) * 180 / kPi;
    EXPECT_NEAR(angle, 90.0 * g.samples[k], 1e-4) << k;
  }
}

TEST(Resample, LinearBakeOfLinearCurveHasNoDeviation) {
  // Keys on the grid: the baked LINEAR playback is the curve itself between frames.
  std::vector<float> t{0, 1, 2};
  std::vector<float> v{0, 5, 1};
  interp::Curve c = curve_of(t, v, 1, interp::Mode::Linear);
  bake::Grid g = bake::make_grid(0, 2, 30);
  std::vector<float> out(g.samples.size());
  ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::Linear, false, false, out}.run()));
  EXPECT_LT(deviation(c, g, out, bake::Interpolation::Linear, 4), 1e-5);
}

TEST(Resample, DeviationOfLinearBakeOfSmoothCurveShrinksQuadratically) {
  // Catmull-Rom through sin(t): a LINEAR bake's chord error is about h^2 / 8 * |f''|, so
  // doubling the frame rate divides it by about four.
  std::vector<float> t, v;
  for (int k = 0; k <= 8; ++k) {
    t.push_back(float(k * 0.25));
    v.push_back(float(std::sin(k * 0.25 * 2)));
  }
  interp::Curve c = curve_of(t, v, 1, interp::Mode::CatmullRom);
  double dev[2];
  for (int i = 0; i < 2; ++i) {
    bake::Grid g = bake::make_grid(0, 2, i == 0 ? 20 : 40);
    std::vector<float> out(g.samples.size());
    ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::Linear, false, false, out}.run()));
    dev[i] = deviation(c, g, out, bake::Interpolation::Linear, 7);
  }
  // h = 1/20 and |f''| about 4 (sin(2t)); the spline's pieces bend a little more than the sine
  // they sample, so allow |f''| <= 5: bound h^2 / 8 * 5 = 1.56e-3.
  EXPECT_GT(dev[0], 1e-5);
  EXPECT_LT(dev[0], 1.6e-3);
  EXPECT_NEAR(dev[0] / dev[1], 4.0, 0.8);
}

TEST(Resample, CubicSplineOutputOfHermiteCurveIsExactAtItsKeys) {
  // keep-keys: the curve's own keys written as CUBICSPLINE reproduce it everywhere.
  std::vector<float> t{0, 0.4f, 1, 1.7f, 2};
  std::vector<float> v{0, 0, 1, 2, 1, 0, -1, 3, 0.5f, 2, 2, 2, 0, 1, 0};
  for (interp::Mode mode : {interp::Mode::CatmullRom, interp::Mode::FiniteDifference, interp::Mode::KochanekBartels}) {
    interp::Curve c = curve_of(t, v, 3, mode);
    ASSERT_TRUE(bake::exact_at_keys(c, bake::Interpolation::CubicSpline));
    bake::Grid g = bake::key_grid(t, 0, 2);
    std::vector<float> out(g.samples.size() * 3 * 3);
    ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::CubicSpline, true, false, out}.run()));
    double dev = deviation(c, g, out, bake::Interpolation::CubicSpline, 9);
    EXPECT_LT(dev, 1e-5) << interp::mode_name(mode);
    // glTF: the first in-tangent and the last out-tangent are zero.
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(out[k], 0.f);
      EXPECT_EQ(out[out.size() - 3 + k], 0.f);
    }
  }
}

TEST(Resample, RotationHermiteKeepsKeysExactlyWithRawTangents) {
  // Component-wise Catmull-Rom on quaternions, then normalized, is glTF's CUBICSPLINE rotation
  // when the tangents are the raw component tangents.
  std::vector<float> t{0, 0.5f, 1.25f, 2};
  interp::Curve c = curve_of(t, quat_z({0, 60, 100, 170}), 4, interp::Mode::CatmullRom, true);
  bake::Grid g = bake::key_grid(t, 0, 2);
  std::vector<float> out(g.samples.size() * 3 * 4);
  ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::CubicSpline, true, false, out}.run()));
  double dev = deviation(c, g, out, bake::Interpolation::CubicSpline, 9);
  EXPECT_LT(dev, 1e-3) << "degrees";
}

TEST(Resample, CubicSplineOnGridFollowsTheCurveClosely) {
  std::vector<float> t{0, 1, 2, 3};
  std::vector<float> v{0, 2, -1, 1};
  interp::Curve c = curve_of(t, v, 1, interp::Mode::CatmullRom);
  bake::Grid g = bake::make_grid(0, 3, 7);  // frames off the keys
  std::vector<float> lin(g.samples.size()), cub(g.samples.size() * 3);
  ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::Linear, false, false, lin}.run()));
  ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::CubicSpline, false, false, cub}.run()));
  double dl = -1, dc = -1;
  dl = deviation(c, g, lin, bake::Interpolation::Linear, 5);
  dc = deviation(c, g, cub, bake::Interpolation::CubicSpline, 5);
  EXPECT_LT(dc, dl / 5) << "Hermite frames with the curve's derivative beat chords";
}

TEST(Resample, StepOutputHoldsEachFrame) {
  std::vector<float> t{0, 1};
  std::vector<float> v{0, 10};
  interp::Curve c = curve_of(t, v, 1, interp::Mode::Linear);
  bake::Grid g = bake::make_grid(0, 1, 2);
  std::vector<float> out(3);
  ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::Step, false, false, out}.run()));
  EXPECT_EQ(out[1], 5.f);
  double dev = deviation(c, g, out, bake::Interpolation::Step, 1);
  // Held 5 on [0.5, 1) against the line's 5 .. 10: furthest off just before the key at 1.
  EXPECT_NEAR(dev, 5.0, 1e-5);
}

TEST(Resample, ClosedLoopCopiesTheFirstFrameBitForBit) {
  std::vector<float> t{0, 0.5f, 1, 1.5f, 2};
  std::vector<float> v{0, 1, 0, -1, 0};
  interp::Curve c = curve_of(t, v, 1, interp::Mode::CatmullRom, false, true);
  bake::Grid g = bake::make_grid(0, 2, 30);
  std::vector<float> out(g.samples.size() * 3);
  ASSERT_TRUE((bake::ResampleJob{&c, g.samples, bake::Interpolation::CubicSpline, false, true, out}.run()));
  EXPECT_EQ(std::memcmp(&out[1], &out[out.size() - 2], sizeof(float)), 0);
}

TEST(Resample, ValidateRejectsWrongSizes) {
  std::vector<float> t{0, 1}, v{0, 1};
  interp::Curve c = curve_of(t, v, 1, interp::Mode::Linear);
  std::vector<double> times{0, 0.5, 1};
  std::vector<float> small(2), one(1);
  EXPECT_FALSE((bake::ResampleJob{&c, times, bake::Interpolation::Linear, false, false, small}.validate()));
  std::vector<double> single{0};
  EXPECT_FALSE((bake::ResampleJob{&c, single, bake::Interpolation::CubicSpline, false, false, one}.validate()));
  std::vector<double> backwards{1, 0.5, 0};
  std::vector<float> three(3);
  EXPECT_FALSE((bake::ResampleJob{&c, backwards, bake::Interpolation::Linear, false, false, three}.validate()));
}

TEST(Resample, QuantizeRoundsToWhatTheDecoderGivesBack) {
  std::vector<float> v{1, -1, 0.5f, -0.25f, 0.123456f};
  bake::quantize_in_place(v, 16, true);
  for (float f : v) {
    float q = std::round(f * 32767.f);
    EXPECT_EQ(f, std::max(q / 32767.f, -1.f)) << "a decoded SHORT value";
  }
  EXPECT_EQ(v[0], 1.f);
  EXPECT_EQ(v[1], -1.f);
  EXPECT_NEAR(v[4], 0.123456, 0.5 / 32767 + 1e-7);
  std::vector<float> w{0.2f, 1.f, 0.f};
  bake::quantize_in_place(w, 8, false);
  EXPECT_EQ(w[0], 51.f / 255.f);
  EXPECT_EQ(w[1], 1.f);
}

}  // namespace
