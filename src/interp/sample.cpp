// Sampling: a cursor walks the pieces over a sorted batch of times and evaluates each piece's
// prepared form. No search and no allocation per sample.
//
// coefs per piece, by Form:
//   Step             none (the key is output)
//   Poly1, Poly3     power basis in s = (t - knot) / span, [power][component]
//   Poly3Normalized  as Poly3 on quaternion components, then normalized (glTF CUBICSPLINE rule)
//   FitNormalized    Newton form on fit_nodes(), [order][component], then normalized
//   Slerp            q0, q_perp, omega: cos(s omega) q0 + sin(s omega) q_perp
#include <algorithm>
#include <cmath>
#include <cstring>

#include "interp/build.h"

namespace interp {

namespace {

// sin and cos for 0 <= x <= pi/2 (slerp on the short arc) by their Taylor series to x^15 and
// x^16: the first omitted terms are below 6e-12 and 5e-13 there. Exact 0 and 1 at x = 0.
inline void sin_cos(double x, double* s, double* c) {
  const double z = x * x;
  *s = x * (1 - z * (1.0 / 6) * (1 - z * (1.0 / 20) * (1 - z * (1.0 / 42) * (1 - z * (1.0 / 72) *
       (1 - z * (1.0 / 110) * (1 - z * (1.0 / 156) * (1 - z * (1.0 / 210))))))));
  *c = 1 - z * (1.0 / 2) * (1 - z * (1.0 / 12) * (1 - z * (1.0 / 30) * (1 - z * (1.0 / 56) *
       (1 - z * (1.0 / 90) * (1 - z * (1.0 / 132) * (1 - z * (1.0 / 182) * (1 - z * (1.0 / 240))))))));
}

template <Form F>
constexpr int degree_of() {
  return F == Form::Poly1 ? 1 : F == Form::FitNormalized ? kFitDegree : 3;
}

// Value of piece p at s into v and, when d, its per-second derivative into d.
template <Form F, int WT>
inline void eval_piece(const Curve& c, size_t p, double s, int W, const double* nodes, float* v, float* d) {
  if constexpr (F == Form::Step) {
    std::memcpy(v, c.keys.data() + size_t(c.key_at[p]) * W, sizeof(float) * W);
    if (d) std::fill(d, d + W, 0.0f);
  } else if constexpr (F == Form::Slerp) {
    const double* a = c.coefs.data() + p * kSlerpStride;
    const double omega = a[8];
    double sn, cs;
    sin_cos(s * omega, &sn, &cs);
    for (int i = 0; i < 4; ++i) v[i] = float(cs * a[i] + sn * a[4 + i]);
    if (d) {
      const double k = omega * c.inv_span[p];  // d/dt of s * omega
      for (int i = 0; i < 4; ++i) d[i] = float(k * (cs * a[4 + i] - sn * a[i]));
    }
  } else {
    constexpr int D = degree_of<F>();
    constexpr bool normalized = F == Form::Poly3Normalized || F == Form::FitNormalized;
    const double* a = c.coefs.data() + p * size_t((D + 1) * W);
    // Horner (Newton form for fits) with the derivative alongside: q = p'(s).
    auto horner = [&](int comp, double* out_r, double* out_q) {
      double r = a[D * W + comp], q = 0;
      for (int k = D - 1; k >= 0; --k) {
        const double x = F == Form::FitNormalized ? s - nodes[k] : s;
        q = q * x + r;
        r = r * x + a[k * W + comp];
      }
      *out_r = r;
      *out_q = q;
    };
    if constexpr (!normalized) {
      const double inv = c.inv_span[p];
      for (int comp = 0; comp < W; ++comp) {
        double r, q;
        horner(comp, &r, &q);
        v[comp] = float(r);
        if (d) d[comp] = float(q * inv);
      }
    } else {
      double r[4], q[4];
      for (int comp = 0; comp < 4; ++comp) horner(comp, &r[comp], &q[comp]);
      const double inv_len = 1 / std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
      double u[4];
      for (int comp = 0; comp < 4; ++comp) {
        u[comp] = r[comp] * inv_len;
        v[comp] = float(u[comp]);
      }
      if (d) {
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
template <Form F, int WT>
void run_span(const Curve& c, const double* times, size_t n, double shift, float* values, float* derivs) {
  const int W = WT > 0 ? WT : c.width;
  const size_t pieces = c.knots.size() - 1;
  const double* knots = c.knots.data();
  const double lo = knots[0], hi = knots[pieces];
  const float* first_key = c.keys.data();
  const float* last_key = c.keys.data() + c.keys.size() - W;
  const double* nodes = fit_nodes();
  size_t p = 0;
  if (n > 0 && pieces > 1) {
    p = size_t(std::upper_bound(knots, knots + pieces, times[0] - shift) - knots);
    p = p > 0 ? p - 1 : 0;
  }
  for (size_t i = 0; i < n; ++i) {
    const double u = times[i] - shift;
    float* v = values + i * W;
    float* d = derivs ? derivs + i * W : nullptr;
    if (u >= lo && u < hi) {
      while (u >= knots[p + 1]) ++p;
      eval_piece<F, WT>(c, p, (u - knots[p]) * c.inv_span[p], W, nodes, v, d);
      if (u == knots[p] && c.key_at[p] >= 0)
        std::memcpy(v, c.keys.data() + size_t(c.key_at[p]) * W, sizeof(float) * W);
    } else if (u < lo) {
      std::memcpy(v, first_key, sizeof(float) * W);
      if (d) std::fill(d, d + W, 0.0f);
    } else {
      // At the last key: its value and the incoming derivative; beyond it the curve is flat.
      if (d) {
        if (u == hi && pieces > 0) eval_piece<F, WT>(c, pieces - 1, 1.0, W, nodes, v, d);
        else std::fill(d, d + W, 0.0f);
      }
      std::memcpy(v, last_key, sizeof(float) * W);
    }
  }
}

template <Form F>
RunFn by_width(int w) {
  switch (w) {
    case 1: return run_span<F, 1>;
    case 3: return run_span<F, 3>;
    case 4: return run_span<F, 4>;
    default: return run_span<F, 0>;
  }
}

RunFn pick(const Curve& c) {
  switch (c.form) {
    case Form::Step: return by_width<Form::Step>(c.width);
    case Form::Poly1: return by_width<Form::Poly1>(c.width);
    case Form::Poly3: return by_width<Form::Poly3>(c.width);
    case Form::Poly3Normalized: return run_span<Form::Poly3Normalized, 4>;
    case Form::FitNormalized: return run_span<Form::FitNormalized, 4>;
    case Form::Slerp: return run_span<Form::Slerp, 4>;
  }
  return nullptr;
}

// Which period a time falls in; 0 for the closed range [start, end].
long period_index(double t, double lo, double hi, double period) {
  if (t >= lo && t <= hi) return 0;
  return long(std::floor((t - lo) / period));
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
  const RunFn fn = pick(c);
  const size_t n = times.size(), w = size_t(c.width);
  float* d = derivatives.empty() ? nullptr : derivatives.data();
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
