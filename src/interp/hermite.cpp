// The keys as evaluated (virtual end keys included), and the Hermite segments of every flavour:
// tangents from the neighbouring keys, power-basis coefficients of one segment.
#include <cassert>

#include "interp/build.h"

namespace interp {

bool is_hermite(Mode m) {
  return m == Mode::FiniteDifference || m == Mode::Cardinal || m == Mode::CatmullRom ||
         m == Mode::KochanekBartels;
}

double padded_time(const Curve& c, int i) {
  const int n = key_count(c);
  return i <= 0 ? c.pad_times[0] : i > n ? c.pad_times[1] : c.knots[size_t(i - 1)];
}

double padded_value(const Curve& c, int i, int comp) {
  const int n = key_count(c);
  if (!c.angles.empty()) return c.angles[size_t(i) * 3 + comp];
  const int w = c.width;
  return i <= 0 ? c.pads[comp] : i > n ? c.pads[size_t(w) + comp] : double(c.keys[size_t(i - 1) * w + comp]);
}

glm::dvec4 unit_key(const Curve& c, int k) {
  const float* q = c.keys.data() + size_t(k) * 4;
  if (c.flipped.empty() || !c.flipped[size_t(k)]) return glm::normalize(glm::dvec4(q[0], q[1], q[2], q[3]));
  // The authored key normalized, then turned to the other hemisphere by glm's negation (0 - x,
  // so a zero component stays +0): the same bits as when the sign is chosen before normalizing.
  return -glm::normalize(glm::dvec4(-q[0], -q[1], -q[2], -q[3]));
}

glm::dvec4 padded_quat(const Curve& c, int i) {
  const int n = key_count(c);
  if (i <= 0) return {c.pads[0], c.pads[1], c.pads[2], c.pads[3]};
  if (i > n) return {c.pads[4], c.pads[5], c.pads[6], c.pads[7]};
  return unit_key(c, i - 1);
}

void pad_linear(const double* first, const double* second, const double* before_last, const double* last,
                int w, double* pad_before, double* pad_after) {
  for (int i = 0; i < w; ++i) {
    pad_before[i] = 2 * first[i] - second[i];
    pad_after[i] = 2 * last[i] - before_last[i];
  }
}

void pad_cyclic(const double* second, const double* before_last, int w, double sign, const double* offset,
                double* pad_before, double* pad_after) {
  for (int i = 0; i < w; ++i) {
    const double off = offset ? offset[i] : 0.0;
    // Before the first key sits key n - 1 one period earlier: f(t - P) = sign * (f(t) - offset).
    pad_before[i] = sign * (before_last[i] - off);
    // After the last key sits key 2 one period later: f(t + P) = sign * f(t) + offset.
    pad_after[i] = sign * second[i] + off;
  }
}

void pad_times(Curve* c) {
  const std::vector<double>& t = c->knots;
  const size_t n = t.size();
  assert(n >= 2);
  if (!c->loop) {
    c->pad_times[0] = 2 * t[0] - t[1];
    c->pad_times[1] = 2 * t[n - 1] - t[n - 2];
  } else {
    const double period = t[n - 1] - t[0];
    c->pad_times[0] = t[n - 2] - period;
    c->pad_times[1] = t[1] + period;
  }
}

namespace {

// Per-second tangents at a key (value v at time t) from its neighbours: incoming and outgoing.
struct Tangent {
  double in, out;
};
Tangent key_tangent(Mode mode, const Options& o, double tp, double t, double tn, double vp, double v, double vn) {
  const double T = o.tension, C = o.continuity, B = o.bias;
  const double hp = t - tp, hn = tn - t, h2 = tn - tp;
  const double d_prev = (v - vp) / hp, d_next = (vn - v) / hn;
  switch (mode) {
    case Mode::FiniteDifference: {  // seed: m_k = d_next / 2 + d_prev / 2
      const double m = (d_prev + d_next) / 2;
      return {m, m};
    }
    case Mode::Cardinal:
    case Mode::CatmullRom: {  // seed: m_k = (1 - c) (v_{k+1} - v_{k-1}) / (t_{k+1} - t_{k-1})
      const double c_card = mode == Mode::Cardinal ? o.tension : 0.0;
      const double m = (1 - c_card) * (vn - vp) / h2;
      return {m, m};
    }
    case Mode::KochanekBartels: {
      // Kochanek and Bartels 1984 (seed-notes.md): weights of the incoming and outgoing slopes.
      const double out_prev = (1 - T) * (1 + B) * (1 + C) / 2, out_next = (1 - T) * (1 - B) * (1 - C) / 2;
      const double in_prev = (1 - T) * (1 + B) * (1 - C) / 2, in_next = (1 - T) * (1 - B) * (1 + C) / 2;
      return {in_prev * d_prev + in_next * d_next, out_prev * d_prev + out_next * d_next};
    }
    default:
      assert(false);
      return {0, 0};
  }
}

}  // namespace

void hermite_segment(const Curve& c, Mode curve, size_t j, double* a) {
  const int n = key_count(c);
  const int i = int(j) + 1;  // padded index of key j
  const double t0 = c.knots[j], t1 = c.knots[j + 1], h = t1 - t0;
  if (c.mode == Mode::CubicSpline) return cubicspline_segment(c, j, c.width, a);
  const double tp = padded_time(c, i - 1), tn = padded_time(c, i + 2);
  const bool zero0 = c.zero_first && j == 0, zero1 = c.zero_last && int(j) + 2 == n;
  auto one = [&](int k, int w, double vp, double v0, double v1, double vn) {
    if (curve == Mode::Linear) {  // seed: v = (1 - s) v_j + s v_{j+1}
      a[k] = v0;
      a[w + k] = v1 - v0;
      a[2 * w + k] = a[3 * w + k] = 0;
      return;
    }
    const double m0 = zero0 ? 0.0 : key_tangent(curve, c.options, tp, t0, t1, vp, v0, v1).out;
    const double m1 = zero1 ? 0.0 : key_tangent(curve, c.options, t0, t1, tn, v0, v1, vn).in;
    hermite_powers(v0, v1, h, m0, m1, a + k, w);
  };
  if (c.kind == Kind::Rotation && c.angles.empty()) {
    const glm::dvec4 q[4] = {padded_quat(c, i - 1), padded_quat(c, i), padded_quat(c, i + 1), padded_quat(c, i + 2)};
    for (int k = 0; k < 4; ++k) one(k, 4, q[0][k], q[1][k], q[2][k], q[3][k]);
    return;
  }
  const int w = c.angles.empty() ? c.width : 3;
  for (int k = 0; k < w; ++k)
    one(k, w, padded_value(c, i - 1, k), padded_value(c, i, k), padded_value(c, i + 1, k), padded_value(c, i + 2, k));
}

void eval_power(const double* coefs, int degree, int width, double s, double* out) {
  for (int c = 0; c < width; ++c) {
    double r = coefs[degree * width + c];
    for (int d = degree - 1; d >= 0; --d) r = r * s + coefs[d * width + c];
    out[c] = r;
  }
}

}  // namespace interp
