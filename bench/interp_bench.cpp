// Samples per second for every interpolation mode on a 100k-key vec3 track and a 100k-key
// quaternion track, sampled at 4 frames per key (the bake's access pattern: one sorted batch).
#include <cmath>
#include <cstdint>
#include <vector>

#include <benchmark/benchmark.h>

#include "interp/curve.h"

namespace {

constexpr int kKeys = 100000;
constexpr int kFramesPerKey = 4;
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

const std::vector<double>& frame_times() {
  static const std::vector<double> t = [] {
    std::vector<double> r;
    for (int i = 0; i < (kKeys - 1) * kFramesPerKey; ++i) r.push_back(i * (kKeyStep / kFramesPerKey));
    return r;
  }();
  return t;
}

interp::Options options_for(interp::Mode m) {
  interp::Options o;
  if (m == interp::Mode::Cardinal) o.tension = 0.3f;
  if (m == interp::Mode::KochanekBartels) {
    o.tension = 0.2f;
    o.continuity = 0.3f;
    o.bias = -0.1f;
  }
  if (m == interp::Mode::Euler) o.euler_curve = interp::Mode::CatmullRom;
  return o;
}

void run(benchmark::State& state, const Track& t, interp::Mode mode, bool derivatives) {
  interp::Curve c;
  const interp::Keys keys{t.times, t.values, t.in, t.out, t.width, t.kind};
  const std::string e = interp::build_curve(keys, mode, options_for(mode), &c);
  if (!e.empty()) {
    state.SkipWithError(e.c_str());
    return;
  }
  const std::vector<double>& times = frame_times();
  std::vector<float> values(times.size() * t.width), deriv(derivatives ? values.size() : 0);
  interp::SampleJob job{&c, times, values, deriv};
  for (auto _ : state) {
    job.run();
    benchmark::DoNotOptimize(values.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(times.size()));
  state.counters["pieces"] = double(c.knots.size() - 1);
}

void build(benchmark::State& state, const Track& t, interp::Mode mode) {
  const interp::Keys keys{t.times, t.values, t.in, t.out, t.width, t.kind};
  for (auto _ : state) {
    interp::Curve c;
    interp::build_curve(keys, mode, options_for(mode), &c);
    benchmark::DoNotOptimize(c.coefs.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kKeys);  // keys per second
}

const int registered = [] {
  using interp::Mode;
  for (Mode m : interp::all_modes()) {
    const std::string name = interp::mode_name(m);
    if (!interp::mode_is_rotation_only(m))
      benchmark::RegisterBenchmark(("sample/vec3/" + name).c_str(),
                                   [m](benchmark::State& s) { run(s, vec3_track(), m, false); })->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("sample/quat/" + name).c_str(),
                                 [m](benchmark::State& s) { run(s, quat_track(), m, false); })->Unit(benchmark::kMillisecond);
  }
  for (Mode m : {Mode::Linear, Mode::CatmullRom}) {
    const std::string name = interp::mode_name(m);
    benchmark::RegisterBenchmark(("sample+derivative/vec3/" + name).c_str(),
                                 [m](benchmark::State& s) { run(s, vec3_track(), m, true); })->Unit(benchmark::kMillisecond);
  }
  for (Mode m : {Mode::Linear, Mode::CatmullRom, Mode::BezierSphere, Mode::Euler}) {
    const std::string name = interp::mode_name(m);
    benchmark::RegisterBenchmark(("sample+derivative/quat/" + name).c_str(),
                                 [m](benchmark::State& s) { run(s, quat_track(), m, true); })->Unit(benchmark::kMillisecond);
  }
  for (Mode m : {Mode::Slerp, Mode::CatmullRom, Mode::BezierSphere, Mode::Euler}) {
    const std::string name = interp::mode_name(m);
    benchmark::RegisterBenchmark(("sample/gentle-quat/" + name).c_str(),
                                 [m](benchmark::State& s) { run(s, gentle_quat_track(), m, false); })->Unit(benchmark::kMillisecond);
  }
  for (Mode m : {Mode::BezierSphere, Mode::Euler})
    benchmark::RegisterBenchmark(("build/gentle-quat/" + std::string(interp::mode_name(m))).c_str(),
                                 [m](benchmark::State& s) { build(s, gentle_quat_track(), m); })->Unit(benchmark::kMillisecond);
  for (Mode m : {Mode::CatmullRom, Mode::Linear, Mode::BezierSphere, Mode::Euler})
    benchmark::RegisterBenchmark(("build/quat/" + std::string(interp::mode_name(m))).c_str(),
                                 [m](benchmark::State& s) { build(s, quat_track(), m); })->Unit(benchmark::kMillisecond);
  return 0;
}();

}  // namespace
