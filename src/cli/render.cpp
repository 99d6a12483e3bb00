// gltf-bake render IN -o SHEET.png (or IN... --out-dir DIR): a contact sheet of a clip, one tile
// per time, through OSMesa.
#include <algorithm>
#include <filesystem>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "cli/command.h"
#include "cli/common.h"
#include "cli/interp_flags.h"
#include "io/document.h"
#include "io/error.h"
#include "io/json_util.h"
#include "io/output.h"
#include "io/text.h"
#include "render/job.h"
#include "render/mesh.h"
#include "render/sheet.h"

namespace fs = std::filesystem;

namespace cli {
namespace {

struct Args {
  std::vector<std::string> inputs;
  std::string out, old_output, out_dir, animation, range, tile = "256x256", camera = "auto", background = "white",
                                                         labels = "on", grid = "on", compare;
  int frames = 0;
  double fps = 0;  // 0: not given (--frames then)
  int columns = 0;
  std::vector<std::string> trails;
  bool allow_external = false, no_sync = false;
  InterpFlags interp;
  Verbosity verbosity;
};

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string fmt(double v) { return io::fixed(v, 3); }

// A node by index or by name (the first with that name).
int find_node(const anim::Rig& rig, const std::string& text, const char* flag) {
  if (!text.empty() && std::all_of(text.begin(), text.end(), ::isdigit)) {
    const size_t n = std::stoul(text);
    if (n >= rig.nodes.size()) throw UsageError(std::string(flag) + ": node " + text + " does not exist");
    return int(n);
  }
  std::vector<std::string> names;
  for (size_t i = 0; i < rig.nodes.size(); ++i) {
    if (rig.nodes[i].name == text) return int(i);
    names.push_back(rig.nodes[i].name);
  }
  throw UsageError(std::string(flag) + ": no node named \"" + text + "\"" + did_you_mean(text, names));
}

// The clip chosen by --animation (name or index, through anim's one selector; default the first).
// Null when the file has no animations and none was asked for, or for "all" (the caller merges).
const anim::Clip* pick_clip(const anim::Animations& a, const std::string& want, const std::string& file) {
  if (want == "all") return nullptr;
  if (want.empty()) return a.clips.empty() ? nullptr : &a.clips[0];
  std::vector<std::string> names;
  for (const anim::Clip& c : a.clips) names.push_back(c.name);
  return &a.clips[size_t(anim::select_animations(names, {want}, file).front())];
}

// Every animation played at once, as viewers do with "play all": a later animation's track on the
// same node and path replaces an earlier one.
anim::Clip merge_clips(const anim::Animations& a) {
  anim::Clip m;
  m.index = -1;
  m.name = "all";
  m.start = a.clips[0].start;
  m.end = a.clips[0].end;
  for (const anim::Clip& c : a.clips) {
    m.start = std::min(m.start, c.start);
    m.end = std::max(m.end, c.end);
    for (const anim::Track& t : c.tracks) {
      auto same = [&](const anim::Track& o) {
        return o.node == t.node && o.path == t.path && (t.path != anim::Path::Pointer || o.pointer == t.pointer);
      };
      m.tracks.erase(std::remove_if(m.tracks.begin(), m.tracks.end(), same), m.tracks.end());
      m.tracks.push_back(t);
    }
  }
  return m;
}

struct Loaded {
  io::Document doc;
  anim::Animations animations;
  anim::Rig rig;
  render::Meshes meshes;
};

// Loads path; its warnings go to *warnings.
void load(const std::string& path, bool allow_external, Loaded* out, std::vector<std::string>* warnings) {
  io::LoadOptions opt;
  opt.meshes = true;
  opt.images = true;
  opt.allow_external_uris = allow_external;
  out->doc = io::load(path, opt);
  for (const std::string& w : out->doc.warnings) warnings->push_back(w);
  out->animations = anim::read_animations(out->doc);
  for (const std::string& w : anim::check_problems(out->animations.problems)) warnings->push_back(w);
  out->rig = anim::read_rig(out->doc);
  out->meshes = render::read_meshes(*out->doc.model, path);
  for (const std::string& w : out->meshes.warnings) warnings->push_back(w);
}

std::string clip_label(const std::string& file, const anim::Clip* clip) {
  std::string s = base_name(file);
  if (clip && clip->index < 0) s += "  all animations at once";
  else if (clip) s += "  animation " + std::to_string(clip->index) + " \"" + clip->name + "\"";
  else s += "  (no animation: rest pose)";
  return s;
}

// The interpolation flags that differ from their defaults, for the title ("" when all are auto).
std::string describe(const InterpFlags& f) {
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (f.interp != "auto") add("interp " + f.interp);
  if (!f.translation.empty()) add("translation " + f.translation);
  if (!f.rotation.empty()) add("rotation " + f.rotation);
  if (!f.scale.empty()) add("scale " + f.scale);
  if (!f.weights.empty()) add("weights " + f.weights);
  if (f.tension) add("tension " + fmt(f.tension));
  if (f.continuity) add("continuity " + fmt(f.continuity));
  if (f.bias) add("bias " + fmt(f.bias));
  if (f.handle != 1.0) add("handle " + fmt(f.handle));
  if (f.ends != "extrapolate") add("ends " + f.ends);
  if (f.loop != "auto") add("loop " + f.loop);
  if (f.interp == "euler" || f.rotation == "euler") add("euler " + f.euler_order + " " + f.euler_curve);
  return s.empty() ? "interpolation: as authored" : s;
}

// What the flags ask for, checked before anything is loaded.
struct Usage {
  int tile_width = 0, tile_height = 0;
  render::Rgba background;
  double range_lo = NAN, range_hi = NAN;  // NaN: the clip's own end
  render::CameraSpec camera;
  std::string camera_node;
  anim::CurveSettings curves;
};

Usage check_usage(const Args& a) {
  Usage u;
  check_verbosity(a.verbosity);
  if (a.frames && a.fps) throw UsageError("--frames and --fps exclude each other");
  if (a.fps) check_fps(a.fps);
  check_choice("--labels", a.labels, {"on", "off"});
  check_choice("--grid", a.grid, {"on", "off"});
  char x = 0, rest = 0;
  if (std::sscanf(a.tile.c_str(), "%d%c%d%c", &u.tile_width, &x, &u.tile_height, &rest) != 3 || (x != 'x' && x != 'X'))
    throw UsageError("--tile wants WxH, e.g. 256x256, not \"" + a.tile + "\"");
  if (!render::parse_color(a.background, &u.background))
    throw UsageError("--background wants #rrggbb, #rrggbbaa, r,g,b or white/black/gray/transparent, not \"" +
                     a.background + "\"");
  if (!a.range.empty()) {
    const size_t colon = a.range.find(':');
    if (colon == std::string::npos) throw UsageError("--range wants START:END in seconds (either may be empty)");
    auto parse = [&](const std::string& s) {
      if (s.empty()) return double(NAN);
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (*end || !std::isfinite(v)) throw UsageError("--range: \"" + s + "\" is not a number of seconds");
      return v;
    };
    u.range_lo = parse(a.range.substr(0, colon));
    u.range_hi = parse(a.range.substr(colon + 1));
    if (u.range_lo > u.range_hi) throw UsageError("--range: START is after END");
  }
  if (a.camera == "auto") {
    u.camera.kind = render::CameraSpec::Kind::Auto;
  } else if (double az, el; std::sscanf(a.camera.c_str(), "%lf,%lf", &az, &el) == 2 &&
                            a.camera.find_first_not_of("0123456789+-.,eE") == std::string::npos) {
    if (el < -90 || el > 90) throw UsageError("--camera: elevation must be within -90..90 degrees");
    u.camera.kind = render::CameraSpec::Kind::Orbit;
    u.camera.azimuth = az;
    u.camera.elevation = el;
  } else {
    u.camera.kind = render::CameraSpec::Kind::Node;
    u.camera_node = a.camera;
  }
  u.curves = curve_settings(a.interp);  // throws UsageError on bad flags
  return u;
}

// The clips drawn: --animation's (or every clip merged for "all") and, for --compare, the other
// file's clip of the same name, else the same index (a bake keeps both).
struct Clips {
  anim::Clip merged, other_merged;
  const anim::Clip* clip = nullptr;
  const anim::Clip* other = nullptr;
};

void pick_clips(const Args& a, const std::string& file, const Loaded& in, const Loaded* other, Clips* c) {
  c->clip = pick_clip(in.animations, a.animation, file);
  if (a.animation == "all" && !in.animations.clips.empty()) c->clip = &(c->merged = merge_clips(in.animations));
  if (!other || !c->clip || other->animations.clips.empty()) return;
  if (c->clip->index < 0) {
    c->other = &(c->other_merged = merge_clips(other->animations));
    return;
  }
  c->other = &other->animations.clips[std::min<size_t>(c->clip->index, other->animations.clips.size() - 1)];
  for (const anim::Clip& o : other->animations.clips)
    if (o.name == c->clip->name) {
      c->other = &o;
      break;
    }
}

// Tile times over the clips (or --range): --frames evenly with both ends, or --fps on the grid.
std::vector<double> tile_times(const Args& a, const Usage& u, const Clips& c) {
  double start = c.clip ? c.clip->start : 0, end = c.clip ? c.clip->end : 0;
  if (c.other) start = std::min(start, double(c.other->start)), end = std::max(end, double(c.other->end));
  if (!std::isnan(u.range_lo)) start = u.range_lo;
  if (!std::isnan(u.range_hi)) end = u.range_hi;
  if (end < start) throw UsageError("--range ends before the clip starts (" + fmt(start) + " s)");
  std::vector<double> times = a.fps ? render::fps_times(start, end, a.fps)
                                    : render::even_times(start, end, end > start ? (a.frames ? a.frames : 16) : 1);
  if (times.empty() || times.size() > size_t(render::kMaxTiles))
    throw UsageError("more than " + std::to_string(render::kMaxTiles) + " tiles: lower --fps or --frames");
  return times;
}

// OUT must name a PNG: render encodes nothing else.
void check_png_name(const std::string& out) {
  std::string ext = out == "-" ? ".png" : fs::path(out).extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  if (!ext.empty() && ext != ".png")
    throw UsageError("-o " + out + ": render writes PNG only; name the sheet .png (or give - for standard output)");
}

void render_file(const Args& a, const Usage& u, const std::string& in_path, const std::string& out, FileRun* run) {
  std::vector<std::string> warnings;
  Loaded in, other;
  load(in_path, a.allow_external, &in, &warnings);
  if (!a.compare.empty()) load(a.compare, a.allow_external, &other, &warnings);
  Clips clips;
  pick_clips(a, in_path, in, a.compare.empty() ? nullptr : &other, &clips);
  const std::vector<double> times = tile_times(a, u, clips);
  if (clips.clip && !a.range.empty())
    if (std::string w = range_warning(io::display_name(in.doc), clips.clip->index, clips.clip->name, times.front(), times.back(),
                                      clips.clip->start, clips.clip->end);
        !w.empty())
      warnings.push_back(w);
  std::vector<int> frames(times.size());
  for (size_t i = 0; i < frames.size(); ++i) frames[i] = int(i);

  render::SheetJob job;
  job.subjects.push_back({&in.doc, &in.rig, &in.meshes, clips.clip, clip_label(in_path, clips.clip)});
  if (!a.compare.empty())
    job.subjects.push_back({&other.doc, &other.rig, &other.meshes, clips.other, clip_label(a.compare, clips.other)});
  job.curves = u.curves;
  job.times = times;
  job.frames = frames;
  job.columns = a.columns ? a.columns : std::min<int>(4, int(times.size()));
  job.tile_width = u.tile_width;
  job.tile_height = u.tile_height;
  job.camera = u.camera;
  if (!u.camera_node.empty()) {
    job.camera.node = find_node(in.rig, u.camera_node, "--camera");
    if (in.rig.nodes[job.camera.node].camera < 0)
      throw UsageError("--camera: node \"" + u.camera_node + "\" has no camera (use auto or AZIMUTH,ELEVATION)");
  }
  job.background = u.background;
  job.labels = a.labels == "on";
  job.grid = a.grid == "on";
  for (const std::string& t : a.trails) job.trails.push_back(find_node(in.rig, t, "--trail"));
  const std::string span = fmt(times.front()) + " .. " + fmt(times.back()) + " s, " + std::to_string(times.size()) +
                           (a.fps ? " frames at " + fmt(a.fps) + " fps" : " frames");
  const std::string modes = describe(a.interp);
  const std::string last = span + (modes.empty() ? "" : "  |  " + modes);
  if (job.subjects.size() == 1) job.title = {job.subjects[0].label, last};
  else job.title = {"A: " + job.subjects[0].label, "B: " + job.subjects[1].label, last};
  if (std::string e = job.validate(); !e.empty()) throw UsageError(e);

  render::Image sheet;
  if (std::string e = job.run(&sheet); !e.empty()) throw io::Error(e);
  const std::vector<uint8_t> png = render::encode_png(sheet);
  io::write_file_atomic(io::output_path(out), png);

  run->bytes_in = asset_bytes(in.doc) + (a.compare.empty() ? 0 : asset_bytes(other.doc));
  run->bytes_out = png.size();
  if (a.verbosity.quiet) return;
  for (const std::string& w : warnings) run->err += "gltf-bake: warning: " + w + "\n";
  run->err += (in_path == "-" ? "<stdin>" : in_path) + (a.compare.empty() ? "" : " and " + a.compare) + " -> " +
              (out == "-" ? "<stdout>" : out) + " (" + bytes_text(png.size()) + "): " + std::to_string(times.size()) +
              " tiles of " + std::to_string(u.tile_width) + "x" + std::to_string(u.tile_height) + " in " +
              std::to_string(job.columns) + " columns (" + std::to_string(sheet.width) + "x" + std::to_string(sheet.height) +
              " px), " + span + "\n";
  if (!a.verbosity.verbose) return;
  for (const render::Subject& s : job.subjects)
    run->err += "  " + s.label + ": " + std::to_string(s.meshes->primitives.size()) + " primitives, " +
                std::to_string(s.meshes->materials.size()) + " materials, " + std::to_string(s.meshes->textures.size()) +
                " textures\n";
  run->err += "  " + modes + "\n";
}

int run(Args& a) {
  const Usage u = check_usage(a);  // nothing is loaded for a command line that cannot work
  io::set_sync(!a.no_sync);
  if (!a.old_output.empty()) {
    if (!a.out.empty() && a.out != a.old_output) throw UsageError("-o " + a.out + " and --output " + a.old_output + " disagree");
    a.out = a.old_output;
    if (!a.verbosity.quiet) std::fprintf(stderr, "gltf-bake: warning: render --output is deprecated: use -o or --out\n");
  }
  const bool batch = !a.out_dir.empty();
  if (batch && !a.out.empty()) throw UsageError("-o and --out-dir exclude each other (-o names one sheet)");
  if (!batch && a.out.empty()) throw UsageError("-o SHEET.png is required (or --out-dir DIR for several inputs)");
  if (!batch && a.inputs.size() > 1) throw UsageError(std::to_string(a.inputs.size()) + " inputs need --out-dir DIR (-o names one sheet)");
  if (batch && !a.compare.empty() && a.inputs.size() > 1) throw UsageError("--compare takes one input");
  std::vector<std::string> outs;
  for (const std::string& in : a.inputs) {
    if (batch && in == "-") throw UsageError("standard input needs -o SHEET.png, not --out-dir");
    outs.push_back(batch ? out_dir_path(a.out_dir, in, ".png") : a.out);
    check_png_name(outs.back());
    for (size_t k = 0; k + 1 < outs.size(); ++k)
      if (outs[k] == outs.back()) throw UsageError(a.inputs[k] + " and " + in + " would both write " + outs.back());
  }
  refuse_terminal(a.out, "PNG bytes");
  if (batch) {
    std::error_code ec;
    fs::create_directories(a.out_dir, ec);
    if (ec || !fs::is_directory(a.out_dir)) io::fail(a.out_dir, "", "cannot make the output folder: " + (ec ? ec.message() : "not a folder"));
  }
  // One sheet after another: each already keeps llvmpipe's threads busy, and the OSMesa loader
  // (render/context.cpp) fills process-wide entry points that two threads must not race on.
  const std::vector<FileRun> runs =
      run_files(a.inputs, 1, [&](size_t i, FileRun* r) { render_file(a, u, a.inputs[i], outs[i], r); });
  if (a.inputs.size() > 1 && !a.verbosity.quiet) std::fprintf(stderr, "gltf-bake: %s\n", total_line(a.inputs, runs, "rendered").c_str());
  return worst_code(runs);
}

void add(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand("render", "Render a contact sheet of an animation (PNG, headless through OSMesa)");
  c->footer(
      "Examples:\n"
      "    gltf-bake render walk.glb -o walk.png                     16 tiles over the first animation\n"
      "    gltf-bake render walk.glb -o run.png --animation Run --fps 10 --camera 90,10\n"
      "    gltf-bake render walk.glb -o check.png --compare walk30.glb --interp catmull-rom --frames 8\n"
      "    gltf-bake render assets/*.glb --out-dir sheets             one sheet per file, sheets/NAME.png\n"
      "Exit codes: 0 written; 1 bad input or GL failure (the sheet untouched); 2 usage error.\n"
      "Manual: cli-render.md in the gltf-bake documentation (share/doc/gltf-bake/docs).");
  c->add_option("IN", args->inputs, "Input .gltf or .glb files ('-' for standard input); several need --out-dir")
      ->type_name("IN")->required();
  c->add_option("-o,--out", args->out, "Output PNG ('-' for standard output)")->type_name("SHEET");
  c->add_option("--output", args->old_output, "Deprecated spelling of -o")->group("");
  c->add_option("--animation", args->animation, "Animation index or name, or all (every animation at once); default 0");
  c->add_option("--frames", args->frames, "Tiles evenly spaced over the clip, both ends included (default 16)")
      ->check(CLI::Range(1, 4096));
  c->add_option("--fps", args->fps, "One tile every 1/F s from the start instead of --frames; F in (0, 1000]")
      ->type_name("F");
  c->add_option("--range", args->range,
                "START:END in seconds (default: the clip's keys; either may be empty); past the clip's keys warns");
  c->add_option("--columns", args->columns, "Tiles per row (default min(4, frames))")->check(CLI::Range(1, 4096));
  c->add_option("--tile", args->tile, "Tile size WxH in pixels (default 256x256)");
  c->add_option("--camera", args->camera,
                "auto, a camera NODE (index or name), or AZIMUTH,ELEVATION in degrees (default auto = 30,20)");
  c->add_option("--background", args->background, "#rrggbb[aa], r,g,b[,a], white, black, gray or transparent");
  c->add_option("--labels", args->labels, "Time, frame and title labels (default on)")->type_name("on|off");
  c->add_option("--grid", args->grid, "Ground grid under the model (default on)")->type_name("on|off");
  c->add_option("--compare", args->compare, "A second file drawn at the same times in a row beneath each row");
  c->add_option("--trail", args->trails, "Draw the path of this node (index or name) over the clip; repeatable");
  c->add_flag("--allow-external-uris", args->allow_external,
              "Read buffers and images whose URIs are absolute or leave the asset's folder");
  add_interp_flags(c, &args->interp);
  c->add_option("--out-dir", args->out_dir, "Write one sheet per input into DIR (made if missing) as NAME.png; instead of -o")
      ->type_name("DIR")->group("Batch");
  add_no_sync(c, &args->no_sync);
  add_verbosity(c, &args->verbosity, "Also each file's primitives, materials and textures, and the curves used");
  c->callback([args, exit_code, c] {
    if (c->count("--fps") && args->fps == 0) check_fps(0);  // 0 is "not given" inside
    *exit_code = run(*args);
  });
}

Command registered(40, add);

}  // namespace
}  // namespace cli
