// The frame grid: t_k = start + k / fps from k, end always a frame, floats strictly increasing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <iterator>
#include <vector>

#include "bake/grid.h"

namespace {

TEST(Grid, WholeSecondAt30HasEveryFrameAndTheEnd) {
  bake::Grid g = bake::make_grid(0, 1, 30);
  ASSERT_EQ(g.times.size(), 31u);
  for (size_t k = 0; k < 31; ++k) EXPECT_EQ(g.times[k], float(double(k) / 30)) << k;
  EXPECT_EQ(g.times.back(), 1.0f);
  EXPECT_EQ(g.samples.front(), 0.0);
  EXPECT_EQ(g.samples.back(), 1.0);
}

TEST(Grid, ShorterLastIntervalKeepsTheExactDuration) {
  // 1.05 s at 30 fps: frames 0 .. 31/30 = 1.0333, then 1.05 itself.
  bake::Grid g = bake::make_grid(0, 1.05, 30);
  ASSERT_EQ(g.times.size(), 33u);
  EXPECT_EQ(g.times[31], float(31.0 / 30));
  EXPECT_EQ(g.times.back(), float(1.05));
  EXPECT_EQ(g.samples.back(), 1.05);
}

TEST(Grid, NoAccumulatedDrift) {
  // A start off the grid (RiggedSimple starts at 0.0417) and a long clip: every frame is the
  // closed form, which a running sum of 1/30 would miss after a few hundred frames.
  const double start = 0.0417, end = 60.0417;
  bake::Grid g = bake::make_grid(start, end, 30);
  ASSERT_EQ(g.times.size(), 1801u);
  for (size_t k = 0; k + 1 < g.times.size(); ++k) ASSERT_EQ(g.times[k], float(start + double(k) / 30)) << k;
  EXPECT_EQ(g.times.back(), float(end));
}

TEST(Grid, FrameWithinRoundingOfTheEndIsTheEnd) {
  // 1/3 s at 3 fps: k = 1 gives exactly the end; there must be no second frame next to it.
  bake::Grid g = bake::make_grid(0, 1.0 / 3, 3);
  ASSERT_EQ(g.times.size(), 2u);
  EXPECT_EQ(g.samples.back(), 1.0 / 3);
}

TEST(Grid, SamplesAtTheWrittenFloatSoKeysLineUp) {
  // Interior frames are evaluated at the float that is written, so a key stored at
  // float(1/3) is hit exactly by the frame at 1/3 s.
  bake::Grid g = bake::make_grid(0, 1, 3);
  ASSERT_EQ(g.times.size(), 4u);
  EXPECT_EQ(g.samples[1], double(float(1.0 / 3)));
}

TEST(Grid, ShiftStartsTrimmedClipsAtZeroWithExactCuts) {
  bake::Grid g = bake::make_grid(0.5, 1.5, 10, 0.5);
  ASSERT_EQ(g.times.size(), 11u);
  EXPECT_EQ(g.times.front(), 0.0f);
  EXPECT_EQ(g.times.back(), 1.0f);
  EXPECT_EQ(g.samples.front(), 0.5);
  EXPECT_EQ(g.samples.back(), 1.5);
  EXPECT_NEAR(g.samples[3], 0.8, 1e-12);
}

TEST(Grid, FloatsStayStrictlyIncreasingLateInLongClips) {
  // At one hour a float resolves 0.24 ms: 1000 fps still fits, frames must never repeat.
  bake::Grid g = bake::make_grid(3600, 3601, 1000);
  for (size_t k = 1; k < g.times.size(); ++k) ASSERT_LT(g.times[k - 1], g.times[k]) << k;
  EXPECT_EQ(g.times.back(), 3601.0f);
  EXPECT_GT(g.times.size(), 900u);
}

TEST(Grid, SingleInstantIsOneFrame) {
  bake::Grid g = bake::make_grid(2, 2, 30);
  ASSERT_EQ(g.times.size(), 1u);
  EXPECT_EQ(g.times[0], 2.0f);
  EXPECT_TRUE(bake::make_grid(2, 1, 30).times.empty());
}

TEST(Grid, KeyGridAddsTheCutPoints) {
  std::vector<float> keys{0, 0.5f, 1, 2};
  bake::Grid g = bake::key_grid(keys, 0.25, 1.5);
  std::vector<float> expected{0.25f, 0.5f, 1.0f, 1.5f};
  EXPECT_EQ(g.times, expected);
  bake::Grid whole = bake::key_grid(keys, 0, 2);
  EXPECT_EQ(whole.times, keys);
  bake::Grid shifted = bake::key_grid(keys, 0.5, 2, 0.5);
  std::vector<float> expected_shifted{0, 0.5f, 1.5f};
  EXPECT_EQ(shifted.times, expected_shifted);
}

// key_rate against its contract read literally: the first listed rate for which every key's
// t * rate lies within 0.01 of an integer (std::round, one key at a time), 0 below two keys.
int key_rate_by_definition(const std::vector<float>& times) {
  if (times.size() < 2) return 0;
  for (int fps : {24, 25, 30, 48, 50, 60, 90, 100, 120, 240}) {
    bool fits = true;
    for (float t : times) fits = fits && std::fabs(double(t) * fps - std::round(double(t) * fps)) <= 0.01;
    if (fits) return fps;
  }
  return 0;
}

std::vector<float> frames(int count, double fps, double offset_frames = 0) {
  std::vector<float> t;
  for (int k = 0; k < count; ++k) t.push_back(float((k + offset_frames) / fps));
  return t;
}

TEST(KeyRate, CommonRatesAndTheirMultiples) {
  EXPECT_EQ(bake::key_rate(frames(600, 24)), 24);
  EXPECT_EQ(bake::key_rate(frames(600, 30)), 30);
  EXPECT_EQ(bake::key_rate(frames(600, 60)), 60);      // odd sixtieths are on no 30 fps frame
  EXPECT_EQ(bake::key_rate(frames(600, 24, 0.5)), 48);  // half-frame keys of 24 fps
  EXPECT_EQ(bake::key_rate(frames(600, 37.5)), 0);      // BrainStem's rate is on no listed grid
  EXPECT_EQ(bake::key_rate(frames(1, 24)), 0);
  EXPECT_EQ(bake::key_rate({}), 0);
}

TEST(KeyRate, ExportersRoundingToFourDecimalsStillFit) {
  std::vector<float> t;
  for (int k = 0; k < 500; ++k) t.push_back(float(std::round(k / 24.0 * 1e4) / 1e4));
  EXPECT_EQ(bake::key_rate(t), 24);
}

TEST(KeyRate, AKeyOffTheGridLateInALongClipIsSeen) {
  // The fast path checks blocks of keys; one key off the 24 fps grid after thousands on it must
  // still rule 24 (and every rate up to 240, whose grid it also misses) out.
  std::vector<float> t = frames(5000, 24);
  t[4321] += float(0.37 / 24);  // 3.7 frames of 240 fps: on no listed grid
  EXPECT_EQ(bake::key_rate(t), 0);
  EXPECT_EQ(bake::key_rate(t), key_rate_by_definition(t));
}

TEST(KeyRate, AgreesWithTheDefinitionOnRandomTimelines) {
  // Grids of every listed rate and some others, offsets, jitter near the 0.01-frame tolerance,
  // times past 2^52 / rate (where every double is an integer), odd lengths.
  uint64_t state = 0x9e3779b97f4a7c15u;
  auto next = [&] { state ^= state << 13, state ^= state >> 7, state ^= state << 17; return state; };
  auto uniform = [&] { return double(next() >> 11) / double(uint64_t(1) << 53); };
  const double rates[] = {24, 25, 30, 48, 50, 60, 90, 100, 120, 240, 37.5, 29.97, 1000};
  for (int run = 0; run < 4000; ++run) {
    const double fps = rates[next() % std::size(rates)];
    const int n = 2 + int(next() % 700);
    const double start = (next() % 4 == 0) ? std::ldexp(1.0, 40 + int(next() % 20)) : double(next() % 100);
    const double jitter = (next() % 3 == 0) ? 0.02 * uniform() : 0;
    std::vector<float> t;
    for (int k = 0; k < n; ++k) t.push_back(float((start + k + jitter * (uniform() - 0.5)) / fps));
    EXPECT_EQ(bake::key_rate(t), key_rate_by_definition(t)) << "run " << run << " fps " << fps << " n " << n;
  }
}

}  // namespace
