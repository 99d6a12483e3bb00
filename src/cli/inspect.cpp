// gltf-bake inspect FILE... [--json]: what an asset's animations are, before anyone bakes them.
#include <algorithm>
#include <cstdarg>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <set>

#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "bake/grid.h"
#include "cli/command.h"
#include "cli/common.h"
#include "io/document.h"
#include "io/gltf.h"
#include "io/json_util.h"
#include "io/text.h"

namespace cli {
namespace {

using io::Json;

// Shortest decimal that reads back as the same float, so JSON output is stable and readable.
double tidy(float v) { return io::rounded(v); }
std::string num(double v) { return io::number(v, 6); }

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
  c.fps = bake::key_rate(t.times);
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

// What an accessor's elements take: count x components x component size (strides and sparse
// substitutes left out); 0 for an accessor that does not read (its problem is reported elsewhere).
uint64_t accessor_bytes(const io::Document& doc, int accessor) {
  try {
    const int type = io::accessor_component_type(doc, accessor, nullptr);
    const uint64_t size = io::component_size(type);
    return uint64_t(io::accessor_count(doc, accessor)) * uint64_t(io::accessor_components(doc, accessor)) * size;
  } catch (const io::Error&) {
    return 0;
  }
}

// The accessors a sampler reads (input and output).
std::vector<int> sampler_accessors(const Json& doc, size_t animation, int sampler) {
  std::vector<int> out;
  const Json* anims = io::member(doc, "animations");
  if (!anims || !anims->is_array() || animation >= anims->size() || sampler < 0) return out;
  const Json* samplers = io::member((*anims)[animation], "samplers");
  if (!samplers || !samplers->is_array() || size_t(sampler) >= samplers->size()) return out;
  for (const char* key : {"input", "output"})
    if (const Json* v = io::member((*samplers)[size_t(sampler)], key); v && v->is_number_integer() && v->get<int64_t>() >= 0 &&
                                                                      v->get<int64_t>() < (int64_t(1) << 30))
      out.push_back(int(v->get<int64_t>()));
  return out;
}

// Byte sizes: the file with every external file read; the animation data of all animations and
// of each, an accessor shared by several samplers (one timeline) counted once.
struct Sizes {
  uint64_t total = 0, animation_data = 0;
  std::vector<uint64_t> per_animation;
};

Sizes measure(const io::Document& doc) {
  Sizes s;
  s.total = asset_bytes(doc);
  const Json* anims = io::member(doc.json, "animations");
  const size_t n = anims && anims->is_array() ? anims->size() : 0;
  std::set<int> all;
  for (size_t a = 0; a < n; ++a) {
    const Json* samplers = io::member((*anims)[a], "samplers");
    std::set<int> mine;
    for (size_t k = 0; samplers && samplers->is_array() && k < samplers->size(); ++k)
      for (int acc : sampler_accessors(doc.json, a, int(k))) mine.insert(acc);
    uint64_t bytes = 0;
    for (int acc : mine) bytes += accessor_bytes(doc, acc);
    s.per_animation.push_back(bytes);
    all.insert(mine.begin(), mine.end());
  }
  for (int acc : all) s.animation_data += accessor_bytes(doc, acc);
  return s;
}

uint64_t channel_bytes(const io::Document& doc, const anim::Clip& clip, const anim::Track& t) {
  uint64_t bytes = 0;
  for (int acc : sampler_accessors(doc.json, size_t(clip.index), t.sampler)) bytes += accessor_bytes(doc, acc);
  return bytes;
}

// A KHR_animation_pointer channel as the glTF Object Model resolves it (anim/pointer.h).
Json pointer_json(const anim::Track& t) {
  const anim::PointerProperty& p = t.property;
  Json j = {{"resolved", p.resolved}};
  if (!p.resolved) {
    j["problem"] = p.problem;
    return j;
  }
  j["object"] = p.target;
  j["property"] = p.property;
  j["type"] = anim::pointer_type_name(p.type);
  if (t.node >= 0) j["drives"] = "node " + std::to_string(t.node) + " " + anim::path_name(t.path);
  if (p.constrained()) {
    j["min"] = std::isinf(p.lo) ? Json(nullptr) : Json(tidy(p.lo));
    j["max"] = std::isinf(p.hi) ? Json(nullptr) : Json(tidy(p.hi));
    if (p.lo_open) j["min_exclusive"] = true;
  }
  if (p.step_only()) j["step_only"] = true;
  return j;
}

// "materials[2] "Red": float4 in [0, 1]", or why the pointer does not resolve.
std::string pointer_text(const anim::Track& t) {
  const anim::PointerProperty& p = t.property;
  if (!p.resolved) return "not resolved: " + p.problem + " (left as it was)";
  std::string s = p.target + ": " + anim::pointer_type_name(p.type);
  if (t.node >= 0) s += " (node " + std::to_string(t.node) + " " + anim::path_name(t.path) + ")";
  if (p.constrained())
    s += std::string(" in ") + (p.lo_open ? "(" : "[") + (std::isinf(p.lo) ? "-inf" : num(p.lo)) + ", " +
         (std::isinf(p.hi) ? "inf)" : num(p.hi) + "]");
  if (p.step_only()) s += ", STEP only";
  return s;
}

Json channel_json(const io::Document& doc, const anim::Clip& clip, const anim::Track& t) {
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
    ch["pointer_target"] = pointer_json(t);
  }
  ch["path"] = t.is_pointer() ? "pointer" : anim::path_name(t.path);
  ch["interpolation"] = io::interpolation_name(t.interpolation);
  ch["keys"] = t.key_count();
  ch["width"] = t.width;
  ch["bytes"] = channel_bytes(doc, clip, t);
  ch["start"] = tidy(t.times.front());
  ch["end"] = tidy(t.times.back());
  ch["min_spacing"] = tidy(c.min_spacing);
  ch["max_spacing"] = tidy(c.max_spacing);
  ch["fps"] = c.fps ? Json(c.fps) : Json(nullptr);
  ch["constant"] = c.constant;
  ch["closes_loop"] = anim::closes_loop(t);
  ch["min"] = floats(c.lo);
  ch["max"] = floats(c.hi);
  return ch;
}

// JSON keys: snake_case for every key gltf-bake names; a key that is a glTF property of the file
// (extensionsUsed, extensionsRequired) keeps glTF's spelling, so jq reads it as it reads the file.
Json inspect_json(const io::Document& doc, const anim::Animations& anims) {
  Json out;
  const Json& j = doc.json;
  Summary s = summarize_meshes(j);
  const Sizes sizes = measure(doc);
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
  out["bytes"] = {{"total", sizes.total}, {"files", 1 + doc.dependencies.size()}, {"animation_data", sizes.animation_data}};
  out["animations"] = Json::array();
  const Json* janims = io::member(j, "animations");
  for (const anim::Clip& clip : anims.clips) {
    Json a;
    a["index"] = clip.index;
    a["name"] = clip.name;
    a["start"] = tidy(clip.start);
    a["end"] = tidy(clip.end);
    a["duration"] = tidy(clip.end - clip.start);
    a["bytes"] = size_t(clip.index) < sizes.per_animation.size() ? sizes.per_animation[size_t(clip.index)] : 0;
    const Json* jch = janims ? io::member((*janims)[clip.index], "channels") : nullptr;
    a["channel_count"] = jch && jch->is_array() ? jch->size() : 0;
    a["channels"] = Json::array();
    for (const anim::Track& t : clip.tracks) a["channels"].push_back(channel_json(doc, clip, t));
    out["animations"].push_back(a);
  }
  out["problems"] = Json::array();
  for (const std::string& w : doc.warnings) out["problems"].push_back({{"severity", "warning"}, {"message", w}});
  for (const anim::Problem& p : anims.problems)
    out["problems"].push_back({{"severity", p.error ? "error" : "warning"}, {"message", p.message}});
  return out;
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

std::string printf_string(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string printf_string(const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string s(size_t(std::max(n, 0)), '\0');
  std::vsnprintf(s.data(), s.size() + 1, format, again);
  va_end(again);
  return s;
}

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? std::string("none") : s;
}

std::string channel_row(const io::Document& doc, const anim::Clip& clip, const anim::Track& t, bool verbose) {
  ChannelInfo c = describe(doc, t);
  std::string target = !t.is_pointer() ? "node " + std::to_string(t.node) + " \"" + c.node_name + "\"" : t.pointer;
  if (target.size() > 28) target = target.substr(0, 25) + "...";
  std::string spacing = num(c.min_spacing) + "/" + num(c.max_spacing);
  std::string row = printf_string("  %-3d %-28s %-11s %-11s %6zu %9s %9s %19s %4s %-5s %-4s ", t.channel, target.c_str(),
                                  t.is_pointer() ? "pointer" : anim::path_name(t.path), io::interpolation_name(t.interpolation),
                                  t.key_count(), num(t.times.front()).c_str(), num(t.times.back()).c_str(), spacing.c_str(),
                                  c.fps ? std::to_string(c.fps).c_str() : "-", c.constant ? "yes" : "no",
                                  anim::closes_loop(t) ? "yes" : "no");
  if (verbose) row += printf_string("%9s ", bytes_text(channel_bytes(doc, clip, t)).c_str());
  row += range_text(c.lo, c.hi) + "\n";
  if (t.is_pointer()) row += "      " + pointer_text(t) + "\n";
  return row;
}

std::string inspect_table(const io::Document& doc, const anim::Animations& anims, bool verbose) {
  const Json& j = doc.json;
  Summary s = summarize_meshes(j);
  const Sizes sizes = measure(doc);
  const size_t files = 1 + doc.dependencies.size();
  std::string out = printf_string("%s: %s, glTF %s, generator \"%s\"\n", io::display_name(doc).c_str(), doc.glb ? "GLB" : "glTF JSON",
                                  io::get_string(j["asset"], "version").c_str(), io::get_string(j["asset"], "generator").c_str());
  out += "size " + bytes_text(sizes.total) + (files > 1 ? " in " + std::to_string(files) + " files" : "") + ", animation data " +
         bytes_text(sizes.animation_data) + "\n";
  out += "extensions used: " + join(strings(j, "extensionsUsed")) + "; required: " + join(strings(j, "extensionsRequired")) + "\n";
  out += printf_string(
      "scenes %zu, nodes %zu, meshes %zu (%zu Draco primitives), skins %zu, morph primitives %zu (max %zu targets), animations %zu\n",
      count_of(j, "scenes"), count_of(j, "nodes"), count_of(j, "meshes"), s.draco_primitives, count_of(j, "skins"),
      s.morph_primitives, s.max_morph_targets, anims.clips.size());
  for (const anim::Clip& clip : anims.clips) {
    const uint64_t bytes = size_t(clip.index) < sizes.per_animation.size() ? sizes.per_animation[size_t(clip.index)] : 0;
    out += printf_string("\nanimation %d \"%s\": %zu channels, %s .. %s s (duration %s s), %s of keys\n", clip.index,
                         clip.name.c_str(), clip.tracks.size(), num(clip.start).c_str(), num(clip.end).c_str(),
                         num(clip.end - clip.start).c_str(), bytes_text(bytes).c_str());
    if (clip.tracks.empty()) continue;
    out += printf_string("  %-3s %-28s %-11s %-11s %6s %9s %9s %19s %4s %-5s %-4s ", "ch", "target", "path", "interp", "keys",
                         "start", "end", "spacing min/max", "fps", "const", "loop");
    if (verbose) out += printf_string("%9s ", "bytes");
    out += "range\n";
    for (const anim::Track& t : clip.tracks) out += channel_row(doc, clip, t, verbose);
  }
  if (!doc.warnings.empty() || !anims.problems.empty()) {
    out += "\nproblems:\n";
    for (const std::string& w : doc.warnings) out += "  warning: " + w + "\n";
    for (const anim::Problem& p : anims.problems) out += std::string("  ") + (p.error ? "error" : "warning") + ": " + p.message + "\n";
  }
  if (verbose && !doc.dependencies.empty()) {
    out += "\nfiles read:\n";
    for (const std::string& d : doc.dependencies) out += "  " + d + "\n";
  }
  return out;
}

struct Flags {
  std::vector<std::string> files;
  bool json = false;
  bool allow_external = false;
  int jobs = 0;
  Verbosity verbosity;
};

// One file; with --json an unreadable file still prints a JSON object, {"file", "error"}.
void inspect_file(const Flags& f, const std::string& file, const std::string& json_lead, const std::string& json_tail,
                  FileRun* run) {
  io::LoadOptions options;
  options.allow_external_uris = f.allow_external;
  options.meshes = true;  // decodes Draco, so a broken primitive is reported here too
  io::Document doc;
  try {
    doc = io::load(file, options);
  } catch (const io::Error& e) {
    if (f.json) run->out = json_lead + Json({{"file", file == "-" ? "<stdin>" : file}, {"error", e.what()}}).dump(2, ' ', false, Json::error_handler_t::replace) + json_tail;
    throw;
  }
  anim::Animations anims = anim::read_animations(doc);
  // The node hierarchy is what sample, render and diff stand on: its errors are problems too.
  try {
    anim::read_rig(doc);
  } catch (const io::Error& e) {
    anims.problems.push_back({true, e.what()});
  }
  run->out = f.json ? json_lead + inspect_json(doc, anims).dump(2, ' ', false, Json::error_handler_t::replace) + json_tail : inspect_table(doc, anims, f.verbosity.verbose);
  run->bytes_in = asset_bytes(doc);
  for (const anim::Problem& p : anims.problems)
    if (p.error) {
      run->err += "gltf-bake: " + p.message + "\n";  // the first error, as one line
      run->code = kInputError;
      break;
    }
}

void run(const Flags& f, int* exit_code) {
  check_verbosity(f.verbosity);
  if (std::count(f.files.begin(), f.files.end(), "-") > 1) throw UsageError("standard input can be read once: give '-' once");
  const size_t n = f.files.size();
  const int jobs = jobs_for(f.jobs, n);
  // Several files: tables one after another, JSON as an array of the objects, in input order.
  if (f.json && n > 1) std::fputs("[\n", stdout);
  const std::vector<FileRun> runs = run_files(f.files, jobs, [&](size_t i, FileRun* r) {
    inspect_file(f, f.files[i], n > 1 && i > 0 ? ",\n" : "", n > 1 ? "" : "\n", r);
    if (!f.json && i > 0) r->out = "\n" + r->out;
  });
  if (f.json && n > 1) std::fputs("\n]\n", stdout);
  if (n > 1 && !f.verbosity.quiet) std::fprintf(stderr, "gltf-bake: %s\n", total_line(f.files, runs, "read").c_str());
  *exit_code = worst_code(runs);
}

void add_inspect(CLI::App& app, int* exit_code) {
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("inspect", "Show an asset's animations: channels, keys, frame rates, loops, sizes, problems");
  cmd->footer(
      "Examples:\n"
      "    gltf-bake inspect walk.glb                         the table\n"
      "    gltf-bake inspect walk.glb --json | jq '.animations[].name'\n"
      "    gltf-bake inspect assets/*.glb --json -j 4 > all.json    several files: a JSON array\n"
      "Exit codes: 0 readable, no animation errors; 1 unreadable or an animation error (also as JSON with --json); 2 usage.\n"
      "Manual: cli-inspect.md in the gltf-bake documentation (share/doc/gltf-bake/docs).");
  cmd->add_option("FILE", flags->files, "The .gltf or .glb files to read ('-' for standard input)")->required();
  cmd->add_flag("--json", flags->json, "Print JSON (one object; an array of them for several files) instead of a table");
  cmd->add_flag("--allow-external-uris", flags->allow_external,
                "Read buffers and images whose URIs are absolute or leave the asset's folder");
  add_jobs(cmd, &flags->jobs);
  add_verbosity(cmd, &flags->verbosity, "Table: a bytes column per channel and the external files read");
  cmd->callback([flags, exit_code] { run(*flags, exit_code); });
}

Command inspect_command(10, add_inspect);

}  // namespace
}  // namespace cli
