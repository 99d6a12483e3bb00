// Sampling: a cursor walks the pieces over a sorted batch of times and evaluates each piece's
// prepared form (layouts by Form in curve.h). No search and no allocation per sample.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "interp/build.h"

namespace interp {

namespace {

// sin and cos of x in [0, omega], omega <= pi/2 (slerp on the short arc), by their Taylor series,
// Horner in x^2, cut where the first omitted term is below 1e-11 on the whole arc:
//   omega <= 1/16 (under 7 degrees of rotation per segment): to x^5 and x^6 (7e-13, 6e-15)
//   omega <= 1/2  (under 57 degrees):                        to x^9 and x^10 (1.2e-11, 5e-13)
//   otherwise:                                               to x^15 and x^16 (6e-12, 5e-13)
// Exactly 0 and 1 at x = 0.
constexpr double kSmallArc = 1.0 / 16, kShortArc = 0.5;
inline void sin_cos(double x, double omega, double* s, double* c) {
  constexpr double s3 = -1.0 / 6, s5 = 1.0 / 120, s7 = -1.0 / 5040, s9 = 1.0 / 362880,
                   s11 = -1.0 / 39916800, s13 = 1.0 / 6227020800, s15 = -1.0 / 1307674368000;
  constexpr double c2 = -1.0 / 2, c4 = 1.0 / 24, c6 = -1.0 / 720, c8 = 1.0 / 40320, c10 = -1.0 / 3628800,
                   c12 = 1.0 / 479001600, c14 = -1.0 / 87178291200, c16 = 1.0 / 20922789888000;
  const double z = x * x;
  if (omega <= kSmallArc) {
    *s = x + x * z * (s3 + z * s5);
    *c = 1 + z * (c2 + z * (c4 + z * c6));
  } else if (omega <= kShortArc) {
    *s = x + x * z * (s3 + z * (s5 + z * (s7 + z * s9)));
    *c = 1 + z * (c2 + z * (c4 + z * (c6 + z * (c8 + z * c10))));
  } else {
    *s = x + x * z * (s3 + z * (s5 + z * (s7 + z * (s9 + z * (s11 + z * (s13 + z * s15))))));
    *c = 1 + z * (c2 + z * (c4 + z * (c6 + z * (c8 + z * (c10 + z * (c12 + z * (c14 + z * c16)))))));
  }
}

// Power basis, value r and derivative q in x of one component: Estrin's scheme, so the chains
// of dependent multiplies stay short and consecutive samples overlap.
template <int D>
inline void power(const double* a, int w, int c, double x, double* r, double* q) {
  if constexpr (D == 1) {
    *r = a[c] + a[w + c] * x;
    *q = a[w + c];
  } else if constexpr (D == 3) {
    const double x2 = x * x;
    *r = (a[c] + a[w + c] * x) + x2 * (a[2 * w + c] + a[3 * w + c] * x);
    *q = (a[w + c] + 2 * a[2 * w + c] * x) + x2 * (3 * a[3 * w + c]);
  } else {
    static_assert(D == kFitDegree);
    const double x2 = x * x, x4 = x2 * x2;
    *r = estrin7(a, w, c, x, x2, x4);
    *q = estrin7_derivative(a, w, c, x, x2, x4);
  }
}

template <Form F>
constexpr int degree_of() {
  return F == Form::Poly1 ? 1 : F == Form::FitNormalized ? kFitDegree : 3;
}

// Value of piece p at s into v and, when Deriv, its per-second derivative into d.
template <Form F, int WT, bool Deriv>
inline void eval_piece(const Curve& c, size_t p, double s, int W, float* v, float* d) {
  if constexpr (F == Form::Step) {
    std::memcpy(v, c.keys.data() + size_t(c.key_at[p]) * W, sizeof(float) * W);
    if constexpr (Deriv) std::fill(d, d + W, 0.0f);
  } else if constexpr (F == Form::Slerp) {
    const double* a = c.coefs.data() + p * kSlerpStride;
    const double omega = a[8];
    double sn, cs;
    sin_cos(s * omega, omega, &sn, &cs);
    for (int i = 0; i < 4; ++i) v[i] = float(cs * a[i] + sn * a[4 + i]);
    if constexpr (Deriv) {
      const double k = omega * c.inv_span[p];  // d/dt of s * omega
      for (int i = 0; i < 4; ++i) d[i] = float(k * (cs * a[4 + i] - sn * a[i]));
    }
  } else {
    constexpr int D = degree_of<F>();
    constexpr bool normalized = F == Form::Poly3Normalized || F == Form::FitNormalized;
    const double* a = c.coefs.data() + p * size_t((D + 1) * W);
    const double x = F == Form::FitNormalized ? s - kFitCenter : s;
    if constexpr (!normalized) {
      const double inv = c.inv_span[p];
      for (int comp = 0; comp < W; ++comp) {
        double r, q;
        power<D>(a, W, comp, x, &r, &q);
        v[comp] = float(r);
        if constexpr (Deriv) d[comp] = float(q * inv);
      }
    } else {
      double r[4], q[4];
      for (int comp = 0; comp < 4; ++comp) power<D>(a, 4, comp, x, &r[comp], &q[comp]);
      const double len2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3];
      if (!(len2 > 1e-24)) {
        // The component curve passes through 0 (authored keys q then -q: a legal full turn), where
        // no rotation is defined: hold the identity rather than output NaN.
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
        const double k = inv_len * c.inv_span[p];
        for (int comp = 0; comp < 4; ++comp) d[comp] = float((q[comp] - u[comp] * ud) * k);
      }
    }
  }
}

using RunFn = void (*)(const Curve&, const double*, size_t, double, float*, float*);

// Samples times[i] - shift for a sorted run of times.
template <Form F, int WT, bool Deriv>
void run_span(const Curve& c, const double* times, size_t n, double shift, float* values, float* derivs) {
  const int W = WT > 0 ? WT : c.width;
  const size_t pieces = c.knots.size() - 1;
  const double* knots = c.knots.data();
  const double lo = knots[0], hi = knots[pieces];
  const float* first_key = c.keys.data();
  const float* last_key = c.keys.data() + c.keys.size() - W;
  size_t p = 0;
  if (n > 0 && pieces > 1) {
    p = size_t(std::upper_bound(knots, knots + pieces, times[0] - shift) - knots);
    p = p > 0 ? p - 1 : 0;
  }
  size_t i = 0;
  while (i < n) {
    double u = times[i] - shift;
    if (u >= lo && u < hi) {
      // One piece's run of samples: its data stays in registers, and only the first sample of
      // the run (or repeats of its time) can sit on the piece's knot.
      while (u >= knots[p + 1]) ++p;
      const double k0 = knots[p], k1 = knots[p + 1], inv = c.inv_span[p];
      const float* key = c.key_at[p] >= 0 ? c.keys.data() + size_t(c.key_at[p]) * W : nullptr;
      do {
        float* v = values + i * W;
        eval_piece<F, WT, Deriv>(c, p, (u - k0) * inv, W, v, Deriv ? derivs + i * W : nullptr);
        if (u == k0 && key) std::memcpy(v, key, sizeof(float) * W);
        if (++i == n) break;
        u = times[i] - shift;
      } while (u < k1);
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
        if (u == hi && pieces > 0) eval_piece<F, WT, true>(c, pieces - 1, 1.0, W, v, d);
        else std::fill(d, d + W, 0.0f);
      }
      std::memcpy(v, last_key, sizeof(float) * W);
    }
    ++i;
  }
}

template <Form F, int WT>
RunFn with_deriv(bool deriv) {
  return deriv ? run_span<F, WT, true> : run_span<F, WT, false>;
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
    case Form::Poly1: return by_width<Form::Poly1>(c.width, deriv);
    case Form::Poly3: return by_width<Form::Poly3>(c.width, deriv);
    case Form::Poly3Normalized: return with_deriv<Form::Poly3Normalized, 4>(deriv);
    case Form::FitNormalized: return with_deriv<Form::FitNormalized, 4>(deriv);
    case Form::Slerp: return with_deriv<Form::Slerp, 4>(deriv);
  }
  return nullptr;
}

// Which period a time falls in; 0 for the closed range [start, end].
long period_index(double t, double lo, double hi, double period) {
  if (t >= lo && t <= hi) return 0;
  const double k = std::floor((t - lo) / period);
  return long(std::clamp(k, -1e15, 1e15));  // beyond that a double time has no fraction left
}

}  // namespace

bool SampleJob::validate() const {
  if (!curve || curve->knots.empty() || curve->width < 1) return false;
  const size_t w = size_t(curve->width);
  if (values.size() != times.size() * w) return false;
  if (!derivatives.empty() && derivatives.size() != values.size()) return false;
  if (curve->form != Form::Step && curve->knots.size() > 1 && curve->coefs.empty()) return false;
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
