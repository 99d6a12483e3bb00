#include "bake/resample.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>

#include "anim/curves.h"
#include "io/meshopt.h"
#include "math/quat.h"

namespace bake {


size_t ResampleJob::expected_size() const {
  if (!curve) return 0;
  return times.size() * size_t(curve->width) * (output == Interpolation::CubicSpline ? 3 : 1);
}

bool ResampleJob::validate() const {
  if (!curve || curve->width < 1 || times.empty()) return false;
  if (output == Interpolation::CubicSpline && times.size() < 2) return false;
  for (size_t i = 1; i < times.size(); ++i)
    if (!(times[i] >= times[i - 1])) return false;
  return values.size() == expected_size();
}

bool ResampleJob::run() const {
  if (!validate()) return false;
  const size_t n = times.size(), w = size_t(curve->width);
  const bool rotation = curve->kind == interp::Kind::Rotation;

  if (output != Interpolation::CubicSpline) {
    interp::SampleJob job{curve, times, values, {}};
    if (!job.run()) return false;
    if (close_loop && n > 1) std::memcpy(values.data() + (n - 1) * w, values.data(), sizeof(float) * w);
    return true;
  }

  // CUBICSPLINE: value and outgoing derivative at each key; incoming derivative just before it,
  // so corners of the curve (linear keys, Kochanek-Bartels with continuity) stay corners.
  std::vector<float> v(n * w), d_out(n * w), d_in(n * w);
  std::vector<double> before(n);
  // Just before each time, kept ascending where times repeat (frames held by a loop's clamp).
  for (size_t i = 0; i < n; ++i)
    before[i] = i == 0 ? times[0] : times[i] == times[i - 1] ? before[i - 1] : std::nextafter(times[i], -INFINITY);
  std::vector<float> scratch(n * w);
  interp::SampleJob at{curve, times, v, d_out};
  interp::SampleJob left{curve, before, scratch, d_in};
  if (!at.run() || !left.run()) return false;
  if (!rotation || raw_rotation_tangents)
    for (size_t i = 0; i < n; ++i)
      interp::knot_tangents(*curve, times[i], std::span(&d_in[i * w], w), std::span(&d_out[i * w], w));
  // A player holds the ends of an open curve and the frames a loop's clamp repeats: no tangent
  // may carry motion into a held stretch (or out of one), or the Hermite overshoots there.
  const double start = interp::curve_start(*curve), end = interp::curve_end(*curve);
  for (size_t i = 0; i < n; ++i) {
    const bool held_after = (i + 1 < n && times[i + 1] == times[i]) || (!curve->loop && times[i] >= end);
    const bool held_before = (i > 0 && times[i - 1] == times[i]) || (!curve->loop && times[i] <= start);
    if (held_after || (!curve->loop && times[i] < start)) std::fill_n(&d_out[i * w], w, 0.f);
    if (held_before || (!curve->loop && times[i] > end)) std::fill_n(&d_in[i * w], w, 0.f);
  }
  if (close_loop && n > 1) {
    float* last = &v[(n - 1) * w];
    // A rotation loop may close on the other hemisphere: the copied value takes its tangents' sign.
    double d = 0;
    for (size_t k = 0; k < w; ++k) d += double(last[k]) * v[k];
    if (rotation && d < 0)
      for (size_t k = 0; k < w; ++k) d_in[(n - 1) * w + k] = -d_in[(n - 1) * w + k];
    std::memcpy(last, v.data(), sizeof(float) * w);
  }
  // glTF: the first in-tangent and the last out-tangent are unused and should be zero.
  std::fill(d_in.begin(), d_in.begin() + w, 0.f);
  std::fill(d_out.end() - w, d_out.end(), 0.f);
  for (size_t i = 0; i < n; ++i) {
    std::memcpy(&values[(3 * i + 0) * w], &d_in[i * w], sizeof(float) * w);
    std::memcpy(&values[(3 * i + 1) * w], &v[i * w], sizeof(float) * w);
    std::memcpy(&values[(3 * i + 2) * w], &d_out[i * w], sizeof(float) * w);
  }
  return true;
}

bool exact_at_keys(const interp::Curve& curve, Interpolation output) {
  interp::Mode m;
  if (!interp::exact_gltf_mode(curve, &m)) return false;
  return output == (m == interp::Mode::Step ? Interpolation::Step : m == interp::Mode::Linear ? Interpolation::Linear : Interpolation::CubicSpline);
}

bool align_rotations(std::span<float> values, Interpolation output) {
  const size_t per = output == Interpolation::CubicSpline ? 12 : 4, at = output == Interpolation::CubicSpline ? 4 : 0;
  const size_t n = values.size() / per;
  auto dot = [&](size_t i, size_t j) {
    const float* a = &values[i * per + at];
    const float* b = &values[j * per + at];
    return double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3];
  };
  for (size_t k = 1; k < n; ++k)
    if (dot(k, k - 1) < 0)
      for (size_t c = 0; c < per; ++c) values[k * per + c] = -values[k * per + c];
  if (n < 2) return false;
  const float* first = &values[at];
  const float* last = &values[(n - 1) * per + at];
  bool negated = true, equal = true;
  for (int c = 0; c < 4; ++c) {
    negated = negated && first[c] == -last[c];
    equal = equal && first[c] == last[c];
  }
  return negated && !equal;
}

bool quaternion_filter_keys(std::span<float> values, Interpolation output) {
  if (output == Interpolation::CubicSpline) return false;
  std::vector<float> q(values.begin(), values.end());
  std::vector<int16_t> shorts;
  io::quaternion_filter_round_trip(q, 16, &shorts);
  for (size_t k = 4; k + 3 < q.size(); k += 4)
    if (double(q[k]) * q[k - 4] + double(q[k + 1]) * q[k - 3] + double(q[k + 2]) * q[k - 2] + double(q[k + 3]) * q[k - 1] < 0)
      return false;
  std::copy(q.begin(), q.end(), values.begin());
  return true;
}

bool player_curve(std::span<const float> times, std::span<const float> values, int width, interp::Kind kind,
                  Interpolation output, interp::Curve* out) {
  const size_t n = times.size(), w = size_t(width);
  interp::Keys keys;
  keys.times = times;
  keys.width = width;
  keys.kind = kind;
  interp::Mode mode = output == Interpolation::Step ? interp::Mode::Step : interp::Mode::Linear;
  std::vector<float> split;  // build_curve copies what it keeps
  if (output == Interpolation::CubicSpline) {
    mode = interp::Mode::CubicSpline;
    split.resize(3 * n * w);  // in-tangents, values, out-tangents, each n * w
    for (size_t k = 0; k < n; ++k)
      for (size_t part = 0; part < 3; ++part)
        std::memcpy(&split[(part * n + k) * w], &values[(3 * k + part) * w], sizeof(float) * w);
    keys.in_tangents = std::span<const float>(split.data(), n * w);
    keys.values = std::span<const float>(split.data() + n * w, n * w);
    keys.out_tangents = std::span<const float>(split.data() + 2 * n * w, n * w);
  } else {
    keys.values = values;
  }
  return interp::build_curve(keys, mode, interp::Options{}, out).empty();
}

bool DeviationJob::validate() const {
  if (!curve || !result || probes < 0 || key_times.empty()) return false;
  const size_t per = size_t(curve->width) * (output == Interpolation::CubicSpline ? 3 : 1);
  if (values.size() != key_times.size() * per) return false;
  for (size_t i = 1; i < key_times.size(); ++i)
    if (!(key_times[i] > key_times[i - 1])) return false;
  for (size_t i = 1; i < extra.size(); ++i)
    if (!(extra[i] >= extra[i - 1])) return false;
  return true;
}

namespace {

// Probe times on the written timeline, in two ascending runs: `own` from the written keys and
// `source` from the curve's or the source's times (the largest deviation does not depend on the
// order or on repeats, so the runs are measured one after the other, not merged). Two curves that
// are both linear between their keys (a LINEAR player of a lerp or slerp curve) part most at a
// key of one of them, so their keys alone give the exact figure (for rotations to slerp's
// curvature, as grid_miss): the written keys and the curve's knots. Otherwise: the written keys,
// `probes` points inside every interval and STEP's left limits; the extra times; and where the
// curve itself jumps (a step curve), the instant before each extra time, its left limit there.
void probe_times(const DeviationJob& j, bool linear_pair, bool curve_jumps, std::vector<double>* own,
                 std::vector<double>* source) {
  const size_t n = j.key_times.size();
  const double first = j.key_times.front(), last = j.key_times.back();
  if (linear_pair) {
    own->assign(j.key_times.begin(), j.key_times.end());
    source->reserve(j.curve->knots.size());
    for (double k : j.curve->knots)
      if (const double x = k - j.shift; x >= first && x <= last) source->push_back(x);
    return;
  }
  const size_t per = size_t(j.probes) + 1 + (j.output == Interpolation::Step ? 1 : 0);
  own->resize((n - 1) * per + 1);
  double* t = own->data();
  for (size_t k = 0; k + 1 < n; ++k) {
    const double a = j.key_times[k], b = j.key_times[k + 1];
    *t++ = a;
    for (int p = 1; p <= j.probes; ++p) *t++ = a + (b - a) * p / (j.probes + 1);
    if (j.output == Interpolation::Step) *t++ = std::nextafter(b, a);
  }
  *t = last;
  // Interior probes of an interval a few ulps long may round past a neighbour.
  if (!std::is_sorted(own->begin(), own->end())) std::sort(own->begin(), own->end());
  source->reserve(j.extra.size() * (curve_jumps ? 2 : 1));
  for (double e : j.extra) {
    if (curve_jumps)
      if (const double x = std::nextafter(e - j.shift, -INFINITY); x >= first && x <= last) source->push_back(x);
    if (const double x = e - j.shift; x >= first && x <= last) source->push_back(x);
  }
}

// The largest deviation so far, found on cheap monotone stand-ins (squared distance, squared
// ratio of the angle's atan2), so the figure is the same bits as measuring every probe fully.
struct Worst {
  double worst = 0, worst_sq = 0, worst_ratio2 = 0;
};

// Plays the written keys (player) and the chosen curve at the written times, and takes their
// largest difference into *w.
bool measure_run(const DeviationJob& j, const interp::Curve& player, const std::vector<double>& written, Worst* w) {
  const size_t n = written.size(), width = size_t(j.curve->width);
  if (n == 0) return true;
  // The curve's times: shifted onto the source timeline, and held at a loop's ends.
  std::vector<double> source;
  if (j.shift != 0 || j.curve->loop) {
    source.resize(n);
    for (size_t i = 0; i < n; ++i) source[i] = written[i] + j.shift;
    if (j.curve->loop) source = anim::held_times(*j.curve, source);
  }
  // Both evaluations in one buffer, not zeroed first (every float is written).
  const std::unique_ptr<float[]> buffer(new float[2 * n * width]);
  const std::span<float> played(buffer.get(), n * width), expected(buffer.get() + n * width, n * width);
  if (!interp::SampleJob{&player, written, played, {}}.run() ||
      !interp::SampleJob{j.curve, source.empty() ? written : source, expected, {}}.run())
    return false;
  for (size_t i = 0; i < n; ++i) {
    const float* p = &played[i * width];
    const float* e = &expected[i * width];
    if (j.curve->kind == interp::Kind::Rotation) {
      // The angle is 2 atan2(|d.xyz|, |d.w|) of d = conj(p) e, increasing with their ratio; a
      // probe whose squared ratio is short of the largest by far more than atan2's rounding
      // cannot be the largest (past 1e3, near 180 degrees, every probe is measured).
      const glm::dquat d = glm::conjugate(math::dquat_from_gltf(p)) * math::dquat_from_gltf(e);
      const double v2 = d.x * d.x + d.y * d.y + d.z * d.z, w2 = d.w * d.w;
      if (v2 < w->worst_ratio2 * (1 - 2e-6) * w2 && v2 < 1e6 * w2) continue;
      w->worst_ratio2 = std::max(w->worst_ratio2, v2 / w2);
      w->worst = std::max(w->worst, math::rotation_angle_degrees(math::dquat_from_gltf(p), math::dquat_from_gltf(e)));
    } else if (j.weights) {
      for (size_t c = 0; c < width; ++c) w->worst = std::max(w->worst, std::fabs(double(p[c]) - e[c]));
    } else {
      double sq = 0;
      for (size_t c = 0; c < width; ++c) sq += (double(p[c]) - e[c]) * (double(p[c]) - e[c]);
      w->worst_sq = std::max(w->worst_sq, sq);  // sqrt is monotone and correctly rounded: sqrt of the largest
    }
  }
  return true;
}

}  // namespace

bool DeviationJob::run() const {
  if (!validate()) return false;
  interp::Curve player;
  if (!player_curve(key_times, values, curve->width, curve->kind, output, &player)) return false;
  interp::Mode exact = interp::Mode::Step;
  const bool glTF_piece = interp::exact_gltf_mode(*curve, &exact);
  const bool linear_pair = glTF_piece && exact == interp::Mode::Linear && output == Interpolation::Linear;
  const bool curve_jumps = glTF_piece && exact == interp::Mode::Step;
  std::vector<double> own, source;
  probe_times(*this, linear_pair, curve_jumps, &own, &source);
  Worst w;
  if (!measure_run(*this, player, own, &w) || !measure_run(*this, player, source, &w)) return false;
  *result = curve->kind != interp::Kind::Rotation && !weights ? std::sqrt(w.worst_sq) : w.worst;
  return true;
}

void quantize_in_place(std::span<float> values, int bits, bool is_signed) {
  const float scale = float((1 << (bits - (is_signed ? 1 : 0))) - 1);  // 32767, 65535, 127, 255
  for (float& f : values) {
    float c = std::clamp(f, is_signed ? -1.f : 0.f, 1.f);
    float q = std::round(c * scale);
    f = is_signed ? std::max(q / scale, -1.f) : q / scale;  // KHR_mesh_quantization decode
  }
}

}  // namespace bake
