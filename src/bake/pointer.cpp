// Greedy key reduction of one pointer property's LINEAR candidates against an absolute bound.
#include "bake/pointer.h"

#include <algorithm>
#include <cmath>

#include "anim/curves.h"

namespace bake {

double reduce_property(const interp::Curve& curve, std::span<const double> samples, io::Interpolation output,
                       double tol, std::vector<float>* times, std::vector<float>* values) {
  const size_t n = times->size(), w = size_t(curve.width);
  if (output != io::Interpolation::Linear || n < 3 || samples.size() != n || values->size() != n * w) return -1;
  // The curve halfway between neighbouring candidates, where a lerp of kept keys is furthest from it.
  std::vector<double> mids(n - 1);
  for (size_t k = 0; k + 1 < n; ++k) mids[k] = 0.5 * (samples[k] + samples[k + 1]);
  const std::vector<double> held = anim::held_times(curve, mids);
  std::vector<float> probe((n - 1) * w);
  interp::SampleJob job{&curve, held, probe, {}};
  if (!job.run()) return -1;
  const std::vector<float>& v = *values;
  const std::vector<float>& t = *times;
  // Largest difference between the lerp from key a to key b and the truth inside [a, b].
  auto error = [&](size_t a, size_t b) {
    double worst = 0;
    const double span = double(t[b]) - t[a];
    for (size_t k = a; k < b; ++k) {
      const double sk = (double(t[k]) - t[a]) / span, sm = (0.5 * (double(t[k]) + t[k + 1]) - t[a]) / span;
      for (size_t c = 0; c < w; ++c) {
        const double va = v[a * w + c], vb = v[b * w + c];
        worst = std::max(worst, std::fabs(va + sk * (vb - va) - v[k * w + c]));
        worst = std::max(worst, std::fabs(va + sm * (vb - va) - probe[k * w + c]));
      }
    }
    return worst;
  };
  std::vector<size_t> kept = {0};
  double measured = 0;
  for (size_t a = 0; a + 1 < n;) {
    size_t b = a + 1;
    while (b + 1 < n && error(a, b + 1) <= tol) ++b;
    measured = std::max(measured, error(a, b));
    kept.push_back(b);
    a = b;
  }
  std::vector<float> kt, kv;
  for (size_t k : kept) {
    kt.push_back(t[k]);
    kv.insert(kv.end(), v.begin() + std::ptrdiff_t(k * w), v.begin() + std::ptrdiff_t((k + 1) * w));
  }
  *times = std::move(kt);
  *values = std::move(kv);
  return measured;
}

}  // namespace bake
