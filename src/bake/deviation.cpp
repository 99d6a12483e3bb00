#include "bake/deviation.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numeric>
#include <vector>

#include "bake/resample.h"
#include "math/quat.h"

namespace bake {

bool DeviationJob::validate() const {
  if (!curve || !result || probes < 0 || refinements < 0 || key_times.empty()) return false;
  const size_t per = size_t(curve->width) * (output == Interpolation::CubicSpline ? 3 : 1);
  if (values.size() != key_times.size() * per) return false;
  // Whole passes without an exit per element (they vectorize; a rejected job is rare).
  size_t unordered = 0;
  const float* kt = key_times.data();
  const double* ex = extra.data();
  for (size_t i = 1; i < key_times.size(); ++i) unordered += !(kt[i] > kt[i - 1]);
  for (size_t i = 1; i < extra.size(); ++i) unordered += !(ex[i] >= ex[i - 1]);
  return unordered == 0;
}

namespace {

// An interval is probed again where its parabola peaks when that peak comes within this share of
// the best measured so far.
constexpr double kRefineMargin = 0.05;

// Scratch that grows and is never zeroed (every element used is written first).
template <class T>
struct Buffer {
  std::unique_ptr<T[]> data;
  size_t size = 0;
  T* get(size_t n) {
    if (n > size) data.reset(new T[n]), size = n;
    return data.get();
  }
};

// sin and cos of x, |x| <= 0.5, by their Taylor series to below 1e-16 (the first term left out is
// x^15 / 15! and x^16 / 16!), Horner in x^2.
void small_sin_cos(double x, double* s, double* c) {
  const double z = x * x;
  *s = x * (1 + z * (-1.0 / 6 + z * (1.0 / 120 + z * (-1.0 / 5040 + z * (1.0 / 362880 + z * (-1.0 / 39916800 + z * (1.0 / 6227020800)))))));
  *c = 1 + z * (-1.0 / 2 + z * (1.0 / 24 + z * (-1.0 / 720 + z * (1.0 / 40320 + z * (-1.0 / 3628800 + z * (1.0 / 479001600 + z * (-1.0 / 87178291200)))))));
}

// A glTF player of the written keys (Appendix C) for LINEAR and STEP, straight from the keys:
// lerp, slerp along the shorter arc between the unit keys, or the held key; on a key, the key as
// written. CUBICSPLINE plays through interp's curve of the keys (player_curve).
struct Player {
  std::span<const float> times, values;
  Interpolation output = Interpolation::Linear;
  size_t at = SIZE_MAX;  // the interval the data below is for
  double t0 = 0, inv = 0;
  double q0[4] = {}, perp[4] = {}, omega = 0;

  // Slerp as a rotation in the plane of q0 and q1: cos(s W) q0 + sin(s W) q_perp, q_perp the unit
  // vector of that plane orthogonal to q0 (Gram-Schmidt, fine for tiny W too).
  void enter_slerp(size_t k) {
    const float* a = &values[k * 4];
    const float* b = &values[(k + 1) * 4];
    const glm::dvec4 u = glm::normalize(glm::dvec4(a[0], a[1], a[2], a[3]));
    glm::dvec4 v = glm::normalize(glm::dvec4(b[0], b[1], b[2], b[3]));
    if (glm::dot(u, v) < 0) v = -v;
    omega = 2 * std::atan2(glm::length(u - v), glm::length(u + v));
    const glm::dvec4 r = v - glm::dot(u, v) * u;
    const double len = glm::length(r);
    for (int c = 0; c < 4; ++c) q0[c] = u[c], perp[c] = len > 0 ? r[c] / len : 0;
    if (!(len > 0)) omega = 0;
  }
  // The value at t in [times[k], times[k + 1]) into out (W floats; W = 0: w of them).
  template <int W, bool Rotation>
  void value(size_t k, double t, size_t w, float* out) {
    if constexpr (W > 0) w = W;
    const float* a = &values[k * w];
    if (t == times[k] || output == Interpolation::Step) {
      for (size_t c = 0; c < w; ++c) out[c] = a[c];
      return;
    }
    if (at != k) {
      at = k, t0 = times[k], inv = 1.0 / (double(times[k + 1]) - t0);
      if constexpr (Rotation) enter_slerp(k);
    }
    const double s = (t - t0) * inv;
    if constexpr (!Rotation) {
      for (size_t c = 0; c < w; ++c) out[c] = float(a[c] + (double(a[w + c]) - a[c]) * s);
    } else {
      double sn, cs;
      if (omega <= 0.5) small_sin_cos(s * omega, &sn, &cs);
      else sn = std::sin(s * omega), cs = std::cos(s * omega);
      for (int c = 0; c < 4; ++c) out[c] = float(cs * q0[c] + sn * perp[c]);
    }
  }
};

// How one probe's difference is measured: Euclidean distance, the largest component's (weights,
// pointers), or the rotation angle.
enum class Metric { Distance, Largest, Angle };

// One probe: the player's p against the curve's x into the running figures (and *e, Each).
template <int W, Metric M, bool Each>
[[gnu::always_inline]] inline void one(const float* p, const float* x, size_t w, double* most_, double* most_sq_,
                                       double* ratio2_, double* e) {
  if constexpr (W > 0) w = W;
  double& most = *most_;
  double& most_sq = *most_sq_;
  double& ratio2 = *ratio2_;
  if constexpr (M == Metric::Angle) {
    // The angle is 2 atan2(|d.xyz|, |d.w|) of d = conj(p) x, increasing with their ratio; a
    // probe whose squared ratio is short of the largest by far more than atan2's rounding
    // cannot be the largest (past 1e3, near 180 degrees, every probe is measured).
    const glm::dquat d = glm::conjugate(math::dquat_from_gltf(p)) * math::dquat_from_gltf(x);
    const double v2 = d.x * d.x + d.y * d.y + d.z * d.z, w2 = d.w * d.w;
    if constexpr (Each) *e = w2 > 0 ? std::sqrt(v2 / w2) : INFINITY;
    if (v2 < ratio2 * (1 - 2e-6) * w2 && v2 < 1e6 * w2) return;
    ratio2 = std::max(ratio2, v2 / w2);
    most = std::max(most, math::rotation_angle_degrees(math::dquat_from_gltf(p), math::dquat_from_gltf(x)));
  } else if constexpr (M == Metric::Largest) {
    double m = 0;
    for (size_t c = 0; c < w; ++c) m = std::max(m, std::fabs(double(p[c]) - x[c]));
    if constexpr (Each) *e = m;
    most = std::max(most, m);
  } else {
    double sq = 0;
    for (size_t c = 0; c < w; ++c) sq += (double(p[c]) - x[c]) * (double(p[c]) - x[c]);
    if constexpr (Each) *e = std::sqrt(sq);
    most_sq = std::max(most_sq, sq);  // sqrt is monotone and correctly rounded: sqrt of the largest
  }
}

// Plays the written keys and the chosen curve at batches of written times, and keeps their
// largest difference. The figure is found on cheap monotone stand-ins (squared distance, squared
// ratio of the angle's atan2), so it is the same bits as measuring every probe fully.
struct Measure {
  Measure(const DeviationJob& job, const interp::Curve* cubic) : j(job), player_curve(cubic) {
    player.times = j.key_times;
    player.values = j.values;
    player.output = j.output;
  }
  const DeviationJob& j;
  const interp::Curve* player_curve;  // CUBICSPLINE only
  Player player;
  double worst = 0, worst_sq = 0, worst_ratio2 = 0;
  Buffer<float> played, expected;
  Buffer<double> source;
  Buffer<int64_t> at;

  // e[i]: the deviation at t[i] or a stand-in that grows with it like a distance (rotations:
  // tan of half the angle), which a parabola through three probes follows near a peak.
  // e may be null: only the figure is kept.
  bool run(std::span<const double> t, double* e);
  template <int W, Metric M, bool Each>
  void compare(std::span<const double> t, const float* sampled, double* e);
  template <int W, Metric M>
  void compare_into(std::span<const double> t, const float* sampled, double* e) {
    if (e) compare<W, M, true>(t, sampled, e);
    else compare<W, M, false>(t, sampled, e);
  }
  // The linear pair's probes strictly inside the written intervals, the curve's knots there, at
  // which the curve is its key: straight from the knots, no list of times. False (figures kept,
  // all from probes the list has too) when a knot is not hit exactly on the source timeline.
  // The written keys are measured here too where they are knots; the others into *missed, for run.
  template <int W, Metric M>
  bool inner_knots(std::vector<double>* missed);
  bool inner_knots(std::vector<double>* missed) {
    if (j.curve->kind == interp::Kind::Rotation) return inner_knots<4, Metric::Angle>(missed);
    if (j.weights) return inner_knots<0, Metric::Largest>(missed);
    if (j.curve->width == 3) return inner_knots<3, Metric::Distance>(missed);
    if (j.curve->width == 1) return inner_knots<1, Metric::Distance>(missed);
    return inner_knots<0, Metric::Distance>(missed);
  }
  double figure() const {
    return j.curve->kind != interp::Kind::Rotation && !j.weights ? std::sqrt(worst_sq) : worst;
  }
};

// The player (W floats a probe; W = 0: the curve's width) against the curve, whose value at probe
// i is its key at[i] >= 0 or sampled[-1 - at[i]].
template <int W, Metric M, bool Each>
void Measure::compare(std::span<const double> t, const float* sampled, double* e) {
  const size_t n = t.size(), w = W > 0 ? size_t(W) : size_t(j.curve->width), keys = j.key_times.size();
  const float* knot_values = j.curve->keys.data();
  const int64_t* where = at.data.get();
  float* p = played.get(player_curve ? n * w : w);
  const float* kt = j.key_times.data();
  const double last = kt[keys - 1];
  // The interval of the first probe by search (a batch may start anywhere), then a cursor.
  size_t k = n > 0 && keys > 1 ? size_t(std::upper_bound(kt, kt + keys - 1, t[0]) - kt) : 0;
  k = k > 0 ? k - 1 : 0;
  double next = kt[std::min<size_t>(k + 1, keys - 1)];
  double most = worst, most_sq = worst_sq, ratio2 = worst_ratio2;  // in registers
  for (size_t i = 0; i < n; ++i) {
    if (player_curve) {
      p = played.data.get() + i * w;
    } else if (t[i] >= last) {
      std::copy_n(&j.values[(keys - 1) * w], w, p);
    } else {
      while (t[i] >= next) next = kt[++k + 1];  // stops before the last key, t[i] < last
      player.value<W, M == Metric::Angle>(k, t[i], w, p);
    }
    const float* x = where[i] >= 0 ? knot_values + size_t(where[i]) * w : sampled + size_t(-1 - where[i]) * w;
    one<W, M, Each>(p, x, w, &most, &most_sq, &ratio2, Each ? &e[i] : nullptr);
  }
  worst = most, worst_sq = most_sq, worst_ratio2 = ratio2;
}

template <int W, Metric M>
bool Measure::inner_knots(std::vector<double>* missed) {
  const interp::Curve& c = *j.curve;
  const size_t w = W > 0 ? size_t(W) : size_t(c.width), keys = j.key_times.size(), knots = c.knots.size();
  const double* knot = c.knots.data();
  const float* knot_values = c.keys.data();
  const float* kt = j.key_times.data();
  const float* kv = j.values.data();
  const double shift = j.shift, lo = interp::curve_start(c), hi = interp::curve_end(c);
  const bool loop = c.loop;
  float* p = played.get(w);
  double* base = source.get(2 * w);
  double* step = base + w;
  double most = worst, most_sq = worst_sq, ratio2 = worst_ratio2;
  bool exact = true;
  size_t g = 0, h = 0;
  for (size_t k = 0; k < keys && exact; ++k) {
    // Written key k: the player is the key; the curve its knot there, or sampled by run.
    const double a = kt[k];
    double s = a + shift;
    if (loop) s = std::clamp(s, lo, hi);
    while (h < knots && knot[h] < s) ++h;
    if (h < knots && knot[h] == s) one<W, M, false>(kv + k * w, knot_values + h * w, w, &most, &most_sq, &ratio2, nullptr);
    else missed->push_back(a);
    if (k + 1 == keys) break;
    const double b = kt[k + 1];
    while (g < knots && knot[g] - shift <= a) ++g;
    double inv = 0;
    if constexpr (M != Metric::Angle) {  // the lerp of Player::value, its terms in double once an interval
      inv = 1.0 / (b - a);
      for (size_t i = 0; i < w; ++i) base[i] = kv[k * w + i], step[i] = double(kv[(k + 1) * w + i]) - kv[k * w + i];
    }
    for (; g < knots && knot[g] - shift < b; ++g) {
      const double t = knot[g] - shift;
      s = t + shift;  // as run maps it
      if (loop) s = std::clamp(s, lo, hi);
      if (s != knot[g] || (g > 0 && knot[g - 1] == s)) {
        exact = false;
        break;
      }
      if constexpr (M != Metric::Angle) {
        const double u = (t - a) * inv;
        for (size_t i = 0; i < w; ++i) p[i] = float(base[i] + step[i] * u);
      } else {
        player.value<W, true>(k, t, w, p);
      }
      one<W, M, false>(p, knot_values + g * w, w, &most, &most_sq, &ratio2, nullptr);
    }
  }
  worst = most, worst_sq = most_sq, worst_ratio2 = ratio2;
  return exact;
}

bool Measure::run(std::span<const double> t, double* e) {
  const interp::Curve& c = *j.curve;
  const size_t n = t.size(), w = size_t(c.width);
  if (n == 0) return true;
  if (player_curve && !interp::SampleJob{player_curve, t, std::span(played.get(n * w), n * w), {}}.run()) return false;
  // The curve's times: shifted onto the source timeline and held at a loop's ends. On one of its
  // own knots the curve is its key bit for bit (interp/curve.h; a rotation maybe negated, the
  // same angle), so only the times between knots are sampled.
  const double lo = interp::curve_start(c), hi = interp::curve_end(c);
  double* src = source.get(n);
  int64_t* where = at.get(n);
  size_t sampled = 0, k = 0;
  const size_t knots = c.knots.size();
  const double* knot = c.knots.data();
  const double shift = j.shift;
  const bool loop = c.loop;
  for (size_t i = 0; i < n; ++i) {
    double s = t[i] + shift;
    if (loop) s = std::clamp(s, lo, hi);
    // The first knot at or after s: most often the next one (probes a knot apart), else galloping
    // (a few steps for a near knot, log steps for a far one).
    if (k < knots && knot[k] < s && ++k < knots && knot[k] < s) {
      size_t step = 1;
      while (k + step < knots && knot[k + step] < s) k += step, step *= 2;
      k = size_t(std::lower_bound(knot + k, knot + std::min(knots, k + step + 1), s) - knot);
    }
    if (k < knots && knot[k] == s) {
      where[i] = int64_t(k);
    } else {
      where[i] = -1 - int64_t(sampled);
      src[sampled++] = s;
    }
  }
  float* values = expected.get(std::max<size_t>(sampled, 1) * w);
  if (!interp::SampleJob{&c, std::span<const double>(src, sampled), std::span(values, sampled * w), {}}.run())
    return false;
  if (c.kind == interp::Kind::Rotation) compare_into<4, Metric::Angle>(t, values, e);
  else if (j.weights) compare_into<0, Metric::Largest>(t, values, e);
  else if (w == 3) compare_into<3, Metric::Distance>(t, values, e);
  else if (w == 1) compare_into<1, Metric::Distance>(t, values, e);
  else compare_into<0, Metric::Distance>(t, values, e);
  return true;
}

// Times that grow without being zeroed first (every element kept is written).
using Times = interp::Cache;

// The source's own times on the written timeline, inside the written keys' range: the extra
// times and, where the curve itself jumps (a step curve), the instant before each (its left
// limit there). Two curves that are both linear between their keys (a LINEAR player of a lerp or
// slerp curve) part most at a key of one of them, so their keys alone give the exact figure (for
// rotations to slerp's curvature, as grid_miss): for them, the curve's knots.
Times source_times(const DeviationJob& j, bool linear_pair, bool curve_jumps) {
  const double first = j.key_times.front(), last = j.key_times.back(), shift = j.shift;
  // Written in place, no capacity check per time (this runs over every source key of a channel).
  Times inside(linear_pair ? j.curve->knots.size() : j.extra.size() * (curve_jumps ? 2 : 1));
  double* out = inside.data();
  size_t m = 0;
  auto keep = [&](double x) {
    out[m] = x;
    m += x >= first && x <= last;
  };
  if (linear_pair) {
    for (double k : j.curve->knots) keep(k - shift);
  } else if (curve_jumps) {
    for (double e : j.extra) keep(std::nextafter(e - shift, -INFINITY)), keep(e - shift);
  } else {
    for (double e : j.extra) keep(e - shift);
  }
  inside.resize(m);
  return inside;
}

// Probes of written intervals, ascending: per interval its keys, the source's times inside it,
// STEP's left limit, and uniform points in every gap between those wider than 1 / (probes + 1)
// of the interval, at most that far apart. (Gaps within 1 % of a multiple of the limit count as
// that multiple: float times of a source on a multiple of the rate, a few ulps of a long clip's
// time off.)
struct Probes {
  struct Span {
    size_t k, a, b;  // written interval k; its keys' probes are t[a] and t[b]
  };
  std::vector<double> t;
  std::vector<Span> spans;

  // The loop of add for a first look without swings or comb, in fewer steps: uniform points only
  // in the gaps wider than the limit (the same points).
  void fill_plain(std::span<const double> inside, size_t* s, double a, double b, double widest) {
    const double* in = inside.data();
    const size_t size = inside.size();
    size_t i = *s;
    for (double prev = a;; ++i) {
      const double x = i < size && in[i] < b ? in[i] : b;
      const double gap = x - prev, parts = gap / widest;
      if (parts > 1 + 1e-2) {
        const int m = int(std::ceil(parts - 1e-2)) - 1;
        for (int c = 1; c <= m; ++c) t.push_back(std::clamp(prev + gap * c / (m + 1), prev, x));
      }
      if (x == b) break;
      if (x > t.back()) t.push_back(x);
      prev = x;
    }
    *s = i;
  }

  // Appends interval k; fill: the uniform points too; fine: bezier-sphere's second look, only
  // when that adds points.
  void add(const DeviationJob& j, std::span<const double> inside, size_t* s, size_t k, bool fill, bool fine) {
    const double a = j.key_times[k], b = j.key_times[k + 1], widest = (b - a) / (j.probes + 1);
    // bezier-sphere's construction (the seed's A_j, a quarter of the way along the neighbours'
    // arc) leaves each key faster than the chord: between two keys it runs ahead of a steady
    // pace and then behind, an S-shaped swing off the player that is 0 half-way. First a gap
    // between source times at least half the limit gets a point a third of the way in instead of
    // the middle; the second look puts at least three in a gap that long (a swing has two humps
    // for the parabolic steps to bracket), one in a gap half as long.
    const bool swings = fill && j.curve->mode == interp::Mode::BezierSphere;
    // CUBICSPLINE output: the residual of a Hermite fit (two humps an interval, or float noise)
    // keeps the comb of 9 uniform points the figure had before besides, so it reads no lower.
    const int comb = fill && j.output == Interpolation::CubicSpline ? 9 : 0;
    const size_t begin = t.size();
    if (t.empty() || t.back() != a) t.push_back(a);
    const size_t at_a = t.size() - 1;
    while (*s < inside.size() && inside[*s] <= a) ++*s;
    bool more = false;
    int p = 1;  // the comb's next point
    if (fill && !fine && !swings && comb == 0) fill_plain(inside, s, a, b, widest);
    else for (double prev = a;; ++*s) {
      const double x = *s < inside.size() && inside[*s] < b ? inside[*s] : b;
      if (!fill) {  // the keys and the source's times only
        if (x == b) break;
        if (x > t.back()) t.push_back(x);
        continue;
      }
      const double gap = x - prev, parts = gap / widest;
      const int coarse = parts > 1 + 1e-2 ? int(std::ceil(parts - 1e-2)) - 1 : 0;
      const int m = !fine ? coarse : parts < 0.5 - 1e-2 ? coarse : parts < 1 - 1e-2 ? std::max(1, coarse) : std::max(3, coarse);
      more = more || m > coarse;
      if (comb > 0) {
        for (; p <= comb && a + (b - a) * p / (comb + 1) < x; ++p) t.push_back(a + (b - a) * p / (comb + 1));
      } else if (swings && !fine && coarse <= 1 && parts >= 0.5 - 1e-2) {
        t.push_back(std::clamp(prev + gap / 3, prev, x));
      } else {
        for (int i = 1; i <= m; ++i) t.push_back(std::clamp(prev + gap * i / (m + 1), prev, x));
      }
      if (x == b) break;
      if (x > t.back()) t.push_back(x);
      prev = x;
    }
    if (fine && !more) {
      t.resize(begin);
      return;
    }
    if (j.output == Interpolation::Step && std::nextafter(b, a) > t.back()) t.push_back(std::nextafter(b, a));
    t.push_back(b);
    spans.push_back({k, at_a, t.size() - 1});
  }
};

// bezier-sphere: intervals whose first probes come within this share of the channel's worst get
// a second, finer look.
constexpr double kFineShare = 0.9;

// bezier-sphere's best-first look gives up for the general path after this share of the intervals.
constexpr size_t kBestFirstShare = 8;
// Bounds (as tan(angle / 2)) all below this: a curve within rounding of its player, left to the
// general path (every bound would reach a worst of 0).
constexpr double kBoundFloor = 1e-5;

// Three probes of one interval, the middle one the best: where the next one goes.
struct Bracket {
  double x[3], f[3];
  double v = 0, peak = 0;  // the vertex of the parabola through the three, and its value there
  // The parabola by divided differences, P(x) = f0 + d1 (x - x0) + c (x - x0)(x - x1); its
  // vertex where P' = 0. False when it has none strictly between the outer two and off the middle.
  bool fit() {
    const double d1 = (f[1] - f[0]) / (x[1] - x[0]), d2 = (f[2] - f[1]) / (x[2] - x[1]);
    const double c = (d2 - d1) / (x[2] - x[0]);
    if (!(c < 0) || !std::isfinite(d1) || !std::isfinite(d2)) return false;
    v = 0.5 * (x[0] + x[1]) - d1 / (2 * c);
    peak = f[0] + d1 * (v - x[0]) + c * (v - x[0]) * (v - x[1]);
    return v > x[0] && v < x[2] && v != x[1];
  }
  // Keeps the best of the four and its neighbours.
  void take(double fv) {
    const bool left = v < x[1];
    if (fv > f[1]) {
      if (left) x[2] = x[1], f[2] = f[1];
      else x[0] = x[1], f[0] = f[1];
      x[1] = v, f[1] = fv;
    } else if (left) {
      x[0] = v, f[0] = fv;
    } else {
      x[2] = v, f[2] = fv;
    }
  }
};

// The brackets worth a probe: a vertex whose parabola reaches within kRefineMargin of the best
// measured so far (its peak estimate; a smooth error's parabola through probes a quarter interval
// apart is close to the error's own peak).
void keep_promising(std::vector<Bracket>* open, double best) {
  size_t kept = 0;
  for (Bracket& b : *open)
    if (b.fit() && b.peak >= (1 - kRefineMargin) * best) (*open)[kept++] = b;
  open->resize(kept);
}

// The interval's best probe and its neighbours, when the best is inside the interval.
void add_bracket(const Probes& p, const Probes::Span& sp, const double* e, std::vector<Bracket>* out) {
  size_t m = sp.a;
  for (size_t i = sp.a + 1; i <= sp.b; ++i)
    if (e[i] > e[m]) m = i;
  if (m != sp.a && m != sp.b) out->push_back({{p.t[m - 1], p.t[m], p.t[m + 1]}, {e[m - 1], e[m], e[m + 1]}});
}

// bezier-sphere against a LINEAR player with every interval bounded: the intervals in the order
// of their bounds, each given the most the general path gives one (its first probes, the fine
// look, and parabolic steps from the best of each), until the next bound is below the worst
// measured: no probe there can beat it. The general path's figure comes from an interval whose
// bound is at least that figure, so that interval is probed here with all the probes the
// general path gives it, and more: the figure is never lower.
struct BestFirst {
  const DeviationJob& j;
  std::span<const double> inside;
  const std::vector<double>& bound;
  Measure& m;
  double best = 0;
  std::vector<double> e = {}, ef = {};
  double two[2] = {}, e2[2] = {};

  // Probes interval k; false when the curve refuses.
  bool look(size_t k) {
    const size_t from = size_t(std::lower_bound(inside.begin(), inside.end(), double(j.key_times[k])) - inside.begin());
    Probes first, fine;
    size_t s = from;
    first.add(j, inside, &s, k, true, false);
    s = from;
    fine.add(j, inside, &s, k, true, true);
    e.resize(first.t.size());
    ef.resize(fine.t.size());
    if (!m.run(first.t, e.data()) || !m.run(fine.t, ef.data())) return false;
    for (double v : e) best = std::max(best, v);
    for (double v : ef) best = std::max(best, v);
    std::vector<Bracket> open;
    add_bracket(first, first.spans[0], e.data(), &open);
    if (!fine.spans.empty()) add_bracket(fine, fine.spans[0], ef.data(), &open);
    // Both brackets' steps side by side, each batch ascending.
    for (int step = 0; step < j.refinements; ++step) {
      size_t kept = 0;
      for (Bracket& b : open)
        if (b.fit()) open[kept++] = b;
      open.resize(kept);
      if (open.empty()) break;
      const bool swap = open.size() == 2 && open[1].v < open[0].v;
      for (size_t b = 0; b < open.size(); ++b) two[b] = open[swap ? 1 - b : b].v;
      if (!m.run(std::span<const double>(two, open.size()), e2)) return false;
      for (size_t b = 0; b < open.size(); ++b) {
        open[swap ? 1 - b : b].take(e2[b]);
        best = std::max(best, e2[b]);
      }
    }
    return true;
  }

  // False when the curve refuses; *done false when too many intervals came near the worst for
  // this to pay (the general path then probes the channel, its figure the larger of the two).
  bool run(bool* done) {
    const size_t intervals = bound.size();
    std::vector<uint32_t> order(intervals);
    std::iota(order.begin(), order.end(), 0u);
    auto higher = [&](uint32_t a, uint32_t b) { return bound[a] > bound[b] || (bound[a] == bound[b] && a < b); };
    size_t sorted = std::min<size_t>(intervals, 64);
    std::partial_sort(order.begin(), order.begin() + long(sorted), order.end(), higher);
    *done = true;
    for (size_t i = 0; i < intervals; ++i) {
      if (i == sorted) {
        std::sort(order.begin() + long(sorted), order.end(), higher);
        sorted = intervals;
      }
      if (bound[order[i]] < best) return true;
      if (i > 16 + intervals / kBestFirstShare) break;
      if (!look(order[i])) return false;
    }
    *done = false;
    return true;
  }
};

// bezier-sphere's best-first figure into m; *done false when the general path is to probe (an
// interval without a bound, a curve within rounding of its player, or too many near the worst).
// Apart from run, so the general path's code stays as it was.
[[gnu::noinline]] bool best_first(const DeviationJob& j, std::span<const double> inside, Measure& m, bool* done) {
  *done = false;
  std::vector<double> bound(j.key_times.size() - 1);
  interp::slerp_player_bounds(*j.curve, j.key_times, j.values, j.shift, bound);
  double top = 0;
  for (double b : bound) {
    if (!std::isfinite(b)) return true;  // +inf (no bound) or NaN
    top = std::max(top, b);
  }
  if (!(top > kBoundFloor)) return true;
  BestFirst bf{j, inside, bound, m};
  return bf.run(done);
}

}  // namespace

bool DeviationJob::run() const {
  if (!validate()) return false;
  interp::Curve cubic;
  if (output == Interpolation::CubicSpline && !player_curve(key_times, values, curve->width, curve->kind, output, &cubic))
    return false;
  interp::Mode exact = interp::Mode::Step;
  const bool glTF_piece = interp::exact_gltf_mode(*curve, &exact);
  const bool linear_pair = glTF_piece && exact == interp::Mode::Linear && output == Interpolation::Linear;
  const bool curve_jumps = glTF_piece && exact == interp::Mode::Step;
  // Unshifted source times without a step curve's left limits are the extra times in the
  // written range as they are: a view, no copy.
  Times owned;
  std::span<const double> inside;
  if (!linear_pair && !curve_jumps && shift == 0) {
    const auto from = std::lower_bound(extra.begin(), extra.end(), double(key_times.front()));
    inside = std::span<const double>(from, std::upper_bound(from, extra.end(), double(key_times.back())));
  } else if (!linear_pair) {
    owned = source_times(*this, linear_pair, curve_jumps);
    inside = owned;
  }
  const bool fill = !linear_pair && probes > 0;
  Measure m(*this, output == Interpolation::CubicSpline ? &cubic : nullptr);
  if (fill && key_times.size() > 1 && refinements > 0 && output == Interpolation::Linear && curve->mode == interp::Mode::BezierSphere) {
    bool done = false;
    if (!best_first(*this, inside, m, &done)) return false;
    if (done) {
      *result = m.figure();
      return true;
    }
  }
  const size_t n = key_times.size();
  if (linear_pair) {
    // The written keys and the curve's knots between them (each once in what Probes gives
    // without fill), measured for the figure alone: by inner_knots when every knot is hit.
    std::vector<double> t;
    if (m.inner_knots(&t)) {
      if (!m.run(t, nullptr)) return false;
    } else {
      const Times inside = source_times(*this, linear_pair, curve_jumps);
      t.clear();
      t.reserve(n + inside.size());
      size_t s = 0;
      for (size_t k = 0; k + 1 < n; ++k) {
        const double a = key_times[k], b = key_times[k + 1];
        if (t.empty() || t.back() != a) t.push_back(a);
        while (s < inside.size() && inside[s] <= a) ++s;
        for (; s < inside.size() && inside[s] < b; ++s)
          if (inside[s] > t.back()) t.push_back(inside[s]);
        t.push_back(b);
      }
      if (n == 1) t.push_back(key_times[0]);
      if (!m.run(t, nullptr)) return false;
    }
    *result = m.figure();
    return true;
  }
  // First probes everywhere.
  Probes first;
  first.t.reserve(n * (fill ? size_t(probes) + 1 : 1) + inside.size() + (output == Interpolation::Step ? n : 0));
  first.spans.reserve(n);
  size_t s = 0;
  for (size_t k = 0; k + 1 < n; ++k) first.add(*this, inside, &s, k, fill, false);
  if (n == 1) first.t.push_back(key_times[0]);
  Buffer<double> errors;  // every element read is written first
  double* e = errors.get(first.t.size());
  if (!m.run(first.t, e)) return false;
  double best = 0;
  for (size_t i = 0; i < first.t.size(); ++i) best = std::max(best, e[i]);
  // Fine probes where the first ones come near the worst.
  Probes fine;
  std::vector<double> ef;
  if (fill && best > 0 && curve->mode == interp::Mode::BezierSphere) {
    s = 0;
    for (const Probes::Span& sp : first.spans) {
      double top = 0;
      for (size_t i = sp.a; i <= sp.b; ++i) top = std::max(top, e[i]);
      if (top >= kFineShare * best) fine.add(*this, inside, &s, sp.k, true, true);
    }
    ef.resize(fine.t.size());
    if (!m.run(fine.t, ef.data())) return false;
    for (double v : ef) best = std::max(best, v);
  }
  if (refinements > 0 && best > 0 && std::isfinite(best)) {
    std::vector<Bracket> open;
    for (size_t i = 0, f = 0; i < first.spans.size(); ++i) {
      if (f < fine.spans.size() && fine.spans[f].k == first.spans[i].k) add_bracket(fine, fine.spans[f++], ef.data(), &open);
      else add_bracket(first, first.spans[i], e, &open);
      // What the first step's keep_promising drops, dropped at once (the same test, so the
      // same brackets kept): the list stays short.
      if (!open.empty() && !(open.back().fit() && open.back().peak >= (1 - kRefineMargin) * best)) open.pop_back();
    }
    std::vector<double> t;
    for (int step = 0; step < refinements; ++step) {
      keep_promising(&open, best);
      if (open.empty()) break;
      // One batch per step, ascending: one vertex per interval, the intervals in order.
      t.resize(open.size());
      for (size_t b = 0; b < open.size(); ++b) t[b] = open[b].v;
      if (!m.run(t, e)) return false;
      for (size_t b = 0; b < open.size(); ++b) {
        open[b].take(e[b]);
        best = std::max(best, e[b]);
      }
    }
  }
  *result = m.figure();
  return true;
}

}  // namespace bake
