// gltf-bake inspect FILE [--json]: what an asset's animations are, before anyone bakes them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "cli/command.h"
#include "io/document.h"
#include "io/json_util.h"
#include "io/text.h"

namespace cli {
namespace {

using io::Json;

// Shortest decimal that reads back as the same float, so JSON output is stable and readable.
double tidy(float v) { return io::rounded(v); }
std::string num(double v) { return io::number(v, 6); }

// The smallest common frame rate whose grid holds every key time (within 1/100 of a frame, which
// absorbs float storage and exporters that round times to 4 decimals).
int detect_fps(const std::vector<float>& times) {
  if (times.size() < 2) return 0;
  static const int kRates[] = {24, 25, 30, 48, 50, 60, 90, 100, 120, 240};
  for (int fps : kRates) {
    bool fits = true;
    for (float t : times) {
      double f = double(t) * fps;
      if (std::fabs(f - std::round(f)) > 0.01) { fits = false; break; }
    }
    if (fits) return fps;
  }
  return 0;
}

struct ChannelInfo {
  const anim::Track* track;
  std::string node_name;
  float min_spacing = 0, max_spacing = 0;
  int fps = 0;
  bool constant = true;
  std::vector<float> lo, hi;
};

ChannelInfo describe(const io::Document& doc, const anim::Track& t) {
  ChannelInfo c{&t, "", 0, 0, 0, true, {}, {}};
  if (t.node >= 0) c.node_name = io::get_string(doc.json["nodes"][t.node], "name");
  for (size_t k = 1; k < t.times.size(); ++k) {
    float d = t.times[k] - t.times[k - 1];
    c.min_spacing = k == 1 ? d : std::min(c.min_spacing, d);
    c.max_spacing = std::max(c.max_spacing, d);
  }
  c.fps = detect_fps(t.times);
  c.lo.assign(t.value(0), t.value(0) + t.width);
  c.hi = c.lo;
  for (size_t k = 0; k < t.key_count(); ++k)
    for (int i = 0; i < t.width; ++i) {
      float v = t.value(k)[i];
      if (v != t.value(0)[i]) c.constant = false;
      c.lo[i] = std::min(c.lo[i], v);
      c.hi[i] = std::max(c.hi[i], v);
    }
  for (float v : t.in_tangents) if (v != 0) c.constant = false;
  for (float v : t.out_tangents) if (v != 0) c.constant = false;
  return c;
}

std::vector<std::string> strings(const Json& doc, const char* key) {
  std::vector<std::string> out;
  if (const Json* a = io::member(doc, key); a && a->is_array())
    for (const Json& s : *a) if (s.is_string()) out.push_back(s.get<std::string>());
  return out;
}

size_t count_of(const Json& doc, const char* key) {
  const Json* a = io::member(doc, key);
  return a && a->is_array() ? a->size() : 0;
}

struct Summary {
  size_t morph_primitives = 0, max_morph_targets = 0, draco_primitives = 0;
};

Summary summarize_meshes(const Json& doc) {
  Summary s;
  if (const Json* meshes = io::member(doc, "meshes"); meshes && meshes->is_array())
    for (const Json& m : *meshes)
      if (const Json* prims = io::member(m, "primitives"); prims && prims->is_array())
        for (const Json& p : *prims) {
          if (const Json* t = io::member(p, "targets"); t && t->is_array() && !t->empty()) {
            ++s.morph_primitives;
            s.max_morph_targets = std::max(s.max_morph_targets, t->size());
          }
          if (const Json* e = io::member(p, "extensions"); e && io::member(*e, "KHR_draco_mesh_compression")) ++s.draco_primitives;
        }
  return s;
}

Json floats(const std::vector<float>& v) {
  Json a = Json::array();
  for (float f : v) a.push_back(tidy(f));
  return a;
}

void print_json(const io::Document& doc, const anim::Animations& anims) {
  Json out;
  const Json& j = doc.json;
  Summary s = summarize_meshes(j);
  out["file"] = io::display_name(doc);
  out["format"] = doc.glb ? "glb" : "gltf";
  out["generator"] = io::get_string(j["asset"], "generator");
  out["version"] = io::get_string(j["asset"], "version");
  out["extensionsUsed"] = strings(j, "extensionsUsed");
  out["extensionsRequired"] = strings(j, "extensionsRequired");
  out["counts"] = {{"scenes", count_of(j, "scenes")},         {"nodes", count_of(j, "nodes")},
                   {"meshes", count_of(j, "meshes")},         {"skins", count_of(j, "skins")},
                   {"morph_primitives", s.morph_primitives},  {"max_morph_targets", s.max_morph_targets},
                   {"draco_primitives", s.draco_primitives},  {"animations", anims.clips.size()}};
  out["animations"] = Json::array();
  const Json* janims = io::member(j, "animations");
  for (const anim::Clip& clip : anims.clips) {
    Json a;
    a["index"] = clip.index;
    a["name"] = clip.name;
    a["start"] = tidy(clip.start);
    a["end"] = tidy(clip.end);
    a["duration"] = tidy(clip.end - clip.start);
    const Json* jch = janims ? io::member((*janims)[clip.index], "channels") : nullptr;
    a["channel_count"] = jch && jch->is_array() ? jch->size() : 0;
    a["channels"] = Json::array();
    for (const anim::Track& t : clip.tracks) {
      ChannelInfo c = describe(doc, t);
      Json ch;
      ch["index"] = t.channel;
      ch["sampler"] = t.sampler;
      if (!t.is_pointer()) {
        ch["node"] = t.node;
        ch["node_name"] = c.node_name;
      } else {
        ch["node"] = nullptr;
        ch["pointer"] = t.pointer;
      }
      ch["path"] = t.is_pointer() ? "pointer" : anim::path_name(t.path);
      ch["interpolation"] = io::interpolation_name(t.interpolation);
      ch["keys"] = t.key_count();
      ch["width"] = t.width;
      ch["start"] = tidy(t.times.front());
      ch["end"] = tidy(t.times.back());
      ch["min_spacing"] = tidy(c.min_spacing);
      ch["max_spacing"] = tidy(c.max_spacing);
      ch["fps"] = c.fps ? Json(c.fps) : Json(nullptr);
      ch["constant"] = c.constant;
      ch["closes_loop"] = anim::closes_loop(t);
      ch["min"] = floats(c.lo);
      ch["max"] = floats(c.hi);
      a["channels"].push_back(ch);
    }
    out["animations"].push_back(a);
  }
  out["problems"] = Json::array();
  for (const std::string& w : doc.warnings) out["problems"].push_back({{"severity", "warning"}, {"message", w}});
  for (const anim::Problem& p : anims.problems)
    out["problems"].push_back({{"severity", p.error ? "error" : "warning"}, {"message", p.message}});
  std::cout << out.dump(2) << "\n";
}

std::string range_text(const std::vector<float>& lo, const std::vector<float>& hi) {
  auto vec = [](const std::vector<float>& v) {
    std::string s = "(";
    for (size_t i = 0; i < v.size() && i < 4; ++i) {
      if (i) s += ' ';
      s += num(v[i]);
    }
    if (v.size() > 4) s += " ...";
    return s + ")";
  };
  return vec(lo) + ".." + vec(hi);
}

void print_table(const io::Document& doc, const anim::Animations& anims) {
  const Json& j = doc.json;
  Summary s = summarize_meshes(j);
  std::printf("%s: %s, glTF %s, generator \"%s\"\n", io::display_name(doc).c_str(), doc.glb ? "GLB" : "glTF JSON",
              io::get_string(j["asset"], "version").c_str(), io::get_string(j["asset"], "generator").c_str());
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (auto& x : v) {
      if (!s.empty()) s += ", ";
      s += x;
    }
    return s.empty() ? std::string("none") : s;
  };
  std::printf("extensions used: %s; required: %s\n", join(strings(j, "extensionsUsed")).c_str(),
              join(strings(j, "extensionsRequired")).c_str());
  std::printf("scenes %zu, nodes %zu, meshes %zu (%zu Draco primitives), skins %zu, morph primitives %zu (max %zu targets), animations %zu\n",
              count_of(j, "scenes"), count_of(j, "nodes"), count_of(j, "meshes"), s.draco_primitives, count_of(j, "skins"),
              s.morph_primitives, s.max_morph_targets, anims.clips.size());
  for (const anim::Clip& clip : anims.clips) {
    std::printf("\nanimation %d \"%s\": %zu channels, %s .. %s s (duration %s s)\n", clip.index, clip.name.c_str(),
                clip.tracks.size(), num(clip.start).c_str(), num(clip.end).c_str(), num(clip.end - clip.start).c_str());
    if (clip.tracks.empty()) continue;
    std::printf("  %-3s %-28s %-11s %-11s %6s %9s %9s %19s %4s %-5s %-4s %s\n", "ch", "target", "path", "interp", "keys",
                "start", "end", "spacing min/max", "fps", "const", "loop", "range");
    for (const anim::Track& t : clip.tracks) {
      ChannelInfo c = describe(doc, t);
      std::string target = !t.is_pointer() ? "node " + std::to_string(t.node) + " \"" + c.node_name + "\"" : t.pointer;
      if (target.size() > 28) target = target.substr(0, 25) + "...";
      std::string spacing = num(c.min_spacing) + "/" + num(c.max_spacing);
      std::printf("  %-3d %-28s %-11s %-11s %6zu %9s %9s %19s %4s %-5s %-4s %s\n", t.channel, target.c_str(),
                  t.is_pointer() ? "pointer" : anim::path_name(t.path), io::interpolation_name(t.interpolation), t.key_count(),
                  num(t.times.front()).c_str(), num(t.times.back()).c_str(), spacing.c_str(),
                  c.fps ? std::to_string(c.fps).c_str() : "-", c.constant ? "yes" : "no", anim::closes_loop(t) ? "yes" : "no",
                  range_text(c.lo, c.hi).c_str());
    }
  }
  if (!doc.warnings.empty() || !anims.problems.empty()) {
    std::printf("\nproblems:\n");
    for (const std::string& w : doc.warnings) std::printf("  warning: %s\n", w.c_str());
    for (const anim::Problem& p : anims.problems) std::printf("  %s: %s\n", p.error ? "error" : "warning", p.message.c_str());
  }
}

void add_inspect(CLI::App& app, int* exit_code) {
  struct Flags {
    std::string file;
    bool json = false;
    bool allow_external = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("inspect", "Show an asset's animations: channels, keys, frame rates, loops, problems");
  cmd->add_option("FILE", flags->file, "The .gltf or .glb to read ('-' for standard input)")->required();
  cmd->add_flag("--json", flags->json, "Print JSON (schema in docs/cli-inspect.md) instead of a table");
  cmd->add_flag("--allow-external-uris", flags->allow_external,
                "Read buffers and images whose URIs are absolute or leave the asset's folder");
  cmd->callback([flags, exit_code] {
    io::LoadOptions options;
    options.allow_external_uris = flags->allow_external;
    options.meshes = true;  // decodes Draco, so a broken primitive is reported here too
    io::Document doc = io::load(flags->file, options);
    anim::Animations anims = anim::read_animations(doc);
    // The node hierarchy is what sample, render and diff stand on: its errors are problems too.
    try {
      anim::read_rig(doc);
    } catch (const io::Error& e) {
      anims.problems.push_back({true, e.what()});
    }
    if (flags->json) print_json(doc, anims);
    else print_table(doc, anims);
    bool errors = false;
    for (const anim::Problem& p : anims.problems)
      if (p.error) {
        if (!errors) std::fprintf(stderr, "gltf-bake: %s\n", p.message.c_str());
        errors = true;
      }
    *exit_code = errors ? kInputError : kOk;
  });
}

Command inspect_command(10, add_inspect);

}  // namespace
}  // namespace cli
