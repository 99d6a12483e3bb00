// Costs of every interpolation mode on 100k-key tracks (a vec3 track, a fast quaternion track of
// ~20 degrees per key and a gentle one of ~5 degrees per key):
//   build/...       build_curve alone, keys per second
//   sample/...      a prepared curve (every segment already used once) sampled at 4 frames per
//                   key in one sorted batch, samples per second: a curve played over and over
//   first-pass/...  build_curve and one such batch, time per sample (per_sample, 95n = 95 ns): a
//                   curve sampled densely once
//   bake/...        build_curve and one batch at 1 frame per 4 keys (the benchmark GLB's pattern:
//                   120 keys per second baked at 30 fps), time per sample; "rate" variants tell the
//                   curve its sample rate (Options::sample_rate)
//   gltf-keys/...   for step, linear and cubicspline, the same batch evaluated straight from the
//                   keys by a loop written here from glTF 2.0 Appendix C (what the bake's faithful
//                   path does), time per sample, to compare with bake/...
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include <benchmark/benchmark.h>

#include "interp/curve.h"

namespace {

using interp::Mode;

constexpr int kKeys = 100000;
constexpr int kFramesPerKey = 4;
constexpr int kKeysPerFrame = 4;
constexpr double kKeyStep = 1.0 / 30;

struct Lcg {
  uint64_t s = 12345;
  double next() {  // [-1, 1)
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    return double(s >> 11) / double(1ull << 52) - 1;
  }
};

struct Track {
  std::vector<float> times, values, in, out;
  int width;
  interp::Kind kind;
  interp::Keys keys() const { return {times, values, in, out, width, kind}; }
};

const Track& vec3_track() {
  static const Track t = [] {
    Track r{{}, {}, {}, {}, 3, interp::Kind::Vector};
    Lcg g;
    double p[3] = {0, 0, 0};
    for (int k = 0; k < kKeys; ++k) {
      r.times.push_back(float(k * kKeyStep));
      for (double& x : p) {
        x += 0.1 * g.next();
        r.values.push_back(float(x));
        r.in.push_back(float(g.next()));
        r.out.push_back(float(g.next()));
      }
    }
    return r;
  }();
  return t;
}

// step: per-component random walk before normalizing; 0.15 turns about 20 degrees per key (a fast
// spin), 0.04 about 5 degrees (ordinary motion at 30 keys per second).
Track make_quat_track(double step) {
  Track r{{}, {}, {}, {}, 4, interp::Kind::Rotation};
  Lcg g;
  double q[4] = {0, 0, 0, 1};
  for (int k = 0; k < kKeys; ++k) {
    r.times.push_back(float(k * kKeyStep));
    double len = 0;
    for (double& x : q) {
      x += step * g.next();
      len += x * x;
    }
    len = std::sqrt(len);
    for (double& x : q) {
      x /= len;
      r.values.push_back(float(x));
      r.in.push_back(float(0.2 * g.next()));
      r.out.push_back(float(0.2 * g.next()));
    }
  }
  return r;
}

const Track& quat_track() {
  static const Track t = make_quat_track(0.15);
  return t;
}

const Track& gentle_quat_track() {
  static const Track t = make_quat_track(0.04);
  return t;
}

std::vector<double> grid(double step) {
  std::vector<double> r;
  for (int i = 0; i * step <= (kKeys - 1) * kKeyStep; ++i) r.push_back(i * step);
  return r;
}

const std::vector<double>& frame_times() {  // 4 frames per key
  static const std::vector<double> t = grid(kKeyStep / kFramesPerKey);
  return t;
}

const std::vector<double>& bake_times() {  // 1 frame per 4 keys
  static const std::vector<double> t = grid(kKeyStep * kKeysPerFrame);
  return t;
}

interp::Options options_for(Mode m) {
  interp::Options o;
  if (m == Mode::Cardinal) o.tension = 0.3f;
  if (m == Mode::KochanekBartels) {
    o.tension = 0.2f;
    o.continuity = 0.3f;
    o.bias = -0.1f;
  }
  if (m == Mode::Euler) o.euler_curve = Mode::CatmullRom;
  return o;
}

bool build_or_skip(benchmark::State& state, const Track& t, Mode mode, const interp::Options& o, interp::Curve* c) {
  const std::string e = interp::build_curve(t.keys(), mode, o, c);
  if (!e.empty()) state.SkipWithError(e.c_str());
  return e.empty();
}

// Fitted pieces per segment and the share of segments evaluated exactly per sample, for
// bezier-sphere and euler (read from the curve's cache; see src/interp/build.h).
void count_pieces(benchmark::State& state, const interp::Curve& c) {
  if (c.form != interp::Form::Bezier && c.form != interp::Form::Euler) return;
  double pieces = 0, exact = 0, used = 0;
  for (int64_t at : c.cache_at)
    if (at >= 0) {
      const double p = c.cache[size_t(at) + 1];
      used += 1;
      pieces += p;
      exact += p == 0;
    }
  if (used > 0) {
    state.counters["pieces/seg"] = pieces / used;
    state.counters["exact"] = exact / used;
  }
}

void sample(benchmark::State& state, const Track& t, Mode mode, bool derivatives) {
  interp::Curve c;
  if (!build_or_skip(state, t, mode, options_for(mode), &c)) return;
  const std::vector<double>& times = frame_times();
  std::vector<float> values(times.size() * t.width), deriv(derivatives ? values.size() : 0);
  interp::SampleJob job{&c, times, values, deriv};
  job.run();  // prepares every segment
  for (auto _ : state) {
    job.run();
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(times.size()));
  count_pieces(state, c);
}

// Seconds per sample, printed with SI prefixes (122n = 122 ns).
void per_sample(benchmark::State& state, size_t samples) {
  state.counters["per_sample"] =
      benchmark::Counter(double(samples), benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// build_curve and one batch, reported per sample.
void once(benchmark::State& state, const Track& t, Mode mode, const std::vector<double>& times, double rate) {
  interp::Options o = options_for(mode);
  o.sample_rate = rate;
  std::vector<float> values(times.size() * t.width);
  interp::Curve c;
  for (auto _ : state) {
    c = interp::Curve{};
    if (!build_or_skip(state, t, mode, o, &c)) return;
    interp::SampleJob job{&c, times, values, {}};
    job.run();
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  per_sample(state, times.size());
  count_pieces(state, c);
}

void build(benchmark::State& state, const Track& t, Mode mode) {
  for (auto _ : state) {
    interp::Curve c;
    interp::build_curve(t.keys(), mode, options_for(mode), &c);
    benchmark::DoNotOptimize(c.keys.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kKeys);  // keys per second
}

// ---- The reference: glTF 2.0 Appendix C straight from the keys, a cursor over them ----

// glTF Appendix C slerp: shortest path (negate b when the dot is negative), acos and two sines.
void ref_slerp(const float* a, const float* b, double s, float* out) {
  double d = double(a[0]) * b[0] + double(a[1]) * b[1] + double(a[2]) * b[2] + double(a[3]) * b[3];
  const double sign = d < 0 ? -1 : 1;
  d = std::fabs(d);
  double wa = 1 - s, wb = s;
  if (d < 1 - 1e-9) {
    const double omega = std::acos(d), so = std::sin(omega);
    wa = std::sin((1 - s) * omega) / so;
    wb = std::sin(s * omega) / so;
  }
  double q[4], len = 0;
  for (int k = 0; k < 4; ++k) {
    q[k] = wa * a[k] + sign * wb * b[k];
    len += q[k] * q[k];
  }
  len = 1 / std::sqrt(len);
  for (int k = 0; k < 4; ++k) out[k] = float(q[k] * len);
}

[[gnu::noinline]] void gltf_keys(const Track& t, Mode interpolation, const std::vector<double>& times, std::vector<float>* values) {
  const size_t n = t.times.size(), w = size_t(t.width);
  const float* v = t.values.data();
  const bool rotation = t.kind == interp::Kind::Rotation;
  size_t k = 0;
  for (size_t i = 0; i < times.size(); ++i) {
    const double x = times[i];
    float* out = values->data() + i * w;
    if (x <= t.times[0] || x >= t.times[n - 1]) {
      std::memcpy(out, x <= t.times[0] ? v : v + (n - 1) * w, sizeof(float) * w);
      continue;
    }
    while (t.times[k + 1] <= x) ++k;
    const double t0 = t.times[k], h = double(t.times[k + 1]) - t0, s = (x - t0) / h;
    const float* a = v + k * w;
    const float* b = a + w;
    if (x == t0 || interpolation == Mode::Step) {
      std::memcpy(out, a, sizeof(float) * w);
    } else if (interpolation == Mode::Linear) {
      if (rotation) ref_slerp(a, b, s, out);
      else
        for (size_t c = 0; c < w; ++c) out[c] = float(a[c] + s * (double(b[c]) - a[c]));
    } else {
      // (2s^3-3s^2+1) v_k + (s^3-2s^2+s) h b_k + (-2s^3+3s^2) v_k+1 + (s^3-s^2) h a_k+1
      const double s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = (s3 - 2 * s2 + s) * h, h01 = -2 * s3 + 3 * s2, h11 = (s3 - s2) * h;
      const float* bk = t.out.data() + k * w;
      const float* ak1 = t.in.data() + (k + 1) * w;
      double r[4], len = 0;
      for (size_t c = 0; c < w; ++c) {
        const double y = h00 * a[c] + h10 * bk[c] + h01 * b[c] + h11 * ak1[c];
        if (rotation) r[c] = y, len += y * y;
        else out[c] = float(y);
      }
      if (rotation)
        for (size_t c = 0; c < 4; ++c) out[c] = float(r[c] / std::sqrt(len));
    }
  }
}

void reference(benchmark::State& state, const Track& t, Mode interpolation) {
  const std::vector<double>& times = bake_times();
  std::vector<float> values(times.size() * t.width);
  for (auto _ : state) {
    gltf_keys(t, interpolation, times, &values);
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  per_sample(state, times.size());
}

void ms(benchmark::internal::Benchmark* b) { b->Unit(benchmark::kMillisecond); }

const int registered = [] {
  struct Named {
    const char* name;
    const Track& (*track)();
  };
  const Named tracks[] = {{"vec3", vec3_track}, {"quat", quat_track}, {"gentle-quat", gentle_quat_track}};
  for (const Named& tr : tracks) {
    const bool rot = tr.track == quat_track || tr.track == gentle_quat_track;
    for (Mode m : interp::all_modes()) {
      if (!rot && interp::mode_is_rotation_only(m)) continue;
      const std::string name = std::string("/") + tr.name + "/" + interp::mode_name(m);
      auto track = tr.track;
      ms(benchmark::RegisterBenchmark(("build" + name).c_str(), [=](benchmark::State& s) { build(s, track(), m); }));
      ms(benchmark::RegisterBenchmark(("sample" + name).c_str(), [=](benchmark::State& s) { sample(s, track(), m, false); }));
      ms(benchmark::RegisterBenchmark(("first-pass" + name).c_str(),
                                      [=](benchmark::State& s) { once(s, track(), m, frame_times(), 0); }));
      ms(benchmark::RegisterBenchmark(("bake" + name).c_str(), [=](benchmark::State& s) { once(s, track(), m, bake_times(), 0); }));
      if (m == Mode::BezierSphere || m == Mode::Euler)
        ms(benchmark::RegisterBenchmark(("bake" + name + "/rate").c_str(), [=](benchmark::State& s) {
          once(s, track(), m, bake_times(), 1 / (kKeyStep * kKeysPerFrame));
        }));
      if (m == Mode::Step || m == Mode::Linear || m == Mode::CubicSpline)
        ms(benchmark::RegisterBenchmark(("gltf-keys" + name).c_str(), [=](benchmark::State& s) { reference(s, track(), m); }));
    }
    for (Mode m : {Mode::Linear, Mode::CatmullRom, Mode::BezierSphere, Mode::Euler}) {
      if (!rot && interp::mode_is_rotation_only(m)) continue;
      auto track = tr.track;
      ms(benchmark::RegisterBenchmark((std::string("sample+derivative/") + tr.name + "/" + interp::mode_name(m)).c_str(),
                                      [=](benchmark::State& s) { sample(s, track(), m, true); }));
    }
  }
  return 0;
}();

}  // namespace
