#include "bake/grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <utility>

#include "math/quat.h"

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

Grid key_grid(std::span<const float> keys, double start, double end, double shift) {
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

namespace {

// Whether every t * rate lies within 0.01 of an integer: the exact test, one key at a time.
bool on_grid_exact(const float* t, size_t n, double rate) {
  for (size_t k = 0; k < n; ++k) {
    const double f = double(t[k]) * rate;
    if (std::fabs(f - std::round(f)) > 0.01) return false;
  }
  return true;
}

// The same test without a libm call or a branch, two keys at a time in GCC vector types (plain
// IEEE arithmetic; GCC does not vectorize this reduction from the scalar loop). Adding and taking
// away 2^52 rounds a double below 2^52 to an integer (to nearest, ties to even, which no distance
// near 0 tells from ties away). Past 2^52 every double is an integer and the sum may round, so
// that a true answer is always right and a false one is checked again by on_grid_exact (which a
// wrong rate fails within its first keys).
using Double2 = double __attribute__((vector_size(16)));
using Mask2 = int64_t __attribute__((vector_size(16)));
inline Double2 abs2(Double2 x) { return Double2(Mask2(x) & INT64_MAX); }
bool on_grid(const float* t, size_t n, double rate) {
  constexpr double kTwo52 = 4503599627370496.0;
  const Double2 big = {kTwo52, kTwo52}, tolerance = {0.01, 0.01}, r = {rate, rate};
  Mask2 off = {0, 0};
  size_t k = 0;
  for (; k + 2 <= n; k += 2) {
    const Double2 a = abs2(Double2{t[k], t[k + 1]} * r);
    off |= abs2(a - ((a + big) - big)) > tolerance;
  }
  if (k < n) {
    const Double2 a = abs2(Double2{t[k], t[k]} * r);
    off |= abs2(a - ((a + big) - big)) > tolerance;
  }
  return (off[0] | off[1]) == 0 || on_grid_exact(t, n, rate);
}

}  // namespace

int key_rate(std::span<const float> times) {
  if (times.size() < 2) return 0;
  static const int kRates[] = {24, 25, 30, 48, 50, 60, 90, 100, 120, 240};
  constexpr size_t kBlock = 256;  // a wrong rate shows within the first keys: stop after that block
  for (int fps : kRates) {
    bool fits = true;
    for (size_t i = 0; i < times.size() && fits; i += kBlock)
      fits = on_grid(times.data() + i, std::min(kBlock, times.size() - i), fps);
    if (fits) return fps;
  }
  return 0;
}

namespace {

// The frame interval [times[f], times[f + 1]) a run of source keys falls in: its first frame's
// values a, the step b - a (rotations: b on a's hemisphere), and 1 / duration.
template <int W>
struct Interval {
  double a[W], step[W], t0 = 0, inv = 0;
  explicit Interval(size_t) {}
};
template <>
struct Interval<0> {  // any width (morph weights)
  std::vector<double> a, step;
  double t0 = 0, inv = 0;
  explicit Interval(size_t w) : a(w), step(w) {}
};

// Walks the source keys strictly inside the grid, interval by interval (one cursor, no search),
// calling at(interval, s, key) for each key that is not on a frame.
template <int W, class At>
void each_key_between_frames(std::span<const float> key_times, std::span<const float> key_values, int width,
                             double shift, std::span<const float> times, std::span<const float> values, bool rotation,
                             At&& at) {
  const size_t n = times.size(), keys = key_times.size(), w = size_t(width);
  size_t k = 0;
  while (k < keys && !(double(key_times[k]) - shift > times.front())) ++k;
  Interval<W> iv(w);
  for (size_t f = 0; f + 1 < n && k < keys; ++f) {
    const double t1 = times[f + 1];
    if (!(double(key_times[k]) - shift < t1)) continue;
    const float* a = &values[f * w];
    const float* b = &values[(f + 1) * w];
    double sb = 1;
    if (rotation) sb = a[0] * double(b[0]) + a[1] * double(b[1]) + a[2] * double(b[2]) + a[3] * double(b[3]) < 0 ? -1 : 1;
    for (size_t c = 0; c < w; ++c) {
      iv.a[c] = a[c];
      iv.step[c] = rotation ? sb * double(b[c]) : double(b[c]) - a[c];  // rotations: (1 - s) a + s b, signed
    }
    iv.t0 = times[f];
    iv.inv = 1 / (t1 - iv.t0);
    for (double t; k < keys && (t = double(key_times[k]) - shift) < t1; ++k)
      if (t != iv.t0) at(iv, (t - iv.t0) * iv.inv, &key_values[k * w]);  // on a frame the grid plays the key itself
  }
}

template <int W, bool Largest>
double vector_miss(std::span<const float> key_times, std::span<const float> key_values, int width, double shift,
                   std::span<const float> times, std::span<const float> values) {
  double worst = 0;
  const int w = W > 0 ? W : width;
  each_key_between_frames<W>(key_times, key_values, w, shift, times, values, false,
                             [&](const Interval<W>& iv, double s, const float* v) {
                               double d = 0;
                               for (int c = 0; c < w; ++c) {
                                 const double e = iv.a[c] + s * iv.step[c] - v[c];
                                 d = Largest ? std::max(d, std::fabs(e)) : d + e * e;
                               }
                               worst = std::max(worst, d);
                             });
  return Largest ? worst : std::sqrt(worst);
}

template <int W>
double vector_miss(std::span<const float> key_times, std::span<const float> key_values, int width, bool largest,
                   double shift, std::span<const float> times, std::span<const float> values) {
  return largest ? vector_miss<W, true>(key_times, key_values, width, shift, times, values)
                 : vector_miss<W, false>(key_times, key_values, width, shift, times, values);
}

// One screened rotation key into the eight largest so far (sorted, ties keep the earlier key).
using Top8 = std::pair<double, const float*>[8];
[[gnu::noinline]] void insert_top(Top8& top, double off, const float* v) {
  top[7] = {off, v};
  for (int i = 7; i > 0 && top[i].first > top[i - 1].first; --i) std::swap(top[i], top[i - 1]);
}

// Rotations are screened with nlerp and the chord (no trigonometry per key), then the few largest
// measured exactly with slerp and the angle, since nlerp and slerp part only by the cube of a
// frame's turn.
double rotation_miss(std::span<const float> key_times, std::span<const float> key_values, double shift,
                     std::span<const float> times, std::span<const float> values) {
  Top8 top = {};  // the largest screened (1 - cos^2, key)
  double least = 0;  // top[7].first
  each_key_between_frames<4>(key_times, key_values, 4, shift, times, values, true,
                             [&](const Interval<4>& iv, double s, const float* v) {
                               double len2 = 0, dot = 0;
                               for (int c = 0; c < 4; ++c) {
                                 const double q = (1 - s) * iv.a[c] + s * iv.step[c];
                                 len2 += q * q;
                                 dot += q * v[c];
                               }
                               const double off = 1 - dot * dot / len2;  // grows with the angle between nlerp and the key
                               if (off > least) {
                                 insert_top(top, off, v);
                                 least = top[7].first;
                               }
                             });
  double worst = 0;
  for (const auto& [off, v] : top) {
    if (!(off > 0)) break;
    const double t = double(key_times[size_t(v - key_values.data()) / 4]) - shift;
    const size_t f = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
    const double s = (t - times[f]) * (1 / (double(times[f + 1]) - times[f]));
    const glm::dquat qa = math::dquat_from_gltf(&values[f * 4]), qb = math::dquat_from_gltf(&values[(f + 1) * 4]);
    worst = std::max(worst, math::rotation_angle_degrees(glm::slerp(qa, glm::dot(qa, qb) < 0 ? -qb : qb, s),
                                                        math::dquat_from_gltf(v)));
  }
  return worst;
}

}  // namespace

double grid_miss(std::span<const float> key_times, std::span<const float> key_values, int width, Miss kind, double shift,
                 std::span<const float> times, std::span<const float> values) {
  if (times.size() < 2 || width < 1 || key_values.size() != key_times.size() * size_t(width) ||
      values.size() != times.size() * size_t(width))
    return 0;
  if (kind == Miss::Rotation) return width == 4 ? rotation_miss(key_times, key_values, shift, times, values) : 0;
  const bool largest = kind == Miss::Largest;
  switch (width) {
    case 1: return vector_miss<1>(key_times, key_values, 1, largest, shift, times, values);
    case 3: return vector_miss<3>(key_times, key_values, 3, largest, shift, times, values);
    case 4: return vector_miss<4>(key_times, key_values, 4, largest, shift, times, values);
    default: break;
  }
  return vector_miss<0>(key_times, key_values, width, largest, shift, times, values);  // morph weights of many targets
}

}  // namespace bake
