// Clip tools: splits as named ranges, the loop blend and root motion as track transforms (clip.h).
#include "bake/clip.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

#include "anim/curves.h"
#include "anim/pose.h"
#include "bake/bake.h"
#include "io/error.h"
#include "io/text.h"
#include "math/quat.h"

namespace bake {

namespace {

constexpr double kDegrees = 57.295779513082320876798;

bool parse_number(const std::string& text, double* v) {
  size_t used = 0;
  try {
    *v = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used > 0 && used == text.size() && std::isfinite(*v);
}

// "1.5" seconds or "45f" frames of fps.
bool parse_time(std::string text, double fps, double* seconds) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.erase(text.begin());
  const bool frames = !text.empty() && text.back() == 'f';
  if (frames) text.pop_back();
  if (!parse_number(text, seconds)) return false;
  if (frames) *seconds /= fps;
  return true;
}


// "" or why name cannot name an animation: empty, control characters, or not UTF-8.
std::string bad_name(const std::string& name) {
  if (name.empty()) return "the name is empty";
  for (size_t i = 0; i < name.size();) {
    const unsigned char c = static_cast<unsigned char>(name[i]);
    if (c < 0x20 || c == 0x7f) return "the name has a control character";
    const size_t len = c < 0x80 ? 1 : (c >> 5) == 6 ? 2 : (c >> 4) == 14 ? 3 : (c >> 3) == 30 ? 4 : 0;
    if (len == 0 || i + len > name.size()) return "the name is not UTF-8";
    for (size_t k = 1; k < len; ++k)
      if ((static_cast<unsigned char>(name[i + k]) >> 6) != 2) return "the name is not UTF-8";
    i += len;
  }
  return "";
}

Split make_split(const std::string& name, double start, double end, const std::string& origin) {
  Split s;
  s.name = name;
  s.start = float_time(start);
  s.end = float_time(end);
  s.origin = origin;
  return s;
}

// Figures for the sidecar: 7 digits, and what is zero up to rounding written as 0.
double tidy(double v) { return std::fabs(v) < 1e-12 ? 0 : io::rounded(v, 7); }

glm::dquat pure(const glm::dvec3& v) { return glm::dquat(0, v.x, v.y, v.z); }
glm::dvec3 vec(const glm::dquat& q) { return glm::dvec3(q.x, q.y, q.z); }
// exp of the pure quaternion (0, v): (cos |v|, sin |v| v / |v|).
glm::dquat qexp(const glm::dvec3& v) {
  const double a = glm::length(v);
  if (a < 1e-300) return glm::dquat(1, v.x, v.y, v.z);
  const double s = std::sin(a) / a;
  return glm::dquat(std::cos(a), s * v.x, s * v.y, s * v.z);
}
// log of a unit quaternion with w >= 0: axis * angle / 2.
glm::dvec3 qlog(const glm::dquat& q) {
  const glm::dvec3 v = vec(q);
  const double s = glm::length(v);
  if (s < 1e-300) return v;
  return v * (std::atan2(s, q.w) / s);
}

}  // namespace

double float_time(double t) {
  // Through a volatile: GCC 12 at -O3 drops the pair of conversions when it vectorizes two
  // adjacent stores of double(float(x)) (seen in parse_split: both ends stored unrounded).
  volatile float f = float(t);
  return double(f);
}

Split parse_split(const std::string& text, double fps) {
  const std::string origin = "--split " + text;
  const size_t eq = text.rfind('=');
  const std::string usage = origin + ": expected NAME=START:END in seconds or NAME=F1-F2f in frames, e.g. --split run=1.5:2.5";
  if (eq == std::string::npos) throw io::UsageError(usage);
  const std::string name = text.substr(0, eq), range = text.substr(eq + 1);
  double start = 0, end = 0;
  if (!range.empty() && range.back() == 'f' && range.find(':') == std::string::npos) {
    const size_t dash = range.find('-', 1);
    if (dash == std::string::npos || !parse_time(range.substr(0, dash) + "f", fps, &start) ||
        !parse_time(range.substr(dash + 1), fps, &end))
      throw io::UsageError(usage);
  } else {
    const size_t colon = range.find(':');
    if (colon == std::string::npos || !parse_time(range.substr(0, colon), fps, &start) ||
        !parse_time(range.substr(colon + 1), fps, &end))
      throw io::UsageError(usage);
  }
  return make_split(name, start, end, origin);
}

std::vector<Split> read_split_file(const std::string& path, double fps) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::UsageError("--split-file " + path + ": cannot read it");
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  std::vector<Split> splits;
  const bool json = path.size() > 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  if (json) {
    io::Json j;
    try {
      j = io::Json::parse(all);
    } catch (const std::exception& e) {
      throw io::UsageError(path + ": not JSON: " + e.what());
    }
    const io::Json* list = j.is_object() && j.contains("clips") ? &j["clips"] : &j;
    if (!list->is_array()) throw io::UsageError(path + ": expected an array of {\"name\", \"start\", \"end\"} (or {\"clips\": [...]})");
    for (size_t i = 0; i < list->size(); ++i) {
      const io::Json& c = (*list)[i];
      const std::string place = path + ": clips[" + std::to_string(i) + "]";
      if (!c.is_object() || !c.contains("name") || !c["name"].is_string() || !c.contains("start") || !c.contains("end"))
        throw io::UsageError(place + ": needs \"name\" (a string), \"start\" and \"end\" (seconds, or \"Nf\" frames)");
      double t[2];
      for (int k = 0; k < 2; ++k) {
        const io::Json& v = c[k ? "end" : "start"];
        if (!(v.is_number() ? (t[k] = v.get<double>(), std::isfinite(t[k])) : v.is_string() && parse_time(v.get<std::string>(), fps, &t[k])))
          throw io::UsageError(place + "." + (k ? "end" : "start") + ": expected seconds or \"Nf\" frames");
      }
      splits.push_back(make_split(c["name"].get<std::string>(), t[0], t[1], place));
    }
    return splits;
  }
  std::istringstream lines(all);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string place = path + ":" + std::to_string(number);
    if (line.find_first_not_of(" \t") == std::string::npos || line[line.find_first_not_of(" \t")] == '#') continue;
    std::vector<std::string> fields;
    std::stringstream fs(line);
    for (std::string f; std::getline(fs, f, ',');) fields.push_back(f);
    double start = 0, end = 0;
    const bool times = fields.size() == 3 && parse_time(fields[1], fps, &start) && parse_time(fields[2], fps, &end);
    if (!times && splits.empty() && number == 1 && fields.size() == 3) continue;  // a header: name,start,end
    if (!times) throw io::UsageError(place + ": expected NAME,START,END (seconds, or frames as 45f)");
    std::string name = fields[0];
    while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
    name.erase(0, std::min(name.size(), name.find_first_not_of(" \t")));
    splits.push_back(make_split(name, start, end, place));
  }
  if (splits.empty()) throw io::UsageError(path + ": no splits in it (lines of NAME,START,END)");
  return splits;
}

std::string validate_clip(const Settings& s) {
  const ClipSettings& c = s.clip;
  std::set<std::string> names;
  for (const Split& sp : c.splits) {
    if (std::string why = bad_name(sp.name); !why.empty()) return sp.origin + ": " + why;
    if (!names.insert(sp.name).second) return sp.origin + ": the name " + sp.name + " is given twice (names must be unique)";
    if (!(sp.start >= 0) || !std::isfinite(sp.end)) return sp.origin + ": needs finite times, START >= 0";
    if (!(sp.end > sp.start)) return sp.origin + ": END must be after START";
  }
  if (!c.splits.empty() && s.has_range) return "--split and --range exclude each other (a split is a named range)";
  if (c.keep_source && c.splits.empty()) return "--keep-source goes with --split";
  if (!(c.loop_blend >= 0) || !std::isfinite(c.loop_blend)) return "--loop-blend takes seconds > 0";
  if (c.loop_blend > 0 && s.curves.loop_period > 0)
    return "--loop-blend and --loop-period exclude each other: the blend closes the clip over its own range";
  if (!c.root.empty() && c.root_motion == RootMotion::Keep) return "--root goes with --root-motion in-place or in-place-yaw";
  return "";
}

std::vector<ClipCut> clip_cuts(const io::Document& d, const std::vector<anim::ClipOutline>& clips,
                               const std::vector<char>& selected, const Settings& s, std::vector<Settings>* storage) {
  std::vector<ClipCut> cuts;
  const std::vector<Split>& splits = s.clip.splits;
  const std::string file = io::display_name(d);
  const size_t chosen = size_t(std::count(selected.begin(), selected.end(), char(1)));
  if (!splits.empty() && chosen != 1)
    throw io::UsageError(file + ": --split cuts one animation and " + std::to_string(chosen) +
                         " are selected: name it with --animation");
  storage->reserve(storage->size() + splits.size());
  for (const anim::ClipOutline& clip : clips) {
    const bool cut = !splits.empty() && selected[size_t(clip.index)];
    if (!cut || s.clip.keep_source) cuts.push_back({clip.index, clip.name, "", &s});
    if (!cut) continue;
    for (const Split& sp : splits) {
      const std::string aplace = anim::animation_place(clip.index, clip.name);
      // The end may pass the last key by float rounding of a frame count (30f at 30 fps), not more.
      if (!clip.has_times || sp.start >= clip.end || sp.end > clip.end + 1e-6 * std::max(1.0, clip.end))
        throw io::UsageError(file + ": " + sp.origin + ": " + io::number(sp.start, 6) + " .. " + io::number(sp.end, 6) +
                             " s is past the end of " + aplace + " (" + io::number(clip.start, 6) + " .. " +
                             io::number(clip.end, 6) + " s)");
      for (const anim::ClipOutline& other : clips)
        if ((other.index != clip.index || s.clip.keep_source) && other.name == sp.name)
          throw io::UsageError(file + ": " + sp.origin + ": the name " + sp.name + " is taken by " +
                               anim::animation_place(other.index, other.name) + "; choose another");
      Settings& one = storage->emplace_back(s);
      one.has_range = true;
      one.range_start = sp.start;
      one.range_end = std::min(sp.end, std::max(sp.start, clip.end));
      cuts.push_back({clip.index, sp.name, clip.name, &one});
    }
  }
  return cuts;
}

ClipPlan plan_clip(const io::Document& d, const anim::ClipOutline& clip, const Settings& s) {
  ClipPlan p;
  if (s.clip.root_motion == RootMotion::Keep) return p;
  const std::string file = io::display_name(d);
  const anim::Rig rig = anim::read_rig(d);
  const int n = int(rig.nodes.size());
  if (!s.clip.root.empty()) {
    for (int i = 0; i < n && p.root < 0; ++i)
      if (rig.nodes[size_t(i)].name == s.clip.root) p.root = i;
    double index = -1;
    if (p.root < 0 && parse_number(s.clip.root, &index) && index >= 0 && index < n && index == std::floor(index))
      p.root = int(index);
    if (p.root < 0) throw io::UsageError(file + ": --root " + s.clip.root + ": no node of that name or index");
  }
  auto depth = [&](int node) {
    int k = 0;
    for (int q = node; q >= 0 && k <= n; q = rig.nodes[size_t(q)].parent) ++k;
    return k;
  };
  auto higher = [&](int a, int b) { return b < 0 || depth(a) < depth(b) || (depth(a) == depth(b) && a < b); };
  const std::vector<int>* joints = rig.skins.empty() || rig.skins[0].joints.empty() ? nullptr : &rig.skins[0].joints;
  if (p.root < 0 && joints) {
    // The top joint of the first skin that this animation moves (a static helper joint above the
    // hips, as Fox's _rootJoint, moves nothing), else the top joint itself.
    for (const anim::ChannelOutline& c : clip.channels)
      if ((c.path == "translation" || c.path == "rotation") && std::find(joints->begin(), joints->end(), c.node) != joints->end() &&
          higher(c.node, p.root))
        p.root = c.node;
    for (int j : *joints)
      if (p.root < 0 && std::find(joints->begin(), joints->end(), rig.nodes[size_t(j)].parent) == joints->end()) p.root = j;
  }
  if (p.root < 0)  // the top animated node: the least deep, then the lowest index
    for (const anim::ChannelOutline& c : clip.channels)
      if (c.node >= 0 && c.node < n && higher(c.node, p.root)) p.root = c.node;
  if (p.root < 0) return p;
  const int parent = rig.nodes[size_t(p.root)].parent;
  if (parent >= 0) {
    const glm::dmat4 world(anim::rest_pose(rig).world[size_t(parent)]);
    p.parent = glm::dmat3(world);
    p.parent_rotation = math::matrix_to_quat(glm::dmat3(glm::normalize(p.parent[0]), glm::normalize(p.parent[1]), glm::normalize(p.parent[2])));
    for (const anim::ChannelOutline& c : clip.channels)
      for (int q = parent; q >= 0; q = rig.nodes[size_t(q)].parent)
        if (c.node == q) p.parent_animated = true;
  }
  return p;
}

namespace {

// The clip tools' own view of the track: the chosen curve as the bake would build it.
std::string source_curve(const anim::Track& track, const Settings& s, interp::Curve* curve) {
  anim::CurveSettings curves = s.curves;
  curves.options.sample_rate = s.fps;
  curves.options.keep_key_signs = false;  // continuous quaternions: derivatives across keys
  std::string why = anim::build_track_curve(track, curves, curve);
  if (!why.empty() && curves.loop != anim::CurveSettings::Loop::Off) {
    curves.loop = anim::CurveSettings::Loop::Off;  // --loop on without a closing key: the blend closes it
    curves.loop_period = 0;
    why = anim::build_track_curve(track, curves, curve);
  }
  return why;
}

// Values and per-second derivatives of curve at times; in: just before each time (the incoming side).
void sample(const interp::Curve& curve, std::span<const double> times, std::vector<float>* v, std::vector<float>* in,
            std::vector<float>* out) {
  const size_t n = times.size(), w = size_t(curve.width);
  const std::vector<double> at = anim::held_times(curve, times);
  std::vector<double> before(n);
  for (size_t i = 0; i < n; ++i) before[i] = i > 0 && at[i] <= before[i - 1] ? before[i - 1] : std::nextafter(at[i], -INFINITY);
  v->assign(n * w, 0);
  out->assign(n * w, 0);
  in->assign(n * w, 0);
  std::vector<float> scratch(n * w);
  interp::SampleJob job{&curve, at, *v, *out};
  interp::SampleJob left{&curve, before, scratch, *in};
  job.run();
  left.run();
}

}  // namespace

bool BlendJob::validate() const {
  const size_t n = times.size() * size_t(width);
  return times.size() >= 2 && width > 0 && (!rotation || width == 4) && seconds > 0 && values.size() == n &&
         in.size() == n && out.size() == n && gap && slope_gap;
}

bool BlendJob::run() const {
  if (!validate()) return false;
  const double A = times.front(), B = times.back();
  const double S = std::min(seconds, B - A), t0 = B - S;
  rotation ? run_rotation(t0, S) : run_vector(t0, S);
  // The seam, bit for bit: the last key is the first (a rotation may close on its negation, the
  // same rotation, to stay continuous with the key before it) and so is its incoming slope.
  const size_t w = size_t(width), last = (times.size() - 1) * w;
  float sign = 1;
  if (rotation) {
    double dot = 0;
    for (size_t c = 0; c < w; ++c) dot += double(values[last + c]) * values[c];
    sign = dot < 0 ? -1.f : 1.f;
  }
  for (size_t c = 0; c < w; ++c) {
    values[last + c] = sign * values[c];
    in[last + c] = sign * out[c];
  }
  return true;
}

void BlendJob::run_vector(double t0, double S) const {
  const size_t w = size_t(width), n = times.size(), last = (n - 1) * w;
  std::vector<double> D(w), Dp(w);
  double g = 0, gp = 0;
  for (size_t c = 0; c < w; ++c) {
    D[c] = double(values[last + c]) - values[c];
    Dp[c] = double(in[last + c]) - out[c];
    g = weights ? std::max(g, std::fabs(D[c])) : g + D[c] * D[c];
    gp = weights ? std::max(gp, std::fabs(Dp[c])) : gp + Dp[c] * Dp[c];
  }
  *gap = weights ? g : std::sqrt(g);
  *slope_gap = weights ? gp : std::sqrt(gp);
  for (size_t k = 0; k < n; ++k) {
    const double u = (times[k] - t0) / S;
    if (!(u > 0)) continue;
    const double wv = u * u * (3 - 2 * u), wd = 6 * u * (1 - u) / S;  // smoothstep and d/dt
    const double hv = S * u * u * (u - 1), hd = u * (3 * u - 2);      // S h11(u) and d/dt
    for (size_t c = 0; c < w; ++c) {
      values[k * w + c] = float(values[k * w + c] - wv * D[c] - hv * Dp[c]);
      in[k * w + c] = float(in[k * w + c] - wd * D[c] - hd * Dp[c]);
      out[k * w + c] = float(out[k * w + c] - wd * D[c] - hd * Dp[c]);
    }
  }
}

void BlendJob::run_rotation(double t0, double S) const {
  const size_t n = times.size(), last = (n - 1) * 4;
  const glm::dquat qa = math::dquat_from_gltf(&values[0]), qb = math::dquat_from_gltf(&values[last]);
  const glm::dquat da = math::dquat_from_gltf(&out[0]), db = math::dquat_from_gltf(&in[last]);
  glm::dquat delta = qa * glm::conjugate(qb);  // takes q(B) to q(A)
  if (delta.w < 0) delta = -delta;
  const glm::dvec3 L = qlog(delta);
  // Angular velocity (q' = 1/2 w q): its gap once the end is turned onto the start.
  const glm::dvec3 wa = 2.0 * vec(da * glm::conjugate(qa)), wb = 2.0 * vec(db * glm::conjugate(qb));
  const glm::dvec3 V = 0.5 * (wa - math::rotate(delta, wb));
  *gap = 2 * glm::length(L) * kDegrees;
  *slope_gap = 2 * glm::length(V) * kDegrees;
  for (size_t k = 0; k < n; ++k) {
    const double u = (times[k] - t0) / S;
    if (!(u > 0)) continue;
    const double wv = u * u * (3 - 2 * u), wd = 6 * u * (1 - u) / S;
    const double hv = S * u * u * (u - 1), hd = u * (3 * u - 2);
    const glm::dquat e1 = qexp(hv * V), e2 = qexp(wv * L), e = e1 * e2;
    const glm::dquat de = hd * (pure(V) * e) + wd * (e1 * pure(L) * e2);  // d/dt exp(hV) exp(wL)
    const glm::dquat q = math::dquat_from_gltf(&values[k * 4]);
    math::dquat_to_gltf(e * q, &values[k * 4]);
    for (std::span<float> d : {in, out}) {
      const glm::dquat dq = math::dquat_from_gltf(&d[k * 4]);
      math::dquat_to_gltf(de * q + e * dq, &d[k * 4]);
    }
  }
}

namespace {

// The turn about the world up axis: 2 atan2(y, w) of the world rotation (its twist about +Y).
double yaw_of(const glm::dquat& world) { return 2 * std::atan2(world.y, world.w); }

// --root-motion in-place-yaw on dense samples: q -> P^-1 Y(-(psi - psi(A))) P q, P the parent's
// world rotation, psi the yaw of P q unwrapped along the samples; derivatives follow by the
// product rule (Y' = -psi'/2 (0, 0, 1, 0) Y, psi' = 2 (w y' - y w') / (w^2 + y^2)).
void remove_yaw(std::span<float> values, std::span<float> in, std::span<float> out, const glm::dquat& P) {
  const size_t n = values.size() / 4;
  double psi0 = 0, prev = 0;
  for (size_t k = 0; k < n; ++k) {
    const glm::dquat q = math::dquat_from_gltf(&values[k * 4]), qw = P * q;
    double psi = yaw_of(qw);
    if (k > 0) psi += 2 * M_PI * std::round((prev - psi) / (2 * M_PI));
    prev = psi;
    if (k == 0) psi0 = psi;
    const double a = -(psi - psi0) / 2;
    const glm::dquat Y(std::cos(a), 0, std::sin(a), 0), Pi = glm::conjugate(P);
    const double r2 = qw.w * qw.w + qw.y * qw.y;
    for (std::span<float> d : {in, out}) {
      const glm::dquat dq = math::dquat_from_gltf(&d[k * 4]), dw = P * dq;
      const double psid = r2 > 1e-12 ? 2 * (qw.w * dw.y - qw.y * dw.w) / r2 : 0;
      const glm::dquat dY = (-psid / 2) * (glm::dquat(0, 0, 1, 0) * Y);
      math::dquat_to_gltf(Pi * (dY * qw + Y * dw), &d[k * 4]);
    }
    math::dquat_to_gltf(Pi * Y * qw, &values[k * 4]);
  }
}

// Consecutive quaternions on one hemisphere (negation is exact and the same rotation).
void align(std::span<float> values, std::span<float> in, std::span<float> out) {
  for (size_t k = 4; k < values.size(); k += 4) {
    double dot = 0;
    for (size_t c = 0; c < 4; ++c) dot += double(values[k + c]) * values[k - 4 + c];
    if (dot < 0)
      for (size_t c = 0; c < 4; ++c) values[k + c] = -values[k + c], in[k + c] = -in[k + c], out[k + c] = -out[k + c];
  }
}

// The root's horizontal travel out of its translation keys: t -> t - M (t - t(A)) with
// M = P^-1 H P (P the parent's world linear part, H the projection on the ground plane, +Y up).
// A linear map of values and tangents, so every curve of the keys maps the same way, exactly.
void remove_travel(anim::Track* track, const Plan& plan, const Settings& s, const interp::Curve& curve, ClipEdit* edit) {
  const glm::dmat3 P = plan.clip.parent, H(1, 0, 0, 0, 0, 0, 0, 0, 1);
  if (std::fabs(glm::determinant(P)) < 1e-12) return;
  const glm::dmat3 M = glm::inverse(P) * H * P;
  const Grid frames = make_grid(plan.start, plan.end, s.fps, plan.shift);
  std::vector<float> v(frames.samples.size() * 3);
  const std::vector<double> at = anim::held_times(curve, frames.samples);
  interp::SampleJob job{&curve, at, v, {}};
  job.run();
  const glm::dvec3 t0(v[0], v[1], v[2]);
  auto map = [&](std::span<float> keys, bool tangent) {
    for (size_t k = 0; k + 2 < keys.size(); k += 3) {
      const glm::dvec3 t(keys[k], keys[k + 1], keys[k + 2]);
      const glm::dvec3 r = t - M * (tangent ? t : t - t0);
      keys[k] = float(r.x), keys[k + 1] = float(r.y), keys[k + 2] = float(r.z);
    }
  };
  map(track->values.edit(), false);
  map(track->in_tangents.edit(), true);
  map(track->out_tangents.edit(), true);
  edit->root = true;
  edit->times = frames.times;
  for (size_t k = 0; k < frames.samples.size(); ++k) {
    const glm::dvec3 r = H * (P * (glm::dvec3(v[k * 3], v[k * 3 + 1], v[k * 3 + 2]) - t0));
    edit->removed.insert(edit->removed.end(), {r.x, r.y, r.z});
  }
}

// The yaw in-place-yaw takes out, at the clip's frames (degrees, unwrapped), for the report.
void removed_yaw(const interp::Curve& curve, const Plan& plan, const Settings& s, ClipEdit* edit) {
  const Grid frames = make_grid(plan.start, plan.end, s.fps, plan.shift);
  std::vector<float> v, in, out;
  sample(curve, frames.samples, &v, &in, &out);
  edit->root = true;
  edit->times = frames.times;
  double psi0 = 0, prev = 0;
  for (size_t k = 0; k < frames.samples.size(); ++k) {
    double psi = yaw_of(plan.clip.parent_rotation * math::dquat_from_gltf(&v[k * 4]));
    if (k > 0) psi += 2 * M_PI * std::round((prev - psi) / (2 * M_PI));
    prev = psi;
    if (k == 0) psi0 = psi;
    edit->removed.push_back((psi - psi0) * kDegrees);
  }
}

// The dense track's curve is glTF playback of its own keys (auto), looping when it closes.
void play_own_keys(anim::Path path, Settings* out) {
  switch (path) {
    case anim::Path::Translation: out->curves.translation.reset(); break;
    case anim::Path::Rotation: out->curves.rotation.reset(); break;
    case anim::Path::Scale: out->curves.scale.reset(); break;
    case anim::Path::Weights: out->curves.weights.reset(); break;
    case anim::Path::Pointer: break;
  }
  out->curves.loop_period = 0;
}

// yaw and/or loop-blend: the track replaced by dense keys of its curve (the clip's frames and its
// own keys inside it) with the yaw taken out and the loop's ends blended; false when there are
// fewer than two such times (the track stays as it is).
bool densify(anim::Track* track, const interp::Curve& curve, const Plan& plan, const Settings& s, const io::Document& d,
             const std::string& cplace, bool yaw, bool blend, ClipEdit* edit) {
  const std::string file = io::display_name(d);
  const ClipSettings& c = s.clip;
  const bool step = curve.mode == interp::Mode::Step;
  // The frames of the clip and the track's own keys inside it, as float times.
  // They count against the document's memory bound (times, values, two tangents, scratch).
  const double samples = frame_count(plan.start, plan.end, s.fps) + double(track->key_count());
  if (!(samples < 1e12) || !io::spend(d, uint64_t(samples * (24 + 16 * double(track->width)))))
    io::fail(file, cplace, "its clip-tool samples would pass the memory bound for a file of " + std::to_string(d.input_bytes) +
                               " bytes: lower --fps or cut a shorter clip");
  const Grid knots = merge_grids(make_grid(plan.start, plan.end, s.fps), key_grid(track->times, plan.start, plan.end));
  std::vector<double> at(knots.times.begin(), knots.times.end());
  if (at.size() < 2) return false;
  std::vector<float> values, in, outs;
  sample(curve, at, &values, &in, &outs);
  const bool rotation = track->path == anim::Path::Rotation && track->width == 4;
  if (yaw) {
    remove_yaw(values, in, outs, plan.clip.parent_rotation);
    removed_yaw(curve, plan, s, edit);
  }
  if (rotation) align(values, in, outs);
  const size_t w = size_t(track->width), last = values.size() - w;
  if (yaw && !blend && curve.loop && interp::curve_start(curve) == plan.start && interp::curve_end(curve) == plan.end) {
    // A loop stays closed bit for bit: the yaw taken out at its end is the one at its start.
    double dot = 0;
    for (size_t k = 0; k < w; ++k) dot += double(values[last + k]) * values[k];
    const float sign = dot < 0 ? -1.f : 1.f;
    for (size_t k = 0; k < w; ++k) values[last + k] = sign * values[k], in[last + k] = sign * outs[k];
  }
  if (blend) {
    double gap = -1, slope_gap = -1;
    BlendJob job{at, track->width, rotation, track->path == anim::Path::Weights, c.loop_blend, values, in, outs, &gap, &slope_gap};
    if (!job.run()) io::fail(file, cplace, "internal: loop blend failed");
    edit->gap = gap;
    edit->slope_gap = slope_gap;
    if (c.loop_blend > plan.end - plan.start)
      edit->note += std::string(edit->note.empty() ? "" : "; ") + "loop-blend: the window is the whole clip (" +
                    io::number(plan.end - plan.start, 6) + " s)";
  }
  std::fill(in.begin(), in.begin() + long(w), 0.f);  // glTF: unused end tangents are zero
  std::fill(outs.end() - long(w), outs.end(), 0.f);
  track->times = knots.times;
  track->values = std::move(values);
  track->in_tangents = step ? std::vector<float>{} : std::move(in);
  track->out_tangents = step ? std::vector<float>{} : std::move(outs);
  track->interpolation = step ? Interpolation::Step : Interpolation::CubicSpline;
  edit->dense = true;
  return true;
}

}  // namespace

const Settings& clip_track(anim::Track* track, const Plan& plan, const Settings& s, const io::Document& d,
                           const std::string& cplace, ClipEdit* edit, std::optional<Settings>* own) {
  const Settings& out = s;
  const ClipSettings& c = s.clip;
  const bool root = c.root_motion != RootMotion::Keep && track->node == plan.clip.root;  // node pointers resolve to their node and path
  const bool travel = root && track->path == anim::Path::Translation;
  const bool yaw = root && c.root_motion == RootMotion::InPlaceYaw && track->path == anim::Path::Rotation && track->width == 4;
  bool blend = c.loop_blend > 0 && track->key_count() > 0;
  if (!travel && !yaw && !blend) return out;
  edit->mode = interp::mode_name(anim::resolve_mode(*track, s.curves));
  if (track->path == anim::Path::Rotation && edit->mode == "linear") edit->mode = "slerp";
  edit->source_interpolation = io::interpolation_name(track->interpolation);
  edit->source_keys = track->key_count();
  interp::Curve curve;
  if (std::string why = source_curve(*track, s, &curve); !why.empty()) return out;  // the bake's own curve says why
  if (travel) {
    remove_travel(track, plan, s, curve, edit);
    if (plan.clip.parent_animated) edit->note = "root motion: the root's parents are animated; their rest pose sets the ground plane";
    if (!yaw && !blend) return out;
    source_curve(*track, s, &curve);
  }
  const bool step = curve.mode == interp::Mode::Step;
  if (blend && step) {
    edit->note += std::string(edit->note.empty() ? "" : "; ") + "loop-blend: a step track is not blended";
    blend = false;
  }
  if (blend && anim::loops(*track, s.curves) && curve.loop && interp::curve_start(curve) == plan.start &&
      interp::curve_end(curve) == plan.end) {
    edit->gap = edit->slope_gap = 0;  // the track loops over the clip already
    blend = false;
  }
  if (!yaw && !blend) return out;
  if (!densify(track, curve, plan, s, d, cplace, yaw, blend, edit)) return out;
  own->emplace(s);
  play_own_keys(track->path, &**own);
  return **own;
}

void finish_clip_report(const ClipEdit& edit, ChannelReport* cr, std::string* note) {
  if (edit.mode.empty()) return;
  const size_t dense_keys = cr->source_keys;
  cr->mode = edit.mode;
  cr->source_interpolation = edit.source_interpolation;
  cr->source_keys = edit.source_keys;
  cr->blend_gap = edit.gap;
  cr->blend_slope_gap = edit.slope_gap;
  if (edit.root) {
    cr->root_motion = true;
    cr->root_times = edit.times;
    cr->root_removed = edit.removed;
  }
  std::string n = edit.dense ? "clip tools: baked from " + std::to_string(dense_keys) + " samples of the chosen curve" : "";
  if (!edit.note.empty()) n += (n.empty() ? "" : "; ") + edit.note;
  if (!n.empty()) *note += (note->empty() ? "" : "; ") + n;
}

void name_splits(io::Document* doc, Result* r) {
  if (r->split_names.empty()) return;
  io::Json& anims = doc->json["animations"];
  for (const auto& [i, name] : r->split_names) {
    io::Json copy = anims[size_t(r->animations[i].source)];
    copy["name"] = name;
    r->animations[i].source = int(anims.size());
    anims.push_back(std::move(copy));
  }
}

std::string root_motion_json(const Report& report) {
  io::Json list = io::Json::array();
  for (const AnimationReport& a : report.animations) {
    const ChannelReport* t = nullptr;
    const ChannelReport* y = nullptr;
    for (const ChannelReport& c : a.channels)
      if (c.root_motion) (c.path == "rotation" ? y : t) = &c;
    if (!t && !y) continue;
    io::Json j = io::Json::object();
    j["animation"] = a.name;
    j["node"] = (t ? t : y)->node;
    j["fps"] = report.fps;
    j["duration"] = a.end - a.start;
    const RootMotionFigures f = root_motion_figures(a);
    j["distance"] = tidy(f.distance);
    j["displacement"] = {tidy(f.displacement[0]), tidy(f.displacement[1]), tidy(f.displacement[2])};
    j["average_velocity"] = {tidy(f.velocity[0]), tidy(f.velocity[1]), tidy(f.velocity[2])};
    j["yaw_degrees"] = tidy(f.yaw);
    const ChannelReport* timed = t ? t : y;
    j["times"] = timed->root_times;
    if (t) {
      io::Json tr = io::Json::array();
      for (size_t k = 0; k + 2 < t->root_removed.size(); k += 3)
        tr.push_back({tidy(t->root_removed[k]), tidy(t->root_removed[k + 1]), tidy(t->root_removed[k + 2])});
      j["translation"] = std::move(tr);
    }
    if (y) {
      io::Json yw = io::Json::array();
      for (double v : y->root_removed) yw.push_back(tidy(v));
      j["yaw"] = std::move(yw);
    }
    list.push_back(std::move(j));
  }
  io::Json out = io::Json::object();
  out["up"] = {0, 1, 0};
  out["animations"] = std::move(list);
  return out.dump(2) + "\n";
}

}  // namespace bake
