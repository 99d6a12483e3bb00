#pragma once
// Figures of the report measured on a second thread while the bake reads and resamples the next
// channels: a LINEAR source's grid miss (bake/grid.h) and a channel's deviation from its curve
// (DeviationJob, bake/resample.h, the bulk of a --report bake). Each figure depends on its own
// task only, so the figures, and everything made from them, are the same bits with the thread or
// without it, and with any interleaving of the two threads.
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <span>
#include <thread>
#include <utility>
#include <variant>
#include <vector>

#include "anim/track.h"
#include "bake/grid.h"
#include "bake/resample.h"
#include "interp/curve.h"

namespace bake {

// grid_miss of one channel. It holds the source keys (the track's: owned, or in place in the
// document, which outlives the queue) and the frames' values (the written sampler's, or a copy
// where the writer's values are quantized or sign-aligned); `times` and values in place must
// stay valid until the queue's finish().
struct MissTask {
  anim::Floats key_times, key_values;
  int width = 0;
  Miss kind = Miss::Distance;
  double shift = 0;
  std::span<const float> times;
  anim::Floats values;
};

// A DeviationJob of one channel. It owns the curve (interp::Curve caches segments as it is
// played, so it must not be shared) and the source key times; key_times and values are the
// written sampler's, which must stay valid until finish() (Result::storage: a deque of vectors,
// whose elements never move).
struct DeviationTask {
  interp::Curve curve;
  std::span<const float> key_times, values;
  Interpolation output = Interpolation::Linear;
  double shift = 0;
  std::vector<double> extra;
  bool weights = false;
};

// A channel's preparation in the plain bake's pipeline (bake.cpp): no figure; the bake waits for
// it by its number and emits channels in their order. run must not throw.
struct ChannelTask {
  std::function<void()> run;
};

using FigureTask = std::variant<MissTask, DeviationTask, ChannelTask>;

// What finish() leaves out: a task without a figure.
constexpr size_t kNoFigure = SIZE_MAX;

// The task's figure (DeviationTask: -1 when the job refuses its input; ChannelTask: runs it, 0).
double measure(const FigureTask& task);

// Whether this process may run on more than one processor (its affinity mask: taskset and cgroup
// cpusets count), so a second thread can run beside the first.
bool second_core();

class FigureQueue {
 public:
  explicit FigureQueue(bool thread);  // false: measure in add()
  ~FigureQueue();
  FigureQueue(const FigureQueue&) = delete;
  FigureQueue& operator=(const FigureQueue&) = delete;
  // Files the task's figure under `tag` and returns the task's number (0, 1, ... since the last
  // finish()). With the thread, when kWaiting tasks wait already the caller measures the oldest
  // itself rather than wait: both processors stay busy.
  size_t add(size_t tag, FigureTask&& task);
  void add(size_t tag, anim::Floats&& key_times, anim::Floats&& key_values, int width, Miss kind,
           double shift, std::span<const float> times, anim::Floats&& values) {
    add(tag, MissTask{std::move(key_times), std::move(key_values), width, kind, shift, times, std::move(values)});
  }
  // Returns once task `number` is done; meanwhile the caller measures waiting tasks (the oldest
  // first, so the one waited for is soon among them).
  void wait(size_t number);
  // Every (tag, figure) added so far but kNoFigure's, in the order added. The caller measures
  // waiting tasks beside the thread until none is left.
  std::vector<std::pair<size_t, double>> finish();

 private:
  struct Waiting {
    size_t seq;  // its place in done_
    FigureTask task;
  };
  struct Done {
    size_t tag;
    double figure;
    bool done;
  };
  // A few MiB of copied keys and curves at most, enough that the two threads rarely wait.
  static constexpr size_t kWaiting = 4;
  void work();
  bool run_one(std::unique_lock<std::mutex>& lock);  // measures the oldest waiting task, if any
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Waiting> waiting_;
  size_t busy_ = 0;  // tasks taken but not done
  bool stop_ = false;
  std::vector<Done> done_;  // in the order added
  std::thread thread_;
};

}  // namespace bake
