// build_curve(): checks keys and options and lays the keys out (loop closing key, hemisphere
// alignment, virtual end keys, euler angles); segments are prepared later, on first use.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <iterator>

#include "interp/build.h"
#include "math/floats.h"

namespace interp {

namespace {

struct ModeName {
  Mode mode;
  const char* name;
};
constexpr ModeName kModes[] = {
    {Mode::Step, "step"},
    {Mode::Linear, "linear"},
    {Mode::Slerp, "slerp"},
    {Mode::FiniteDifference, "finite-difference"},
    {Mode::Cardinal, "cardinal"},
    {Mode::CatmullRom, "catmull-rom"},
    {Mode::KochanekBartels, "kochanek-bartels"},
    {Mode::CubicSpline, "cubicspline"},
    {Mode::BezierSphere, "bezier-sphere"},
    {Mode::Euler, "euler"},
};
constexpr Mode kAllModes[] = {Mode::Step,       Mode::Linear,          Mode::Slerp,
                              Mode::FiniteDifference, Mode::Cardinal, Mode::CatmullRom,
                              Mode::KochanekBartels, Mode::CubicSpline, Mode::BezierSphere,
                              Mode::Euler};

bool in_unit_range(double x) { return x >= -1 && x <= 1; }  // false for NaN

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string check_shape(const Keys& k) {
  const size_t n = k.times.size();
  if (k.width < 1) return "width must be at least 1";
  if (k.kind == Kind::Rotation && k.width != 4) return "rotation keys must have width 4";
  if (n == 0) return "no keys";
  if (k.values.size() != n * size_t(k.width))
    return "expected " + std::to_string(n * k.width) + " values for " + std::to_string(n) +
           " keys of width " + std::to_string(k.width) + ", got " + std::to_string(k.values.size());
  if (k.in_tangents.size() != k.out_tangents.size() ||
      (!k.in_tangents.empty() && k.in_tangents.size() != k.values.size()))
    return "tangents must be empty or one in- and one out-tangent per value";
  return "";
}

// The first bad key, named (the copies below found that there is one).
std::string first_bad_key(const Keys& k) {
  const size_t n = k.times.size();
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(k.times[i])) return "key " + std::to_string(i) + " has a non-finite time";
    if (i > 0 && !(k.times[i] > k.times[i - 1]))
      return "key times must increase strictly (key " + std::to_string(i) + ")";
  }
  for (size_t i = 0; i < k.values.size(); ++i)
    if (!std::isfinite(k.values[i]) || (!k.in_tangents.empty() &&
                                        (!std::isfinite(k.in_tangents[i]) || !std::isfinite(k.out_tangents[i]))))
      return "key " + std::to_string(i / k.width) + " has a non-finite value or tangent";
  if (k.kind == Kind::Rotation)
    for (size_t i = 0; i < n; ++i) {
      const float* q = k.values.data() + i * 4;
      if (q[0] == 0 && q[1] == 0 && q[2] == 0 && q[3] == 0)
        return "rotation key " + std::to_string(i) + " is the zero quaternion";
    }
  return "key check failed";
}

// Four lanes of GCC vector types: plain SSE2, which GCC does not reach from the scalar loops.
using U32x4 = uint32_t __attribute__((vector_size(16)));
using F32x4 = float __attribute__((vector_size(16)));
using I32x4 = int32_t __attribute__((vector_size(16)));
// Whether t[i] > t[i - 1] for every i (false for NaN), four at a time.
bool increasing(const float* t, size_t n) {
  I32x4 ok = {-1, -1, -1, -1};
  size_t i = 1;
  for (; i + 4 <= n; i += 4) {
    F32x4 a, b;
    std::memcpy(&a, t + i, sizeof a);
    std::memcpy(&b, t + i - 1, sizeof b);
    ok &= a > b;
  }
  int32_t all = ok[0] & ok[1] & ok[2] & ok[3];
  for (; i < n; ++i) all &= -int32_t(t[i] > t[i - 1]);
  return all != 0;
}

// Appends src to *dst (capacity reserved for `extra` more) and checks it, block by block so each
// block is checked while it sits in the cache; dst null: check only.
bool copy_finite(std::span<const float> src, std::vector<float>* dst, size_t extra) {
  if (!dst) return math::all_finite(src);
  constexpr size_t kBlock = 2048;
  dst->reserve(src.size() + extra);
  bool ok = true;
  for (size_t i = 0; i < src.size(); i += kBlock) {
    const size_t n = std::min(kBlock, src.size() - i);
    dst->insert(dst->end(), src.begin() + i, src.begin() + i + n);
    ok &= math::all_finite({dst->data() + i, n});
  }
  return ok;
}

// Key times into knots (room for a closing key): true when finite and increasing (or checked so).
bool copy_times(std::span<const float> t, bool checked, std::vector<double>* knots) {
  knots->reserve(t.size() + 1);
  knots->assign(t.begin(), t.end());
  return checked || (math::all_finite(t) && increasing(t.data(), t.size()));
}

// No key is (+-0, +-0, +-0, +-0): four keys at a time, each one's components' bits but the sign
// ORed into one lane.
bool no_zero_quaternion(std::span<const float> v) {
  const size_t keys = v.size() / 4;
  const float* q = v.data();
  I32x4 zero = {0, 0, 0, 0};
  size_t k = 0;
  for (; k + 4 <= keys; k += 4, q += 16) {
    U32x4 a, b, c, d;
    std::memcpy(&a, q, 16), std::memcpy(&b, q + 4, 16), std::memcpy(&c, q + 8, 16), std::memcpy(&d, q + 12, 16);
    const U32x4 ab = __builtin_shufflevector(a, b, 0, 4, 1, 5) | __builtin_shufflevector(a, b, 2, 6, 3, 7);
    const U32x4 cd = __builtin_shufflevector(c, d, 0, 4, 1, 5) | __builtin_shufflevector(c, d, 2, 6, 3, 7);
    const U32x4 any = (__builtin_shufflevector(ab, cd, 0, 1, 4, 5) | __builtin_shufflevector(ab, cd, 2, 3, 6, 7)) & 0x7FFFFFFFu;
    zero |= I32x4(any == 0u);
  }
  int32_t bad = zero[0] | zero[1] | zero[2] | zero[3];
  for (; k < keys; ++k, q += 4) bad |= int(q[0] == 0) & int(q[1] == 0) & int(q[2] == 0) & int(q[3] == 0);
  return !bad;
}

std::string check_options(Mode mode, Kind kind, bool tangents, const Options& o) {
  if (mode_is_rotation_only(mode) && kind != Kind::Rotation)
    return std::string(mode_name(mode)) + " applies to rotations only" +
           (mode == Mode::Slerp ? " (use linear)" : "");
  if (mode == Mode::CubicSpline && !tangents) return "cubicspline needs CUBICSPLINE keys (in- and out-tangents)";
  if (!in_unit_range(o.tension) || !in_unit_range(o.continuity) || !in_unit_range(o.bias))
    return "tension, continuity and bias must lie in [-1, 1]";
  if (!(o.handle >= 0 && o.handle <= 1)) return "bezier-sphere handle must lie in [0, 1]";
  if (!(o.period >= 0) || !std::isfinite(o.period)) return "loop period must be a finite number >= 0";
  if (!(o.sample_rate >= 0) || !std::isfinite(o.sample_rate)) return "sample rate must be a finite number >= 0";
  if (mode == Mode::Euler) {
    const Mode m = o.euler_curve;
    if (m != Mode::Step && m != Mode::Linear && !is_hermite(m))
      return std::string("euler curves take step, linear, finite-difference, cardinal, catmull-rom or "
                         "kochanek-bartels angles, not ") + mode_name(m);
    const int* ax = o.euler_order.axes;
    for (int i = 0; i < 3; ++i)
      if (ax[i] < 0 || ax[i] > 2) return "euler order axes must be 0, 1 or 2";
    if (ax[0] == ax[1] || ax[1] == ax[2]) return "euler order needs consecutive axes to differ";
  }
  return "";
}

bool same_bits(const float* a, const float* b, int w) { return std::memcmp(a, b, sizeof(float) * w) == 0; }

bool negated_bits(const float* a, const float* b, int w) {
  for (int i = 0; i < w; ++i)
    if (std::bit_cast<uint32_t>(a[i]) != (std::bit_cast<uint32_t>(b[i]) ^ 0x80000000u)) return false;
  return true;
}

}  // namespace

bool parse_mode(std::string_view name, Mode* out) {
  for (const ModeName& m : kModes)
    if (name == m.name) {
      *out = m.mode;
      return true;
    }
  return false;
}

const char* mode_name(Mode m) {
  for (const ModeName& e : kModes)
    if (e.mode == m) return e.name;
  return "?";
}

std::span<const Mode> all_modes() { return kAllModes; }

bool mode_is_rotation_only(Mode m) { return m == Mode::Slerp || m == Mode::BezierSphere || m == Mode::Euler; }

namespace {

// Whether a loop needs a closing key at t_first + period, or why it cannot loop. A loop closes
// itself when the last key repeats the first (for rotations its negation is the same rotation)
// and no longer period is asked for; otherwise the period adds the closing key. A period that
// matches the key range up to float rounding of the times is that range (a closing key a
// rounding error after the last would make a degenerate segment).
std::string closing_key(const Keys& keys, const Options& o, bool* append) {
  *append = false;
  const int n = int(keys.times.size()), w = keys.width;
  const float* first = keys.values.data();
  const float* last = keys.values.data() + size_t(n - 1) * w;
  const bool repeats =
      n >= 2 && (same_bits(first, last, w) || (keys.kind == Kind::Rotation && negated_bits(first, last, w)));
  const double t_first = keys.times[0], t_last = keys.times[n - 1];
  // Four float ulps of the last time: rounding of a stored time, relative to the times themselves
  // (a fixed fraction of t refused valid periods of short tracks far from t = 0).
  const float t_last_f = float(std::abs(t_last));
  const double slack = 4.0 * (double(std::nextafter(t_last_f, INFINITY)) - double(t_last_f));
  const bool longer = o.period > 0 && t_first + o.period > t_last + slack;
  if (o.loop && o.period > 0 && t_first + o.period < t_last - slack)
    return "loop period " + fmt(o.period) + " s is shorter than the key range " + fmt(t_last - t_first) + " s";
  if (o.loop && (n >= 2 || o.period > 0) && !(repeats && !longer)) {  // one key, no period: constant
    if (!(o.period > 0)) return "loop needs a period when the last key differs from the first";
    if (!longer)
      return "loop period " + fmt(o.period) + " s must exceed the key range " + fmt(t_last - t_first) + " s";
    *append = true;
  }
  return "";
}

// The keys: knots in double, values as authored (what the curve outputs exactly at key times),
// cubicspline's tangents, with room for a loop's closing key; false when a key is bad.
bool copy_keys(const Keys& keys, Mode mode, Curve* c) {
  const size_t w = size_t(keys.width);
  const bool cubic = mode == Mode::CubicSpline;
  bool ok = copy_times(keys.times, keys.checked, &c->knots);
  if (keys.borrow) {
    c->keys = math::Floats::in_place(keys.values);
    ok &= keys.checked || math::all_finite(keys.values);
  } else {
    std::vector<float> values;
    ok &= copy_finite(keys.values, &values, w);
    c->keys = std::move(values);
  }
  ok &= copy_finite(keys.in_tangents, cubic ? &c->in_tangents : nullptr, w);
  ok &= copy_finite(keys.out_tangents, cubic ? &c->out_tangents : nullptr, w);
  if (keys.kind == Kind::Rotation) ok &= no_zero_quaternion(keys.values);
  return ok;
}

// A loop's closing key at t_first + period holds the first key (and its tangents).
void append_closing_key(double period, Curve* c) {
  const size_t w = size_t(c->width);
  c->knots.push_back(c->knots[0] + period);
  c->keys.append({c->keys.data(), w});
  if (!c->in_tangents.empty()) {
    c->in_tangents.insert(c->in_tangents.end(), c->in_tangents.begin(), c->in_tangents.begin() + w);
    c->out_tangents.insert(c->out_tangents.end(), c->out_tangents.begin(), c->out_tangents.begin() + w);
  }
}

// Flips each key onto the hemisphere of the one before it (normalized, as evaluated), so slerp
// and the component-wise cubics take the short way and the output is continuous. Scaling does
// not change the sign of a dot product, so the raw keys decide it, unless it is so close to 0
// that rounding could (then the normalized keys decide, as they are evaluated).
void align_hemispheres(Curve* c) {
  const int m = key_count(*c);
  for (int k = 1; k < m; ++k) {
    // data() again each key: the first flip gives a borrowed curve its own copy.
    const float* q = c->keys.data() + size_t(k) * 4;
    const float* p = q - 4;
    const double dot = double(q[0]) * p[0] + double(q[1]) * p[1] + double(q[2]) * p[2] + double(q[3]) * p[3];
    const double scale = (double(q[0]) * q[0] + double(q[1]) * q[1] + double(q[2]) * q[2] + double(q[3]) * q[3]) +
                         (double(p[0]) * p[0] + double(p[1]) * p[1] + double(p[2]) * p[2] + double(p[3]) * p[3]);
    const bool flip = std::abs(dot) > 1e-12 * scale ? dot < 0 : glm::dot(unit_key(*c, k), unit_key(*c, k - 1)) < 0;
    if (flip) {
      if (c->flipped.empty()) c->flipped.assign(size_t(m), 0);
      c->flipped[size_t(k)] = 1;
      float* own = c->keys.edit().data() + size_t(k) * 4;
      for (int i = 0; i < 4; ++i) own[i] = -own[i];
    }
  }
}

// The virtual keys beyond the ends (open: extrapolated; loop: across the seam).
void pad_keys(Curve* c) {
  const int m = key_count(*c), w = c->width;
  if (c->kind == Kind::Rotation) {
    const glm::dvec4 q1 = unit_key(*c, 0), q2 = unit_key(*c, 1), qm1 = unit_key(*c, m - 2), qm = unit_key(*c, m - 1);
    glm::dvec4 before, after;
    if (!c->loop) {
      before = double_arc(q2, q1);
      after = double_arc(qm1, qm);
    } else {
      const double sign = glm::dot(q1, qm) < 0 ? -1.0 : 1.0;
      before = sign * qm1;
      after = sign * q2;
    }
    c->pads = {before.x, before.y, before.z, before.w, after.x, after.y, after.z, after.w};
    return;
  }
  std::vector<double> v(4 * size_t(w));
  for (int i = 0; i < w; ++i) {
    v[i] = c->keys[i];
    v[w + i] = c->keys[size_t(w) + i];
    v[2 * w + i] = c->keys[size_t(m - 2) * w + i];
    v[3 * w + i] = c->keys[size_t(m - 1) * w + i];
  }
  c->pads.assign(2 * size_t(w), 0.0);
  if (!c->loop) pad_linear(&v[0], &v[w], &v[2 * w], &v[3 * w], w, &c->pads[0], &c->pads[w]);
  else pad_cyclic(&v[w], &v[2 * w], w, 1.0, nullptr, &c->pads[0], &c->pads[w]);
}

// The form that evaluates mode on keys of this kind.
Form form_of(Mode mode, bool rot, const Options& o) {
  switch (mode) {
    case Mode::Step: return Form::Step;
    case Mode::Linear: case Mode::Slerp: return rot ? Form::Slerp : Form::Lerp;
    case Mode::CubicSpline: return rot ? Form::HermiteNormalized : Form::Hermite;
    case Mode::BezierSphere: return Form::Bezier;
    case Mode::Euler: return o.euler_curve == Mode::Step ? Form::Step : Form::Euler;
    default: return rot ? Form::HermiteNormalized : Form::Hermite;  // the Hermite modes
  }
}

}  // namespace

std::string build_curve(const Keys& keys, Mode mode, const Options& o, Curve* out) {
  *out = Curve{};
  if (std::string e = check_shape(keys); !e.empty()) return e;
  Curve& c = *out;
  c.width = keys.width;
  if (!copy_keys(keys, mode, &c)) {
    *out = Curve{};
    return first_bad_key(keys);
  }
  bool append = false;
  std::string e = check_options(mode, keys.kind, !keys.in_tangents.empty(), o);
  if (e.empty()) e = closing_key(keys, o, &append);
  if (!e.empty()) {
    *out = Curve{};
    return e;
  }
  c.mode = mode;
  c.kind = keys.kind;
  c.loop = o.loop;
  c.options = o;
  if (append) append_closing_key(o.period, &c);
  const int m = key_count(c);
  const bool rot = keys.kind == Kind::Rotation;
  // One key, step and cubicspline take the keys as authored; the other modes need neighbours.
  c.form = m == 1 ? Form::Step : form_of(mode, rot, o);
  if (m > 1 && mode != Mode::Step && mode != Mode::CubicSpline) {
    c.zero_first = c.zero_last = !o.loop && o.ends == Ends::ZeroSlope;
    pad_times(&c);
    if (mode == Mode::Euler) {
      if (c.form == Form::Euler) build_euler(&c);
    } else {
      if (rot && !(c.form == Form::Slerp && o.keep_key_signs)) align_hemispheres(&c);
      pad_keys(&c);
    }
  }
  if (c.form != Form::Step && c.form != Form::Lerp && mode != Mode::CubicSpline) c.cache_at.assign(size_t(m - 1), -1);
  const float* k0 = c.keys.data();
  const float* kn = c.keys.data() + c.keys.size() - c.width;
  c.loop_sign = (c.loop && !same_bits(k0, kn, c.width)) ? -1.0f : 1.0f;
  return "";
}

double curve_start(const Curve& c) { return c.knots.empty() ? 0.0 : c.knots.front(); }
double curve_end(const Curve& c) { return c.knots.empty() ? 0.0 : c.knots.back(); }
double curve_period(const Curve& c) { return c.loop ? curve_end(c) - curve_start(c) : 0.0; }

std::vector<double> key_times(const Curve& c) { return c.knots; }

bool exact_gltf_mode(const Curve& c, Mode* out) {
  switch (c.form) {
    case Form::Step: *out = Mode::Step; return true;
    case Form::Lerp: case Form::Slerp: *out = Mode::Linear; return true;
    case Form::Hermite: case Form::HermiteNormalized: *out = Mode::CubicSpline; return true;
    case Form::Bezier: case Form::Euler: return false;
  }
  return false;
}

bool knot_tangents(const Curve& c, double t, std::span<float> in, std::span<float> out) {
  const size_t w = size_t(c.width);
  if ((c.form != Form::Hermite && c.form != Form::HermiteNormalized) || in.size() != w || out.size() != w) return false;
  auto it = std::lower_bound(c.knots.begin(), c.knots.end(), t);
  if (it == c.knots.end() || *it != t) return false;
  const size_t i = size_t(it - c.knots.begin()), segments = c.knots.size() - 1;
  // Power basis in s = (t - t_j) / h: d/dt at s = 0 is c1 / h, at s = 1 (c1 + 2 c2 + 3 c3) / h.
  std::fill(in.begin(), in.end(), 0.f);
  std::fill(out.begin(), out.end(), 0.f);
  std::vector<double> a(4 * w);
  if (i > 0) {
    hermite_segment(c, c.mode, i - 1, a.data());
    const double inv = 1.0 / (c.knots[i] - c.knots[i - 1]);
    for (size_t k = 0; k < w; ++k) in[k] = float((a[w + k] + 2 * a[2 * w + k] + 3 * a[3 * w + k]) * inv);
  }
  if (i < segments) {
    hermite_segment(c, c.mode, i, a.data());
    const double inv = 1.0 / (c.knots[i + 1] - c.knots[i]);
    for (size_t k = 0; k < w; ++k) out[k] = float(a[w + k] * inv);
  }
  if (i == 0) std::copy(out.begin(), out.end(), in.begin());
  if (i == segments) std::copy(in.begin(), in.end(), out.begin());
  return true;
}

}  // namespace interp
