// FigureQueue: deviation tasks measure what a direct DeviationJob of the same input measures (and
// an analytic figure), and a queue of many mixed tasks (more than wait at once, so the adder and
// finish() measure beside the thread) files the same bits, in the order added, with its thread
// and without.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <random>
#include <vector>

#include "bake/queue.h"

namespace {

// A 3-wide curve through n random keys at 1/120 s, in `mode`.
interp::Curve random_curve(interp::Mode mode, unsigned seed, std::vector<float>* key_times, size_t n = 241) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> values;
  key_times->clear();
  for (size_t k = 0; k < n; ++k) {
    key_times->push_back(float(double(k) / 120));
    for (int c = 0; c < 3; ++c) values.push_back(u(rng));
  }
  interp::Keys keys;
  keys.times = *key_times;
  keys.values = values;
  keys.width = 3;
  interp::Curve curve;
  EXPECT_EQ(interp::build_curve(keys, mode, interp::Options{}, &curve), "");
  return curve;
}

// The written sampler of one task: frames at 1/30 s sampled from the curve, played LINEAR.
struct Written {
  std::vector<float> times, values;
};
Written frames_of(const interp::Curve& curve, const std::vector<float>& key_times) {
  Written w;
  std::vector<double> at;
  for (size_t k = 0; k < key_times.size(); k += 4) w.times.push_back(key_times[k]), at.push_back(key_times[k]);
  w.values.resize(at.size() * 3);
  EXPECT_TRUE((interp::SampleJob{&curve, at, w.values, {}}.run()));
  return w;
}

double direct(const interp::Curve& curve, const Written& w, const std::vector<float>& key_times) {
  const std::vector<double> extra(key_times.begin(), key_times.end());
  double figure = -2;
  bake::DeviationJob job;
  job.curve = &curve;
  job.key_times = w.times;
  job.values = w.values;
  job.extra = extra;
  job.result = &figure;
  EXPECT_TRUE(job.run());
  return figure;
}

bake::DeviationTask task_of(interp::Curve curve, const Written& w, const std::vector<float>& key_times) {
  bake::DeviationTask t;
  t.curve = std::move(curve);
  t.key_times = w.times;
  t.values = w.values;
  t.extra.assign(key_times.begin(), key_times.end());
  return t;
}

TEST(FigureQueue, StepOfARampIsOffByTheRampJustBeforeTheKey) {
  // A linear ramp from 0 to 1 over one second, written as STEP keys at 0 and 1: the player holds
  // 0 until the last key, so the largest deviation is the ramp's value just before t = 1.
  const std::vector<float> times = {0, 1}, values = {0, 0, 0, 1, 0, 0};
  interp::Keys keys;
  keys.times = times;
  keys.values = values;
  keys.width = 3;
  bake::DeviationTask t;
  ASSERT_EQ(interp::build_curve(keys, interp::Mode::Linear, interp::Options{}, &t.curve), "");
  t.key_times = times;
  t.values = values;
  t.output = bake::Interpolation::Step;
  EXPECT_NEAR(bake::measure(bake::FigureTask(std::move(t))), 1.0, 1e-6);
  // The same keys written LINEAR play the ramp itself.
  bake::DeviationTask linear;
  ASSERT_EQ(interp::build_curve(keys, interp::Mode::Linear, interp::Options{}, &linear.curve), "");
  linear.key_times = times;
  linear.values = values;
  EXPECT_EQ(bake::measure(bake::FigureTask(std::move(linear))), 0.0);
}

TEST(FigureQueue, SameFiguresWithAndWithoutItsThread) {
  // Deviation tasks of catmull-rom and linear curves, and grid-miss tasks, interleaved: 48 in
  // all, so the adder measures some itself and finish() measures the rest beside the thread.
  struct Input {
    std::vector<float> key_times, key_values;  // key_values: the source keys of a grid-miss task
    Written written;
    double expected = 0;
  };
  auto mode_of = [](unsigned seed) { return seed % 3 == 0 ? interp::Mode::Linear : interp::Mode::CatmullRom; };
  std::deque<Input> inputs;  // the queue's spans point into it
  for (unsigned seed = 1; seed <= 48; ++seed) {
    Input& in = inputs.emplace_back();
    const interp::Curve curve = random_curve(mode_of(seed), seed, &in.key_times);
    in.written = frames_of(curve, in.key_times);
    if (seed % 2) {
      in.expected = direct(curve, in.written, in.key_times);
    } else {
      // The curve at its keys, as a piecewise-linear source that the LINEAR frames cut.
      in.key_values.resize(in.key_times.size() * 3);
      const std::vector<double> at(in.key_times.begin(), in.key_times.end());
      EXPECT_TRUE((interp::SampleJob{&curve, at, in.key_values, {}}.run()));
      in.expected = bake::grid_miss(in.key_times, in.key_values, 3, bake::Miss::Distance, 0, in.written.times,
                                    in.written.values);
    }
  }
  std::vector<std::pair<size_t, double>> figures[2];
  for (int threaded = 0; threaded < 2; ++threaded) {
    bake::FigureQueue q(threaded == 1);
    unsigned seed = 1;
    for (const Input& in : inputs) {
      if (seed % 2) {
        std::vector<float> times;
        q.add(1000 + seed, task_of(random_curve(mode_of(seed), seed, &times), in.written, in.key_times));
      } else {
        q.add(1000 + seed, std::vector<float>(in.key_times), std::vector<float>(in.key_values), 3, bake::Miss::Distance, 0,
              in.written.times, std::vector<float>(in.written.values));
      }
      ++seed;
    }
    figures[threaded] = q.finish();
  }
  ASSERT_EQ(figures[0].size(), inputs.size());
  EXPECT_EQ(figures[0], figures[1]);  // bit for bit, in the order added
  for (size_t i = 0; i < inputs.size(); ++i) {
    EXPECT_EQ(figures[1][i].first, 1001 + i);
    EXPECT_EQ(figures[1][i].second, inputs[i].expected) << i;  // a direct DeviationJob's or grid_miss's bits
  }
  // Catmull-rom frames at a quarter of the keys miss the keys between them: the figures are not all 0.
  EXPECT_GT(figures[1][0].second, 1e-3);
  EXPECT_GT(figures[1][1].second, 1e-3);
}

}  // namespace
