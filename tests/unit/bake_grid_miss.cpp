// grid_miss: the figure against a brute-force evaluation written here (every source key played by
// the frames, full slerp and angle for rotations, no screening), and through bake/queue.h's
// FigureQueue the same figures with its thread and without.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bake/grid.h"
#include "bake/queue.h"

namespace {

struct Case {
  std::vector<float> key_times, keys, times, frames;
};

// Keys every 1/120 s of a smooth random motion; frames at 1/30 s (every fourth key time, so
// three keys of four fall between frames) taken from the keys plus a little noise.
Case make_case(int width, bool rotation, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Case c;
  const int n = 481;
  double phase[4], speed[4];
  for (int i = 0; i < 4; ++i) phase[i] = 3 * u(rng), speed[i] = 2 + 2 * u(rng);
  for (int k = 0; k < n; ++k) {
    const double t = k / 120.0;
    c.key_times.push_back(float(t));
    double v[4];
    for (int i = 0; i < width; ++i) v[i] = std::sin(speed[i] * t + phase[i]) + 0.01 * u(rng);
    if (rotation) {
      const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]);
      for (int i = 0; i < 4; ++i) v[i] /= len;
    }
    for (int i = 0; i < width; ++i) c.keys.push_back(float(v[i]));
  }
  for (int k = 0; k < n; k += 4) {
    c.times.push_back(c.key_times[size_t(k)]);
    for (int i = 0; i < width; ++i) c.frames.push_back(c.keys[size_t(k * width + i)]);
  }
  return c;
}

glm::dquat quat(const float* q) { return glm::dquat(q[3], q[0], q[1], q[2]); }

// The largest distance between the LINEAR frames and the keys, checked at every key.
double brute_force(const Case& c, int width, bool rotation, bool largest) {
  double worst = 0;
  const size_t w = size_t(width);
  for (size_t k = 0; k < c.key_times.size(); ++k) {
    const double t = c.key_times[k];
    size_t f = 0;
    while (f + 2 < c.times.size() && c.times[f + 1] <= t) ++f;
    const double s = (t - c.times[f]) / (double(c.times[f + 1]) - c.times[f]);
    const float* a = &c.frames[f * w];
    const float* b = &c.frames[(f + 1) * w];
    const float* v = &c.keys[k * w];
    if (rotation) {
      const glm::dquat qa = quat(a), qb = quat(b);
      const glm::dquat p = glm::slerp(qa, glm::dot(qa, qb) < 0 ? -qb : qb, s);
      const double dot = std::fabs(glm::dot(glm::normalize(p), glm::normalize(quat(v))));
      worst = std::max(worst, 2 * std::acos(std::min(1.0, dot)) * 180 / 3.14159265358979323846);
      continue;
    }
    double d = 0;
    for (size_t i = 0; i < w; ++i) {
      const double e = a[i] + s * (double(b[i]) - a[i]) - v[i];
      d = largest ? std::max(d, std::fabs(e)) : d + e * e;
    }
    worst = std::max(worst, largest ? d : std::sqrt(d));
  }
  return worst;
}

TEST(GridMiss, VectorsMatchEveryKeyPlayedByTheFrames) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Case c = make_case(3, false, seed);
    const double got = bake::grid_miss(c.key_times, c.keys, 3, bake::Miss::Distance, 0, c.times, c.frames);
    EXPECT_GT(got, 0);
    EXPECT_NEAR(got, brute_force(c, 3, false, false), 1e-12) << seed;
  }
}

TEST(GridMiss, WeightsOfManyTargetsTakeTheLargestComponent) {
  for (int width : {1, 5}) {
    const Case c = make_case(width == 5 ? 4 : 1, false, 7);
    // Five targets: the four-wide motion plus one copy of its first component.
    Case m = c;
    if (width == 5) {
      m.keys.clear();
      m.frames.clear();
      for (size_t k = 0; k < c.key_times.size(); ++k) {
        for (int i = 0; i < 4; ++i) m.keys.push_back(c.keys[k * 4 + size_t(i)]);
        m.keys.push_back(-c.keys[k * 4]);
      }
      for (size_t f = 0; f < c.times.size(); ++f) {
        for (int i = 0; i < 4; ++i) m.frames.push_back(c.frames[f * 4 + size_t(i)]);
        m.frames.push_back(-c.frames[f * 4]);
      }
    }
    const double got = bake::grid_miss(m.key_times, m.keys, width, bake::Miss::Largest, 0, m.times, m.frames);
    EXPECT_GT(got, 0);
    EXPECT_NEAR(got, brute_force(m, width, false, true), 1e-12) << width;
  }
}

TEST(GridMiss, RotationsScreenedFindTheLargestAngle) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Case c = make_case(4, true, seed);
    const double got = bake::grid_miss(c.key_times, c.keys, 4, bake::Miss::Rotation, 0, c.times, c.frames);
    EXPECT_GT(got, 0.01);
    EXPECT_NEAR(got, brute_force(c, 4, true, false), 1e-6) << seed;  // acos here, atan2 there
  }
}

TEST(GridMiss, KeysOnFramesAndAShiftedTimeline) {
  // Frames that are the keys themselves miss nothing.
  Case c = make_case(3, false, 3);
  EXPECT_EQ(bake::grid_miss(c.key_times, c.keys, 3, bake::Miss::Distance, 0, c.key_times, c.keys), 0);
  // Written times start at 0 for a clip trimmed at 1 s: source = written + 1.
  Case shifted = c;
  for (float& t : shifted.key_times) t += 1.0f;
  const double plain = bake::grid_miss(c.key_times, c.keys, 3, bake::Miss::Distance, 0, c.times, c.frames);
  const double moved = bake::grid_miss(shifted.key_times, shifted.keys, 3, bake::Miss::Distance, 1.0, c.times, c.frames);
  EXPECT_NEAR(moved, plain, 1e-6);
}

TEST(FigureQueue, GridMissesOfRotationsAndVectorsSameWithAndWithoutItsThread) {
  std::vector<Case> cases;
  for (unsigned seed = 1; seed <= 12; ++seed) cases.push_back(make_case(seed % 2 ? 3 : 4, seed % 2 == 0, seed));
  std::vector<std::pair<size_t, double>> figures[2];
  for (int threaded = 0; threaded < 2; ++threaded) {
    bake::FigureQueue q(threaded == 1);
    for (size_t i = 0; i < cases.size(); ++i) {
      Case c = cases[i];
      const bool rot = i % 2 == 1;
      q.add(100 + i, std::move(c.key_times), std::move(c.keys), rot ? 4 : 3, rot ? bake::Miss::Rotation : bake::Miss::Distance, 0,
            cases[i].times, std::move(c.frames));
    }
    figures[threaded] = q.finish();
  }
  ASSERT_EQ(figures[0].size(), cases.size());
  EXPECT_EQ(figures[0], figures[1]);  // bit for bit, in the order added
  for (size_t i = 0; i < cases.size(); ++i) {
    EXPECT_EQ(figures[1][i].first, 100 + i);
    const bool rot = i % 2 == 1;
    EXPECT_EQ(figures[1][i].second, bake::grid_miss(cases[i].key_times, cases[i].keys, rot ? 4 : 3,
                                                    rot ? bake::Miss::Rotation : bake::Miss::Distance, 0, cases[i].times,
                                                    cases[i].frames));
  }
}

}  // namespace
