#include "bake/resample.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "io/meshopt.h"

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

void quantize_in_place(std::span<float> values, int bits, bool is_signed) {
  const float scale = float((1 << (bits - (is_signed ? 1 : 0))) - 1);  // 32767, 65535, 127, 255
  for (float& f : values) {
    float c = std::clamp(f, is_signed ? -1.f : 0.f, 1.f);
    float q = std::round(c * scale);
    f = is_signed ? std::max(q / scale, -1.f) : q / scale;  // KHR_mesh_quantization decode
  }
}

}  // namespace bake
