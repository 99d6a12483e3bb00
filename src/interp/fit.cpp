// Rotation curves without a closed form per sample (bezier-sphere, euler) become, once per
// track, normalized polynomials per piece whose error is measured against the exact curve.
// Sampling then costs a degree-7 Newton form and a normalization instead of six slerps.
#include <array>
#include <cmath>

#include "interp/build.h"

namespace interp {

namespace {

constexpr int kD = kFitDegree;
constexpr int kMaxDepth = 12;  // at most 4096 pieces per key segment

struct Nodes {
  std::array<double, kD + 1> x;
  Nodes() {
    // Chebyshev-Lobatto points mapped to [0, 1]: x_i = (1 - cos(i pi / D)) / 2
    for (int i = 0; i <= kD; ++i) x[i] = (1 - std::cos(i * M_PI / kD)) / 2;
    x[0] = 0;
    x[kD] = 1;
  }
};

const Nodes& nodes() {
  static const Nodes n;
  return n;
}

glm::dvec4 eval(const double* a, double s) {
  const double x = s - kFitCenter, x2 = x * x, x4 = x2 * x2;
  return {estrin7(a, 4, 0, x, x2, x4), estrin7(a, 4, 1, x, x2, x4), estrin7(a, 4, 2, x, x2, x4),
          estrin7(a, 4, 3, x, x2, x4)};
}

struct Fitter {
  std::span<const double> times;
  const ExactRotation& exact;
  Curve* c;

  void piece(int seg, double lo, double hi, int depth) {
    const double* x = nodes().x.data();
    std::array<double, (kD + 1) * 4> a;
    for (int i = 0; i <= kD; ++i) {
      const glm::dvec4 q = exact(seg, i == 0 ? lo : i == kD ? hi : lo + (hi - lo) * x[i]);
      for (int comp = 0; comp < 4; ++comp) a[i * 4 + comp] = q[comp];
    }
    // Divided differences in place: a_k = f[x_0, ..., x_k], the Newton form
    // p = a_0 + (s - x_0)(a_1 + (s - x_1)(a_2 + ...)).
    for (int k = 1; k <= kD; ++k)
      for (int i = kD; i >= k; --i)
        for (int comp = 0; comp < 4; ++comp)
          a[i * 4 + comp] = (a[i * 4 + comp] - a[(i - 1) * 4 + comp]) / (x[i] - x[i - k]);
    // Expanded into powers of y = s - 1/2, innermost factor first: P <- P (y + 1/2 - x_k) + a_k.
    std::array<double, (kD + 1) * 4> m{};
    for (int comp = 0; comp < 4; ++comp) m[comp] = a[kD * 4 + comp];
    for (int k = kD - 1; k >= 0; --k) {
      const double c = kFitCenter - x[k];
      for (int i = kD - k; i >= 0; --i)
        for (int comp = 0; comp < 4; ++comp)
          m[i * 4 + comp] = (i > 0 ? m[(i - 1) * 4 + comp] : 0.0) + c * m[i * 4 + comp];
      for (int comp = 0; comp < 4; ++comp) m[comp] += a[k * 4 + comp];
    }
    a = m;
    double err = 0;
    for (int i = 0; i < kD; ++i) {
      const double m = (x[i] + x[i + 1]) / 2;
      const glm::dvec4 d = glm::normalize(eval(a.data(), m)) - exact(seg, lo + (hi - lo) * m);
      err = std::max({err, std::abs(d.x), std::abs(d.y), std::abs(d.z), std::abs(d.w)});
    }
    if (!(err <= kFitTolerance) && depth < kMaxDepth) {
      const double mid = (lo + hi) / 2;
      piece(seg, lo, mid, depth + 1);
      piece(seg, mid, hi, depth + 1);
      return;
    }
    const double t0 = times[seg], t1 = times[seg + 1];
    c->knots.push_back(lo == 0 ? t0 : t0 + (t1 - t0) * lo);
    c->key_at.push_back(lo == 0 ? seg : -1);
    c->coefs.insert(c->coefs.end(), a.begin(), a.end());
  }
};

}  // namespace

void fit_rotation(std::span<const double> key_times, const ExactRotation& exact, Curve* c) {
  const int n = int(key_times.size());
  c->knots.clear();
  c->key_at.clear();
  c->coefs.clear();
  c->stride = (kD + 1) * 4;
  Fitter f{key_times, exact, c};
  for (int j = 0; j + 1 < n; ++j) f.piece(j, 0.0, 1.0, 0);
  c->knots.push_back(key_times[n - 1]);
  c->key_at.push_back(n - 1);
  c->inv_span.resize(c->knots.size() - 1);
  for (size_t p = 0; p + 1 < c->knots.size(); ++p) c->inv_span[p] = 1.0 / (c->knots[p + 1] - c->knots[p]);
}

}  // namespace interp
