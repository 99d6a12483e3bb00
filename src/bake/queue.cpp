#include "bake/queue.h"

#include <sched.h>

namespace bake {

double measure(const FigureTask& task) {
  if (const ChannelTask* c = std::get_if<ChannelTask>(&task)) {
    c->run();
    return 0;
  }
  if (const MissTask* m = std::get_if<MissTask>(&task))
    return grid_miss(m->key_times, m->key_values, m->width, m->kind, m->shift, m->times, m->values);
  const DeviationTask& t = std::get<DeviationTask>(task);
  double deviation = -1;
  DeviationJob dev;
  dev.curve = &t.curve;
  dev.key_times = t.key_times;
  dev.values = t.values;
  dev.output = t.output;
  dev.shift = t.shift;
  dev.extra = t.extra;
  dev.weights = t.weights;
  dev.result = &deviation;
  return dev.run() ? deviation : -1;
}

bool second_core() {
  cpu_set_t set;
  return ::sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 1;
}

FigureQueue::FigureQueue(bool thread) {
  if (thread) thread_ = std::thread([this] { work(); });
}

FigureQueue::~FigureQueue() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

size_t FigureQueue::add(size_t tag, FigureTask&& task) {
  if (!thread_.joinable()) {
    done_.push_back({tag, measure(task), true});
    return done_.size() - 1;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  const size_t seq = done_.size();
  done_.push_back({tag, 0.0, false});
  waiting_.push_back({seq, std::move(task)});
  changed_.notify_all();
  while (waiting_.size() > kWaiting) run_one(lock);
  return seq;
}

void FigureQueue::wait(size_t number) {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!done_[number].done)
    if (!run_one(lock)) changed_.wait(lock, [&] { return done_[number].done || !waiting_.empty(); });
}

bool FigureQueue::run_one(std::unique_lock<std::mutex>& lock) {
  if (waiting_.empty()) return false;
  Waiting w = std::move(waiting_.front());
  waiting_.pop_front();
  ++busy_;
  lock.unlock();
  const size_t seq = w.seq;
  const double figure = measure(w.task);
  w = {};  // the task's copies go before the lock is taken again
  lock.lock();
  done_[seq].figure = figure;
  done_[seq].done = true;
  --busy_;
  changed_.notify_all();
  return true;
}

void FigureQueue::work() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return stop_ || !waiting_.empty(); });
    if (!run_one(lock)) return;  // stopping, nothing left
  }
}

std::vector<std::pair<size_t, double>> FigureQueue::finish() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (run_one(lock)) {
  }
  changed_.wait(lock, [this] { return waiting_.empty() && busy_ == 0; });
  std::vector<std::pair<size_t, double>> figures;
  for (const Done& d : done_)
    if (d.tag != kNoFigure) figures.emplace_back(d.tag, d.figure);
  done_.clear();
  return figures;
}

}  // namespace bake
