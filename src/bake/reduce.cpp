// Key reduction against a world-space bound: per channel a greedy farthest reach over its
// candidates (the tolerance comes from its node's budget and how far that node's subtree reaches),
// then the written result composed down the hierarchy and checked; budgets shrink where a node is
// still over the bound, and those channels are reduced again. The first budgets split the bound
// along each path from a root where trial reductions say it saves the most keys.
#include "bake/reduce.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "anim/curves.h"
#include "io/meshopt.h"
#include "math/quat.h"

namespace bake {

namespace {

constexpr int kInterior = 3;     // probes inside each candidate interval of a smooth curve
constexpr int kMaxPasses = 12;   // reduce-and-verify rounds before falling back to every candidate
constexpr size_t kChunk = 512;   // probe times composed at once in the world check
constexpr int kPeaks = 3;          // a node's local maxima refined between probes
constexpr double kPeakShare = 0.9; // of them, those within this share of the node's largest
constexpr int kRounds = 4;         // bisection rounds on each (the bracket shrinks 16 times)
constexpr int kLadder = 3;         // budgets D, D / 4, D / 16 (and a floor) tried per node for the first split
// The reduction aims at this share of the bound: what it measures between probes may still sit a
// little under a player's peak.
constexpr double kMargin = 0.99;
constexpr double kLittle = 0.98;   // a pass that saves under 2 % of the keys ends the growth

enum class Metric { Distance, Angle, Largest };  // vectors, rotations (radians), weights

Metric metric_of(const anim::Track& t) {
  return t.path == anim::Path::Rotation ? Metric::Angle : t.path == anim::Path::Weights ? Metric::Largest : Metric::Distance;
}

double difference(Metric m, const float* a, const float* b, int w) {
  if (m == Metric::Angle) return math::rotation_angle(math::dquat_from_gltf(a), math::dquat_from_gltf(b));
  double d = 0;
  for (int c = 0; c < w; ++c) {
    const double e = double(a[c]) - b[c];
    d = m == Metric::Largest ? std::max(d, std::fabs(e)) : d + e * e;
  }
  return m == Metric::Largest ? d : std::sqrt(d);
}

// difference(m, a, b) <= tol without the square root or the arc tangent per probe: squared
// distances against tol^2, and for rotations tan(angle / 2) = |vector part| / |w| of conj(a) b
// (math::rotation_angle's atan2 form, so the test is exactly as fine near 0) against tan(tol / 2).
double limit_of(Metric m, double tol) {
  if (m == Metric::Distance) return tol * tol;
  if (m == Metric::Angle) return tol >= 3.14159265358979 ? INFINITY : std::tan(tol / 2);
  return tol;
}

bool within(Metric m, const float* a, const float* b, int w, double limit) {
  if (m == Metric::Angle) {
    const glm::dquat d = glm::conjugate(math::dquat_from_gltf(a)) * math::dquat_from_gltf(b);
    return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) <= limit * std::fabs(d.w);
  }
  double d = 0;
  for (int c = 0; c < w; ++c) {
    const double e = double(a[c]) - b[c];
    d = m == Metric::Largest ? std::max(d, std::fabs(e)) : d + e * e;
  }
  return d <= limit;
}

// Where the written curve can part from the chosen one between two candidates: everywhere inside
// when either is smooth (a Hermite segment of CUBICSPLINE output bows between its keys even over
// a piecewise-linear source), just before the next candidate for a STEP curve (it jumps there),
// nowhere for a piecewise-linear curve written LINEAR (two piecewise-linear curves are furthest
// apart at a key of one of them).
struct Probing {
  int inner = 0;        // evenly spaced probes inside each candidate interval
  bool before = false;  // and the instant before the next candidate
};

Probing probing(const ReduceChannel& c) {
  interp::Mode m;
  const bool exact = interp::exact_gltf_mode(*c.curve, &m);
  const bool step = exact && m == interp::Mode::Step;
  if (c.output == Interpolation::CubicSpline) return {kInterior, step};
  if (step) return {0, true};
  return {!exact || m == interp::Mode::CubicSpline ? kInterior : 0, false};
}

// The channel's probe times (source timeline, ascending) and, per candidate, the index of its own
// probe (the candidate itself).
std::vector<double> channel_probes(const ReduceChannel& c, std::vector<size_t>* at) {
  const Probing how = probing(c);
  const size_t m = c.samples.size();
  std::vector<double> p;
  p.reserve(m * size_t(1 + how.inner + how.before));
  at->resize(m);
  for (size_t i = 0; i < m; ++i) {
    (*at)[i] = p.size();
    p.push_back(c.samples[i]);
    if (i + 1 == m) break;
    const double a = c.samples[i], b = c.samples[i + 1];
    for (int k = 1; k <= how.inner; ++k) p.push_back(a + (b - a) * k / (how.inner + 1));
    if (how.before && std::nextafter(b, a) > p.back()) p.push_back(std::nextafter(b, a));
  }
  return p;
}

std::vector<float> truth_at(const ReduceChannel& c, std::span<const double> probes) {
  const std::vector<double> held = anim::held_times(*c.curve, probes);
  std::vector<float> v(probes.size() * size_t(c.curve->width));
  interp::SampleJob{c.curve, held, v, {}}.run();
  return v;
}

// The segment of kept candidates a..b as a glTF player plays it (Appendix C); what does not
// change along it (its keys, and for slerp the angle between them) is found once.
struct Segment {
  const ReduceChannel& c;
  int w;
  bool rotation;
  double t0, h;
  const float *va, *vb, *out_a = nullptr, *in_b = nullptr;
  double sign = 1, omega = 0, sin_omega = 0;  // slerp: shortest path, angle, its sine

  Segment(const ReduceChannel& ch, size_t a, size_t b)
      : c(ch), w(ch.curve->width), rotation(ch.curve->kind == interp::Kind::Rotation), t0(ch.times[a]),
        h(double(ch.times[b]) - ch.times[a]) {
    const bool cubic = c.output == Interpolation::CubicSpline;
    const size_t stride = cubic ? 3 * size_t(w) : size_t(w), at = cubic ? size_t(w) : 0;
    va = &c.values[a * stride + at];
    vb = &c.values[b * stride + at];
    if (cubic) {
      out_a = &c.values[a * stride + 2 * size_t(w)];
      in_b = &c.values[b * stride];
    } else if (rotation && c.output == Interpolation::Linear) {
      double d = 0;
      for (int k = 0; k < 4; ++k) d += double(va[k]) * vb[k];
      sign = d < 0 ? -1 : 1;
      const double cosw = std::min(1.0, std::fabs(d));
      if (cosw < 1 - 1e-12) omega = std::acos(cosw), sin_omega = std::sin(omega);
    }
  }

  // The value at written time t; other_form: lerp spelled (1 - s) a + s b instead of a + s (b - a).
  void play(double t, bool other_form, float* out) const {
    const double s = std::clamp((t - t0) / h, 0.0, 1.0);
    double q[64];
    if (c.output == Interpolation::Step) {
      std::memcpy(out, s < 1 ? va : vb, sizeof(float) * size_t(w));
      return;
    }
    if (c.output == Interpolation::CubicSpline) {
      // glTF Appendix C: (2s^3-3s^2+1) v_a + (s^3-2s^2+s) h b_a + (-2s^3+3s^2) v_b + (s^3-s^2) h a_b
      const double s2 = s * s, s3 = s2 * s;
      for (int k = 0; k < w; ++k)
        q[k] = (2 * s3 - 3 * s2 + 1) * va[k] + (s3 - 2 * s2 + s) * h * out_a[k] + (-2 * s3 + 3 * s2) * vb[k] +
               (s3 - s2) * h * in_b[k];
    } else if (rotation) {
      // Shortest-path slerp (glTF Appendix C).
      double wa = 1 - s, wb = s;
      if (sin_omega > 0) {
        wa = std::sin((1 - s) * omega) / sin_omega;
        wb = std::sin(s * omega) / sin_omega;
      }
      for (int k = 0; k < 4; ++k) q[k] = wa * va[k] + sign * wb * vb[k];
    } else {
      for (int k = 0; k < w; ++k)
        q[k] = other_form ? (1 - s) * va[k] + s * double(vb[k]) : va[k] + s * (double(vb[k]) - va[k]);
    }
    if (rotation && c.output == Interpolation::CubicSpline) {  // glTF normalizes CUBICSPLINE rotations
      const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int k = 0; k < 4; ++k) q[k] = n > 0 ? q[k] / n : (k == 3 ? 1 : 0);
    }
    for (int k = 0; k < w; ++k) out[k] = float(q[k]);
  }
};

// Whether playing candidates a..b keeps every probe between them within tol of the truth. tol 0
// is the lossless test: each candidate between them is reproduced bit for bit by the chord (in
// both common spellings of lerp), and nothing else is asked.
struct SegmentCheck {
  const ReduceChannel& c;
  const std::vector<double>& probes;
  const std::vector<size_t>& at;  // candidate -> its probe
  const std::vector<float>& truth;
  double tol;
  Metric metric;
  double shift;
  double limit;  // limit_of(metric, tol)

  bool operator()(size_t a, size_t b) const {
    const int w = c.curve->width;
    const Segment seg(c, a, b);
    float played[64], other[64];
    if (tol == 0) {
      const size_t stride = c.output == Interpolation::CubicSpline ? 3 * size_t(w) : size_t(w);
      for (size_t k = a + 1; k < b; ++k) {
        const float* want = &c.values[k * stride];
        seg.play(c.times[k], false, played);
        seg.play(c.times[k], true, other);
        // A CUBICSPLINE key is removable losslessly only where nothing moves: zero tangents.
        if (c.output == Interpolation::CubicSpline)
          for (int i = 0; i < w; ++i)
            if (want[i] != 0 || want[2 * w + i] != 0) return false;
        const float* v = c.output == Interpolation::CubicSpline ? want + w : want;
        if (std::memcmp(played, v, sizeof(float) * size_t(w)) != 0 || std::memcmp(other, v, sizeof(float) * size_t(w)) != 0)
          return false;
      }
      return true;
    }
    for (size_t p = at[a] + 1; p < at[b]; ++p) {
      seg.play(probes[p] - shift, false, played);
      if (!within(metric, played, &truth[p * size_t(w)], w, limit)) return false;
    }
    return true;
  }
};

// STEP output: the first and last candidates and every one whose value differs from the one before.
std::vector<uint32_t> step_keys(const ReduceChannel& c) {
  const size_t m = c.samples.size(), w = size_t(c.curve->width);
  std::vector<uint32_t> kept{0};
  for (size_t k = 1; k + 1 < m; ++k)
    if (std::memcmp(&c.values[k * w], &c.values[(k - 1) * w], sizeof(float) * w) != 0) kept.push_back(uint32_t(k));
  if (m > 1) kept.push_back(uint32_t(m - 1));
  return kept;
}

// Greedy farthest reach: from each kept candidate, the furthest one whose segment passes the
// check (galloping, then bisecting), so a long run costs a logarithmic number of checks.
// A channel's probes and the truth there, built once for several tolerances.
struct ChannelTruth {
  std::vector<size_t> at;
  std::vector<double> probes;
  std::vector<float> truth;  // empty when only the lossless test is asked
};

ChannelTruth channel_truth(const ReduceChannel& c, bool with_truth) {
  ChannelTruth t;
  if (c.output == Interpolation::Step) return t;
  t.probes = channel_probes(c, &t.at);
  if (with_truth) t.truth = truth_at(c, t.probes);
  return t;
}

std::vector<uint32_t> reduce_channel(const ReduceChannel& c, const ChannelTruth& t, double tol, double shift) {
  if (c.output == Interpolation::Step) return step_keys(c);
  const Metric metric = metric_of(*c.track);
  const SegmentCheck ok{c, t.probes, t.at, t.truth, tol, metric, shift, limit_of(metric, tol)};
  const size_t m = c.samples.size();
  std::vector<uint32_t> kept{0};
  size_t a = 0;
  while (a + 1 < m) {
    size_t lo = a + 1, hi = 0, stride = 1;
    while (lo + 1 < m) {
      const size_t b = std::min(m - 1, lo + stride);
      if (!ok(a, b)) {
        hi = b;
        break;
      }
      lo = b;
      stride *= 2;
    }
    while (hi > lo + 1) {
      const size_t mid = lo + (hi - lo) / 2;
      (ok(a, mid) ? lo : hi) = mid;
    }
    kept.push_back(uint32_t(lo));
    a = lo;
  }
  return kept;
}

std::vector<uint32_t> reduce_channel(const ReduceChannel& c, double tol, double shift) {
  return reduce_channel(c, channel_truth(c, tol > 0), tol, shift);
}

// Rotations through the quaternion filter at `bits` and back (the values a player decodes), if the
// filter's canonical signs keep consecutive keys on one hemisphere; else false, values untouched.
bool filter_keys(std::span<float> values, Interpolation output, int bits) {
  if (output == Interpolation::CubicSpline) return false;
  std::vector<float> q(values.begin(), values.end());
  std::vector<int16_t> shorts;
  io::quaternion_filter_round_trip(q, bits, &shorts);
  for (size_t k = 4; k + 3 < q.size(); k += 4)
    if (double(q[k]) * q[k - 4] + double(q[k + 1]) * q[k - 3] + double(q[k + 2]) * q[k - 2] + double(q[k + 3]) * q[k - 1] < 0)
      return false;
  std::copy(q.begin(), q.end(), values.begin());
  return true;
}

// The candidates as the unreduced bake writes them: quantized (or through the quaternion filter)
// and hemisphere-aligned. A lossless reduction judges these, what a player decodes, so a key it
// drops is one the player reproduces from its neighbours as the unreduced bake wrote it.
std::vector<float> decoded_candidates(const ReduceChannel& c, bool* filtered) {
  std::vector<float> v(c.values.begin(), c.values.end());
  *filtered = c.quaternion_filter && filter_keys(v, c.output, c.filter_bits);
  if (*filtered) return v;
  if (c.quantize_bits) quantize_in_place(v, c.quantize_bits, c.quantize_signed);
  if (c.curve->kind == interp::Kind::Rotation) align_rotations(v, c.output);
  return v;
}

// Whether consecutive written rotations stay on one hemisphere (what the quaternion filter needs).
bool continuous(std::span<const float> q) {
  for (size_t k = 4; k + 3 < q.size(); k += 4)
    if (double(q[k]) * q[k - 4] + double(q[k + 1]) * q[k - 3] + double(q[k + 2]) * q[k - 2] + double(q[k + 3]) * q[k - 1] < 0)
      return false;
  return true;
}

// The kept candidates as a player decodes them: quantized, then hemisphere-aligned. With
// `decoded` (the lossless case) they are taken from the unreduced bake's decoded values as they are.
void write_kept(ReduceChannel& c, std::span<const float> decoded = {}, bool decoded_filtered = false) {
  const size_t per = size_t(c.curve->width) * (c.output == Interpolation::CubicSpline ? 3 : 1);
  const std::span<const float> from = decoded.empty() ? c.values : decoded;
  if (decoded_filtered && c.kept.size() < c.samples.size()) {
    std::vector<float> q;
    for (uint32_t k : c.kept) q.insert(q.end(), &from[k * per], &from[k * per] + per);
    if (!continuous(q)) {  // the filtered subset would flip: keep every candidate
      c.kept.resize(c.samples.size());
      for (size_t k = 0; k < c.kept.size(); ++k) c.kept[k] = uint32_t(k);
    }
  }
  c.written.resize(c.kept.size() * per);
  for (size_t i = 0; i < c.kept.size(); ++i)
    std::memcpy(&c.written[i * per], &from[c.kept[i] * per], sizeof(float) * per);
  if (c.output == Interpolation::CubicSpline && !c.kept.empty()) {
    // glTF: the first in-tangent and the last out-tangent are unused and should be zero.
    std::fill_n(c.written.begin(), c.curve->width, 0.f);
    std::fill_n(c.written.end() - c.curve->width, c.curve->width, 0.f);
  }
  if (!decoded.empty()) {
    c.filtered = decoded_filtered;
    if (!c.filtered && c.curve->kind == interp::Kind::Rotation) align_rotations(c.written, c.output);
    return;
  }
  c.filtered = c.quaternion_filter && filter_keys(c.written, c.output, c.filter_bits);
  if (c.filtered) return;
  if (c.quantize_bits) quantize_in_place(c.written, c.quantize_bits, c.quantize_signed);
  if (c.curve->kind == interp::Kind::Rotation) align_rotations(c.written, c.output);
}

// The channel's keys at tolerance tol (-1: every candidate, the unreduced bake), written as a
// player decodes them; a lossless reduction (tol 0) judges the decoded values.
void reduce_and_write(ReduceChannel& c, double tol, double shift) {
  c.kept.clear();
  c.written.clear();
  if (tol < 0) {
    for (size_t k = 0; k < c.samples.size(); ++k) c.kept.push_back(uint32_t(k));
    write_kept(c);
  } else if (tol == 0 && c.output != Interpolation::Step) {
    bool filtered = false;
    const std::vector<float> decoded = decoded_candidates(c, &filtered);
    ReduceChannel view = c;
    view.values = decoded;
    c.kept = reduce_channel(view, 0, shift);
    write_kept(c, decoded, filtered);
  } else if (c.quantize_bits || c.quaternion_filter) {
    // Keys fitted against what a player decodes: the quantization is part of each segment's error.
    bool filtered = false;
    const std::vector<float> decoded = decoded_candidates(c, &filtered);
    ReduceChannel view = c;
    view.values = decoded;
    c.kept = reduce_channel(view, tol, shift);
    write_kept(c, decoded, filtered);
  } else {
    c.kept = reduce_channel(c, tol, shift);
    write_kept(c);
  }
}

// What a node's error means for each of its channels.
// The rest pose gives them first; the unreduced bake's check then raises reach and parent_gain to
// what the animation itself shows (a rig whose nodes all sit at the origin at rest has long levers
// once its translations play).
struct Sensitivity {
  std::vector<glm::dvec3> points;  // per node: 4 local points (origin, three axis points at L)
  std::vector<double> reach;       // per node: largest distance from its origin to a point of its subtree
  std::vector<double> parent_gain; // per node: how much its parent's world matrix stretches a vector
  std::vector<double> min_scale;   // per node: its smallest rest scale component
};

Sensitivity sensitivity(const anim::Rig& rig, double L) {
  const size_t n = rig.nodes.size();
  Sensitivity s{std::vector<glm::dvec3>(n * 4), std::vector<double>(n, L), std::vector<double>(n, 1),
                std::vector<double>(n, 1)};
  const anim::Pose rest = anim::rest_pose(rig);
  std::vector<glm::dvec3> world(n * 4);
  for (size_t i = 0; i < n; ++i) {
    const glm::dmat4 w(rest.world[i]);
    s.points[i * 4] = glm::dvec3(0);
    for (int j = 0; j < 3; ++j) {
      const double len = glm::length(glm::dvec3(w[j]));
      glm::dvec3 e(0);
      e[j] = len > 1e-12 ? L / len : L;
      s.points[i * 4 + 1 + j] = e;
    }
    for (int j = 0; j < 4; ++j) world[i * 4 + j] = glm::dvec3(w * glm::dvec4(s.points[i * 4 + j], 1));
    const int p = rig.nodes[i].parent;
    if (p >= 0) {
      const glm::dmat3 pm(glm::dmat4(rest.world[p]));
      double f = 0;  // Frobenius norm: an upper bound of the largest stretch
      for (int a = 0; a < 3; ++a) f += glm::dot(pm[a], pm[a]);
      s.parent_gain[i] = std::sqrt(f);
    }
    const glm::vec3 sc = rig.nodes[i].rest.scale;
    s.min_scale[i] = std::max(1e-6, double(std::min({std::fabs(sc.x), std::fabs(sc.y), std::fabs(sc.z)})));
  }
  // Each point raises the reach of its node and of every ancestor.
  for (size_t i = 0; i < n; ++i)
    for (int j = 0; j < 4; ++j)
      for (int a = int(i); a >= 0; a = rig.nodes[a].parent) s.reach[a] = std::max(s.reach[a], glm::length(world[i * 4 + j] - world[size_t(a) * 4]));
  return s;
}

// A channel's tolerance, in its own units, from its node's budget shared by the node's channels.
double channel_tolerance(const ReduceChannel& c, const Sensitivity& s, double budget, int sharing, double weights_bound) {
  if (c.track->path == anim::Path::Weights) return weights_bound;
  const size_t n = size_t(c.track->node);
  const double share = budget / std::max(1, sharing);
  switch (c.track->path) {
    case anim::Path::Translation: return share / s.parent_gain[n];
    case anim::Path::Rotation: return 2 * std::asin(std::min(1.0, share / (2 * s.reach[n])));
    case anim::Path::Scale: return share * s.min_scale[n] / s.reach[n];
    default: return 0;
  }
}

// Whether the candidates differ at all.
bool moves(const ReduceChannel& c) {
  const size_t per = size_t(c.curve->width) * (c.output == Interpolation::CubicSpline ? 3 : 1);
  for (size_t k = 1; k < c.samples.size(); ++k)
    if (std::memcmp(&c.values[k * per], &c.values[0], sizeof(float) * per) != 0) return true;
  return false;
}

// Whether the channel's truth holds the node's rest value within tol at every probe.
bool holds_rest(const ReduceChannel& c, const anim::Rig& rig, double tol) {
  const anim::Rig::Node& node = rig.nodes[size_t(c.track->node)];
  float rest[64];
  const int w = c.curve->width;
  switch (c.track->path) {
    case anim::Path::Translation: std::memcpy(rest, &node.rest.translation.x, 12); break;
    case anim::Path::Scale: std::memcpy(rest, &node.rest.scale.x, 12); break;
    case anim::Path::Rotation: math::quat_to_gltf(node.rest.rotation, rest); break;
    case anim::Path::Weights:
      if (node.weights.size() != size_t(w)) return false;
      std::copy(node.weights.begin(), node.weights.end(), rest);
      break;
    default: return false;
  }
  std::vector<size_t> at;
  const std::vector<double> probes = channel_probes(c, &at);
  const std::vector<float> truth = truth_at(c, probes);
  const Metric m = metric_of(*c.track);
  for (size_t p = 0; p < probes.size(); ++p)
    if (difference(m, rest, &truth[p * size_t(w)], w) > tol) return false;
  return true;
}

// Every channel's probes in one ascending list (they depend on the candidates only).
std::vector<double> world_probes(std::span<const ReduceChannel> channels) {
  std::vector<double> probes;
  std::vector<size_t> at;
  for (const ReduceChannel& c : channels) {
    const std::vector<double> p = channel_probes(c, &at);
    probes.insert(probes.end(), p.begin(), p.end());
  }
  std::sort(probes.begin(), probes.end());
  probes.erase(std::unique(probes.begin(), probes.end()), probes.end());
  return probes;
}

// Plays the truth and the written keys at every probe, composes both down the hierarchy and
// measures each node's virtual points (and each weights channel): the errors of the written file.
// The probes are dense (kInterior inside every candidate interval of a smooth segment), and a
// node's largest local maxima are then bracketed and bisected, since a Hermite segment or a
// composed rotation may peak between two probes; every figure is one measured at some time.
struct WorldCheck {
  const anim::Rig& rig;
  const Sensitivity& sens;
  std::span<ReduceChannel> channels;
  double shift;
  double floor;                  // a node's peaks below this, and below half the largest, are not refined
  bool smooth;                   // some channel may peak inside its candidate intervals: refine peaks
  Sensitivity* learn = nullptr;  // raise its reach and parent gain to the truth's at every probe

  void run(std::span<const double> probes, std::vector<double>* node_error, std::vector<double>* weights_error) const {
    node_error->assign(rig.nodes.size(), 0);
    weights_error->assign(channels.size(), 0);
    std::vector<interp::Curve> players(channels.size());
    for (size_t i = 0; i < channels.size(); ++i) {
      const ReduceChannel& c = channels[i];
      if (c.dropped) continue;
      std::vector<float> kept_times;
      for (uint32_t k : c.kept) kept_times.push_back(c.times[k]);
      player_curve(kept_times, c.written, c.curve->width, c.curve->kind, c.output, &players[i]);
    }
    std::vector<float> e;  // probes x nodes
    errors_at(probes, players, &e, node_error, weights_error);
    if (smooth) refine(probes, e, players, node_error, weights_error);
  }

  // A node's largest local maxima over the probes, each bracketed by its two neighbours, halved
  // kRounds times around the largest of five points.
  void refine(std::span<const double> probes, const std::vector<float>& e, const std::vector<interp::Curve>& players,
              std::vector<double>* node_error, std::vector<double>* weights_error) const {
    struct Peak {
      size_t node;
      double t[3];
      double e[3];
    };
    const size_t nodes = rig.nodes.size();
    std::vector<Peak> peaks;
    std::vector<std::pair<float, size_t>> local;
    // Near the bound for its verdict, near the largest for the report's figure.
    const double least = std::min(floor, 0.5 * *std::max_element(node_error->begin(), node_error->end()));
    for (size_t n = 0; n < nodes; ++n) {
      const double top = (*node_error)[n];
      if (!(top > least)) continue;
      local.clear();
      for (size_t p = 1; p + 1 < probes.size(); ++p) {
        const float v = e[p * nodes + n], l = e[(p - 1) * nodes + n], r = e[(p + 1) * nodes + n];
        if (v >= l && v >= r && (v > l || v > r) && v >= kPeakShare * top) local.push_back({v, p});
      }
      const size_t keep = std::min(local.size(), size_t(kPeaks));
      std::partial_sort(local.begin(), local.begin() + long(keep), local.end(), std::greater<>());
      for (size_t i = 0; i < keep; ++i) {
        const size_t p = local[i].second;
        peaks.push_back({n, {probes[p - 1], probes[p], probes[p + 1]},
                         {e[(p - 1) * nodes + n], e[p * nodes + n], e[(p + 1) * nodes + n]}});
      }
    }
    if (peaks.empty()) return;
    std::vector<std::pair<double, size_t>> order(2 * peaks.size());
    std::vector<double> times(order.size());
    std::vector<float> got;
    for (int round = 0; round < kRounds; ++round) {
      for (size_t i = 0; i < peaks.size(); ++i) {
        order[2 * i] = {0.5 * (peaks[i].t[0] + peaks[i].t[1]), 2 * i};
        order[2 * i + 1] = {0.5 * (peaks[i].t[1] + peaks[i].t[2]), 2 * i + 1};
      }
      std::sort(order.begin(), order.end());  // the samplers want ascending times
      for (size_t k = 0; k < order.size(); ++k) times[k] = order[k].first;
      errors_at(times, players, &got, node_error, weights_error);
      std::vector<double> mid(order.size());
      for (size_t k = 0; k < order.size(); ++k) mid[order[k].second] = got[k * nodes + peaks[order[k].second / 2].node];
      for (size_t i = 0; i < peaks.size(); ++i) {
        Peak& pk = peaks[i];
        const double t[5] = {pk.t[0], 0.5 * (pk.t[0] + pk.t[1]), pk.t[1], 0.5 * (pk.t[1] + pk.t[2]), pk.t[2]};
        const double v[5] = {pk.e[0], mid[2 * i], pk.e[1], mid[2 * i + 1], pk.e[2]};
        const int best = std::clamp(int(std::max_element(v, v + 5) - v), 1, 3);
        pk = {pk.node, {t[best - 1], t[best], t[best + 1]}, {v[best - 1], v[best], v[best + 1]}};
      }
    }
  }

  // The errors at `times` (ascending): per time and node into *e, the largest into the maxima.
  void errors_at(std::span<const double> times, const std::vector<interp::Curve>& players, std::vector<float>* e,
                 std::vector<double>* node_error, std::vector<double>* weights_error) const {
    const size_t nodes = rig.nodes.size();
    e->assign(times.size() * nodes, 0.f);
    for (size_t from = 0; from < times.size(); from += kChunk) {
      const std::span<const double> part = times.subspan(from, std::min(kChunk, times.size() - from));
      chunk(part, players, std::span<float>(e->data() + from * nodes, part.size() * nodes), node_error, weights_error);
    }
  }

  void chunk(std::span<const double> times, const std::vector<interp::Curve>& players, std::span<float> e,
             std::vector<double>* node_error, std::vector<double>* weights_error) const {
    std::vector<anim::Sampled> truth, written;
    std::vector<double> played_at(times.size());
    for (size_t k = 0; k < times.size(); ++k) played_at[k] = times[k] - shift;
    for (size_t i = 0; i < channels.size(); ++i) {
      const ReduceChannel& c = channels[i];
      const size_t w = size_t(c.curve->width);
      anim::Sampled t{c.track, truth_at(c, times)};
      if (!c.dropped) {
        anim::Sampled p{c.track, std::vector<float>(times.size() * w)};
        interp::SampleJob{&players[i], played_at, p.values, {}}.run();
        if (c.track->path == anim::Path::Weights)
          for (size_t k = 0; k < times.size(); ++k)
            (*weights_error)[i] = std::max((*weights_error)[i], difference(Metric::Largest, &p.values[k * w], &t.values[k * w], int(w)));
        written.push_back(std::move(p));
      }
      truth.push_back(std::move(t));
    }
    std::vector<anim::Pose> pt(times.size()), pw(times.size());
    anim::PoseJob{&rig, truth, pt}.run();
    anim::PoseJob{&rig, written, pw}.run();
    const size_t nodes = rig.nodes.size();
    for (size_t k = 0; k < times.size(); ++k)
      for (size_t n = 0; n < nodes; ++n) {
        // A p - B p = (A - B) p: one product per point.
        const glm::dmat4 delta = glm::dmat4(pt[k].world[n]) - glm::dmat4(pw[k].world[n]);
        double d = 0;
        for (int j = 0; j < 4; ++j) d = std::max(d, glm::length(glm::dvec3(delta * glm::dvec4(sens.points[n * 4 + j], 1))));
        e[k * nodes + n] = float(d);
        (*node_error)[n] = std::max((*node_error)[n], d);
      }
    if (learn)
      for (const anim::Pose& pose : pt) learn_levers(pose);
  }

  void learn_levers(const anim::Pose& pose) const {
    for (size_t n = 0; n < rig.nodes.size(); ++n) {
      const glm::dmat4 w(pose.world[n]);
      if (const int p = rig.nodes[n].parent; p >= 0) {
        const glm::dmat3 pm(glm::dmat4(pose.world[size_t(p)]));
        learn->parent_gain[n] = std::max(learn->parent_gain[n], std::sqrt(glm::dot(pm[0], pm[0]) + glm::dot(pm[1], pm[1]) + glm::dot(pm[2], pm[2])));
      }
      for (int j = 0; j < 4; ++j) {
        const glm::dvec3 q(w * glm::dvec4(sens.points[n * 4 + j], 1));
        for (int a = int(n); a >= 0; a = rig.nodes[size_t(a)].parent)
          learn->reach[size_t(a)] = std::max(learn->reach[size_t(a)], glm::length(q - glm::dvec3(pose.world[size_t(a)][3])));
      }
    }
  }
};

// The first budgets: each node's share of the bound, such that along every path from a root the
// shares add up to at most D (to first order a node's error adds to each descendant's own, moved
// by the lever arm its tolerance already counts). Shares go where they save keys: each node's
// channels are reduced on a ladder of budgets, and the step up the ladder that saves the most
// keys per unit of budget is taken while every path through the node stays within D (a deep
// chain's root sway, amplified along the chain, takes most of it when its links keep their own
// keys anyway). Then whatever a path leaves goes to its nodes, those with the most keys first.
template <class KeysOn>
std::vector<double> first_budgets(const anim::Rig& rig, std::span<const ReduceChannel> channels, double D, KeysOn keys_on) {
  const size_t nodes = rig.nodes.size();
  std::vector<std::vector<size_t>> own(nodes);  // per node: its TRS channels that move
  for (size_t i = 0; i < channels.size(); ++i)
    if (channels[i].track->path != anim::Path::Weights && !channels[i].dropped && moves(channels[i]))
      own[size_t(channels[i].track->node)].push_back(i);
  std::vector<int> depth(nodes, 0);  // nodes with a budget on the path from the root, itself included
  int deepest = 1;
  for (int n : rig.order) {
    const int p = rig.nodes[size_t(n)].parent;
    depth[size_t(n)] = (p >= 0 ? depth[size_t(p)] : 0) + (own[size_t(n)].empty() ? 0 : 1);
    deepest = std::max(deepest, depth[size_t(n)]);
  }
  std::vector<double> level;
  for (int k = 0; k < kLadder; ++k) level.push_back(D / double(1 << (2 * k)));
  if (D / (64.0 * deepest) < level.back()) level.push_back(D / (64.0 * deepest));
  const size_t low = level.size() - 1;
  std::vector<std::vector<size_t>> keys(nodes);
  std::vector<size_t> at(nodes, low);
  std::vector<double> b(nodes, 0);
  for (size_t n = 0; n < nodes; ++n) {
    if (own[n].empty()) continue;
    keys[n].assign(level.size(), 0);
    for (size_t i : own[n]) {
      const std::vector<size_t> k = keys_on(i, level);
      for (size_t j = 0; j < level.size(); ++j) keys[n][j] += k[j];
    }
    b[n] = level[low];
  }
  std::vector<double> up(nodes), down(nodes);  // budgets above a node; the largest sum of a path below it
  auto paths = [&] {
    for (int n : rig.order)
      if (const int p = rig.nodes[size_t(n)].parent; p >= 0) up[size_t(n)] = up[size_t(p)] + b[size_t(p)];
    std::fill(down.begin(), down.end(), 0.0);
    for (auto it = rig.order.rbegin(); it != rig.order.rend(); ++it)
      if (const int p = rig.nodes[size_t(*it)].parent; p >= 0)
        down[size_t(p)] = std::max(down[size_t(p)], down[size_t(*it)] + b[size_t(*it)]);
  };
  const double room = D * (1 + 1e-12);
  for (;;) {
    paths();
    double best = 0;
    size_t bn = nodes, bl = 0;
    for (size_t n = 0; n < nodes; ++n)
      for (size_t j = 0; j < at[n] && !own[n].empty(); ++j) {
        if (up[n] + level[j] + down[n] > room || keys[n][j] >= keys[n][at[n]]) continue;
        const double gain = double(keys[n][at[n]] - keys[n][j]) / (level[j] - b[n]);
        if (gain > best) best = gain, bn = n, bl = j;
      }
    if (bn == nodes) break;
    at[bn] = bl;
    b[bn] = level[bl];
  }
  std::vector<size_t> by_keys;
  for (size_t n = 0; n < nodes; ++n)
    if (!own[n].empty()) by_keys.push_back(n);
  std::stable_sort(by_keys.begin(), by_keys.end(), [&](size_t x, size_t y) { return keys[x][at[x]] > keys[y][at[y]]; });
  for (size_t n : by_keys) {
    paths();
    b[n] += std::max(0.0, D - (up[n] + b[n] + down[n]));
  }
  for (size_t n = 0; n < nodes; ++n)
    if (own[n].empty()) b[n] = D;  // no channel of its own: its budget only scales with its ancestors'
  return b;
}

// What the verification aims at: per node and per weights channel.
struct Targets {
  std::vector<double> node, weights;
};

// The aims, from the unreduced bake's figures: the bound with its margin, or what that bake
// itself shows where it is further off. *held: whether the unreduced bake keeps the bound.
Targets aims(const ReduceSettings& s, const std::vector<double>& node_error, const std::vector<double>& weights_error,
             bool* held) {
  Targets aim{std::vector<double>(node_error.size()), std::vector<double>(weights_error.size())};
  for (size_t n = 0; n < node_error.size(); ++n) {
    // Lossless TRS (bound 0) is exact by construction; only the weights are verified then.
    aim.node[n] = s.max_error > 0 ? std::max(kMargin * s.max_error, node_error[n]) : INFINITY;
    if (node_error[n] > s.max_error) *held = false;
  }
  for (size_t i = 0; i < weights_error.size(); ++i) {
    aim.weights[i] = std::max(kMargin * s.max_error_weights, weights_error[i]);
    if (weights_error[i] > s.max_error_weights) *held = false;
  }
  return aim;
}

bool holds(const Targets& aim, const std::vector<double>& node_error, const std::vector<double>& weights_error) {
  for (size_t n = 0; n < node_error.size(); ++n)
    if (node_error[n] > aim.node[n]) return false;
  for (size_t i = 0; i < weights_error.size(); ++i)
    if (weights_error[i] > aim.weights[i]) return false;
  return true;
}

// The pass that held with the fewest keys: its figures and what it reduced with (a channel's
// reduction is a function of its tolerance, so the keys come back by reducing again).
struct Snapshot {
  std::vector<double> node_error, weights_error;
  size_t keys = 0;
  int pass = 0;  // 0: the unreduced bake
  std::vector<double> budget, wtol;
};

// Reduce, play back, compose and adjust: a node over its aim shrinks its budget and its
// ancestors' (each by the largest shrink any node under it asks, not their product, which would
// starve a deep chain's root); a node whose whole subtree is well under gets more (its tolerance
// came from the farthest point it can move, a bound rarely reached) while passes remain to check
// that. Each pass that holds with fewer keys than the best so far becomes the best.
template <class Reduce, class Check>
void adjust_and_verify(const anim::Rig& rig, std::span<ReduceChannel> channels, double D, Reduce& reduce, Check& check,
                       std::vector<double>& budget, std::vector<double>& wtol, const Targets& aim,
                       const std::vector<double>& node_error, const std::vector<double>& weights_error, Snapshot* best,
                       int* passes) {
  const size_t nodes = rig.nodes.size(), count = channels.size();
  std::vector<char> dirty(count, 1), settled(nodes, 0);
  for (*passes = 1;; ++*passes) {
    for (size_t i = 0; i < count; ++i)
      if (dirty[i]) reduce(i, false);
    check();
    size_t keys = 0;
    for (const ReduceChannel& c : channels) keys += c.kept.size();
    if (keys < best->keys && holds(aim, node_error, weights_error)) {
      const bool little = best->pass > 0 && double(keys) > kLittle * double(best->keys);
      *best = Snapshot{node_error, weights_error, keys, *passes, budget, wtol};
      if (little) break;  // more budget saves too few keys to pay for another pass
    }
    if (*passes >= kMaxPasses) break;
    std::vector<double> shrink(nodes, 1);
    for (size_t n = 0; n < nodes; ++n) {
      if (!(node_error[n] > aim.node[n])) continue;
      const double f = std::clamp(0.9 * aim.node[n] / node_error[n], 0.1, 0.9);
      for (int a = int(n); a >= 0; a = rig.nodes[size_t(a)].parent) shrink[size_t(a)] = std::min(shrink[size_t(a)], f);
    }
    std::vector<char> changed(nodes, 0);
    for (size_t n = 0; n < nodes; ++n)
      if (shrink[n] < 1) {
        budget[n] *= shrink[n];
        changed[n] = settled[n] = 1;  // once over, a budget only shrinks
      }
    std::vector<double> subtree(node_error);
    for (auto it = rig.order.rbegin(); it != rig.order.rend(); ++it)
      if (const int p = rig.nodes[size_t(*it)].parent; p >= 0) subtree[size_t(p)] = std::max(subtree[size_t(p)], subtree[size_t(*it)]);
    if (*passes + 2 <= kMaxPasses)
      for (size_t n = 0; n < nodes; ++n)
        if (!settled[n] && subtree[n] < 0.6 * D && budget[n] < 16 * D) {
          budget[n] *= subtree[n] > 0 ? std::min(2.0, 0.8 * D / subtree[n]) : 2.0;
          changed[n] = 1;
        }
    bool any = false;
    for (size_t i = 0; i < count; ++i) {
      const ReduceChannel& c = channels[i];
      if (c.dropped) continue;
      if (c.track->path != anim::Path::Weights) {
        dirty[i] = D > 0 && changed[size_t(c.track->node)];
      } else if ((dirty[i] = weights_error[i] > aim.weights[i])) {
        wtol[i] *= std::clamp(0.9 * aim.weights[i] / weights_error[i], 0.1, 0.9);
      }
      any = any || dirty[i];
    }
    if (!any) break;
  }
}

// The candidates that are the track's own key times, and the two ends; empty when some key
// inside the clip is not a candidate.
std::vector<uint32_t> own_key_candidates(const ReduceChannel& c) {
  const std::span<const float> keys = c.track->times;
  const size_t m = c.samples.size();
  std::vector<uint32_t> s{0};
  size_t j = 0, inside = 0;
  for (size_t k = 1; k + 1 < m; ++k) {
    while (j < keys.size() && double(keys[j]) < c.samples[k]) ++j;
    if (j < keys.size() && double(keys[j]) == c.samples[k]) s.push_back(uint32_t(k));
  }
  for (float t : keys) inside += double(t) > c.samples.front() && double(t) < c.samples.back();
  if (s.size() - 1 != inside) return {};
  if (m > 1) s.push_back(uint32_t(m - 1));
  return s;
}

// Channels that keep most of their source's keys write all of them instead where that lets two or
// more share one time accessor (the writer shares equal inputs): 4 bytes per key of each one's
// own times against the few values added. Only for piecewise-linear curves written LINEAR, which
// play their own keys back exactly, so no channel moves away from its curve. Returns whether
// any channel changed.
bool share_source_timelines(std::span<ReduceChannel> channels) {
  std::map<std::vector<double>, std::vector<std::pair<size_t, std::vector<uint32_t>>>> by_keys;
  for (size_t i = 0; i < channels.size(); ++i) {
    const ReduceChannel& c = channels[i];
    interp::Mode m;
    if (c.dropped || c.output != Interpolation::Linear || !interp::exact_gltf_mode(*c.curve, &m) || m != interp::Mode::Linear)
      continue;
    std::vector<uint32_t> own = own_key_candidates(c);
    if (own.size() < 3 || own == c.kept) continue;
    const size_t value_bytes = size_t(c.curve->width) * (c.quantize_bits ? size_t(c.quantize_bits / 8) : 4);
    if ((own.size() - std::min(own.size(), c.kept.size())) * value_bytes >= 4 * c.kept.size()) continue;
    std::vector<double> times;
    for (uint32_t k : own) times.push_back(c.samples[k]);
    by_keys[times].push_back({i, std::move(own)});
  }
  bool any = false;
  for (auto& [times, group] : by_keys) {
    if (group.size() < 2) continue;
    for (auto& [i, own] : group) {
      channels[i].kept = std::move(own);
      write_kept(channels[i]);
      any = true;
    }
  }
  return any;
}


// Encodings (ReduceChannel::choose_encoding): rotations and weights as 8- or 16-bit normalized
// integers where the bound leaves room, else float. Each node may lose `fraction` of what the
// float bake leaves of the bound to quantization, measured like any key set: all such channels
// start at 8 bits, and while a node is over its share, the channel on its path from the root whose
// rounding moves the most (its largest rounding angle times its reach) widens, 8 -> 16 -> float.
// An encoding: normalized integers of `bits` (0: float), through the quaternion filter at
// filter_bits when that is > 0.
struct Encoding {
  int bits = 0, filter_bits = 0;
};

void set_encoding(ReduceChannel& c, Encoding e) {
  c.quantize_bits = e.bits;
  c.quaternion_filter = e.filter_bits > 0;
  c.filter_bits = e.filter_bits > 0 ? e.filter_bits : 16;
}

// The ladder from narrowest to float: 8 bits, (compressed rotations: the quaternion filter at 12,
// 14 and 16 bits,) 16 bits, float.
Encoding wider(const ReduceChannel& c) {
  if (c.filter_only) return c.filter_bits < 16 ? Encoding{16, c.filter_bits + 2} : Encoding{16, 16};
  const bool filter = c.filter_allowed && c.curve->kind == interp::Kind::Rotation && c.output != Interpolation::CubicSpline;
  if (c.quantize_bits == 8) return filter ? Encoding{16, 10} : Encoding{16, 0};
  if (c.quaternion_filter && c.filter_bits < 16) return {16, c.filter_bits + 2};
  return {0, 0};
}

// The largest change the encoding makes to a candidate: radians for rotations, else per component.
double rounding_error(const ReduceChannel& c) {
  bool filtered = false;
  const std::vector<float> q = decoded_candidates(c, &filtered);
  const Metric m = metric_of(*c.track);
  const int w = c.curve->width;
  double e = 0;
  for (size_t k = 0; k + size_t(w) <= q.size(); k += size_t(w)) e = std::max(e, difference(m, &c.values[k], &q[k], w));
  return e;
}

template <class Reduce, class Check>
void choose_encodings(const anim::Rig& rig, const Sensitivity& sens, std::span<ReduceChannel> channels,
                      const ReduceSettings& s, double fraction, Reduce& reduce, Check& check,
                      const std::vector<double>& node_error, const std::vector<double>& weights_error) {
  const size_t nodes = rig.nodes.size(), count = channels.size();
  std::vector<double> allowed(nodes), allowed_weights(count);
  for (size_t n = 0; n < nodes; ++n) allowed[n] = node_error[n] + fraction * std::max(0.0, s.max_error - node_error[n]);
  for (size_t i = 0; i < count; ++i)
    allowed_weights[i] = weights_error[i] + fraction * std::max(0.0, s.max_error_weights - weights_error[i]);
  std::vector<std::vector<size_t>> of_node(nodes);
  for (size_t i = 0; i < count; ++i)
    if (channels[i].choose_encoding && !channels[i].dropped && channels[i].track->path != anim::Path::Weights)
      of_node[size_t(channels[i].track->node)].push_back(i);
  // The first guess, so that fewer measured rounds follow: no channel starts narrower than one
  // whose rounding alone (its largest rounding angle times its reach) fills the smallest share in
  // its node's subtree.
  std::vector<double> least(allowed);
  for (auto it = rig.order.rbegin(); it != rig.order.rend(); ++it)
    if (const int p = rig.nodes[size_t(*it)].parent; p >= 0) least[size_t(p)] = std::min(least[size_t(p)], least[size_t(*it)]);
  bool any = false;
  for (size_t i = 0; i < count; ++i) {
    ReduceChannel& c = channels[i];
    if (!c.choose_encoding || c.dropped) continue;
    set_encoding(c, c.filter_only ? Encoding{16, 8} : Encoding{8, 0});
    const bool weights = c.track->path == anim::Path::Weights;
    const size_t n = size_t(c.track->node);
    const double lever = c.track->path == anim::Path::Rotation ? sens.reach[n] : 1;
    const double part = weights ? allowed_weights[i] : least[n];
    while (c.quantize_bits && rounding_error(c) * lever > part && !(c.filter_only && c.filter_bits == 16)) set_encoding(c, wider(c));
    reduce(i, true);
    any = true;
  }
  std::vector<double> now_nodes, now_weights;
  while (any) {
    check(now_nodes, now_weights);
    std::vector<char> widen(count, 0);
    for (size_t i = 0; i < count; ++i)
      widen[i] = channels[i].choose_encoding && channels[i].quantize_bits && channels[i].track->path == anim::Path::Weights &&
                 now_weights[i] > allowed_weights[i];
    for (size_t n = 0; n < nodes; ++n) {
      if (!(now_nodes[n] > allowed[n])) continue;
      double most = -1;
      size_t pick = count;
      for (int a = int(n); a >= 0; a = rig.nodes[size_t(a)].parent)
        for (size_t i : of_node[size_t(a)]) {
          if (!channels[i].quantize_bits || (channels[i].filter_only && channels[i].filter_bits == 16)) continue;
          const double lever = channels[i].track->path == anim::Path::Rotation ? sens.reach[size_t(a)] : 1;
          if (const double e = rounding_error(channels[i]) * lever; e > most) most = e, pick = i;
        }
      if (pick < count) widen[pick] = 1;
    }
    any = false;
    for (size_t i = 0; i < count; ++i)
      if (widen[i]) {
        set_encoding(channels[i], wider(channels[i]));
        reduce(i, true);
        any = true;
      }
  }
}

// The bytes of one stream as the writer stores it: with compression, the smaller of the raw
// bytes and the meshopt stream plus its view's JSON (io/write.cpp's choice).
size_t stream_bytes(std::span<const uint8_t> data, size_t element, bool compress) {
  const size_t stride = element % 4 == 0 ? element : data.size() % 4 == 0 ? 4 : 0;
  if (!compress || stride == 0 || stride > 256 || data.empty()) return data.size();
  return std::min(data.size(), io::encode_meshopt_attributes(data, data.size() / stride, stride).size() + 128);
}

template <class T>
std::span<const uint8_t> bytes_of(const std::vector<T>& v) {
  return {reinterpret_cast<const uint8_t*>(v.data()), v.size() * sizeof(T)};
}

// What the written keys take in the file: values at their encoding, each distinct timeline once
// (the writer shares equal inputs), compressed streams at their compressed size.
size_t written_bytes(std::span<const ReduceChannel> channels) {
  const bool compress = std::any_of(channels.begin(), channels.end(), [](const ReduceChannel& c) { return c.filter_allowed; });
  std::map<std::vector<float>, size_t> timelines;
  size_t bytes = 0;
  for (const ReduceChannel& c : channels) {
    if (c.dropped) continue;
    std::vector<float> t;
    for (uint32_t k : c.kept) t.push_back(c.times[k]);
    const size_t n = t.size();
    if (!timelines.count(t)) timelines[t] = stream_bytes(bytes_of(t), 4, compress);
    const size_t element = c.written.size() / std::max<size_t>(1, n) * (c.quantize_bits ? size_t(c.quantize_bits / 8) : 4);
    if (c.filtered) {
      std::vector<float> q(c.written);
      std::vector<int16_t> shorts;
      io::quaternion_filter_round_trip(q, c.filter_bits, &shorts);
      bytes += stream_bytes(bytes_of(shorts), 8, compress);
    } else if (c.quantize_bits) {
      const double scale = double((1 << (c.quantize_bits - (c.quantize_signed ? 1 : 0))) - 1);
      std::vector<int16_t> wide;
      std::vector<int8_t> narrow;
      for (float v : c.written) (c.quantize_bits == 16 ? wide.push_back(int16_t(std::lround(v * scale)))
                                                       : narrow.push_back(int8_t(std::lround(v * scale))));
      bytes += stream_bytes(c.quantize_bits == 16 ? bytes_of(wide) : bytes_of(narrow), element, compress);
    } else {
      bytes += stream_bytes(bytes_of(c.written), element, compress);
    }
  }
  for (const auto& [t, b] : timelines) bytes += b;
  return bytes;
}

}  // namespace

std::string ReduceJob::validate() const {
  if (!rig || !result) return "no rig or result";
  if (!(settings.max_error >= 0) || !(settings.max_error_weights >= 0) || !(settings.point_distance > 0))
    return "bounds must be non-negative and the point distance positive";
  for (const ReduceChannel& c : channels) {
    if (!c.track || !c.curve || c.samples.size() != c.times.size() || c.samples.empty()) return "a channel without candidates";
    if (c.curve->width > 64) return "a channel wider than 64 floats";
    const size_t per = size_t(c.curve->width) * (c.output == Interpolation::CubicSpline ? 3 : 1);
    if (c.values.size() != c.samples.size() * per) return "candidate values do not match the candidates";
    if (c.track->path == anim::Path::Pointer || c.track->node < 0 || size_t(c.track->node) >= rig->nodes.size())
      return "a channel that drives no node of the rig";
  }
  return "";
}

namespace {

// How many keys channel c keeps at each budget level (tolerance(level) its tolerance there),
// judged on what a player decodes, as reduce_and_write does.
template <class Tolerance>
std::vector<size_t> keys_at_levels(const ReduceChannel& c, const std::vector<double>& levels, Tolerance tolerance, double shift) {
  const ChannelTruth t = channel_truth(c, true);
  ReduceChannel view = c;
  bool filtered = false;
  const std::vector<float> decoded = decoded_candidates(view, &filtered);
  if (view.quantize_bits || view.quaternion_filter) view.values = decoded;
  std::vector<size_t> keys;
  for (double l : levels) keys.push_back(reduce_channel(view, t, tolerance(l), shift).size());
  return keys;
}

// The measured errors into each channel (its node's, or its own for weights) and the result's
// worst node.
void file_errors(std::span<ReduceChannel> channels, const std::vector<double>& node_error,
                 const std::vector<double>& weights_error, ReduceResult* r) {
  for (size_t i = 0; i < channels.size(); ++i) {
    ReduceChannel& c = channels[i];
    c.error = c.track->path == anim::Path::Weights ? weights_error[i] : node_error[size_t(c.track->node)];
  }
  for (size_t n = 0; n < node_error.size(); ++n)
    if (node_error[n] > r->max_error) r->max_error = node_error[n], r->worst_node = int(n);
}

// Shared timelines are measured like any other key set; they stay only if they hold, else every
// channel goes back to its own keys (reduce(i, keep_all)) and errors (check() measured into
// node_error and weights_error).
template <class Reduce, class Check>
void try_shared_timelines(std::span<ReduceChannel> channels, const Targets& aim, const std::vector<double>& used,
                          Reduce& reduce, Check& check, std::vector<double>& node_error, std::vector<double>& weights_error) {
  if (!share_source_timelines(channels)) return;
  const std::vector<double> before_nodes = node_error, before_weights = weights_error;
  check();
  if (holds(aim, node_error, weights_error)) return;
  for (size_t i = 0; i < channels.size(); ++i)
    if (!channels[i].dropped) reduce(i, used[i] < 0);
  node_error = before_nodes;
  weights_error = before_weights;
}

// A node's budget is shared by its TRS channels that move (a constant one costs nothing): how
// many each node has.
std::map<int, int> moving_per_node(std::span<const ReduceChannel> channels) {
  std::map<int, int> sharing;
  for (const ReduceChannel& c : channels)
    if (c.track->path != anim::Path::Weights && moves(c)) ++sharing[c.track->node];
  return sharing;
}

// One reduction (encoding fraction 0: the chosen channels float).
void run_pass(const ReduceJob& job, double fraction) {
  const anim::Rig* rig = job.rig;
  const std::span<ReduceChannel> channels = job.channels;
  ReduceResult& r = *job.result;
  r = ReduceResult{};
  const ReduceSettings& s = job.settings;
  for (ReduceChannel& c : channels)
    if (c.choose_encoding) set_encoding(c, c.filter_only ? Encoding{16, 16} : Encoding{0, 0});
  Sensitivity sens = sensitivity(*rig, s.point_distance);
  const size_t nodes = rig->nodes.size(), count = channels.size();
  std::map<int, int> sharing = moving_per_node(channels);
  std::vector<double> budget(nodes, s.max_error), wtol(count, s.max_error_weights);
  auto tolerance_at = [&](size_t i, double b) {
    const ReduceChannel& c = channels[i];
    if (c.track->path == anim::Path::Weights) return wtol[i];
    return s.max_error == 0 ? 0.0 : channel_tolerance(c, sens, b, sharing[c.track->node], 0);
  };
  auto tolerance = [&](size_t i) { return tolerance_at(i, budget[size_t(channels[i].track->node)]); };
  for (size_t i = 0; i < count; ++i) channels[i].dropped = s.drop_constant && holds_rest(channels[i], *rig, tolerance(i));

  // keep_all: every candidate (the unreduced bake); otherwise the channel's reduction at its
  // current tolerance, judged on the decoded values when lossless.
  std::vector<double> used(count, -1);  // the tolerance each channel's keys come from (-1: all kept)
  auto reduce = [&](size_t i, bool keep_all) {
    if (channels[i].dropped) return;
    used[i] = keep_all ? -1 : tolerance(i);
    reduce_and_write(channels[i], used[i], s.shift);
  };
  std::vector<double> node_error, weights_error;
  const std::vector<double> probes = world_probes(channels);
  // Piecewise-linear curves written LINEAR part furthest at the probes (their keys); only smooth
  // segments need their peaks found between probes.
  const bool smooth = std::any_of(channels.begin(), channels.end(), [](const ReduceChannel& c) { return probing(c).inner > 0; });
  auto check = [&](Sensitivity* learn = nullptr) {
    WorldCheck{*rig, sens, channels, s.shift, 0.25 * s.max_error, smooth, learn}.run(probes, &node_error, &weights_error);
  };

  // Lossless (both bounds 0) is exact at every candidate by construction: one pass.
  if (s.max_error == 0 && s.max_error_weights == 0) {
    for (size_t i = 0; i < count; ++i) reduce(i, false);
    check();
    r.passes = 1;
  } else {
    // The unreduced bake first: no key set can play closer to the curve than every candidate
    // (keys on a grid cut a smooth curve's chords; quantization rounds). A node the bound cannot
    // hold there is held to that figure instead, and the result says so.
    for (size_t i = 0; i < count; ++i) reduce(i, true);
    Sensitivity learnt = sens;
    check(&learnt);
    sens = std::move(learnt);
    if (fraction > 0) {
      auto measure = [&](std::vector<double>& nodes_out, std::vector<double>& weights_out) {
        WorldCheck{*rig, sens, channels, s.shift, 0.25 * s.max_error, smooth, nullptr}.run(probes, &nodes_out, &weights_out);
      };
      choose_encodings(*rig, sens, channels, s, fraction, reduce, measure, node_error, weights_error);
      check();
    }
    const Targets aim = aims(s, node_error, weights_error, &r.held);
    if (s.max_error > 0)
      budget = first_budgets(*rig, channels, s.max_error, [&](size_t i, const std::vector<double>& levels) {
        return keys_at_levels(channels[i], levels, [&](double l) { return tolerance_at(i, l); }, s.shift);
      });
    Snapshot best{node_error, weights_error, 0, 0, {}, {}};  // the unreduced bake: within aim by definition
    for (const ReduceChannel& c : channels) best.keys += c.kept.size();
    adjust_and_verify(*rig, channels, s.max_error, reduce, check, budget, wtol, aim, node_error, weights_error, &best,
                      &r.passes);
    // The fewest keys that held: back to them (or to the unreduced bake).
    if (best.pass != r.passes) {
      if (best.pass > 0) budget = best.budget, wtol = best.wtol;
      for (size_t i = 0; i < count; ++i)
        if (best.pass == 0 || tolerance(i) != used[i]) reduce(i, best.pass == 0);
    }
    node_error = best.node_error;
    weights_error = best.weights_error;
    if (s.max_error > 0) try_shared_timelines(channels, aim, used, reduce, check, node_error, weights_error);
  }
  file_errors(channels, node_error, weights_error, &r);
}

// The shares of the bound tried for rounding; the smallest file that holds is kept. All-float
// (share 0) is tried only when neither holds: a channel that rounding cannot afford stays float
// inside a quantized pass anyway, and halving the budget costs smooth keys about sqrt(2) more of
// them (linear error ~ h^2) at half the bytes or less, so float wins only where nothing else holds.
constexpr double kFractions[] = {0.5, 0.9, 0};

}  // namespace

bool ReduceJob::run() const {
  if (!validate().empty()) return false;
  const bool choosing = settings.max_error > 0 &&
                        std::any_of(channels.begin(), channels.end(), [](const ReduceChannel& c) { return c.choose_encoding; });
  if (!choosing) {
    run_pass(*this, 0);
    return true;
  }
  struct Written {
    std::vector<uint32_t> kept;
    std::vector<float> written;
    bool dropped, filtered, quaternion_filter;
    double error;
    int bits;
  };
  std::vector<Written> best;
  ReduceResult best_result;
  size_t best_bytes = 0;
  for (double f : kFractions) {
    if (f == 0 && !best.empty() && best_result.held) break;
    run_pass(*this, f);
    const size_t bytes = written_bytes(channels);
    if (!best.empty() && (best_result.held > result->held || (best_result.held == result->held && bytes >= best_bytes))) continue;
    best.clear();
    for (ReduceChannel& c : channels)
      best.push_back({std::move(c.kept), std::move(c.written), c.dropped, c.filtered, c.quaternion_filter, c.error, c.quantize_bits});
    best_result = *result;
    best_bytes = bytes;
  }
  for (size_t i = 0; i < channels.size(); ++i) {
    ReduceChannel& c = channels[i];
    Written& w = best[i];
    c.kept = std::move(w.kept);
    c.written = std::move(w.written);
    c.dropped = w.dropped, c.filtered = w.filtered, c.quaternion_filter = w.quaternion_filter;
    c.error = w.error, c.quantize_bits = w.bits;
  }
  *result = best_result;
  return true;
}

}  // namespace bake
