// build_curve(): checks keys and options, lays the keys out (loop closing key, hemisphere
// alignment, virtual end keys) and hands them to the family that prepares the pieces.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <iterator>

#include "interp/build.h"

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

bool is_hermite(Mode m) {
  return m == Mode::FiniteDifference || m == Mode::Cardinal || m == Mode::CatmullRom ||
         m == Mode::KochanekBartels;
}

bool in_unit_range(double x) { return x >= -1 && x <= 1; }  // false for NaN

std::string fmt(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

std::string check_keys(const Keys& k) {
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
  return "";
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

std::string build_curve(const Keys& keys, Mode mode, const Options& o, Curve* out) {
  *out = Curve{};
  if (std::string e = check_keys(keys); !e.empty()) return e;
  const bool tangents = !keys.in_tangents.empty();
  if (std::string e = check_options(mode, keys.kind, tangents, o); !e.empty()) return e;

  const int w = keys.width;
  const int n = int(keys.times.size());
  const bool rot = keys.kind == Kind::Rotation;
  Curve& c = *out;
  c.mode = mode;
  c.kind = keys.kind;
  c.width = w;
  c.loop = o.loop;

  // A loop closes itself when the last key repeats the first (for rotations its negation is
  // the same rotation) and no longer period is asked for; otherwise the period adds the closing
  // key. A period that matches the key range up to float rounding of the times is that range
  // (a closing key a rounding error after the last would make a degenerate segment).
  const float* first = keys.values.data();
  const float* last = keys.values.data() + size_t(n - 1) * w;
  const bool repeats = n >= 2 && (same_bits(first, last, w) || (rot && negated_bits(first, last, w)));
  const double t_first = keys.times[0], t_last = keys.times[n - 1];
  // Four float ulps of the last time: rounding of a stored time, relative to the times themselves
  // (a fixed fraction of t refused valid periods of short tracks far from t = 0).
  const float t_last_f = float(std::abs(t_last));
  const double slack = 4.0 * (double(std::nextafter(t_last_f, INFINITY)) - double(t_last_f));
  const bool longer = o.period > 0 && t_first + o.period > t_last + slack;
  bool append = false;
  if (o.loop && o.period > 0 && t_first + o.period < t_last - slack)
    return "loop period " + fmt(o.period) + " s is shorter than the key range " + fmt(t_last - t_first) + " s";
  if (o.loop && (n >= 2 || o.period > 0) && !(repeats && !longer)) {  // one key, no period: constant
    if (!(o.period > 0)) return "loop needs a period when the last key differs from the first";
    if (!longer)
      return "loop period " + fmt(o.period) + " s must exceed the key range " + fmt(t_last - t_first) + " s";
    append = true;
  }
  const int m = n + (append ? 1 : 0);

  // Authored keys (closing key included): what the curve outputs exactly at key times.
  std::vector<float> authored(keys.values.begin(), keys.values.end());
  std::vector<float> in_tan(keys.in_tangents.begin(), keys.in_tangents.end());
  std::vector<float> out_tan(keys.out_tangents.begin(), keys.out_tangents.end());
  if (append) {
    authored.insert(authored.end(), first, first + w);
    if (tangents) {
      in_tan.insert(in_tan.end(), keys.in_tangents.begin(), keys.in_tangents.begin() + w);
      out_tan.insert(out_tan.end(), keys.out_tangents.begin(), keys.out_tangents.begin() + w);
    }
  }

  Sequence s;
  s.width = w;
  s.count = m;
  s.t.assign(size_t(m) + 2, 0.0);
  s.v.assign(size_t(m + 2) * w, 0.0);
  for (int k = 0; k < n; ++k) s.t[k + 1] = keys.times[k];
  if (append) s.t[m] = double(keys.times[0]) + o.period;
  for (int k = 0; k < m; ++k)
    for (int i = 0; i < w; ++i) s.at(k + 1)[i] = authored[size_t(k) * w + i];
  c.keys = authored;

  auto finish = [&]() {
    const float* k0 = c.keys.data();
    const float* kn = c.keys.data() + c.keys.size() - w;
    c.loop_sign = (c.loop && !same_bits(k0, kn, w)) ? -1.0f : 1.0f;
    return std::string();
  };

  // One key, step, and cubicspline take the keys as authored.
  if (m == 1 || mode == Mode::Step) {
    c.form = Form::Step;
    key_pieces(s, &c);
    return finish();
  }
  if (mode == Mode::CubicSpline) {
    // glTF CUBICSPLINE: segment j uses b_j (out of key j) and a_{j+1} (in of key j + 1), per
    // second, components as authored; rotations are normalized after evaluation.
    std::vector<double> a(in_tan.begin(), in_tan.end()), b(out_tan.begin(), out_tan.end());
    hermite_coefs(s, a, b, &c.coefs);
    c.stride = 4 * w;
    c.form = rot ? Form::Poly3Normalized : Form::Poly3;
    key_pieces(s, &c);
    return finish();
  }

  const bool open = !o.loop;
  if (rot) {
    // Normalize, then flip each key onto the hemisphere of the one before it, so slerp and the
    // component-wise cubics take the short way and the output is continuous.
    for (int k = 0; k < m; ++k) {
      glm::dvec4 q = glm::normalize(s.quat(k + 1));
      if (k > 0 && mode != Mode::Euler && glm::dot(q, s.quat(k)) < 0) {
        q = -q;
        for (int i = 0; i < 4; ++i) c.keys[size_t(k) * 4 + i] = -c.keys[size_t(k) * 4 + i];
      }
      s.set_quat(k + 1, q);
    }
    if (mode == Mode::Euler) {
      if (std::string e = build_euler(s, authored, o.loop, o.ends, o, &c); !e.empty()) return e;
      return finish();
    }
    const double sign = glm::dot(s.quat(1), s.quat(m)) < 0 ? -1.0 : 1.0;
    if (open) pad_double_arc(&s);
    else pad_cyclic(&s, sign, nullptr);
  } else {
    if (open) pad_linear(&s);
    else pad_cyclic(&s, 1.0, nullptr);
  }
  if (open) s.zero_first = s.zero_last = o.ends == Ends::ZeroSlope;

  if (mode == Mode::Linear || mode == Mode::Slerp) {
    key_pieces(s, &c);
    if (rot) {
      slerp_coefs(s, &c.coefs);
      c.stride = kSlerpStride;
      c.form = Form::Slerp;
    } else {
      linear_coefs(s, &c.coefs);
      c.stride = 2 * w;
      c.form = Form::Poly1;
    }
    return finish();
  }
  if (is_hermite(mode)) {
    std::vector<double> in, out_t;
    hermite_tangents(s, mode, o, &in, &out_t);
    hermite_coefs(s, in, out_t, &c.coefs);
    c.stride = 4 * w;
    c.form = rot ? Form::Poly3Normalized : Form::Poly3;
    key_pieces(s, &c);
    return finish();
  }
  if (mode == Mode::BezierSphere) {
    std::vector<glm::dvec4> a, b;
    bezier_sphere_controls(s, o.handle, &a, &b);
    const std::span<const double> times(s.t.data() + 1, size_t(m));
    fit_rotation(
        times,
        [&](int j, double u) {
          // seed: segment j has control points Q_j, A_j, B_{j+1}, Q_{j+1}
          return spherical_bezier(s.quat(j + 1), a[j], b[j + 1], s.quat(j + 2), u);
        },
        &c);
    c.form = Form::FitNormalized;
    return finish();
  }
  return std::string("mode ") + mode_name(mode) + " is not handled";
}

double curve_start(const Curve& c) { return c.knots.empty() ? 0.0 : c.knots.front(); }
double curve_end(const Curve& c) { return c.knots.empty() ? 0.0 : c.knots.back(); }
double curve_period(const Curve& c) { return c.loop ? curve_end(c) - curve_start(c) : 0.0; }

std::vector<double> key_times(const Curve& c) {
  std::vector<double> out;
  for (size_t k = 0; k < c.key_at.size(); ++k)
    if (c.key_at[k] >= 0) out.push_back(c.knots[k]);
  return out;
}

bool exact_gltf_mode(const Curve& c, Mode* out) {
  switch (c.form) {
    case Form::Step: *out = Mode::Step; return true;
    case Form::Poly1: case Form::Slerp: *out = Mode::Linear; return true;
    case Form::Poly3: case Form::Poly3Normalized: *out = Mode::CubicSpline; return true;
    case Form::FitNormalized: return false;
  }
  return false;
}

bool knot_tangents(const Curve& c, double t, std::span<float> in, std::span<float> out) {
  const size_t w = size_t(c.width);
  if ((c.form != Form::Poly3 && c.form != Form::Poly3Normalized) || in.size() != w || out.size() != w) return false;
  auto it = std::lower_bound(c.knots.begin(), c.knots.end(), t);
  if (it == c.knots.end() || *it != t) return false;
  const size_t i = size_t(it - c.knots.begin()), pieces = c.knots.size() - 1;
  // Power basis in s = (t - knot_p) * inv_span: d/dt at s = 0 is c1 * inv, at s = 1 (c1 + 2 c2 + 3 c3) * inv.
  std::fill(in.begin(), in.end(), 0.f);
  std::fill(out.begin(), out.end(), 0.f);
  if (i > 0) {
    const double* a = c.coefs.data() + (i - 1) * size_t(c.stride);
    for (size_t k = 0; k < w; ++k) in[k] = float((a[w + k] + 2 * a[2 * w + k] + 3 * a[3 * w + k]) * c.inv_span[i - 1]);
  }
  if (i < pieces) {
    const double* a = c.coefs.data() + i * size_t(c.stride);
    for (size_t k = 0; k < w; ++k) out[k] = float(a[w + k] * c.inv_span[i]);
  }
  if (i == 0) std::copy(out.begin(), out.end(), in.begin());
  if (i == pieces) std::copy(in.begin(), in.end(), out.begin());
  return true;
}

}  // namespace interp
