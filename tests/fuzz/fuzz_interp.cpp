// interp's curves, in-process and cheap (no file, no CLI): keys, mode and options chosen by the
// input, the curve built and sampled over and around its keys. Beyond what the sanitizers catch,
// it checks what interp/curve.h promises:
//  - one batch, two batches split in the middle (on a curve built afresh) and the same times one
//    by one in the reverse order (sample_at) give the same bits, values and derivatives ("the
//    same bits whatever was sampled earlier and in whatever batches");
//  - a time exactly on a key gives that key's value bit for bit (a rotation: or its negation).
//
// Input: 8 bytes of choices, then the keys (see read_keys).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iterator>
#include <vector>

#include "driver.h"
#include "interp/curve.h"

namespace {

struct Reader {
  const uint8_t* p;
  size_t left;
  uint8_t byte() { return left ? (--left, *p++) : 0; }
  float raw() {
    float f = 0;
    if (left >= 4) {
      std::memcpy(&f, p, 4);
      p += 4;
      left -= 4;
    } else {
      left = 0;
    }
    return f;
  }
};

struct Case {
  interp::Keys keys;
  interp::Mode mode = interp::Mode::Linear;
  interp::Options options;
  std::vector<float> times, values, in, out;
};

// Choices: b0 mode, b1 flags (bit 0 rotation, bits 1-3 width - 1 for vectors, bit 4 tangents,
// bit 5 raw float times, bit 6 raw float values, bit 7 loop), b2 tension, b3 continuity, b4 bias,
// b5 handle, b6 loop period (0: none, 128: the key range, less: too short), b7 ends / sample rate
// / keep_key_signs. Then per key a time (1 byte step or 4 raw) and width values (1 byte or
// 4 raw), with in and out tangents too when bit 4 is set: at most 12 keys (a few reach every kind
// of segment: ends, pads, seams).
bool read_case(Reader r, Case* c) {
  if (r.left < 8) return false;
  // Not bezier-sphere and euler: a segment of theirs is fitted on first use (50-100 us under the
  // sanitizers, ten times a whole input here); fuzz_bake and fuzz_sample reach them by their flags.
  static const interp::Mode modes[] = {interp::Mode::Step,       interp::Mode::Linear,          interp::Mode::Slerp,
                                       interp::Mode::FiniteDifference, interp::Mode::Cardinal, interp::Mode::CatmullRom,
                                       interp::Mode::KochanekBartels,  interp::Mode::CubicSpline};
  const uint8_t b0 = r.byte(), b1 = r.byte(), b2 = r.byte(), b3 = r.byte(), b4 = r.byte(), b5 = r.byte(), b6 = r.byte(),
                b7 = r.byte();
  c->mode = modes[b0 % std::size(modes)];
  const bool rotation = b1 & 1, tangents = b1 & 16, raw_times = b1 & 32, raw_values = b1 & 64;
  const int width = rotation ? 4 : 1 + ((b1 >> 1) & 7);
  interp::Options& o = c->options;
  o.tension = std::clamp((b2 - 128) / 127.0f, -1.0f, 1.0f);
  o.continuity = std::clamp((b3 - 128) / 127.0f, -1.0f, 1.0f);
  o.bias = std::clamp((b4 - 128) / 127.0f, -1.0f, 1.0f);
  o.handle = b5 / 255.0;
  o.loop = b1 & 128;
  o.ends = b7 & 1 ? interp::Ends::ZeroSlope : interp::Ends::Extrapolate;
  o.sample_rate = b7 & 2 ? 30 : 0;
  o.keep_key_signs = b7 & 4;

  const size_t per_key = (raw_times ? 4 : 1) + size_t(width) * (raw_values ? 4 : 1) * (tangents ? 3 : 1);
  const size_t n = std::min<size_t>(12, r.left / per_key);
  float t = 0;
  auto value = [&] { return raw_values ? r.raw() : (r.byte() - 128) / 32.0f; };
  for (size_t k = 0; k < n; ++k) {
    t = raw_times ? r.raw() : t + (k == 0 ? r.byte() / 16.0f : (r.byte() + 1) / 64.0f);
    c->times.push_back(t);
    for (int i = 0; i < width; ++i) c->values.push_back(value());
    if (tangents)
      for (int i = 0; i < width; ++i) {
        c->in.push_back(value());
        c->out.push_back(value());
      }
  }
  if (o.loop && b6 && n >= 2) o.period = double(c->times.back() - c->times.front()) * (b6 / 128.0);
  c->keys.times = c->times;
  c->keys.values = c->values;
  c->keys.in_tangents = c->in;
  c->keys.out_tangents = c->out;
  c->keys.width = width;
  c->keys.kind = rotation ? interp::Kind::Rotation : interp::Kind::Vector;
  return true;
}

[[noreturn]] void fail(const char* what, double t, size_t i) {
  char line[200];
  std::snprintf(line, sizeof line, "fuzz_interp: %s at t = %.17g (component %zu)", what, t, i);
  fuzz::report(line);
  std::abort();
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Case c;
  if (!read_case({data, size}, &c)) return 0;
  interp::Curve curve;
  if (!interp::build_curve(c.keys, c.mode, c.options, &curve).empty()) return 0;  // refused: fine
  const int w = curve.width;
  if (w != c.keys.width) fail("a curve of another width than its keys", 0, 0);

  // Times before, over and after the keys, and every key time, sorted.
  const double a = interp::curve_start(curve), b = interp::curve_end(curve);
  const double pad = std::isfinite(b - a) ? 0.5 * (b - a) + 0.1 : 1.0;
  std::vector<double> times;
  for (int i = 0; i <= 8; ++i) times.push_back(a - pad + (b - a + 2 * pad) * i / 8.0);
  for (float k : c.times) times.push_back(k);
  std::sort(times.begin(), times.end());
  if (!std::all_of(times.begin(), times.end(), [](double t) { return std::isfinite(t); })) return 0;

  const size_t n = times.size() * size_t(w);
  std::vector<float> values(n), slopes(n);
  interp::SampleJob job{&curve, times, values, slopes};
  if (!job.run()) fail("a batch refused", times[0], 0);

  // Two batches split in the middle, on the curve built afresh (an empty cache).
  interp::Curve split;
  if (!interp::build_curve(c.keys, c.mode, c.options, &split).empty()) fail("a second build refused", 0, 0);
  std::vector<float> v2(n), d2(n);
  const size_t half = times.size() / 2;
  interp::SampleJob first{&split, std::span(times).first(half), std::span(v2).first(half * w), std::span(d2).first(half * w)};
  interp::SampleJob second{&split, std::span(times).subspan(half), std::span(v2).subspan(half * w),
                           std::span(d2).subspan(half * w)};
  if (!first.run() || !second.run()) fail("a split batch refused", times[half], 0);
  for (size_t i = 0; i < n; ++i)
    if (!same_bits(values[i], v2[i]) || !same_bits(slopes[i], d2[i])) fail("two batches differ from one", times[i / w], i % w);

  // One time at a time, from the last to the first (on the split curve: what the batches prepared).
  std::vector<float> v(w), d(w);
  for (size_t s = times.size(); s-- > 0;) {
    if (!interp::sample_at(split, times[s], v, d)) fail("sample_at refused", times[s], 0);
    for (int i = 0; i < w; ++i)
      if (!same_bits(v[i], values[s * w + i]) || !same_bits(d[i], slopes[s * w + i]))
        fail("sample_at differs from the batch", times[s], size_t(i));
  }

  // On a key: the key (rotations may come out negated, as a whole).
  for (size_t k = 0; k < c.times.size(); ++k) {
    if (!interp::sample_at(split, c.times[k], v)) fail("sample_at refused", c.times[k], 0);
    const float* key = c.values.data() + k * w;
    bool same = true, negated = c.keys.kind == interp::Kind::Rotation;
    for (int i = 0; i < w; ++i) {
      same = same && same_bits(v[i], key[i]);
      negated = negated && same_bits(v[i], -key[i]);
    }
    if (!same && !negated) fail("a key time that does not give its key", c.times[k], k);
  }
  return 0;
}
