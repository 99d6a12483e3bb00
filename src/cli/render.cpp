// gltf-bake render IN -o SHEET.png: a contact sheet of a clip, one tile per time, through OSMesa.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "cli/command.h"
#include "cli/interp_flags.h"
#include "io/document.h"
#include "io/error.h"
#include "io/json_util.h"
#include "render/job.h"
#include "render/mesh.h"
#include "render/sheet.h"

namespace cli {
namespace {

struct Args {
  std::string in, out, animation, range, columns_text, tile = "256x256", camera = "auto", background = "white",
                                                        labels = "on", grid = "on", compare;
  int frames = 0;
  double fps = 0;
  int columns = 0;
  std::vector<std::string> trails;
  InterpFlags interp;
};

std::string base_name(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f", v);
  return b;
}

// A node by index or by name (the first with that name).
int find_node(const anim::Rig& rig, const std::string& text, const char* flag) {
  if (!text.empty() && std::all_of(text.begin(), text.end(), ::isdigit)) {
    const size_t n = std::stoul(text);
    if (n >= rig.nodes.size()) throw UsageError(std::string(flag) + ": node " + text + " does not exist");
    return int(n);
  }
  for (size_t i = 0; i < rig.nodes.size(); ++i)
    if (rig.nodes[i].name == text) return int(i);
  throw UsageError(std::string(flag) + ": no node named \"" + text + "\"");
}

// The clip chosen by --animation (index or name); for --compare, the clip of the same name, else
// the same index. Null when the file has no animations.
const anim::Clip* pick_clip(const anim::Animations& a, const std::string& want, const std::string& file) {
  if (a.clips.empty()) {
    if (!want.empty()) throw io::Error(file + ": has no animations, --animation " + want + " cannot be found");
    return nullptr;
  }
  if (want.empty()) return &a.clips[0];
  if (want == "all") return nullptr;  // the caller merges every clip
  if (std::all_of(want.begin(), want.end(), ::isdigit)) {
    const size_t i = std::stoul(want);
    if (i >= a.clips.size())
      throw io::Error(file + ": --animation " + want + ": there are " + std::to_string(a.clips.size()) + " animations");
    return &a.clips[i];
  }
  for (const anim::Clip& c : a.clips)
    if (c.name == want) return &c;
  std::string names;
  for (const anim::Clip& c : a.clips) names += (names.empty() ? "" : ", ") + ("\"" + c.name + "\"");
  throw io::Error(file + ": no animation named \"" + want + "\" (there are " + names + ")");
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

void load(const std::string& path, Loaded* out) {
  io::LoadOptions opt;
  opt.meshes = true;
  opt.images = true;
  out->doc = io::load(path, opt);
  for (const std::string& w : out->doc.warnings) std::fprintf(stderr, "gltf-bake: warning: %s\n", w.c_str());
  out->animations = anim::read_animations(out->doc);
  for (const anim::Problem& p : out->animations.problems)
    std::fprintf(stderr, "gltf-bake: %s: %s\n", p.error ? "error" : "warning", p.message.c_str());
  out->rig = anim::read_rig(out->doc);
  out->meshes = render::read_meshes(*out->doc.model, path);
  for (const std::string& w : out->meshes.warnings) std::fprintf(stderr, "gltf-bake: warning: %s\n", w.c_str());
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

void run(const Args& a) {
  // Usage checks first: nothing is loaded for a command line that cannot work.
  if (a.frames && a.fps) throw UsageError("--frames and --fps exclude each other");
  int tw = 0, th = 0;
  {
    char x = 0;
    char rest = 0;
    if (std::sscanf(a.tile.c_str(), "%d%c%d%c", &tw, &x, &th, &rest) != 3 || (x != 'x' && x != 'X'))
      throw UsageError("--tile wants WxH, e.g. 256x256, not \"" + a.tile + "\"");
  }
  render::Rgba bg;
  if (!render::parse_color(a.background, &bg))
    throw UsageError("--background wants #rrggbb, #rrggbbaa, r,g,b or white/black/gray/transparent, not \"" +
                     a.background + "\"");
  double range_lo = NAN, range_hi = NAN;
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
    range_lo = parse(a.range.substr(0, colon));
    range_hi = parse(a.range.substr(colon + 1));
    if (range_lo > range_hi) throw UsageError("--range: START is after END");
  }
  render::CameraSpec cam;
  std::string camera_node;
  if (a.camera == "auto") {
    cam.kind = render::CameraSpec::Kind::Auto;
  } else if (double az, el; std::sscanf(a.camera.c_str(), "%lf,%lf", &az, &el) == 2 &&
                            a.camera.find_first_not_of("0123456789+-.,eE") == std::string::npos) {
    if (el < -90 || el > 90) throw UsageError("--camera: elevation must be within -90..90 degrees");
    cam.kind = render::CameraSpec::Kind::Orbit;
    cam.azimuth = az;
    cam.elevation = el;
  } else {
    cam.kind = render::CameraSpec::Kind::Node;
    camera_node = a.camera;
  }
  anim::CurveSettings settings = curve_settings(a.interp);  // throws UsageError on bad flags

  Loaded in, other;
  load(a.in, &in);
  const anim::Clip* clip = pick_clip(in.animations, a.animation, a.in);
  anim::Clip merged, other_merged;
  if (a.animation == "all" && !in.animations.clips.empty()) {
    clip = &(merged = merge_clips(in.animations));
  }
  const anim::Clip* other_clip = nullptr;
  if (!a.compare.empty()) {
    load(a.compare, &other);
    if (clip && clip->index < 0 && !other.animations.clips.empty()) {
      other_clip = &(other_merged = merge_clips(other.animations));
    } else if (clip && !other.animations.clips.empty()) {
      // The animation of the same name, else the same index (a bake keeps both).
      other_clip = &other.animations.clips[std::min<size_t>(clip->index, other.animations.clips.size() - 1)];
      for (const anim::Clip& c : other.animations.clips)
        if (c.name == clip->name) {
          other_clip = &c;
          break;
        }
    }
  }

  // Tile times over the clip (or --range): --frames evenly with both ends, or --fps on the grid.
  double start = clip ? clip->start : 0, end = clip ? clip->end : 0;
  if (other_clip) start = std::min(start, double(other_clip->start)), end = std::max(end, double(other_clip->end));
  if (!std::isnan(range_lo)) start = range_lo;
  if (!std::isnan(range_hi)) end = range_hi;
  if (end < start) throw UsageError("--range ends before the clip starts (" + fmt(start) + " s)");
  std::vector<double> times;
  if (a.fps) times = render::fps_times(start, end, a.fps);
  else times = render::even_times(start, end, end > start ? (a.frames ? a.frames : 16) : 1);
  if (times.empty() || times.size() > size_t(render::kMaxTiles))
    throw UsageError("more than " + std::to_string(render::kMaxTiles) + " tiles: lower --fps or --frames");
  std::vector<int> frames(times.size());
  for (size_t i = 0; i < frames.size(); ++i) frames[i] = int(i);

  render::SheetJob job;
  job.subjects.push_back({&in.doc, &in.rig, &in.meshes, clip, clip_label(a.in, clip)});
  if (!a.compare.empty()) job.subjects.push_back({&other.doc, &other.rig, &other.meshes, other_clip, clip_label(a.compare, other_clip)});
  job.curves = settings;
  job.times = times;
  job.frames = frames;
  job.columns = a.columns ? a.columns : std::min<int>(4, int(times.size()));
  job.tile_width = tw;
  job.tile_height = th;
  job.camera = cam;
  if (!camera_node.empty()) {
    job.camera.node = find_node(in.rig, camera_node, "--camera");
    if (in.rig.nodes[job.camera.node].camera < 0)
      throw UsageError("--camera: node \"" + camera_node + "\" has no camera (use auto or AZIMUTH,ELEVATION)");
  }
  job.background = bg;
  job.labels = a.labels == "on";
  job.grid = a.grid == "on";
  for (const std::string& t : a.trails) job.trails.push_back(find_node(in.rig, t, "--trail"));
  const std::string span = fmt(times.front()) + " .. " + fmt(times.back()) + " s, " + std::to_string(times.size()) +
                           (a.fps ? " frames at " + fmt(a.fps) + " fps" : " frames");
  const std::string modes = describe(a.interp);
  if (job.subjects.size() == 1) {
    job.title = {job.subjects[0].label, span + (modes.empty() ? "" : "  |  " + modes)};
  } else {
    job.title = {"A: " + job.subjects[0].label, "B: " + job.subjects[1].label,
                 span + (modes.empty() ? "" : "  |  " + modes)};
  }
  if (std::string e = job.validate(); !e.empty()) throw UsageError(e);

  render::Image sheet;
  if (std::string e = job.run(&sheet); !e.empty()) throw io::Error(e);
  if (std::string e = render::write_file(a.out, render::encode_png(sheet)); !e.empty()) throw io::Error(a.out + ": " + e);
}

void add(CLI::App& app, int* exit_code) {
  auto* args = new Args();  // lives as long as the process, like the App
  CLI::App* c = app.add_subcommand("render", "Render a contact sheet of an animation (PNG, headless through OSMesa)");
  c->add_option("IN", args->in, "Input .gltf or .glb")->required();
  c->add_option("-o,--output", args->out, "Output PNG (- for standard output)")->required();
  c->add_option("--animation", args->animation, "Animation index or name, or all (every animation at once); default 0");
  c->add_option("--frames", args->frames, "Tiles evenly spaced over the clip, both ends included (default 16)")
      ->check(CLI::Range(1, 4096));
  c->add_option("--fps", args->fps, "One tile every 1/F s from the start instead of --frames")
      ->check(CLI::PositiveNumber);
  c->add_option("--range", args->range, "START:END in seconds (default: the clip's keys; either may be empty)");
  c->add_option("--columns", args->columns, "Tiles per row (default min(4, frames))")->check(CLI::Range(1, 4096));
  c->add_option("--tile", args->tile, "Tile size WxH in pixels (default 256x256)");
  c->add_option("--camera", args->camera,
                "auto, a camera NODE (index or name), or AZIMUTH,ELEVATION in degrees (default auto = 30,20)");
  c->add_option("--background", args->background, "#rrggbb[aa], r,g,b[,a], white, black, gray or transparent");
  c->add_option("--labels", args->labels, "Time, frame and title labels (default on)")->check(CLI::IsMember({"on", "off"}));
  c->add_option("--grid", args->grid, "Ground grid under the model (default on)")->check(CLI::IsMember({"on", "off"}));
  c->add_option("--compare", args->compare, "A second file drawn at the same times in a row beneath each row");
  c->add_option("--trail", args->trails, "Draw the path of this node (index or name) over the clip; repeatable");
  add_interp_flags(c, &args->interp);
  c->callback([args, exit_code] {
    run(*args);
    *exit_code = kOk;
  });
}

Command registered(40, add);

}  // namespace
}  // namespace cli
