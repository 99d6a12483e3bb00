// Affine pieces: virtual end keys, Hermite tangents of every flavour, power-basis coefficients.
#include <cassert>

#include "interp/build.h"

namespace interp {

void pad_linear(Sequence* s) {
  const int n = s->count, w = s->width;
  assert(n >= 2);
  s->t[0] = 2 * s->t[1] - s->t[2];
  s->t[n + 1] = 2 * s->t[n] - s->t[n - 1];
  for (int c = 0; c < w; ++c) {
    s->at(0)[c] = 2 * s->at(1)[c] - s->at(2)[c];
    s->at(n + 1)[c] = 2 * s->at(n)[c] - s->at(n - 1)[c];
  }
}

void pad_double_arc(Sequence* s) {
  const int n = s->count;
  assert(n >= 2 && s->width == 4);
  s->t[0] = 2 * s->t[1] - s->t[2];
  s->t[n + 1] = 2 * s->t[n] - s->t[n - 1];
  s->set_quat(0, double_arc(s->quat(2), s->quat(1)));
  s->set_quat(n + 1, double_arc(s->quat(n - 1), s->quat(n)));
}

void pad_cyclic(Sequence* s, double sign, const double* offset) {
  const int n = s->count, w = s->width;
  assert(n >= 2);
  const double period = s->t[n] - s->t[1];
  // Before the first key sits key n - 1 one period earlier: f(t - P) = sign * (f(t) - offset).
  s->t[0] = s->t[n - 1] - period;
  // After the last key sits key 2 one period later: f(t + P) = sign * f(t) + offset.
  s->t[n + 1] = s->t[2] + period;
  for (int c = 0; c < w; ++c) {
    const double off = offset ? offset[c] : 0.0;
    s->at(0)[c] = sign * (s->at(n - 1)[c] - off);
    s->at(n + 1)[c] = sign * s->at(2)[c] + off;
  }
}

void hermite_tangents(const Sequence& s, Mode mode, const Options& o, std::vector<double>* in,
                      std::vector<double>* out) {
  const int n = s.count, w = s.width;
  in->assign(size_t(n) * w, 0.0);
  out->assign(size_t(n) * w, 0.0);
  const double T = o.tension, C = o.continuity, B = o.bias;
  const double c_card = mode == Mode::Cardinal ? o.tension : 0.0;
  // Kochanek and Bartels 1984 (seed-notes.md): weights of the incoming and outgoing slopes.
  const double out_prev = (1 - T) * (1 + B) * (1 + C) / 2, out_next = (1 - T) * (1 - B) * (1 - C) / 2;
  const double in_prev = (1 - T) * (1 + B) * (1 - C) / 2, in_next = (1 - T) * (1 - B) * (1 + C) / 2;
  for (int k = 0; k < n; ++k) {
    const int i = k + 1;
    const double* vp = s.at(i - 1);
    const double* v = s.at(i);
    const double* vn = s.at(i + 1);
    const double hp = s.t[i] - s.t[i - 1], hn = s.t[i + 1] - s.t[i], h2 = s.t[i + 1] - s.t[i - 1];
    double* mi = in->data() + size_t(k) * w;
    double* mo = out->data() + size_t(k) * w;
    for (int c = 0; c < w; ++c) {
      const double d_prev = (v[c] - vp[c]) / hp, d_next = (vn[c] - v[c]) / hn;
      switch (mode) {
        case Mode::FiniteDifference:  // seed: m_k = d_next / 2 + d_prev / 2
          mi[c] = mo[c] = (d_prev + d_next) / 2;
          break;
        case Mode::Cardinal:
        case Mode::CatmullRom:  // seed: m_k = (1 - c) (v_{k+1} - v_{k-1}) / (t_{k+1} - t_{k-1})
          mi[c] = mo[c] = (1 - c_card) * (vn[c] - vp[c]) / h2;
          break;
        case Mode::KochanekBartels:
          mo[c] = out_prev * d_prev + out_next * d_next;
          mi[c] = in_prev * d_prev + in_next * d_next;
          break;
        default:
          assert(false);
      }
    }
  }
  if (s.zero_first)
    for (int c = 0; c < w; ++c) (*in)[c] = (*out)[c] = 0;
  if (s.zero_last)
    for (int c = 0; c < w; ++c) (*in)[size_t(n - 1) * w + c] = (*out)[size_t(n - 1) * w + c] = 0;
}

void hermite_coefs(const Sequence& s, std::span<const double> in, std::span<const double> out,
                   std::vector<double>* coefs) {
  const int n = s.count, w = s.width;
  coefs->assign(size_t(n - 1) * 4 * w, 0.0);
  for (int j = 0; j + 1 < n; ++j) {
    const double* v0 = s.at(j + 1);
    const double* v1 = s.at(j + 2);
    const double h = s.t[j + 2] - s.t[j + 1];
    const double* m0 = out.data() + size_t(j) * w;
    const double* m1 = in.data() + size_t(j + 1) * w;
    double* a = coefs->data() + size_t(j) * 4 * w;
    for (int c = 0; c < w; ++c) {
      // Hermite (glTF 2.0 Appendix C): (2s^3-3s^2+1) v0 + (s^3-2s^2+s) h m0 + (-2s^3+3s^2) v1
      // + (s^3-s^2) h m1, collected by powers of s.
      a[0 * w + c] = v0[c];
      a[1 * w + c] = h * m0[c];
      a[2 * w + c] = 3 * (v1[c] - v0[c]) - 2 * h * m0[c] - h * m1[c];
      a[3 * w + c] = 2 * (v0[c] - v1[c]) + h * m0[c] + h * m1[c];
    }
  }
}

void linear_coefs(const Sequence& s, std::vector<double>* coefs) {
  const int n = s.count, w = s.width;
  coefs->assign(size_t(n - 1) * 2 * w, 0.0);
  for (int j = 0; j + 1 < n; ++j) {
    const double* v0 = s.at(j + 1);
    const double* v1 = s.at(j + 2);
    double* a = coefs->data() + size_t(j) * 2 * w;
    for (int c = 0; c < w; ++c) {  // seed: v = (1 - s) v_j + s v_{j+1}
      a[c] = v0[c];
      a[w + c] = v1[c] - v0[c];
    }
  }
}

void key_pieces(const Sequence& s, Curve* c) {
  const int n = s.count;
  c->knots.assign(s.t.begin() + 1, s.t.begin() + 1 + n);
  c->key_at.resize(n);
  for (int k = 0; k < n; ++k) c->key_at[k] = k;
  c->inv_span.resize(n - 1);
  for (int j = 0; j + 1 < n; ++j) c->inv_span[j] = 1.0 / (c->knots[j + 1] - c->knots[j]);
}

void eval_power(const double* coefs, int degree, int width, double s, double* out) {
  for (int c = 0; c < width; ++c) {
    double r = coefs[degree * width + c];
    for (int d = degree - 1; d >= 0; --d) r = r * s + coefs[d * width + c];
    out[c] = r;
  }
}

}  // namespace interp
