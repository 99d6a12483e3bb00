// Key reduction against a world-space bound: per channel a greedy farthest reach over its
// candidates (the tolerance comes from its node's budget and how far that node's subtree reaches),
// then the written result composed down the hierarchy and checked; budgets shrink where a node is
// still over the bound, and those channels are reduced again.
#include "bake/reduce.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "anim/curves.h"
#include "math/quat.h"

namespace bake {

namespace {

constexpr int kInterior = 3;     // probes inside each candidate interval of a smooth curve
constexpr int kMaxPasses = 12;   // reduce-and-verify rounds before falling back to every candidate
constexpr size_t kChunk = 512;   // probe times composed at once in the world check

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

// Where a curve can differ from a chord between two candidates: everywhere for a smooth curve,
// just before the next candidate for a STEP one (it jumps there), nowhere for a piecewise-linear
// one (two piecewise-linear curves are furthest apart at a key of one of them).
int interior_probes(const interp::Curve& curve) {
  interp::Mode m;
  if (!interp::exact_gltf_mode(curve, &m) || m == interp::Mode::CubicSpline) return kInterior;
  return m == interp::Mode::Step ? -1 : 0;
}

// The channel's probe times (source timeline, ascending) and, per candidate, the index of its own
// probe (the candidate itself).
std::vector<double> channel_probes(const ReduceChannel& c, std::vector<size_t>* at) {
  const int inner = interior_probes(*c.curve);
  const size_t m = c.samples.size();
  std::vector<double> p;
  p.reserve(m * size_t(1 + std::max(inner, 1)));
  at->resize(m);
  for (size_t i = 0; i < m; ++i) {
    (*at)[i] = p.size();
    p.push_back(c.samples[i]);
    if (i + 1 == m) break;
    const double a = c.samples[i], b = c.samples[i + 1];
    if (inner < 0 && std::nextafter(b, a) > a) p.push_back(std::nextafter(b, a));
    for (int k = 1; k <= inner; ++k) p.push_back(a + (b - a) * k / (inner + 1));
  }
  return p;
}

std::vector<float> truth_at(const ReduceChannel& c, std::span<const double> probes) {
  const std::vector<double> held = anim::held_times(*c.curve, probes);
  std::vector<float> v(probes.size() * size_t(c.curve->width));
  interp::SampleJob{c.curve, held, v, {}}.run();
  return v;
}

// The value the segment of kept candidates a..b plays at written time t (glTF Appendix C).
void play_segment(const ReduceChannel& c, size_t a, size_t b, double t, bool other_form, float* out) {
  const int w = c.curve->width;
  const bool rotation = c.curve->kind == interp::Kind::Rotation;
  const double t0 = c.times[a], t1 = c.times[b], h = t1 - t0, s = std::clamp((t - t0) / h, 0.0, 1.0);
  double q[64];
  const size_t stride = c.output == Interpolation::CubicSpline ? 3 * size_t(w) : size_t(w);
  const size_t at = c.output == Interpolation::CubicSpline ? size_t(w) : 0;
  const float* va = &c.values[a * stride + at];
  const float* vb = &c.values[b * stride + at];
  if (c.output == Interpolation::Step) {
    std::memcpy(out, s < 1 ? va : vb, sizeof(float) * size_t(w));
    return;
  }
  if (c.output == Interpolation::CubicSpline) {
    // glTF Appendix C: (2s^3-3s^2+1) v_a + (s^3-2s^2+s) h b_a + (-2s^3+3s^2) v_b + (s^3-s^2) h a_b
    const float* out_a = &c.values[a * stride + 2 * size_t(w)];
    const float* in_b = &c.values[b * stride];
    const double s2 = s * s, s3 = s2 * s;
    for (int k = 0; k < w; ++k)
      q[k] = (2 * s3 - 3 * s2 + 1) * va[k] + (s3 - 2 * s2 + s) * h * out_a[k] + (-2 * s3 + 3 * s2) * vb[k] +
             (s3 - s2) * h * in_b[k];
  } else if (rotation) {
    // Shortest-path slerp (glTF Appendix C).
    double d = 0;
    for (int k = 0; k < 4; ++k) d += double(va[k]) * vb[k];
    const double sign = d < 0 ? -1 : 1, cosw = std::min(1.0, std::fabs(d));
    double wa = 1 - s, wb = s;
    if (cosw < 1 - 1e-12) {
      const double omega = std::acos(cosw), so = std::sin(omega);
      wa = std::sin((1 - s) * omega) / so;
      wb = std::sin(s * omega) / so;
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

  bool operator()(size_t a, size_t b) const {
    const int w = c.curve->width;
    float played[64], other[64];
    if (tol == 0) {
      const size_t stride = c.output == Interpolation::CubicSpline ? 3 * size_t(w) : size_t(w);
      for (size_t k = a + 1; k < b; ++k) {
        const float* want = &c.values[k * stride];
        play_segment(c, a, b, c.times[k], false, played);
        play_segment(c, a, b, c.times[k], true, other);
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
      play_segment(c, a, b, probes[p] - shift, false, played);
      if (difference(metric, played, &truth[p * size_t(w)], w) > tol) return false;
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
std::vector<uint32_t> reduce_channel(const ReduceChannel& c, double tol, double shift) {
  if (c.output == Interpolation::Step) return step_keys(c);
  std::vector<size_t> at;
  const std::vector<double> probes = channel_probes(c, &at);
  const std::vector<float> truth = tol > 0 ? truth_at(c, probes) : std::vector<float>();
  const SegmentCheck ok{c, probes, at, truth, tol, metric_of(*c.track), shift};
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

// The kept candidates as a player decodes them: quantized, then hemisphere-aligned.
void write_kept(ReduceChannel& c) {
  const size_t per = size_t(c.curve->width) * (c.output == Interpolation::CubicSpline ? 3 : 1);
  c.written.resize(c.kept.size() * per);
  for (size_t i = 0; i < c.kept.size(); ++i)
    std::memcpy(&c.written[i * per], &c.values[c.kept[i] * per], sizeof(float) * per);
  if (c.output == Interpolation::CubicSpline && !c.kept.empty()) {
    // glTF: the first in-tangent and the last out-tangent are unused and should be zero.
    std::fill_n(c.written.begin(), c.curve->width, 0.f);
    std::fill_n(c.written.end() - c.curve->width, c.curve->width, 0.f);
  }
  c.filtered = c.quaternion_filter && quaternion_filter_keys(c.written, c.output);
  if (c.filtered) return;
  if (c.quantize_bits) quantize_in_place(c.written, c.quantize_bits, c.quantize_signed);
  if (c.curve->kind == interp::Kind::Rotation) align_rotations(c.written, c.output);
}

// What a node's error means for each of its channels.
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

// Plays the truth and the written keys at every probe, composes both down the hierarchy and
// measures each node's virtual points (and each weights channel): the errors of the written file.
struct WorldCheck {
  const anim::Rig& rig;
  const Sensitivity& sens;
  std::span<ReduceChannel> channels;
  double shift;

  void run(std::vector<double>* node_error, std::vector<double>* weights_error) const {
    std::vector<double> probes;
    std::vector<size_t> at;
    for (const ReduceChannel& c : channels) {
      const std::vector<double> p = channel_probes(c, &at);
      probes.insert(probes.end(), p.begin(), p.end());
    }
    std::sort(probes.begin(), probes.end());
    probes.erase(std::unique(probes.begin(), probes.end()), probes.end());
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
    for (size_t from = 0; from < probes.size(); from += kChunk)
      chunk(std::span<const double>(probes).subspan(from, std::min(kChunk, probes.size() - from)), players, node_error,
            weights_error);
  }

  void chunk(std::span<const double> times, const std::vector<interp::Curve>& players, std::vector<double>* node_error,
             std::vector<double>* weights_error) const {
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
    for (size_t k = 0; k < times.size(); ++k)
      for (size_t n = 0; n < rig.nodes.size(); ++n) {
        const glm::dmat4 a(pt[k].world[n]), b(pw[k].world[n]);
        double e = 0;
        for (int j = 0; j < 4; ++j) {
          const glm::dvec4 p(sens.points[n * 4 + j], 1);
          e = std::max(e, glm::length(glm::dvec3(a * p) - glm::dvec3(b * p)));
        }
        (*node_error)[n] = std::max((*node_error)[n], e);
      }
  }
};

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

bool ReduceJob::run() const {
  if (!validate().empty()) return false;
  ReduceResult& r = *result;
  r = ReduceResult{};
  const ReduceSettings& s = settings;
  const Sensitivity sens = sensitivity(*rig, s.point_distance);
  const size_t nodes = rig->nodes.size(), count = channels.size();
  // A node's budget is shared by its TRS channels that move (a constant one costs nothing).
  std::map<int, int> sharing;
  for (const ReduceChannel& c : channels)
    if (c.track->path != anim::Path::Weights && moves(c)) ++sharing[c.track->node];
  std::vector<double> budget(nodes, s.max_error), wtol(count, s.max_error_weights);
  auto tolerance = [&](size_t i) {
    const ReduceChannel& c = channels[i];
    if (c.track->path == anim::Path::Weights) return wtol[i];
    return s.max_error == 0 ? 0.0 : channel_tolerance(c, sens, budget[size_t(c.track->node)], sharing[c.track->node], 0);
  };
  for (size_t i = 0; i < count; ++i) channels[i].dropped = s.drop_constant && holds_rest(channels[i], *rig, tolerance(i));

  // keep_all: every candidate (the unreduced bake); otherwise the channel's reduction at its
  // current tolerance.
  auto reduce = [&](size_t i, bool keep_all) {
    ReduceChannel& c = channels[i];
    c.kept.clear();
    c.written.clear();
    if (c.dropped) return;
    if (keep_all) {
      for (size_t k = 0; k < c.samples.size(); ++k) c.kept.push_back(uint32_t(k));
    } else {
      c.kept = reduce_channel(c, tolerance(i), s.shift);
    }
    write_kept(c);
  };
  std::vector<double> node_error, weights_error;
  auto check = [&] { WorldCheck{*rig, sens, channels, s.shift}.run(&node_error, &weights_error); };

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
    check();
    std::vector<double> node_bound(nodes), weights_bound(count);
    for (size_t n = 0; n < nodes; ++n) {
      node_bound[n] = std::max(s.max_error, node_error[n]);
      if (node_error[n] > s.max_error) r.held = false;
    }
    for (size_t i = 0; i < count; ++i) {
      weights_bound[i] = std::max(s.max_error_weights, weights_error[i]);
      if (weights_error[i] > s.max_error_weights) r.held = false;
    }
    // Then reduce, play back, compose and adjust: a node over its bound shrinks its budget and
    // its ancestors'; a node whose whole subtree is well under gets more (its tolerance came from
    // the farthest point it can move, a bound rarely reached), while passes remain to check that.
    std::vector<char> dirty(count, 1), settled(nodes, 0);
    for (r.passes = 1;; ++r.passes) {
      const bool last = r.passes > kMaxPasses;
      for (size_t i = 0; i < count; ++i)
        if (dirty[i]) reduce(i, last);
      check();
      if (last) break;
      std::vector<char> changed(nodes, 0);
      for (size_t n = 0; n < nodes; ++n) {
        if (!(node_error[n] > node_bound[n])) continue;
        const double f = std::clamp(0.9 * node_bound[n] / node_error[n], 0.1, 0.9);
        for (int a = int(n); a >= 0; a = rig->nodes[size_t(a)].parent) {
          budget[size_t(a)] *= f;
          changed[size_t(a)] = settled[size_t(a)] = 1;  // once over, a budget only shrinks
        }
      }
      std::vector<double> subtree(node_error);
      for (auto it = rig->order.rbegin(); it != rig->order.rend(); ++it)
        if (const int p = rig->nodes[size_t(*it)].parent; p >= 0) subtree[size_t(p)] = std::max(subtree[size_t(p)], subtree[size_t(*it)]);
      if (r.passes + 2 <= kMaxPasses)
        for (size_t n = 0; n < nodes; ++n)
          if (!settled[n] && subtree[n] < 0.6 * s.max_error && budget[n] < 16 * s.max_error) {
            budget[n] *= subtree[n] > 0 ? std::min(2.0, 0.8 * s.max_error / subtree[n]) : 2.0;
            changed[n] = 1;
          }
      bool any = false;
      for (size_t i = 0; i < count; ++i) {
        const ReduceChannel& c = channels[i];
        if (c.dropped) continue;
        if (c.track->path != anim::Path::Weights) {
          dirty[i] = changed[size_t(c.track->node)];
        } else if ((dirty[i] = weights_error[i] > weights_bound[i])) {
          wtol[i] *= std::clamp(0.9 * weights_bound[i] / weights_error[i], 0.1, 0.9);
        }
        any = any || dirty[i];
      }
      if (!any) break;
    }
  }
  for (size_t i = 0; i < count; ++i) {
    ReduceChannel& c = channels[i];
    c.error = c.track->path == anim::Path::Weights ? weights_error[i] : node_error[size_t(c.track->node)];
  }
  for (size_t n = 0; n < node_error.size(); ++n)
    if (node_error[n] > r.max_error) r.max_error = node_error[n], r.worst_node = int(n);
  return true;
}

}  // namespace bake
