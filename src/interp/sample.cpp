// Sampling: a cursor walks the segments over a sorted batch of times and evaluates each segment's
// form (curve.h), preparing the segment on its first use (segment.cpp). No search per sample.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "interp/build.h"

namespace interp {

namespace {

constexpr double kInf = __builtin_inf();

// Power basis, value r and derivative q in x of one component: Estrin's scheme, so the chains
// of dependent multiplies stay short and consecutive samples overlap.
template <int D>
inline void power(const double* a, int w, int c, double x, double* r, double* q) {
  static_assert(D == 3);
  const double x2 = x * x;
  *r = (a[c] + a[w + c] * x) + x2 * (a[2 * w + c] + a[3 * w + c] * x);
  *q = (a[w + c] + 2 * a[2 * w + c] * x) + x2 * (3 * a[3 * w + c]);
}

// r / |r| into v, and when Deriv the derivative of r / |r| from r' = q * k into d. When r is 0
// (the component curve passes through 0: authored keys q then -q, a legal full turn) no rotation
// is defined: then the identity, derivative 0, rather than NaN.
template <bool Deriv>
[[gnu::always_inline]] inline void normalized(const double r[4], const double q[4], double k, float* v, float* d) {
  const double len2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
  if (!(len2 > 1e-24)) {
    v[0] = v[1] = v[2] = 0;
    v[3] = 1;
    if constexpr (Deriv) d[0] = d[1] = d[2] = d[3] = 0;
    return;
  }
  const double inv_len = 1 / std::sqrt(len2);
  double u[4];
  for (int comp = 0; comp < 4; ++comp) {
    u[comp] = r[comp] * inv_len;
    v[comp] = float(u[comp]);
  }
  if constexpr (Deriv) {
    // d(r / |r|) = (r' - u (u . r')) / |r|
    const double ud = u[0] * q[0] + u[1] * q[1] + u[2] * q[2] + u[3] * q[3];
    const double kk = inv_len * k;
    for (int comp = 0; comp < 4; ++comp) d[comp] = float((q[comp] - u[comp] * ud) * kk);
  }
}

// One segment as a run of samples sees it: its prepared data (after 1 / duration), first key and
// 1 / duration.
struct Seg {
  const double* a;
  const float* key;
  double inv;
};

// A fitted bezier-sphere piece (fitted_value in build.h) at x = (s - s_lo) / (s_hi - s_lo) - 1/2,
// normalized: the four components at a time, the sums of products in component order. Wide:
// in AVX registers; else in SSE2 halves (fitted_value_sse2), the same operations.
template <bool Deriv, bool Wide>
[[gnu::always_inline]] inline void fitted_at(const double* b, double x, double inv, float* v, float* d) {
  Double4 r;
  if constexpr (Wide) {
    fitted_value(b, x, &r);
  } else {
    Double2 h[2];
    fitted_value_sse2(b, x, h);
    r = __builtin_shufflevector(h[0], h[1], 0, 1, 2, 3);
  }
  const Double4 r2 = r * r;
  const double k = near_unit_scale(r2[0] + r2[1] + r2[2] + r2[3]);
  const Double4 u = r * k;
  const Float4 uf = __builtin_convertvector(u, Float4);
  std::memcpy(v, &uf, sizeof uf);
  if constexpr (Deriv) {
    // d(r / |r|) = (r' - u (u . r')) / |r|, per second
    Double4 q;
    fitted_derivative(b, x, &q);
    const Double4 uq = u * q;
    const double ud = uq[0] + uq[1] + uq[2] + uq[3];
    const double kk = k * inv * b[1];
    const Float4 df = __builtin_convertvector((q - u * ud) * kk, Float4);
    std::memcpy(d, &df, sizeof df);
  }
}

inline double piece_x(const double* b, double s) { return (s - b[0]) * b[1] - kFitCenter; }

// Value of the segment at s into v and, when Deriv, its per-second derivative into d. Bezier and
// euler segments: the exact curve when not fitted, else the fitted piece that holds s.
template <Form F, int WT, bool Deriv>
[[gnu::always_inline]] inline void eval_piece(const Curve& c, const Seg& g, double s, int W, float* v, float* d) {
  if constexpr (F == Form::Step) {
    std::memcpy(v, g.key, sizeof(float) * W);
    if constexpr (Deriv) std::fill(d, d + W, 0.0f);
  } else if constexpr (F == Form::Lerp) {
    for (int comp = 0; comp < W; ++comp) {  // seed: v = (1 - s) v_j + s v_{j+1} = v_j + s (v_{j+1} - v_j)
      v[comp] = float(g.a[comp] + g.a[W + comp] * s);
      if constexpr (Deriv) d[comp] = float(g.a[W + comp] * g.inv);
    }
  } else if constexpr (F == Form::Slerp) {
    const double* a = g.a;
    const double omega = a[8];
    double sn, cs;
    sin_cos(s * omega, omega, &sn, &cs);
    for (int i = 0; i < 4; ++i) v[i] = float(cs * a[i] + sn * a[4 + i]);
    if constexpr (Deriv) {
      const double k = omega * g.inv;  // d/dt of s * omega
      for (int i = 0; i < 4; ++i) d[i] = float(k * (cs * a[4 + i] - sn * a[i]));
    }
  } else if constexpr (F == Form::Hermite) {
    for (int comp = 0; comp < W; ++comp) {
      double r, q;
      power<3>(g.a, W, comp, s, &r, &q);
      v[comp] = float(r);
      if constexpr (Deriv) d[comp] = float(q * g.inv);
    }
  } else if constexpr (F == Form::HermiteNormalized) {
    double r[4], q[4];
    for (int comp = 0; comp < 4; ++comp) power<3>(g.a, 4, comp, s, &r[comp], &q[comp]);
    normalized<Deriv>(r, q, g.inv, v, d);
  } else {
    static_assert(F == Form::Bezier || F == Form::Euler);
    if (g.a[0] == 0) {  // the exact curve
      double q[4], dq[4];
      if constexpr (F == Form::Bezier) bezier_exact(g.a + 1, s, q, Deriv ? dq : nullptr);
      else euler_eval(g.a + 1, c.options.euler_order, s, q, Deriv ? dq : nullptr);
      for (int i = 0; i < 4; ++i) v[i] = float(q[i]);
      if constexpr (Deriv)
        for (int i = 0; i < 4; ++i) d[i] = float(dq[i] * g.inv);
      return;
    }
    const double* b = g.a + 1;
    for (int p = 1, pieces = int(g.a[0]); p < pieces && s >= b[kFitPiece]; ++p) b += kFitPiece;
    fitted_at<Deriv, true>(b, piece_x(b, s), g.inv, v, d);
  }
}

// Segment j's data for a run of samples: lerp's and cubicspline's coefficients come from the keys
// for each run (into scratch), the prepared forms' from the cache.
template <Form F, int WT>
[[gnu::always_inline]] inline Seg segment(const Curve& c, size_t j, int W, double* scratch) {
  if constexpr (WT > 0) W = WT;
  Seg g{nullptr, c.keys.data() + j * size_t(W), 0.0};
  if constexpr (F == Form::Step || F == Form::Lerp) {
    g.inv = 1.0 / (c.knots[j + 1] - c.knots[j]);
    if constexpr (F == Form::Lerp) {
      for (int comp = 0; comp < W; ++comp) {
        scratch[comp] = g.key[comp];
        scratch[W + comp] = double(g.key[W + comp]) - scratch[comp];
      }
      g.a = scratch;
    }
    return g;
  }
  if constexpr (F == Form::Hermite || F == Form::HermiteNormalized) {
    if (c.mode == Mode::CubicSpline) {
      cubicspline_segment(c, j, W, scratch);
      g.a = scratch;
      g.inv = 1.0 / (c.knots[j + 1] - c.knots[j]);
      return g;
    }
  }
  const double* a = segment_data(c, j);
  g.inv = a[0];
  g.a = a + 1;
  return g;
}

// The key at a sample that lands on it, for euler with the sign of the curve there (its keys
// are stored as authored).
template <Form F>
inline void put_key(const float* key, int W, float* v) {
  if constexpr (F == Form::Euler) {
    const double dot = double(v[0]) * key[0] + double(v[1]) * key[1] + double(v[2]) * key[2] + double(v[3]) * key[3];
    for (int k = 0; k < 4; ++k) v[k] = dot < 0 ? -key[k] : key[k];
  } else {
    std::memcpy(v, key, sizeof(float) * W);
  }
}

// The samples of fitted segment p (segment data a) from times[i] on, a cursor over its pieces;
// returns the index of the first sample past the segment (or n). The run ends at the first time
// at or past the segment's end, or at n when the batch ends inside the segment: which one is
// known up front, so each sample tests one of them.
template <Form F, bool Deriv, bool Wide, bool ToEnd>
[[gnu::always_inline]] inline size_t fitted_segment(const Curve& c, const double* a, size_t p, const double* times,
                                                   size_t i, size_t n, double shift, float* values, float* derivs) {
  const double k0 = c.knots[p], k1 = c.knots[p + 1], inv = a[0];
  const double* b = a + 2;
  const double* last = b + kFitPiece * (size_t(a[1]) - 1);
  double next = b == last ? kInf : b[kFitPiece];  // where the piece after b starts
  float* v = values + 4 * i;
  float* d = Deriv ? derivs + 4 * i : nullptr;
  for (double u = times[i] - shift;;) {
    const double s = (u - k0) * inv;
    while (s >= next) {
      b += kFitPiece;
      next = b == last ? kInf : b[kFitPiece];
    }
    fitted_at<Deriv, Wide>(b, piece_x(b, s), inv, v, d);
    if constexpr (Deriv) {  // (without, run_span wrote a sample on the key itself)
      if (u == k0) put_key<F>(c.keys.data() + 4 * p, 4, v);
      d += 4;
    }
    v += 4;
    ++i;
    if constexpr (ToEnd) {
      if (i == n) return i;
      u = times[i] - shift;
    } else {
      u = times[i] - shift;
      if (!(u < k1)) return i;
    }
  }
}

// Segment j's data on its way into the cache, when prepared: seven lines, two pieces. A dense
// batch of a prepared curve streams that data from memory (100k segments: ~40 MB), and asking a
// dozen segments ahead gains ~10 % on the fast curves when other processes share the memory.
inline void prefetch_segment(const Curve& c, size_t j) {
  if (j >= c.cache_at.size() || c.cache_at[j] < 0) return;
  const char* q = reinterpret_cast<const char*>(c.cache.data() + c.cache_at[j]);
  for (int line = 0; line < 7; ++line) __builtin_prefetch(q + 64 * line);
}

// Fitted segments one after another from segment *p (data a), times[i] in it, while the next
// sample falls in a later fitted segment inside the curve, not on a key unless derivatives are
// asked; anything else is left to run_span from the returned index (*p: the last segment seen).
template <Form F, bool Deriv, bool Wide>
[[gnu::always_inline]] inline size_t run_fitted(const Curve& c, const double* a, size_t* p, const double* times, size_t i,
                                               size_t n, double shift, float* values, float* derivs) {
  const double* knots = c.knots.data();
  const double hi = knots[c.knots.size() - 1], end = times[n - 1] - shift;
  size_t j = *p;
  for (;;) {
    i = end < knots[j + 1] ? fitted_segment<F, Deriv, Wide, true>(c, a, j, times, i, n, shift, values, derivs)
                           : fitted_segment<F, Deriv, Wide, false>(c, a, j, times, i, n, shift, values, derivs);
    if (i == n) break;
    const double u = times[i] - shift;
    if (!(u < hi)) break;
    do ++j;
    while (u >= knots[j + 1]);
    if (!Deriv && u == knots[j]) break;
    if (c.cache_at[j] < 0) break;
    a = c.cache.data() + c.cache_at[j];
    if (a[1] == 0) break;
    prefetch_segment(c, j + 12);
  }
  *p = j;
  return i;
}

// Samples times[i], times[i + 1], ... (minus shift) while they fall in segment p, from u =
// times[i] - shift on; returns the index of the first sample past the segment (or n). Only the
// first sample (or repeats of its time) can sit on the segment's first key.
template <Form F, int WT, bool Deriv>
[[gnu::always_inline]] inline size_t run_segment(const Curve& c, const Seg& g, size_t p, const double* times, size_t i,
                                                size_t n, double shift, int W, float* values, float* derivs) {
  const double k0 = c.knots[p], k1 = c.knots[p + 1];
  double u = times[i] - shift;
  do {
    float* v = values + i * W;
    eval_piece<F, WT, Deriv>(c, g, (u - k0) * g.inv, W, v, Deriv ? derivs + i * W : nullptr);
    if (u == k0) put_key<F>(g.key, W, v);
    if (++i == n) break;
    u = times[i] - shift;
  } while (u < k1);
  return i;
}

using RunFn = void (*)(const Curve&, const double*, size_t, double, float*, float*);

// Samples times[i] - shift for a sorted run of times.
template <Form F, int WT, bool Deriv, bool Wide = false>
[[gnu::always_inline]] inline void run_span(const Curve& c, const double* times, size_t n, double shift, float* values,
                                           float* derivs) {
  const int W = WT > 0 ? WT : c.width;
  const size_t segments = c.knots.size() - 1;
  const double* knots = c.knots.data();
  const double lo = knots[0], hi = knots[segments];
  const float* first_key = c.keys.data();
  const float* last_key = c.keys.data() + c.keys.size() - W;
  double local[64];
  std::vector<double> heap;
  double* scratch = local;
  if (4 * W > 64) {
    heap.resize(4 * size_t(W));
    scratch = heap.data();
  }
  size_t p = 0;
  if (n > 0 && segments > 1) {
    p = size_t(std::upper_bound(knots, knots + segments, times[0] - shift) - knots);
    p = p > 0 ? p - 1 : 0;
  }
  size_t i = 0;
  while (i < n) {
    const double u = times[i] - shift;
    if (u >= lo && u < hi) {
      while (u >= knots[p + 1]) ++p;
      if constexpr (!Deriv) {
        // On a key the value is the key, bit for bit: nothing to prepare (a bake whose frames
        // fall on source keys touches no segment's data). Euler takes the sign of the curve there.
        if (u == knots[p]) {
          if constexpr (F == Form::Euler) euler_at_key(c, p, values + i * W);
          else std::memcpy(values + i * W, c.keys.data() + p * size_t(W), sizeof(float) * W);
          ++i;
          continue;
        }
      }
      if constexpr (F == Form::Bezier || F == Form::Euler) {
        const double* a = segment_data(c, p);
        if (a[1] != 0) {
          i = run_fitted<F, Deriv, Wide>(c, a, &p, times, i, n, shift, values, derivs);
          continue;
        }
      }
      i = run_segment<F, WT, Deriv>(c, segment<F, WT>(c, p, W, scratch), p, times, i, n, shift, W, values, derivs);
      continue;
    }
    float* v = values + i * W;
    float* d = Deriv ? derivs + i * W : nullptr;
    if (u < lo) {
      std::memcpy(v, first_key, sizeof(float) * W);
      if constexpr (Deriv) std::fill(d, d + W, 0.0f);
    } else {
      // At the last key: its value and the incoming derivative; beyond it the curve is flat.
      if constexpr (Deriv) {
        if (u == hi && segments > 0) eval_piece<F, WT, true>(c, segment<F, WT>(c, segments - 1, W, scratch), 1.0, W, v, d);
        else std::fill(d, d + W, 0.0f);
      }
      std::memcpy(v, last_key, sizeof(float) * W);
    }
    ++i;
  }
}

template <Form F, int WT, bool Deriv>
void run_span_sse2(const Curve& c, const double* times, size_t n, double shift, float* values, float* derivs) {
  run_span<F, WT, Deriv>(c, times, n, shift, values, derivs);
}

// Bezier-sphere and euler once more for AVX2, whose fitted pieces are four-component vector
// arithmetic (fitted_value): one AVX register per group and three-operand forms take a fitted
// sample from 102 to 65 instructions (callgrind, sample/quat/bezier-sphere). The same IEEE
// operations in the same order (the target adds no fused multiply-add), so the same bits on every
// CPU (tests/unit/interp_sample_paths.cpp).
template <Form F, bool Deriv>
[[gnu::target("avx2")]] void run_span_avx2(const Curve& c, const double* times, size_t n, double shift, float* values,
                                          float* derivs) {
  run_span<F, 4, Deriv, true>(c, times, n, shift, values, derivs);
}

bool has_avx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes && sample_avx2;
}

template <Form F>
RunFn rotation_run(bool deriv) {
  if (has_avx2()) return deriv ? run_span_avx2<F, true> : run_span_avx2<F, false>;
  return deriv ? run_span_sse2<F, 4, true> : run_span_sse2<F, 4, false>;
}

template <Form F, int WT>
RunFn with_deriv(bool deriv) {
  return deriv ? run_span_sse2<F, WT, true> : run_span_sse2<F, WT, false>;
}

template <Form F>
RunFn by_width(int w, bool deriv) {
  switch (w) {
    case 1: return with_deriv<F, 1>(deriv);
    case 3: return with_deriv<F, 3>(deriv);
    case 4: return with_deriv<F, 4>(deriv);
    default: return with_deriv<F, 0>(deriv);
  }
}

RunFn pick(const Curve& c, bool deriv) {
  switch (c.form) {
    case Form::Step: return by_width<Form::Step>(c.width, deriv);
    case Form::Lerp: return by_width<Form::Lerp>(c.width, deriv);
    case Form::Hermite: return by_width<Form::Hermite>(c.width, deriv);
    case Form::HermiteNormalized: return with_deriv<Form::HermiteNormalized, 4>(deriv);
    case Form::Slerp: return with_deriv<Form::Slerp, 4>(deriv);
    case Form::Bezier: return rotation_run<Form::Bezier>(deriv);
    case Form::Euler: return rotation_run<Form::Euler>(deriv);
  }
  return nullptr;
}

// Whether the curve holds what its form evaluates from.
bool well_formed(const Curve& c) {
  const size_t n = c.knots.size(), w = size_t(c.width);
  if (n == 0 || w < 1 || c.keys.size() != n * w) return false;
  if (n == 1 || c.form == Form::Step || c.form == Form::Lerp) return true;
  if ((c.form == Form::HermiteNormalized || c.form == Form::Slerp || c.form == Form::Bezier || c.form == Form::Euler) && w != 4)
    return false;
  if (c.mode == Mode::CubicSpline) return c.in_tangents.size() == n * w && c.out_tangents.size() == n * w;
  return c.cache_at.size() == n - 1;
}

// Which period a time falls in; 0 for the closed range [start, end].
long period_index(double t, double lo, double hi, double period) {
  if (t >= lo && t <= hi) return 0;
  const double k = std::floor((t - lo) / period);
  return long(std::clamp(k, -1e15, 1e15));  // beyond that a double time has no fraction left
}

}  // namespace

bool sample_avx2 = true;

bool SampleJob::validate() const {
  if (!curve || !well_formed(*curve)) return false;
  const size_t w = size_t(curve->width);
  if (values.size() != times.size() * w) return false;
  if (!derivatives.empty() && derivatives.size() != values.size()) return false;
  for (size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) return false;
    if (i > 0 && times[i] < times[i - 1]) return false;
  }
  return true;
}

bool SampleJob::run() const {
  if (!validate()) return false;
  const Curve& c = *curve;
  float* d = derivatives.empty() ? nullptr : derivatives.data();
  const RunFn fn = pick(c, d != nullptr);
  const size_t n = times.size(), w = size_t(c.width);
  // A batch with a sample for every segment or more reaches most of them: prepare them in one pass.
  if (n >= c.cache_at.size() && c.cache.empty()) prepare_all_segments(c);
  if (!c.loop || c.knots.size() < 2) {
    fn(c, times.data(), n, 0.0, values.data(), d);
    return true;
  }
  // A looped curve repeats: value(t + k period) = loop_sign^k value(t). Each run of times in
  // one period is sampled with its shift.
  const double lo = curve_start(c), hi = curve_end(c), period = hi - lo;
  size_t i = 0;
  while (i < n) {
    const long k = period_index(times[i], lo, hi, period);
    size_t j = i + 1;
    while (j < n && period_index(times[j], lo, hi, period) == k) ++j;
    fn(c, times.data() + i, j - i, double(k) * period, values.data() + i * w, d ? d + i * w : nullptr);
    if (c.loop_sign < 0 && (k & 1)) {
      for (size_t e = i * w; e < j * w; ++e) values[e] = -values[e];
      if (d)
        for (size_t e = i * w; e < j * w; ++e) d[e] = -d[e];
    }
    i = j;
  }
  return true;
}

bool sample_at(const Curve& curve, double time, std::span<float> value, std::span<float> derivative) {
  SampleJob job;
  job.curve = &curve;
  job.times = std::span<const double>(&time, 1);
  job.values = value;
  job.derivatives = derivative;
  return job.run();
}

}  // namespace interp
