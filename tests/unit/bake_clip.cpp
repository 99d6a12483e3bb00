// Clip tools (bake/clip.h): split syntax and files, the checks on names, and the loop blend's
// formula against an independent evaluation of f - w D - h D' (and its rotation form's seam).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "bake/bake.h"
#include "bake/clip.h"
#include "io/error.h"
#include "math/quat.h"

namespace {

TEST(Split, SecondsAndFrames) {
  bake::Split s = bake::parse_split("run=1.5:2.25", 30);
  EXPECT_EQ(s.name, "run");
  EXPECT_EQ(s.start, 1.5);
  EXPECT_EQ(s.end, 2.25);
  // Frames of --fps; cut times are glTF floats.
  s = bake::parse_split("walk=10-40f", 30);
  EXPECT_EQ(s.start, double(float(10.0 / 30)));
  EXPECT_EQ(s.end, double(float(40.0 / 30)));
  // The last '=' ends the name.
  s = bake::parse_split("a=b=0:1", 24);
  EXPECT_EQ(s.name, "a=b");
  EXPECT_EQ(s.origin, "--split a=b=0:1");
}

TEST(Split, BadSyntaxIsAUsageError) {
  for (const char* bad : {"run", "run=1", "run=1:x", "run=1-2", "run=a-2f", "run=1:2f:3", "run=:1"})
    EXPECT_THROW(bake::parse_split(bad, 30), io::UsageError) << bad;
}

std::string temp_file(const char* name, const std::string& text) {
  const std::string path = std::string(::testing::TempDir()) + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(Split, CsvAndJsonFiles) {
  const std::string csv = temp_file("clips.csv", "name,start,end\r\n# comment\nidle, 0, 1.5\n\nrun,45f,60f\n");
  std::vector<bake::Split> s = bake::read_split_file(csv, 30);
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "idle");
  EXPECT_EQ(s[0].end, 1.5);
  EXPECT_EQ(s[1].start, 1.5);
  EXPECT_EQ(s[1].end, 2.0);
  EXPECT_EQ(s[1].origin, csv + ":5");
  const std::string js = temp_file("clips.json", R"([{"name": "idle", "start": 0, "end": "15f"}])");
  s = bake::read_split_file(js, 10);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].end, 1.5);
  EXPECT_THROW(bake::read_split_file(temp_file("bad.csv", "idle,0\n"), 30), io::UsageError);
  EXPECT_THROW(bake::read_split_file(temp_file("bad.json", R"([{"name": 3, "start": 0, "end": 1}])"), 30), io::UsageError);
  EXPECT_THROW(bake::read_split_file(temp_file("empty.csv", "# nothing\n"), 30), io::UsageError);
}

TEST(Split, NamesMustBeUniqueAndValid) {
  bake::Settings s;
  s.clip.splits = {bake::parse_split("a=0:1", 30), bake::parse_split("b=0.5:2", 30)};  // overlaps are fine
  EXPECT_EQ(bake::validate_clip(s), "");
  s.clip.splits.push_back(bake::parse_split("a=2:3", 30));
  EXPECT_NE(bake::validate_clip(s).find("given twice"), std::string::npos);
  s.clip.splits = {bake::parse_split("=0:1", 30)};
  EXPECT_NE(bake::validate_clip(s).find("empty"), std::string::npos);
  s.clip.splits = {bake::parse_split("\xff\xfe=0:1", 30)};
  EXPECT_NE(bake::validate_clip(s).find("UTF-8"), std::string::npos);
  s.clip.splits = {bake::parse_split("caf\xc3\xa9=0:1", 30)};
  EXPECT_EQ(bake::validate_clip(s), "");
  s.clip.splits = {bake::parse_split("a=1:1", 30)};
  EXPECT_NE(bake::validate_clip(s).find("END must be after START"), std::string::npos);
}

// f(t) = (t^2, sin t, 0.5 t) sampled with exact derivatives; the blend computed here from its
// definition, independently of BlendJob's loop.
TEST(BlendJob, VectorsFollowTheFormulaAndCloseC1) {
  const int n = 201;
  const double A = 0.5, B = 2.5, S = 0.8;
  std::vector<double> t(n);
  std::vector<float> v(n * 3), in(n * 3), out(n * 3);
  auto f = [](double x) { return std::vector<double>{x * x, std::sin(x), 0.5 * x}; };
  auto fd = [](double x) { return std::vector<double>{2 * x, std::cos(x), 0.5}; };
  for (int k = 0; k < n; ++k) {
    t[k] = A + (B - A) * k / (n - 1);
    for (int c = 0; c < 3; ++c) {
      v[k * 3 + c] = float(f(t[k])[c]);
      in[k * 3 + c] = out[k * 3 + c] = float(fd(t[k])[c]);
    }
  }
  double gap = -1, slope_gap = -1;
  bake::BlendJob job{t, 3, false, false, S, v, in, out, &gap, &slope_gap};
  ASSERT_TRUE(job.run());
  std::vector<double> D(3), Dp(3);
  double g = 0, gp = 0;
  for (int c = 0; c < 3; ++c) {
    D[c] = double(float(f(B)[c])) - double(float(f(A)[c]));
    Dp[c] = double(float(fd(B)[c])) - double(float(fd(A)[c]));
    g += D[c] * D[c], gp += Dp[c] * Dp[c];
  }
  EXPECT_NEAR(gap, std::sqrt(g), 1e-12);
  EXPECT_NEAR(slope_gap, std::sqrt(gp), 1e-12);
  for (int k = 0; k < n; ++k) {
    const double u = std::max(0.0, (t[k] - (B - S)) / S);
    const double w = u * u * (3 - 2 * u), h = S * (u * u * u - u * u);
    const double wd = 6 * u * (1 - u) / S, hd = 3 * u * u - 2 * u;
    for (int c = 0; c < 3; ++c) {
      const double want = f(t[k])[c] - w * D[c] - h * Dp[c];
      const double want_d = fd(t[k])[c] - wd * D[c] - hd * Dp[c];
      if (k == n - 1) continue;  // the seam: checked bit for bit below
      EXPECT_NEAR(v[k * 3 + c], want, 2e-6) << k;
      EXPECT_NEAR(out[k * 3 + c], want_d, 2e-6) << k;
      if (t[k] < B - S) {
        EXPECT_EQ(v[k * 3 + c], float(f(t[k])[c])) << "before the window: untouched";
      }
    }
  }
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(v[(n - 1) * 3 + c], v[c]) << "the seam closes bit for bit";
    EXPECT_EQ(in[(n - 1) * 3 + c], out[c]) << "and the slope carries across";
  }
}

TEST(BlendJob, WeightsUseTheLargestComponentAndAWindowPastTheClipIsTheClip) {
  std::vector<double> t = {0, 0.5, 1};
  std::vector<float> v = {0, 0, 0.5f, 1, 1, 3}, in(6, 0.f), out(6, 0.f);
  double gap = -1, slope_gap = -1;
  bake::BlendJob job{t, 2, false, true, 5.0, v, in, out, &gap, &slope_gap};
  ASSERT_TRUE(job.run());
  EXPECT_EQ(gap, 3.0);
  EXPECT_EQ(slope_gap, 0.0);
  // S = 1 (the clip): at u = 1/2 the smoothstep is 1/2.
  EXPECT_FLOAT_EQ(v[2], 0.5f - 0.5f * 1);
  EXPECT_FLOAT_EQ(v[3], 1 - 0.5f * 3);
  EXPECT_EQ(v[4], v[0]);
  EXPECT_EQ(v[5], v[1]);
}

TEST(BlendJob, RotationsTurnTheEndOntoTheStartAlongTheSphere) {
  // A steady spin about z at 1 rad/s from 0 to 2.5 rad: the end is 2.5 rad from the start.
  const int n = 101;
  std::vector<double> t(n);
  std::vector<float> v(n * 4), in(n * 4), out(n * 4);
  for (int k = 0; k < n; ++k) {
    t[k] = 2.5 * k / (n - 1);
    const double a = t[k] / 2;
    const float q[4] = {0, 0, float(std::sin(a)), float(std::cos(a))};
    const float d[4] = {0, 0, float(0.5 * std::cos(a)), float(-0.5 * std::sin(a))};
    for (int c = 0; c < 4; ++c) v[k * 4 + c] = q[c], in[k * 4 + c] = out[k * 4 + c] = d[c];
  }
  double gap = -1, slope_gap = -1;
  bake::BlendJob job{t, 4, true, false, 1.0, v, in, out, &gap, &slope_gap};
  ASSERT_TRUE(job.run());
  EXPECT_NEAR(gap, 2.5 * 180 / M_PI, 1e-4);
  EXPECT_NEAR(slope_gap, 0, 1e-4);  // same angular velocity at both ends, once turned
  for (int c = 0; c < 4; ++c) EXPECT_EQ(std::fabs(v[(n - 1) * 4 + c]), std::fabs(v[c]));
  for (int k = 0; k < n; ++k) {
    const glm::dquat q = math::dquat_from_gltf(&v[k * 4]);
    EXPECT_NEAR(glm::length(q), 1, 1e-6) << k;
    // The spin about z stays about z: the blend turns about the gap's own axis.
    EXPECT_NEAR(q.x, 0, 1e-7);
    EXPECT_NEAR(q.y, 0, 1e-7);
    // About one axis the blend is the vector formula on the angle: t - 2.5 w(u), u = t - 1.5.
    const double u = std::max(0.0, t[k] - 1.5), w = u * u * (3 - 2 * u);
    const double angle = 2 * std::atan2(q.z, q.w);
    if (k < n - 1) {
      EXPECT_NEAR(angle, t[k] - 2.5 * w, 2e-6) << k;
    }
  }
  // The derivatives are those of the blended angle: dq/dt = (theta' / 2) (0, 0, cos, -sin)(theta / 2)
  // with theta' = 1 - 2.5 w'(u), which is the spin's own 1 at the window's start (C1 there).
  for (int k = 0; k + 1 < n; ++k) {
    const double u = std::max(0.0, t[k] - 1.5), w = u * u * (3 - 2 * u), wd = 6 * u * (1 - u);
    const double theta = t[k] - 2.5 * w, rate = 1 - 2.5 * wd;
    EXPECT_NEAR(out[k * 4 + 2], 0.5 * rate * std::cos(theta / 2), 2e-6) << k;
    EXPECT_NEAR(out[k * 4 + 3], -0.5 * rate * std::sin(theta / 2), 2e-6) << k;
  }
}

TEST(BlendJob, ValidateRefusesMismatchedSpans) {
  std::vector<double> t = {0, 1};
  std::vector<float> v(6), in(6), out(5);
  double g, gp;
  EXPECT_FALSE((bake::BlendJob{t, 3, false, false, 0.5, v, in, out, &g, &gp}.run()));
  std::vector<float> o(6);
  EXPECT_FALSE((bake::BlendJob{t, 3, false, false, 0, v, in, o, &g, &gp}.run()));
  EXPECT_FALSE((bake::BlendJob{t, 3, true, false, 0.5, v, in, o, &g, &gp}.run()));
  EXPECT_TRUE((bake::BlendJob{t, 3, false, false, 0.5, v, in, o, &g, &gp}.run()));
}

}  // namespace
