// gltf-bake sample IN: every chosen node's pose at chosen times, as text that diffs well (CSV or
// JSON), through the same curves as bake, so it is also a numeric preview of a mode.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "anim/pointer.h"
#include "anim/pose.h"
#include "anim/read.h"
#include "bake/grid.h"
#include "cli/command.h"
#include "cli/common.h"
#include "cli/interp_flags.h"
#include "io/error.h"
#include "io/text.h"
#include "math/euler.h"
#include "math/quat.h"
#include "math/trs.h"

namespace cli {
namespace {

std::string num(double v) { return io::number(v); }
double tidy(double v) { return io::rounded(v); }

// RFC 4180: quote a field that holds a comma, a quote or a line break.
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

struct Flags {
  std::string file;
  std::vector<std::string> animations;
  std::string times_text;
  double fps = 30;
  std::string range;
  std::vector<std::string> nodes;
  std::string space = "local";
  std::string format = "csv";
  std::string rotation = "quat";
  bool allow_external = false;
  InterpFlags interp;
  Verbosity verbosity;
};

enum class RotationFormat { Quat, Matrix, Euler };

struct Output {
  RotationFormat rotation = RotationFormat::Quat;
  math::EulerOrder order;
};

Output parse_rotation(const std::string& text) {
  Output o;
  if (text == "quat") return o;
  if (text == "matrix") {
    o.rotation = RotationFormat::Matrix;
    return o;
  }
  if (text.rfind("euler:", 0) == 0 && math::parse_euler_order(text.substr(6), &o.order)) {
    o.rotation = RotationFormat::Euler;
    return o;
  }
  const std::string near = nearest(text, {"quat", "matrix", "euler:xyz", "euler:XYZ"});
  throw UsageError("--rotation-format " + text + ": " + (near.empty() ? "" : "did you mean '" + near + "'? ") +
                   "(choose quat, matrix or euler:ORDER: xyz extrinsic, XYZ intrinsic, any of the 12 orders)");
}

std::vector<double> parse_times(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    double t = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(t)) throw UsageError("--times: \"" + item + "\" is not a number");
    out.push_back(t);
  }
  std::sort(out.begin(), out.end());
  return out;
}

bool parse_range(const std::string& text, double* a, double* b) {
  size_t colon = text.find(':');
  if (colon == std::string::npos) return false;
  char* e1 = nullptr;
  char* e2 = nullptr;
  std::string sa = text.substr(0, colon), sb = text.substr(colon + 1);
  *a = std::strtod(sa.c_str(), &e1);
  *b = std::strtod(sb.c_str(), &e2);
  return !sa.empty() && !sb.empty() && *e1 == '\0' && *e2 == '\0' && std::isfinite(*a) && std::isfinite(*b) && *a <= *b;
}

// The node's pose as the numbers that get printed: translation, rotation (per format), scale.
struct NodeValues {
  std::vector<double> translation, rotation, scale, matrix;
};

NodeValues node_values(const anim::Rig& rig, const anim::Pose& pose, int n, bool world, const Output& out) {
  NodeValues v;
  glm::dmat4 m;
  math::Trs trs;
  if (world || rig.nodes[n].has_matrix) {
    // A node given as a matrix has no TRS of its own: print its matrix, decomposed.
    m = glm::dmat4(world ? pose.world[n] : rig.nodes[n].matrix);
    math::matrix_to_trs(m, &trs);  // a sheared matrix prints its nearest TRS
  } else {
    const anim::Trs& t = pose.local[n];
    trs.translation = glm::dvec3(t.translation);
    trs.rotation = glm::dquat(t.rotation);
    trs.scale = glm::dvec3(t.scale);
    m = math::trs_to_matrix(trs);
  }
  if (out.rotation == RotationFormat::Matrix) {
    double e[16];
    math::matrix_to_gltf(m, e);
    v.matrix.assign(e, e + 16);
    return v;
  }
  v.translation = {trs.translation.x, trs.translation.y, trs.translation.z};
  v.scale = {trs.scale.x, trs.scale.y, trs.scale.z};
  if (out.rotation == RotationFormat::Quat) {
    const glm::dquat& q = trs.rotation;
    v.rotation = {q.x, q.y, q.z, q.w};
  } else {
    glm::dvec3 a = math::quat_to_euler(trs.rotation, out.order);
    v.rotation = {glm::degrees(a.x), glm::degrees(a.y), glm::degrees(a.z)};
  }
  return v;
}

int resolve_node(const anim::Rig& rig, const std::string& want, const std::string& file) {
  for (size_t i = 0; i < rig.nodes.size(); ++i)
    if (rig.nodes[i].name == want) return int(i);
  char* end = nullptr;
  long index = std::strtol(want.c_str(), &end, 10);
  if (!want.empty() && *end == '\0' && index >= 0 && size_t(index) < rig.nodes.size()) return int(index);
  throw UsageError("--nodes: " + file + " has no node named or numbered \"" + want + "\"");
}

std::string csv_header(const Output& out, bool pointers) {
  std::string csv = "animation,time,node,name,";
  if (out.rotation == RotationFormat::Matrix) {
    for (int i = 0; i < 16; ++i) csv += "m" + std::to_string(i) + ",";
  } else {
    csv += "tx,ty,tz,";
    csv += out.rotation == RotationFormat::Quat ? "qx,qy,qz,qw," : "e1_deg,e2_deg,e3_deg,";
    csv += "sx,sy,sz,";
  }
  return csv + (pointers ? "weights,pointer,value\n" : "weights\n");
}

// KHR_animation_pointer properties (materials, cameras, lights, ...) the Object Model resolves:
// sampled beside the nodes and printed by pointer string, clamped into the property's range as
// bake writes them.
bool prints(const anim::Track& t) { return t.is_property() && t.property.resolved; }

void clamp_pointers(std::vector<anim::Sampled>* sampled) {
  for (anim::Sampled& s : *sampled)
    if (prints(*s.track))
      anim::clamp_to_property(s.track->property, s.track->values, s.track->width, io::Interpolation::Linear, {}, s.values);
}

std::string pointer_text(const anim::Track& t, const float* v) {
  std::string text;
  for (int c = 0; c < t.width; ++c)
    text += (c ? " " : "") + (t.property.step_only() ? std::string(v[c] != 0 ? "true" : "false") : num(v[c]));
  return text;
}

io::Json pointer_json(const anim::Track& t, const float* v) {
  if (t.property.step_only()) return v[0] != 0;
  if (t.width == 1 && t.property.type != anim::PointerType::FloatArray) return tidy(v[0]);
  io::Json a = io::Json::array();
  for (int c = 0; c < t.width; ++c) a.push_back(tidy(v[c]));
  return a;
}

// The times to sample a clip at: --times (inside --range when both are given), else the frame
// grid of --fps over the clip or the range. A grid's cost counts against the document's memory
// bound before it is made: per time the grid (12 bytes), each track's sampled values, and a pose
// slot (PoseJob refuses the poses themselves), so a small file claiming a clip of 1e6 s is a line.
std::vector<double> sample_times(const Flags& f, const anim::Clip& clip, bool has_range, double range_a, double range_b,
                                 const io::Document& doc, const std::string& file) {
  std::vector<double> times;
  if (!f.times_text.empty()) {
    times = parse_times(f.times_text);
    if (has_range)
      times.erase(std::remove_if(times.begin(), times.end(), [&](double t) { return t < range_a || t > range_b; }), times.end());
    return times;
  }
  const double a = has_range ? range_a : clip.start, b = has_range ? range_b : clip.end;
  if (std::string why = bake::check_frame_count(a, b, f.fps); !why.empty())
    throw io::Error(file + ": animations[" + std::to_string(clip.index) + "]: " + why);
  double per_time = 12 + 8 + sizeof(anim::Pose);
  for (const anim::Track& t : clip.tracks) per_time += 4.0 * t.width;
  const double bytes = bake::frame_count(a, b, f.fps) * per_time;
  io::spend_or_fail(doc, bytes, "animations[" + std::to_string(clip.index) + "]",
                    "sampling it at " + io::number(f.fps, 6) + " fps", "lower --fps, or give --range or --times");
  return bake::make_grid(a, b, f.fps).samples;
}

// The nodes asked for, else every node the clip drives, in index order.
std::vector<int> nodes_to_print(const Flags& f, const anim::Rig& rig, const anim::Clip& clip, const std::string& file) {
  std::vector<int> nodes;
  if (!f.nodes.empty()) {
    for (const std::string& n : f.nodes) nodes.push_back(resolve_node(rig, n, file));
  } else {
    for (const anim::Track& t : clip.tracks)
      if (t.node >= 0 && t.node < int(rig.nodes.size())) nodes.push_back(t.node);
  }
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  return nodes;
}

// One CSV row per node and time.
void add_csv_row(std::string* csv, int clip, double time, int n, const anim::Rig& rig, const NodeValues& v,
                 const std::vector<float>& w, const Output& out, bool pointers) {
  *csv += std::to_string(clip) + "," + num(time) + "," + std::to_string(n) + "," + csv_field(rig.nodes[n].name) + ",";
  auto add = [&](const std::vector<double>& xs) {
    for (double x : xs) *csv += num(x) + ",";
  };
  if (out.rotation == RotationFormat::Matrix) {
    add(v.matrix);
  } else {
    add(v.translation);
    add(v.rotation);
    add(v.scale);
  }
  for (size_t k = 0; k < w.size(); ++k) {
    if (k) *csv += ' ';
    *csv += num(w[k]);
  }
  *csv += pointers ? ",,\n" : "\n";
}

// One CSV row per pointer and time: the node and pose columns empty, the value's components
// space-separated (bool: true or false).
void add_pointer_row(std::string* csv, int clip, double time, const anim::Track& t, const float* v, const Output& out) {
  *csv += std::to_string(clip) + "," + num(time) + ",,," + std::string(out.rotation == RotationFormat::Matrix ? 16 : out.rotation == RotationFormat::Quat ? 10 : 9, ',') +
          "," + csv_field(t.pointer) + "," + pointer_text(t, v) + "\n";
}

io::Json json_node(int n, const anim::Rig& rig, const NodeValues& v, const std::vector<float>& w, const Output& out) {
  auto arr = [](const std::vector<double>& xs) {
    io::Json a = io::Json::array();
    for (double x : xs) a.push_back(tidy(x));
    return a;
  };
  io::Json jn = {{"index", n}, {"name", rig.nodes[n].name}};
  if (out.rotation == RotationFormat::Matrix) {
    jn["matrix"] = arr(v.matrix);
  } else {
    jn["translation"] = arr(v.translation);
    jn["rotation"] = arr(v.rotation);
    jn["scale"] = arr(v.scale);
  }
  jn["weights"] = arr(std::vector<double>(w.begin(), w.end()));
  return jn;
}

void run_sample(const Flags& f) {
  check_verbosity(f.verbosity);
  check_fps(f.fps);
  check_choice("--space", f.space, {"local", "world"});
  check_choice("--format", f.format, {"csv", "json"});
  Output out = parse_rotation(f.rotation);
  const bool world = f.space == "world";
  anim::CurveSettings settings = curve_settings(f.interp);
  double range_a = 0, range_b = 0;
  const bool has_range = !f.range.empty();
  if (has_range && !parse_range(f.range, &range_a, &range_b))
    throw UsageError("--range \"" + f.range + "\": use START:END in seconds with START <= END");

  io::LoadOptions options;
  options.allow_external_uris = f.allow_external;
  io::Document doc = io::load(f.file, options);
  const std::string file = io::display_name(doc);
  anim::Animations anims = anim::read_animations(doc);
  std::vector<std::string> warnings = anim::check_problems(anims.problems);
  anim::Rig rig = anim::read_rig(doc);
  std::vector<std::string> names;
  for (const anim::Clip& c : anims.clips) names.push_back(c.name);
  const std::vector<int> clips = anim::select_animations(names, f.animations, file);

  io::Json json = {{"file", f.file}, {"space", f.space}, {"rotation_format", f.rotation}, {"animations", io::Json::array()}};
  bool pointers = false;
  for (int ci : clips)
    for (const anim::Track& t : anims.clips[ci].tracks) pointers = pointers || prints(t);
  std::string csv = f.format == "csv" ? csv_header(out, pointers) : "";
  size_t rows = 0;
  for (int ci : clips) {
    const anim::Clip& clip = anims.clips[ci];
    if (has_range)
      if (std::string w = range_warning(file, clip.index, clip.name, range_a, range_b, clip.start, clip.end); !w.empty())
        warnings.push_back(w);
    const std::vector<double> times = sample_times(f, clip, has_range, range_a, range_b, doc, file);
    rows += times.size() * nodes_to_print(f, rig, clip, file).size();
    const std::vector<int> nodes = nodes_to_print(f, rig, clip, file);
    std::vector<anim::Sampled> sampled;
    // A mode that cannot apply to a channel is the user's choice, not the file's fault.
    if (std::string why = anim::sample_clip(clip, settings, times, &sampled, true); !why.empty()) throw UsageError(file + ": " + why);
    clamp_pointers(&sampled);
    std::vector<anim::Pose> poses(times.size());
    anim::PoseJob job{&rig, sampled, poses};
    if (std::string why = job.validate(); !why.empty()) throw io::Error(file + ": " + why);
    job.run();

    io::Json janim = {{"index", clip.index}, {"name", clip.name}, {"samples", io::Json::array()}};
    for (size_t i = 0; i < times.size(); ++i) {
      io::Json jsample = {{"time", tidy(times[i])}, {"nodes", io::Json::array()}};
      for (int n : nodes) {
        const NodeValues v = node_values(rig, poses[i], n, world, out);
        if (f.format == "csv") add_csv_row(&csv, clip.index, times[i], n, rig, v, poses[i].weights[n], out, pointers);
        else jsample["nodes"].push_back(json_node(n, rig, v, poses[i].weights[n], out));
      }
      for (const anim::Sampled& s : sampled) {
        if (!prints(*s.track)) continue;
        const float* v = s.values.data() + i * size_t(s.track->width);
        if (f.format == "csv") add_pointer_row(&csv, clip.index, times[i], *s.track, v, out);
        else jsample["pointers"][s.track->pointer] = pointer_json(*s.track, v);
      }
      if (f.format == "json") janim["samples"].push_back(jsample);
    }
    if (f.format == "json") json["animations"].push_back(janim);
  }
  if (!f.verbosity.quiet)
    for (const std::string& w : warnings) std::fprintf(stderr, "gltf-bake: warning: %s\n", w.c_str());
  if (f.format == "csv") std::cout << csv;
  else std::cout << json.dump(2) << "\n";
  std::cout.flush();
  if (f.verbosity.verbose)
    std::fprintf(stderr, "gltf-bake: %s: %zu animation%s, %zu poses (node x time) printed\n", file.c_str(), clips.size(),
                 clips.size() == 1 ? "" : "s", rows);
}

void add_sample(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("sample", "Print node poses at chosen times (CSV or JSON), through the same curves as bake");
  cmd->footer(
      "Examples:\n"
      "    gltf-bake sample walk.glb --fps 10 --nodes Hips           CSV, one row per node and time\n"
      "    gltf-bake sample walk.glb --times 0.5 --space world --rotation-format euler:XYZ --format json\n"
      "    gltf-bake sample walk.glb --rotation catmull-rom --fps 60  preview a curve before baking\n"
      "KHR_animation_pointer properties (materials, cameras, lights) print by pointer: CSV columns pointer,value; JSON \"pointers\".\n"
      "Exit codes: 0 printed; 1 bad input; 2 usage error (an unknown --animation too).\n"
      "Manual: cli-sample-diff.md in the gltf-bake documentation (share/doc/gltf-bake/docs).");
  cmd->add_option("IN", f->file, "The .gltf or .glb to sample ('-' for standard input)")->required();
  cmd->add_option("--animation", f->animations, "Animation to sample, by name or index (repeatable; default: all)");
  auto* times = cmd->add_option("--times", f->times_text, "Comma-separated times in seconds, e.g. 0,0.5,1.25");
  cmd->add_option("--fps", f->fps, "Sample at t = start + k/fps, the end included; in (0, 1000], default 30")
      ->type_name("FPS")->excludes(times);
  cmd->add_option("--range", f->range, "START:END in seconds: sample only inside it");
  cmd->add_option("--nodes", f->nodes, "Nodes to print, by name or index (comma-separated; default: the animated ones)")
      ->delimiter(',');
  cmd->add_option("--space", f->space, "local: each node's own TRS; world: composed down the hierarchy (M = T*R*S)")
      ->type_name("local|world")->default_str("local");
  cmd->add_option("--format", f->format, "CSV or JSON on standard output")->type_name("csv|json")->default_str("csv");
  cmd->add_option("--rotation-format", f->rotation,
                  "quat (x,y,z,w as glTF stores it), matrix (the node's column-major 4x4 instead of T/R/S), "
                  "or euler:ORDER in degrees (xyz extrinsic, XYZ intrinsic, any of the 12 orders)")
      ->default_val("quat");
  cmd->add_flag("--allow-external-uris", f->allow_external, "Read URIs that are absolute or leave the asset's folder");
  add_interp_flags(cmd, &f->interp);
  add_verbosity(cmd, &f->verbosity, "A line on stderr saying how many poses were printed");
  cmd->callback([f, exit_code] {
    run_sample(*f);
    *exit_code = kOk;
  });
}

Command sample_command(40, add_sample);

}  // namespace
}  // namespace cli
