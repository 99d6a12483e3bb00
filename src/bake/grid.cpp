#include "bake/grid.h"

#include <cstdio>

#include <cmath>

namespace bake {

namespace {

// Appends one frame, keeping the written floats strictly increasing.
void push(Grid& g, double t, double shift, bool exact) {
  float written = float(t - shift);
  if (!g.times.empty() && !(written > g.times.back())) return;
  g.times.push_back(written);
  g.samples.push_back(exact || shift != 0 ? t : double(written));
}

// The end frame: earlier frames that round onto or past it give way, so the end always stays.
void push_end(Grid& g, double end, double shift) {
  float written = float(end - shift);
  while (!g.times.empty() && !(g.times.back() < written)) {
    g.times.pop_back();
    g.samples.pop_back();
  }
  g.times.push_back(written);
  g.samples.push_back(end);
}

}  // namespace

double frame_count(double start, double end, double fps) {
  if (!(start <= end) || !(fps > 0)) return 0;
  return std::ceil((end - start) * fps) + 1;
}

std::string check_frame_count(double start, double end, double fps) {
  const double n = frame_count(start, end, fps);
  if (n <= kMaxFrames) return "";
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.6g .. %.6g s at %.6g fps is %.3g frames, more than the %.3g one clip may have", start,
                end, fps, n, kMaxFrames);
  return buf;
}

Grid make_grid(double start, double end, double fps, double shift) {
  Grid g;
  if (!(start <= end) || !(fps > 0) || frame_count(start, end, fps) > kMaxFrames) return g;
  // A frame within a nanosecond of the end is the end: (end - start) * fps can miss an integer
  // by one rounding (1.0 / 30 * 30 != 1), and a 1 ns last interval is not a frame.
  const double tiny = 1e-9 * std::max(1.0, std::fabs(end));
  size_t reserve = size_t(std::ceil((end - start) * fps)) + 2;
  g.times.reserve(reserve);
  g.samples.reserve(reserve);
  push(g, start, shift, true);
  for (size_t k = 1;; ++k) {
    double t = start + double(k) / fps;  // from k, never by accumulation
    if (t >= end - tiny) break;
    push(g, t, shift, false);
  }
  if (end > start) push_end(g, end, shift);
  return g;
}

Grid merge_grids(const Grid& a, const Grid& b) {
  Grid g;
  g.times.reserve(a.times.size() + b.times.size());
  g.samples.reserve(a.times.size() + b.times.size());
  size_t i = 0, j = 0;
  while (i < a.times.size() || j < b.times.size()) {
    const bool take_b = i == a.times.size() || (j < b.times.size() && b.times[j] <= a.times[i]);
    const float t = take_b ? b.times[j] : a.times[i];
    const double sample = take_b ? b.samples[j] : a.samples[i];
    if (!g.times.empty() && !(t > g.times.back())) {
      if (take_b) g.samples.back() = sample;  // same written time: the key's exact time
    } else {
      g.times.push_back(t);
      g.samples.push_back(sample);
    }
    (take_b ? j : i)++;
  }
  return g;
}

Grid key_grid(const std::vector<float>& keys, double start, double end, double shift) {
  Grid g;
  if (!(start <= end)) return g;
  push(g, start, shift, true);
  for (float k : keys) {
    double t = k;
    if (t > start && t < end) push(g, t, shift, shift == 0);
  }
  if (end > start) push_end(g, end, shift);
  return g;
}

int key_rate(std::span<const float> times) {
  if (times.size() < 2) return 0;
  static const int kRates[] = {24, 25, 30, 48, 50, 60, 90, 100, 120, 240};
  for (int fps : kRates) {
    bool fits = true;
    for (float t : times) {
      const double f = double(t) * fps;
      if (std::fabs(f - std::round(f)) > 0.01) { fits = false; break; }
    }
    if (fits) return fps;
  }
  return 0;
}

}  // namespace bake
