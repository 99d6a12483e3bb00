// gltf-bake diff A B: how far two files' animations are apart, in units people can judge, with
// the exit code of diff and cmp (0 within tolerance, 1 outside, 2 trouble).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "anim/curves.h"
#include "anim/pose.h"
#include "anim/read.h"
#include "bake/grid.h"
#include "cli/command.h"
#include "cli/common.h"
#include "io/error.h"
#include "io/json_util.h"
#include "io/text.h"
#include "math/quat.h"

namespace cli {
namespace {

using io::Json;

struct Side {
  io::Document doc;
  anim::Animations anims;
  anim::Rig rig;
  std::vector<std::string> node_names;
  std::map<std::string, int> name_count;  // how often each node name occurs
};

void load_side(const std::string& path, bool allow_external, bool quiet, Side* s) {
  io::LoadOptions options;
  options.allow_external_uris = allow_external;
  s->doc = io::load(path, options);
  s->anims = anim::read_animations(s->doc);
  for (const std::string& w : anim::check_problems(s->anims.problems))
    if (!quiet) std::fprintf(stderr, "gltf-bake: warning: %s\n", w.c_str());
  s->rig = anim::read_rig(s->doc);
  for (const auto& n : s->rig.nodes) {
    s->node_names.push_back(n.name);
    ++s->name_count[n.name];
  }
}

// Nodes match by name when the name is non-empty and unique in its file, else by index.
std::string node_key(const Side& s, int node) {
  const std::string& name = s.node_names[node];
  if (!name.empty() && s.name_count.at(name) == 1) return "name:" + name;
  return "index:" + std::to_string(node);
}

// A KHR_animation_pointer track on /nodes/N/path matches the plain channel it stands for.
std::string track_key(const Side& s, const anim::Track& t) {
  if (t.node < 0 || t.node >= int(s.node_names.size())) return "pointer:" + t.pointer;
  return node_key(s, t.node) + "/" + anim::path_name(t.path);
}

std::string track_label(const Side& s, const anim::Track& t) {
  if (t.node < 0 || t.node >= int(s.node_names.size())) return std::string("pointer ") + t.pointer;
  return "node " + std::to_string(t.node) + " \"" + s.node_names[t.node] + "\" " + anim::path_name(t.path);
}

// The first animation --animation names in this side's file (anim's one selector).
const anim::Clip& find_clip(const Side& s, const std::string& want, const std::string& file) {
  std::vector<std::string> names;
  for (const anim::Clip& c : s.anims.clips) names.push_back(c.name);
  return s.anims.clips[size_t(anim::select_animations(names, {want}, file).front())];
}

struct Tolerances {
  double translation = 1e-4, rotation = 1e-2, scale = 1e-4, weights = 1e-4;
  double of(anim::Path p) const {
    switch (p) {
      case anim::Path::Translation: return translation;
      case anim::Path::Rotation: return rotation;
      case anim::Path::Scale: return scale;
      default: return weights;
    }
  }
};

// Difference of one sample in the path's unit: distance, degrees, or largest absolute difference.
double difference(anim::Path path, const float* a, const float* b, int width) {
  if (path == anim::Path::Rotation)
    return math::rotation_angle_degrees(math::dquat_from_gltf(a), math::dquat_from_gltf(b));
  if (path == anim::Path::Translation || path == anim::Path::Scale) {
    double d2 = 0;
    for (int i = 0; i < 3; ++i) d2 += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
    return std::sqrt(d2);
  }
  double m = 0;
  for (int i = 0; i < width; ++i) m = std::max(m, std::fabs(double(a[i]) - b[i]));
  return m;
}

const char* unit_of(anim::Path p) {
  switch (p) {
    case anim::Path::Rotation: return "deg";
    case anim::Path::Translation: return "units";
    case anim::Path::Scale: return "scale";
    default: return "abs";
  }
}

double tidy(double v) { return io::rounded(v); }

struct Flags {
  std::string a, b, animation;
  double fps = 60;
  std::string space = "local";
  Tolerances tol;
  bool json = false;
  bool allow_external = false;
  Verbosity verbosity;
};

// One timeline: both ranges at fps, plus every source key of both, so no key's error hides between frames.
std::vector<double> common_times(const Flags& f, const anim::Clip& ca, const anim::Clip& cb, double* start, double* end) {
  *start = std::min(ca.start, cb.start);
  *end = std::max(ca.end, cb.end);
  if (std::string why = bake::check_frame_count(*start, *end, f.fps); !why.empty())
    throw io::Error(f.a + " and " + f.b + ": animation " + std::to_string(ca.index) + ": " + why);
  std::vector<double> times = bake::make_grid(*start, *end, f.fps).samples;
  for (const anim::Clip* c : {&ca, &cb})
    for (const anim::Track& t : c->tracks) times.insert(times.end(), t.times.begin(), t.times.end());
  std::sort(times.begin(), times.end());
  times.erase(std::unique(times.begin(), times.end()), times.end());
  return times;
}

// One channel of A against its match in B: the largest difference and where it is.
Json compare_channel(const Flags& f, const Side& A, const anim::Sampled& s, const anim::Sampled& o,
                     std::span<const double> times, bool* within) {
  const anim::Track& t = *s.track;
  const anim::Path path = t.path;  // a pointer at a node's TRS is judged in that path's unit
  Json ch = {{"channel", track_label(A, t)}, {"path", anim::path_name(path)}, {"unit", unit_of(path)}};
  if (t.is_property() && t.property.resolved) ch["pointer_type"] = anim::pointer_type_name(t.property.type);
  const double tol = f.tol.of(path);
  if (o.track->width != t.width) {
    ch["problem"] = "widths differ (" + std::to_string(t.width) + " and " + std::to_string(o.track->width) + ")";
    ch["within"] = false;
    *within = false;
    return ch;
  }
  double worst = 0, at = times.empty() ? 0 : times[0];
  for (size_t i = 0; i < times.size(); ++i) {
    double d = difference(path, &s.values[i * t.width], &o.values[i * t.width], t.width);
    if (d > worst) worst = d, at = times[i];
  }
  ch["max"] = tidy(worst);
  ch["at"] = tidy(at);
  ch["tolerance"] = tol;
  ch["within"] = worst <= tol;
  *within = *within && worst <= tol;
  return ch;
}

// World positions of every node both files have, composed down each file's own hierarchy.
Json compare_world(const Flags& f, const Side& A, std::span<const anim::Sampled> sa, const Side& B,
                   std::span<const anim::Sampled> sb, std::span<const double> times, bool* within) {
  std::vector<anim::Pose> pa(times.size()), pb(times.size());
  anim::PoseJob ja{&A.rig, sa, pa}, jb{&B.rig, sb, pb};
  if (std::string why = ja.validate(); !why.empty()) throw io::Error(f.a + ": " + why);
  if (std::string why = jb.validate(); !why.empty()) throw io::Error(f.b + ": " + why);
  ja.run();
  jb.run();
  std::map<std::string, int> b_nodes;
  for (size_t n = 0; n < B.rig.nodes.size(); ++n) b_nodes[node_key(B, int(n))] = int(n);
  Json world = Json::array();
  for (size_t n = 0; n < A.rig.nodes.size(); ++n) {
    auto it = b_nodes.find(node_key(A, int(n)));
    if (it == b_nodes.end()) continue;
    double worst = 0, at = times.empty() ? 0 : times[0];
    for (size_t i = 0; i < times.size(); ++i) {
      glm::vec3 p = pa[i].world[n][3], q = pb[i].world[it->second][3];
      double d = glm::length(glm::dvec3(p) - glm::dvec3(q));
      if (d > worst) worst = d, at = times[i];
    }
    const bool ok = worst <= f.tol.translation;
    *within = *within && ok;
    world.push_back({{"node", int(n)}, {"name", A.node_names[n]}, {"max", tidy(worst)}, {"at", tidy(at)},
                     {"tolerance", f.tol.translation}, {"within", ok}});
  }
  return world;
}

// Compares one pair of clips; appends its report to out and returns whether all is within tolerance.
bool compare_clips(const Flags& f, const Side& A, const anim::Clip& ca, const Side& B, const anim::Clip& cb, Json* out) {
  double start = 0, end = 0;
  const std::vector<double> times = common_times(f, ca, cb, &start, &end);
  // Each sampler as a glTF player plays it: its own interpolation, clamped outside its keys.
  // Every track, pointers at materials, cameras or lights too (the pose ignores those).
  anim::CurveSettings settings;
  settings.loop = anim::CurveSettings::Loop::Off;
  std::vector<anim::Sampled> sa, sb;
  if (std::string why = anim::sample_clip(ca, settings, times, &sa, true); !why.empty()) throw io::Error(f.a + ": " + why);
  if (std::string why = anim::sample_clip(cb, settings, times, &sb, true); !why.empty()) throw io::Error(f.b + ": " + why);

  std::map<std::string, const anim::Sampled*> in_b;
  for (const anim::Sampled& s : sb) in_b[track_key(B, *s.track)] = &s;
  Json& r = *out;
  r["a"] = {{"index", ca.index}, {"name", ca.name}};
  r["b"] = {{"index", cb.index}, {"name", cb.name}};
  r["times"] = times.size();
  r["start"] = tidy(start);
  r["end"] = tidy(end);
  r["channels"] = Json::array();
  r["only_in_a"] = Json::array();
  r["only_in_b"] = Json::array();
  bool within = true;
  std::map<std::string, bool> matched;
  for (const anim::Sampled& s : sa) {
    const std::string key = track_key(A, *s.track);
    auto it = in_b.find(key);
    if (it == in_b.end()) {
      r["only_in_a"].push_back(track_label(A, *s.track));
      within = false;
      continue;
    }
    matched[key] = true;
    r["channels"].push_back(compare_channel(f, A, s, *it->second, times, &within));
  }
  for (const anim::Sampled& s : sb)
    if (!matched.count(track_key(B, *s.track))) {
      r["only_in_b"].push_back(track_label(B, *s.track));
      within = false;
    }
  if (f.space == "world") r["world"] = compare_world(f, A, sa, B, sb, times, &within);
  r["within"] = within;
  return within;
}

void print_text(const Json& report) {
  for (const Json& a : report["animations"]) {
    if (a.contains("only_in")) {
      std::printf("animation %s only in %s\n", a["label"].get<std::string>().c_str(), a["only_in"].get<std::string>().c_str());
      continue;
    }
    std::printf("animation %d \"%s\" vs %d \"%s\": %zu times over %.6g .. %.6g s\n", a["a"]["index"].get<int>(),
                a["a"]["name"].get<std::string>().c_str(), a["b"]["index"].get<int>(), a["b"]["name"].get<std::string>().c_str(),
                a["times"].get<size_t>(), a["start"].get<double>(), a["end"].get<double>());
    for (const Json& c : a["channels"]) {
      if (c.contains("problem")) {
        std::printf("  %-44s %s  OVER\n", c["channel"].get<std::string>().c_str(), c["problem"].get<std::string>().c_str());
        continue;
      }
      std::printf("  %-44s max %-12.6g %-5s at t=%-9.6g %s\n", c["channel"].get<std::string>().c_str(), c["max"].get<double>(),
                  c["unit"].get<std::string>().c_str(), c["at"].get<double>(), c["within"].get<bool>() ? "ok" : "OVER");
    }
    for (const Json& s : a["only_in_a"]) std::printf("  only in A: %s\n", s.get<std::string>().c_str());
    for (const Json& s : a["only_in_b"]) std::printf("  only in B: %s\n", s.get<std::string>().c_str());
    if (a.contains("world"))
      for (const Json& w : a["world"])
        std::printf("  world position node %d \"%s\": max %.6g units at t=%.6g %s\n", w["node"].get<int>(),
                    w["name"].get<std::string>().c_str(), w["max"].get<double>(), w["at"].get<double>(),
                    w["within"].get<bool>() ? "ok" : "OVER");
  }
  std::printf("%s\n", report["within"].get<bool>() ? "within tolerance" : "outside tolerance");
}

// -v: one line on stderr with what was compared.
void print_counts(const Flags& f, const Json& report) {
  size_t animations = 0, channels = 0, over = 0;
  for (const Json& a : report["animations"]) {
    if (a.contains("only_in")) continue;
    ++animations;
    for (const Json& c : a["channels"]) {
      ++channels;
      if (!c["within"].get<bool>()) ++over;
    }
  }
  std::fprintf(stderr, "gltf-bake: %s vs %s: %zu animation pair%s, %zu channels compared, %zu outside tolerance\n", f.a.c_str(),
               f.b.c_str(), animations, animations == 1 ? "" : "s", channels, over);
}

int run_diff(const Flags& f) {
  check_verbosity(f.verbosity);
  check_fps(f.fps);
  check_choice("--space", f.space, {"local", "world"});
  Side A, B;
  load_side(f.a, f.allow_external, f.verbosity.quiet, &A);
  load_side(f.b, f.allow_external, f.verbosity.quiet, &B);
  Json report;
  report["a"] = f.a;
  report["b"] = f.b;
  report["space"] = f.space;
  report["fps"] = f.fps;
  report["animations"] = Json::array();
  bool within = true;
  if (!f.animation.empty()) {
    const anim::Clip& ca = find_clip(A, f.animation, f.a);
    const anim::Clip& cb = find_clip(B, f.animation, f.b);
    Json r;
    within = compare_clips(f, A, ca, B, cb, &r);
    report["animations"].push_back(r);
  } else {
    // Animations pair by name when it is non-empty, else by index.
    std::vector<bool> used(B.anims.clips.size(), false);
    for (const anim::Clip& ca : A.anims.clips) {
      const anim::Clip* cb = nullptr;
      for (const anim::Clip& c : B.anims.clips)
        if (!used[c.index] && ((!ca.name.empty() && c.name == ca.name) || (ca.name.empty() && c.index == ca.index))) {
          cb = &c;
          break;
        }
      if (!cb) {
        report["animations"].push_back({{"only_in", "A"}, {"label", std::to_string(ca.index) + " \"" + ca.name + "\""}});
        within = false;
        continue;
      }
      used[cb->index] = true;
      Json r;
      within = compare_clips(f, A, ca, B, *cb, &r) && within;
      report["animations"].push_back(r);
    }
    for (const anim::Clip& cb : B.anims.clips)
      if (!used[cb.index]) {
        report["animations"].push_back({{"only_in", "B"}, {"label", std::to_string(cb.index) + " \"" + cb.name + "\""}});
        within = false;
      }
  }
  report["within"] = within;
  if (f.json) std::cout << report.dump(2) << "\n";
  else print_text(report);
  std::cout.flush();
  std::fflush(stdout);
  if (f.verbosity.verbose) print_counts(f, report);
  return within ? 0 : 1;
}

void add_diff(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("diff", "Compare two files' animations; exit 0 within tolerance, 1 outside, 2 on error");
  cmd->footer(
      "Examples:\n"
      "    gltf-bake diff walk.glb walk30.glb                        per channel: largest difference and when\n"
      "    gltf-bake diff golden.glb new.glb --tolerance-rotation 0.001 --space world\n"
      "    gltf-bake diff a.glb b.glb --json | jq '.within'\n"
      "Exit codes, as diff(1) and cmp(1): 0 within tolerance, 1 outside, 2 trouble (bad input or usage).\n"
      "Manual: cli-sample-diff.md in the gltf-bake documentation (share/doc/gltf-bake/docs).");
  cmd->add_option("A", f->a, "First .gltf/.glb")->required();
  cmd->add_option("B", f->b, "Second .gltf/.glb")->required();
  cmd->add_option("--animation", f->animation, "Compare only this animation (name or index, looked up in both files)");
  cmd->add_option("--fps", f->fps, "Sampling rate of the common timeline, in (0, 1000]; every source key time is added too")
      ->type_name("FPS")->default_str("60");
  cmd->add_option("--space", f->space, "local: per channel; world: also each node's world position")
      ->type_name("local|world")->default_str("local");
  cmd->add_option("--tolerance-translation", f->tol.translation, "Largest allowed translation distance (scene units; also world positions)")
      ->default_val(1e-4)->check(CLI::NonNegativeNumber);
  cmd->add_option("--tolerance-rotation", f->tol.rotation, "Largest allowed rotation angle between the two, in degrees")
      ->default_val(1e-2)->check(CLI::NonNegativeNumber);
  cmd->add_option("--tolerance-scale", f->tol.scale, "Largest allowed scale distance")->default_val(1e-4)->check(CLI::NonNegativeNumber);
  cmd->add_option("--tolerance-weights", f->tol.weights, "Largest allowed morph weight (and pointer value) difference")
      ->default_val(1e-4)->check(CLI::NonNegativeNumber);
  cmd->add_flag("--json", f->json, "Print the report as JSON");
  cmd->add_flag("--allow-external-uris", f->allow_external, "Read URIs that are absolute or leave the asset's folder");
  add_verbosity(cmd, &f->verbosity, "A line on stderr counting the animations and channels compared");
  cmd->callback([f, exit_code] { *exit_code = run_diff(*f); });
}

Command diff_command(50, add_diff);

}  // namespace
}  // namespace cli
