// The keys as evaluated (virtual end keys included), and the Hermite segments of every flavour:
// tangents from the neighbouring keys, power-basis coefficients of one segment.
#include <algorithm>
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

// The keys j - 1 .. j + 2 around segment j, as evaluated (width doubles each), and their times.
struct Neighbours {
  double t[4];
  const double* v[4];
};

// Per-second tangents of one flavour at the two keys of a segment, from their neighbours:
// out at key j (keys j - 1, j, j + 1) and in at key j + 1 (keys j, j + 1, j + 2).
struct Slopes {
  double hp, hn, h2;  // t - t_prev, t_next - t, t_next - t_prev
  explicit Slopes(double tp, double t, double tn) : hp(t - tp), hn(tn - t), h2(tn - tp) {}
};

template <Mode M, int WT>
void hermite_rows(const Options& o, const Neighbours& k, bool zero0, bool zero1, int w, double* a) {
  if constexpr (WT > 0) w = WT;
  const Slopes s0(k.t[0], k.t[1], k.t[2]), s1(k.t[1], k.t[2], k.t[3]);
  const double h = k.t[2] - k.t[1];
  const double T = o.tension, C = o.continuity, B = o.bias;
  // Kochanek and Bartels 1984 (seed-notes.md): weights of the incoming and outgoing slopes.
  double out_prev = 0, out_next = 0, in_prev = 0, in_next = 0;
  if constexpr (M == Mode::KochanekBartels) {
    out_prev = (1 - T) * (1 + B) * (1 + C) / 2, out_next = (1 - T) * (1 - B) * (1 - C) / 2;
    in_prev = (1 - T) * (1 + B) * (1 - C) / 2, in_next = (1 - T) * (1 - B) * (1 + C) / 2;
  }
  const double c_card = M == Mode::Cardinal ? o.tension : 0.0;
  // The tangent (out when `out`, else in) at a key of value v between vp and vn.
  auto tangent = [&](const Slopes& sl, double vp, double v, double vn, bool out) {
    const double d_prev = (v - vp) / sl.hp, d_next = (vn - v) / sl.hn;
    if constexpr (M == Mode::FiniteDifference) return (d_prev + d_next) / 2;  // seed: m_k = d_next / 2 + d_prev / 2
    // seed: m_k = (1 - c) (v_{k+1} - v_{k-1}) / (t_{k+1} - t_{k-1})
    if constexpr (M == Mode::Cardinal || M == Mode::CatmullRom) return (1 - c_card) * (vn - vp) / sl.h2;
    if constexpr (M == Mode::KochanekBartels)
      return out ? out_prev * d_prev + out_next * d_next : in_prev * d_prev + in_next * d_next;
  };
  for (int c = 0; c < w; ++c) {
    const double vp = k.v[0][c], v0 = k.v[1][c], v1 = k.v[2][c], vn = k.v[3][c];
    const double m0 = zero0 ? 0.0 : tangent(s0, vp, v0, v1, true);
    const double m1 = zero1 ? 0.0 : tangent(s1, v0, v1, vn, false);
    hermite_powers(v0, v1, h, m0, m1, a + c, w);
  }
}

// Padded key i as evaluated, w doubles (into buf when it has to be converted).
template <int WT>
const double* row(const Curve& c, int i, int w, double* buf) {
  if constexpr (WT > 0) w = WT;
  if (!c.angles.empty()) return c.angles.data() + size_t(i) * 3;
  const int n = key_count(c);
  if (i <= 0) return c.pads.data();
  if (i > n) return c.pads.data() + w;
  if (c.kind == Kind::Rotation) {
    const glm::dvec4 q = unit_key(c, i - 1);
    for (int k = 0; k < 4; ++k) buf[k] = q[k];
    return buf;
  }
  const float* key = c.keys.data() + size_t(i - 1) * w;
  for (int k = 0; k < w; ++k) buf[k] = key[k];
  return buf;
}

// hermite_segment for width WT (0: any).
template <int WT>
void segment_of_width(const Curve& c, Mode curve, size_t j, int w, double* a) {
  if constexpr (WT > 0) w = WT;
  const int n = key_count(c), i = int(j) + 1;  // padded index of key j
  double local[4 * 16];
  std::vector<double> heap(w > 16 ? 4 * size_t(w) : 0);
  double* buf = w > 16 ? heap.data() : local;
  Neighbours k;
  for (int r = 0; r < 4; ++r) {
    k.t[r] = padded_time(c, i - 1 + r);
    k.v[r] = row<WT>(c, i - 1 + r, w, buf + r * w);
  }
  const bool zero0 = c.zero_first && j == 0, zero1 = c.zero_last && int(j) + 2 == n;
  switch (curve) {
    case Mode::Linear:  // euler's linear angle curves; seed: v = (1 - s) v_j + s v_{j+1}
      for (int q = 0; q < w; ++q) {
        a[q] = k.v[1][q];
        a[w + q] = k.v[2][q] - k.v[1][q];
        a[2 * w + q] = a[3 * w + q] = 0;
      }
      return;
    case Mode::FiniteDifference: return hermite_rows<Mode::FiniteDifference, WT>(c.options, k, zero0, zero1, w, a);
    case Mode::Cardinal: return hermite_rows<Mode::Cardinal, WT>(c.options, k, zero0, zero1, w, a);
    case Mode::CatmullRom: return hermite_rows<Mode::CatmullRom, WT>(c.options, k, zero0, zero1, w, a);
    case Mode::KochanekBartels: return hermite_rows<Mode::KochanekBartels, WT>(c.options, k, zero0, zero1, w, a);
    default: assert(false);
  }
}

// hermite_all for width WT (0: any): every key as evaluated once, then each segment from them,
// with the very arithmetic of segment_of_width, so the coefficients are the same bits.
template <int WT>
void all_of_width(const Curve& c, int w, double* cache, size_t stride) {
  if constexpr (WT > 0) w = WT;
  const int n = key_count(c);
  std::vector<double> rows(size_t(n + 2) * w);
  for (int i = 0; i <= n + 1; ++i) {
    double* r = &rows[size_t(i) * w];
    const double* v = row<WT>(c, i, w, r);
    if (v != r) std::copy(v, v + w, r);
  }
  for (size_t j = 0; j + 1 < size_t(n); ++j) {
    Neighbours k;
    for (int r = 0; r < 4; ++r) {
      k.t[r] = padded_time(c, int(j) + r);
      k.v[r] = &rows[(j + size_t(r)) * w];
    }
    const bool zero0 = c.zero_first && j == 0, zero1 = c.zero_last && int(j) + 2 == n;
    double* a = cache + j * stride + 1;
    switch (c.mode) {
      case Mode::FiniteDifference: hermite_rows<Mode::FiniteDifference, WT>(c.options, k, zero0, zero1, w, a); break;
      case Mode::Cardinal: hermite_rows<Mode::Cardinal, WT>(c.options, k, zero0, zero1, w, a); break;
      case Mode::CatmullRom: hermite_rows<Mode::CatmullRom, WT>(c.options, k, zero0, zero1, w, a); break;
      case Mode::KochanekBartels: hermite_rows<Mode::KochanekBartels, WT>(c.options, k, zero0, zero1, w, a); break;
      default: assert(false);
    }
  }
}

}  // namespace

void hermite_all(const Curve& c, double* cache, size_t stride) {
  switch (c.width) {
    case 1: return all_of_width<1>(c, 1, cache, stride);
    case 3: return all_of_width<3>(c, 3, cache, stride);
    case 4: return all_of_width<4>(c, 4, cache, stride);
    default: return all_of_width<0>(c, c.width, cache, stride);
  }
}

void hermite_segment(const Curve& c, Mode curve, size_t j, double* a) {
  if (c.mode == Mode::CubicSpline) return cubicspline_segment(c, j, c.width, a);
  const int w = c.angles.empty() ? c.width : 3;
  switch (w) {
    case 1: return segment_of_width<1>(c, curve, j, w, a);
    case 3: return segment_of_width<3>(c, curve, j, w, a);
    case 4: return segment_of_width<4>(c, curve, j, w, a);
    default: return segment_of_width<0>(c, curve, j, w, a);
  }
}

}  // namespace interp
