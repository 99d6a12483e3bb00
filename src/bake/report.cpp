#include "bake/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "io/text.h"

namespace bake {

namespace {

using Json = nlohmann::ordered_json;

// Deviations are measured in double but only meaningful to a few digits; rounding keeps the
// report stable across compilers' last-bit differences.
double round_sig(double v) { return v <= 0 ? v : io::rounded(v, 6); }
// Signed figures: 6 digits, and what is zero up to rounding (1e-17 of a sine) written as 0.
double tidy(double v) { return std::fabs(v) < 1e-12 ? 0 : io::rounded(v, 6); }

}  // namespace

RootMotionFigures root_motion_figures(const AnimationReport& a) {
  RootMotionFigures f;
  const double duration = a.end - a.start;
  for (const ChannelReport& c : a.channels) {
    if (!c.root_motion || c.root_removed.empty()) continue;
    f.any = true;
    f.node = c.node;
    const std::vector<double>& r = c.root_removed;
    if (c.path == "rotation") {
      f.yaw = r.back();
      continue;
    }
    for (size_t k = 3; k + 2 < r.size(); k += 3)
      f.distance += std::hypot(r[k] - r[k - 3], r[k + 1] - r[k - 2], r[k + 2] - r[k - 1]);
    for (int i = 0; i < 3; ++i) {
      f.displacement[i] = r[r.size() - 3 + size_t(i)];
      f.velocity[i] = duration > 0 ? f.displacement[i] / duration : 0;
    }
  }
  return f;
}

std::string report_json(const Report& r) {
  Json j = Json::object();
  j["input"] = r.input;
  j["output"] = r.output;
  j["fps"] = r.fps;
  j["output_interpolation"] = r.output_interpolation;
  Json anims = Json::array();
  for (const AnimationReport& a : r.animations) {
    Json ja = Json::object();
    ja["index"] = a.index;
    ja["name"] = a.name;
    ja["baked"] = a.baked;
    if (a.baked) {
      ja["start"] = a.start;
      ja["end"] = a.end;
      ja["time_shift"] = a.time_shift;
      ja["frames"] = a.frames;
      if (a.max_error_bound >= 0) {
        ja["max_error_bound"] = round_sig(a.max_error_bound);
        ja["max_world_error"] = round_sig(a.max_world_error);
        ja["max_world_error_node"] = a.worst_node;
        ja["bound_held"] = a.bound_held;
      }
      if (!a.split_of.empty()) ja["split_of"] = a.split_of;
      if (const RootMotionFigures f = root_motion_figures(a); f.any) {
        Json rm = Json::object();
        rm["node"] = f.node;
        rm["distance"] = round_sig(f.distance);
        rm["displacement"] = {tidy(f.displacement[0]), tidy(f.displacement[1]), tidy(f.displacement[2])};
        rm["average_velocity"] = {tidy(f.velocity[0]), tidy(f.velocity[1]), tidy(f.velocity[2])};
        rm["yaw_degrees"] = tidy(f.yaw);
        ja["root_motion"] = std::move(rm);
      }
    }
    Json chans = Json::array();
    for (const ChannelReport& c : a.channels) {
      Json jc = Json::object();
      jc["channel"] = c.channel;
      if (c.node >= 0) jc["node"] = c.node;
      jc["path"] = c.path;
      if (!c.pointer.empty()) jc["pointer"] = c.pointer;
      if (!c.pointer_type.empty()) jc["pointer_type"] = c.pointer_type;
      if (c.clamped) jc["clamped"] = c.clamped;
      jc["kept"] = c.kept;
      if (!c.mode.empty()) jc["mode"] = c.mode;
      jc["source_interpolation"] = c.source_interpolation;
      jc["output_interpolation"] = c.output_interpolation;
      jc["source_keys"] = c.source_keys;
      jc["output_keys"] = c.output_keys;
      if (c.candidates) jc["candidates"] = c.candidates;
      jc["looped"] = c.looped;
      jc["loop_closed"] = c.loop_closed;
      if (c.loop_sign < 0) jc["loop_sign"] = c.loop_sign;
      if (c.world_error >= 0) jc["world_error"] = round_sig(c.world_error);
      if (c.grid_miss >= 0) {
        jc["grid_miss"] = round_sig(c.grid_miss);
        if (c.key_rate > 0) jc["key_rate"] = c.key_rate;
      }
      if (c.blend_gap >= 0) {
        jc["loop_blend_gap"] = round_sig(c.blend_gap);
        jc["loop_blend_slope_gap"] = round_sig(c.blend_slope_gap);
      }
      if (c.max_deviation >= 0) {
        jc["max_deviation"] = round_sig(c.max_deviation);
        jc["deviation_unit"] = c.deviation_unit;
      }
      if (!c.note.empty()) jc["note"] = c.note;
      chans.push_back(std::move(jc));
    }
    ja["channels"] = std::move(chans);
    anims.push_back(std::move(ja));
  }
  j["animations"] = std::move(anims);
  j["notes"] = r.notes;
  return j.dump(2) + "\n";
}

std::string report_summary(const Report& r, bool verbose) {
  std::string s;
  size_t baked = 0, kept = 0, in_keys = 0, out_keys = 0, candidates = 0, clamped = 0;
  double worst_units = -1, worst_degrees = -1, bound = -1, world = -1;
  bool held = true;
  for (const AnimationReport& a : r.animations) {
    if (a.max_error_bound >= 0) {
      bound = std::max(bound, a.max_error_bound);
      world = std::max(world, a.max_world_error);
      held = held && a.bound_held;
    }
    for (const ChannelReport& c : a.channels) {
      candidates += c.candidates;
      clamped += c.clamped;
      (c.kept ? kept : baked)++;
      in_keys += c.source_keys;
      out_keys += c.output_keys;
      if (c.max_deviation >= 0) {
        double& w = std::string(c.deviation_unit) == "degrees" ? worst_degrees : worst_units;
        w = std::max(w, c.max_deviation);
      }
    }
  }
  s += r.output + ": " + std::to_string(baked) + " channel" + (baked == 1 ? "" : "s") + " baked";
  if (r.fps > 0 && r.output_interpolation != "keys") s += " at " + io::number(r.fps, 6) + " fps";
  s += " (" + r.output_interpolation + ")";
  if (kept) s += ", " + std::to_string(kept) + " kept as they were";
  s += "; " + std::to_string(in_keys) + " keys in, " + std::to_string(out_keys) + " out";
  if (bound >= 0)
    s += " (reduced from " + std::to_string(candidates) + " candidates; largest world error " + io::number(world, 3) +
         (held ? ", within " : ", the bound of ") + io::number(bound, 3) + (held ? "" : " not held: see the warning") + ")";
  if (worst_units >= 0) s += "; max deviation " + io::number(worst_units, 3) + " units";
  if (worst_degrees >= 0) s += (worst_units >= 0 ? ", " : "; max deviation ") + io::number(worst_degrees, 3) + " deg";
  s += "\n";
  if (clamped)
    s += "  note: " + std::to_string(clamped) + " pointer value component" + (clamped == 1 ? "" : "s") +
         " clamped back into the property's legal range (the curve overshot it)\n";
  for (const std::string& n : r.notes) s += "  note: " + n + "\n";
  for (const AnimationReport& a : r.animations) {
    const std::string name = "animations[" + std::to_string(a.index) + "]" + (a.name.empty() ? "" : " \"" + a.name + "\"");
    double gap_units = -1, gap_degrees = -1;
    for (const ChannelReport& c : a.channels)
      if (c.blend_gap >= 0) (c.path == "rotation" ? gap_degrees : gap_units) = std::max(c.path == "rotation" ? gap_degrees : gap_units, c.blend_gap);
    if (gap_units >= 0 || gap_degrees >= 0)
      s += "  " + name + ": loop-blend closed gaps of up to " + io::number(std::max(gap_units, 0.0), 3) + " units and " +
           io::number(std::max(gap_degrees, 0.0), 3) + " deg\n";
    if (const RootMotionFigures f = root_motion_figures(a); f.any)
      s += "  " + name + ": root motion removed from node " + std::to_string(f.node) + ": " + io::number(f.distance, 4) +
           " units travelled, average velocity (" + io::number(tidy(f.velocity[0]), 4) + ", " + io::number(tidy(f.velocity[1]), 4) +
           ", " + io::number(tidy(f.velocity[2]), 4) + ") per s, yaw " + io::number(tidy(f.yaw), 4) + " deg\n";
  }
  if (!verbose) return s;
  for (const AnimationReport& a : r.animations) {
    s += "  animations[" + std::to_string(a.index) + "]" + (a.name.empty() ? "" : " \"" + a.name + "\"");
    if (a.baked) {
      s += ": " + io::number(a.start, 6) + " .. " + io::number(a.end, 6) + " s, " + std::to_string(a.frames) + " frames";
    } else {
      s += ": not selected, kept";
    }
    s += "\n";
    for (const ChannelReport& c : a.channels) {
      s += "    channels[" + std::to_string(c.channel) + "] ";
      s += c.node >= 0 ? "node " + std::to_string(c.node) + " " + c.path : c.path + " " + c.pointer;
      if (c.kept) {
        s += ": kept (" + c.note + ")\n";
        continue;
      }
      s += ": " + c.mode + ", " + c.source_interpolation + " " + std::to_string(c.source_keys) + " keys -> " +
           c.output_interpolation + " " + std::to_string(c.output_keys);
      if (c.looped) s += c.loop_closed ? ", loop closed" : ", looped";
      if (c.max_deviation >= 0) s += ", max deviation " + io::number(c.max_deviation, 3) + " " + c.deviation_unit;
      if (c.clamped) s += ", " + std::to_string(c.clamped) + " clamped";
      if (!c.note.empty()) s += " (" + c.note + ")";
      s += "\n";
    }
  }
  return s;
}

}  // namespace bake
