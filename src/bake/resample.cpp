#include "bake/resample.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace bake {

namespace {

constexpr double kDegrees = 57.295779513082320876798154814105;

double dot4(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]; }

void normalize(double* q, int w) {
  double len = 0;
  for (int k = 0; k < w; ++k) len += q[k] * q[k];
  len = std::sqrt(len);
  if (len > 1e-12) {
    for (int k = 0; k < w; ++k) q[k] /= len;
  } else if (w == 4) {
    // Authored keys q then -q pass the component curve through 0: hold the identity, as interp does.
    q[0] = q[1] = q[2] = 0;
    q[3] = 1;
  }
}

// glTF Appendix C slerp: shortest path (negate b when the dot is negative).
void slerp(const float* a, const float* b, double s, double* out) {
  double qa[4] = {a[0], a[1], a[2], a[3]}, qb[4] = {b[0], b[1], b[2], b[3]};
  double d = dot4(qa, qb);
  double sign = d < 0 ? -1 : 1;
  d = std::fabs(d);
  double wa, wb;
  if (d > 1 - 1e-9) {
    wa = 1 - s;
    wb = s;
  } else {
    double omega = std::acos(d), so = std::sin(omega);
    wa = std::sin((1 - s) * omega) / so;
    wb = std::sin(s * omega) / so;
  }
  for (int k = 0; k < 4; ++k) out[k] = wa * qa[k] + sign * wb * qb[k];
  normalize(out, 4);
}

// Angle between two rotations: 4 asin(|a - b| / 2) with b on a's hemisphere (precise near 0,
// unlike 2 acos(|a . b|)).
double angle_degrees(const double* a, const float* b) {
  double qa[4] = {a[0], a[1], a[2], a[3]}, qb[4] = {b[0], b[1], b[2], b[3]};
  normalize(qa, 4);
  normalize(qb, 4);
  double sign = dot4(qa, qb) < 0 ? -1 : 1, d2 = 0;
  for (int k = 0; k < 4; ++k) d2 += (qa[k] - sign * qb[k]) * (qa[k] - sign * qb[k]);
  return 4 * std::asin(std::min(1.0, std::sqrt(d2) / 2)) * kDegrees;
}

}  // namespace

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
  for (size_t i = 0; i < n; ++i) before[i] = i == 0 ? times[0] : std::nextafter(times[i], -INFINITY);
  std::vector<float> scratch(n * w);
  interp::SampleJob at{curve, times, v, d_out};
  interp::SampleJob left{curve, before, scratch, d_in};
  if (!at.run() || !left.run()) return false;
  if (!rotation || raw_rotation_tangents)
    for (size_t i = 0; i < n; ++i)
      interp::knot_tangents(*curve, times[i], std::span(&d_in[i * w], w), std::span(&d_out[i * w], w));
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

bool KeysJob::validate() const {
  const size_t n = keys.times.size(), w = size_t(keys.width);
  if (n == 0 || w == 0 || keys.values.size() != n * w) return false;
  if (interpolation == Interpolation::CubicSpline && (keys.in_tangents.size() != n * w || keys.out_tangents.size() != n * w))
    return false;
  if (keys.kind == interp::Kind::Rotation && w != 4) return false;
  for (size_t i = 1; i < times.size(); ++i)
    if (!(times[i] >= times[i - 1])) return false;
  return values.size() == times.size() * w;
}

bool KeysJob::run() const {
  if (!validate()) return false;
  const size_t n = keys.times.size(), w = size_t(keys.width);
  const bool rotation = keys.kind == interp::Kind::Rotation;
  const float* v = keys.values.data();
  size_t k = 0;  // cursor: keys.times[k] <= t < keys.times[k + 1]
  double tmp[4];
  for (size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    float* out = values.data() + i * w;
    if (t <= keys.times[0] || n == 1) {
      std::memcpy(out, v, sizeof(float) * w);
      continue;
    }
    if (t >= keys.times[n - 1]) {
      std::memcpy(out, v + (n - 1) * w, sizeof(float) * w);
      continue;
    }
    while (k + 1 < n && keys.times[k + 1] <= t) ++k;
    const double t0 = keys.times[k], t1 = keys.times[k + 1];
    if (t == t0 || interpolation == Interpolation::Step) {
      std::memcpy(out, v + k * w, sizeof(float) * w);
      continue;
    }
    const double h = t1 - t0, s = (t - t0) / h;
    const float* a = v + k * w;
    const float* b = v + (k + 1) * w;
    if (interpolation == Interpolation::Linear) {
      if (rotation) {
        slerp(a, b, s, tmp);
        for (size_t c = 0; c < 4; ++c) out[c] = float(tmp[c]);
      } else {
        for (size_t c = 0; c < w; ++c) out[c] = float(double(a[c]) + s * (double(b[c]) - double(a[c])));
      }
      continue;
    }
    // glTF Appendix C: (2s^3-3s^2+1) v_k + (s^3-2s^2+s) h b_k + (-2s^3+3s^2) v_k+1 + (s^3-s^2) h a_k+1
    const double s2 = s * s, s3 = s2 * s;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = (s3 - 2 * s2 + s) * h, h01 = -2 * s3 + 3 * s2, h11 = (s3 - s2) * h;
    const float* bk = keys.out_tangents.data() + k * w;
    const float* ak1 = keys.in_tangents.data() + (k + 1) * w;
    if (rotation) {
      for (size_t c = 0; c < 4; ++c) tmp[c] = h00 * a[c] + h10 * bk[c] + h01 * b[c] + h11 * ak1[c];
      normalize(tmp, 4);
      for (size_t c = 0; c < 4; ++c) out[c] = float(tmp[c]);
    } else {
      for (size_t c = 0; c < w; ++c) out[c] = float(h00 * a[c] + h10 * bk[c] + h01 * b[c] + h11 * ak1[c]);
    }
  }
  return true;
}

bool exact_at_keys(const interp::Curve& curve, Interpolation output) {
  interp::Mode m;
  if (!interp::exact_gltf_mode(curve, &m)) return false;
  return output == (m == interp::Mode::Step ? Interpolation::Step : m == interp::Mode::Linear ? Interpolation::Linear : Interpolation::CubicSpline);
}

bool DeviationJob::validate() const {
  if (!curve || !result || probes < 1 || times.empty()) return false;
  size_t per = size_t(curve->width) * (output == Interpolation::CubicSpline ? 3 : 1);
  return values.size() == times.size() * per;
}

bool DeviationJob::run() const {
  if (!validate()) return false;
  const size_t n = times.size(), w = size_t(curve->width);
  const bool rotation = curve->kind == interp::Kind::Rotation;
  *result = 0;
  if (n < 2) return true;
  std::vector<double> probe_times;
  probe_times.reserve((n - 1) * size_t(probes));
  for (size_t k = 0; k + 1 < n; ++k)
    for (int j = 1; j <= probes; ++j) probe_times.push_back(times[k] + (times[k + 1] - times[k]) * j / (probes + 1));
  std::vector<float> expected(probe_times.size() * w);
  interp::SampleJob job{curve, probe_times, expected, {}};
  if (!job.run()) return false;

  std::vector<double> played(w);
  std::vector<float> played_f(w);
  double worst = 0;
  size_t p = 0;
  for (size_t k = 0; k + 1 < n; ++k) {
    const double h = times[k + 1] - times[k];
    for (int j = 1; j <= probes; ++j, ++p) {
      const double s = double(j) / (probes + 1);
      if (output == Interpolation::Step) {
        for (size_t c = 0; c < w; ++c) played[c] = values[k * w + c];
      } else if (output == Interpolation::Linear) {
        if (rotation) {
          slerp(&values[k * w], &values[(k + 1) * w], s, played.data());
        } else {
          for (size_t c = 0; c < w; ++c) played[c] = (1 - s) * values[k * w + c] + s * values[(k + 1) * w + c];
        }
      } else {
        // glTF Appendix C Hermite: (2s^3-3s^2+1) v_k + (s^3-2s^2+s) h b_k + (-2s^3+3s^2) v_k+1 + (s^3-s^2) h a_k+1
        const double s2 = s * s, s3 = s2 * s;
        const float* vk = &values[(3 * k + 1) * w];
        const float* bk = &values[(3 * k + 2) * w];
        const float* ak1 = &values[(3 * (k + 1) + 0) * w];
        const float* vk1 = &values[(3 * (k + 1) + 1) * w];
        for (size_t c = 0; c < w; ++c)
          played[c] = (2 * s3 - 3 * s2 + 1) * vk[c] + (s3 - 2 * s2 + s) * h * bk[c] + (-2 * s3 + 3 * s2) * vk1[c] +
                      (s3 - s2) * h * ak1[c];
        if (rotation) normalize(played.data(), 4);
      }
      const float* e = &expected[p * w];
      double dev = 0;
      if (rotation) {
        dev = angle_degrees(played.data(), e);
      } else if (weights) {
        for (size_t c = 0; c < w; ++c) dev = std::max(dev, std::fabs(played[c] - e[c]));
      } else {
        for (size_t c = 0; c < w; ++c) dev += (played[c] - e[c]) * (played[c] - e[c]);
        dev = std::sqrt(dev);
      }
      worst = std::max(worst, dev);
    }
  }
  *result = worst;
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
