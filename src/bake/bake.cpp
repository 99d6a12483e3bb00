// The bake of a whole document: per animation a frame grid, then one channel at a time read,
// curved, resampled and dropped again, so a long clip's decoded keys never all sit in memory
// beside the file (only the baked output accumulates).
#include "bake/bake.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "anim/read.h"
#include "bake/grid.h"
#include "io/error.h"
#include "io/json_util.h"

namespace bake {

namespace {

using io::Json;

const Json* member(const Json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}


std::string animation_place(int a, const std::string& name) {
  return "animations[" + std::to_string(a) + "]" + (name.empty() ? "" : " \"" + name + "\"");
}

const std::optional<interp::Mode>& chosen_mode(const anim::CurveSettings& s, anim::Path p) {
  static const std::optional<interp::Mode> none;
  switch (p) {
    case anim::Path::Translation: return s.translation;
    case anim::Path::Rotation: return s.rotation;
    case anim::Path::Scale: return s.scale;
    case anim::Path::Weights: return s.weights;
    case anim::Path::Pointer: return none;
  }
  return none;
}

int sampler_index(const Json& channel) {
  const Json* s = member(channel, "sampler");
  return s && s->is_number_unsigned() ? s->get<int>() : -1;
}

std::string channel_path(const Json& channel) {
  const Json* target = member(channel, "target");
  return target ? io::get_string(*target, "path") : "";
}

bool has_node(const Json& channel) {
  const Json* target = member(channel, "target");
  return target && member(*target, "node");
}

}  // namespace

std::vector<int> select_animations(const io::Document& doc, const std::vector<std::string>& selectors) {
  const Json* anims = member(doc.json, "animations");
  size_t count = anims && anims->is_array() ? anims->size() : 0;
  std::vector<char> picked(count, 0);
  if (selectors.empty()) std::fill(picked.begin(), picked.end(), 1);
  for (const std::string& sel : selectors) {
    bool found = false;
    for (size_t a = 0; a < count; ++a)
      if (io::get_string((*anims)[a], "name") == sel) picked[a] = 1, found = true;
    if (!found && !sel.empty() && sel.find_first_not_of("0123456789") == std::string::npos && sel.size() < 10) {
      size_t i = std::stoul(sel);
      if (i < count) picked[i] = 1, found = true;
    }
    if (!found) {
      std::string list;
      for (size_t a = 0; a < count && a < 20; ++a)
        list += (a ? ", " : "") + std::to_string(a) + " \"" + io::get_string((*anims)[a], "name") + "\"";
      if (count > 20) list += ", ...";
      throw UsageError(io::display_name(doc) + ": --animation " + sel + ": no animation has that name or index" +
                       (count ? " (the file has " + list + ")" : " (the file has no animations)"));
    }
  }
  std::vector<int> out;
  for (size_t a = 0; a < count; ++a)
    if (picked[a]) out.push_back(int(a));
  return out;
}

std::string BakeJob::validate() const {
  const Settings& s = settings;
  if (!doc) return "no document";
  if (!result) return "no result";
  if (!(s.fps > 0) || !std::isfinite(s.fps) || s.fps > 1000) return "--fps must be a number in (0, 1000], got " + fmt(s.fps);
  if (s.has_range) {
    if (!std::isfinite(s.range_start) || !std::isfinite(s.range_end) || s.range_start < 0)
      return "--range START:END needs finite times, START >= 0";
    if (!(s.range_end > s.range_start)) return "--range END must be after START";
  }
  if (s.curves.loop_period < 0 || !std::isfinite(s.curves.loop_period)) return "--loop-period must be positive";
  if (s.quantize_bits != 0 && s.quantize_bits != 8 && s.quantize_bits != 16) return "--quantize takes 8 or 16 bits";
  return "";
}

void BakeJob::run() const {
  if (std::string p = validate(); !p.empty()) throw UsageError(p);
  const io::Document& d = *doc;
  const Settings& s = settings;
  Result& r = *result;
  const std::string file = io::display_name(d);
  r.report.fps = s.keep_keys ? 0 : s.fps;
  r.report.output_interpolation = s.keep_keys ? "keys" : output_name(s.output);

  const Json* anims = member(d.json, "animations");
  if (!anims) {
    r.report.notes.push_back("the file has no animations; written unchanged otherwise");
    return;
  }
  if (!anims->is_array()) io::fail(file, "animations", "not an array");
  std::vector<int> selected = select_animations(d, s.animations);
  std::vector<char> is_selected(anims->size(), 0);
  size_t total_channels = 0, done_channels = 0;
  for (int a : selected) {
    is_selected[size_t(a)] = 1;
    if (const Json* ch = member((*anims)[size_t(a)], "channels"); ch && ch->is_array()) total_channels += ch->size();
  }

  std::vector<std::string> errors;
  for (size_t a = 0; a < anims->size(); ++a) {
    const Json& anim = (*anims)[a];
    AnimationReport ar;
    ar.index = int(a);
    ar.name = io::get_string(anim, "name");
    const std::string aplace = animation_place(int(a), ar.name);
    const Json* channels = member(anim, "channels");
    const Json* samplers = member(anim, "samplers");
    if (!channels || !channels->is_array() || channels->empty()) {
      r.report.notes.push_back(aplace + " has no channels; left out");
      r.report.animations.push_back(std::move(ar));
      continue;
    }
    const size_t n_samplers = samplers && samplers->is_array() ? samplers->size() : 0;

    io::AnimationOut out;
    out.source = int(a);
    // A channel written as it was keeps its sampler (one copy however many channels share it).
    std::map<int, int> kept_sampler;
    auto keep_channel = [&](size_t c, const std::string& why, const std::string& path) {
      int smp = sampler_index((*channels)[c]);
      if (smp < 0 || size_t(smp) >= n_samplers) {
        errors.push_back(io::where(file, aplace + " channels[" + std::to_string(c) + "]", "sampler index is missing or out of range"));
        return;
      }
      auto [it, fresh] = kept_sampler.emplace(smp, int(out.samplers.size()));
      if (fresh) {
        io::SamplerOut keep;
        keep.keep = smp;
        out.samplers.push_back(keep);
      }
      out.channels.push_back({int(c), it->second});
      ChannelReport cr;
      cr.channel = int(c);
      cr.path = path;
      if (const Json* t = member((*channels)[c], "target"))
        if (const Json* n = member(*t, "node"); n && n->is_number_unsigned()) cr.node = n->get<int>();
      cr.kept = true;
      cr.note = why;
      cr.source_interpolation = io::get_string((*samplers)[size_t(smp)], "interpolation");
      if (cr.source_interpolation.empty()) cr.source_interpolation = "LINEAR";
      cr.output_interpolation = cr.source_interpolation;
      ar.channels.push_back(std::move(cr));
    };

    if (!is_selected[a]) {
      for (size_t c = 0; c < channels->size(); ++c) keep_channel(c, "animation not selected", channel_path((*channels)[c]));
      r.report.animations.push_back(std::move(ar));
      if (!out.channels.empty()) r.animations.push_back(std::move(out));
      continue;
    }
    ar.baked = true;

    // Pass 1: the animation's time range from its samplers' inputs (times only, each accessor once).
    std::map<int, std::pair<float, float>> input_range;
    bool any = false;
    double clip_start = 0, clip_end = 0;
    for (size_t c = 0; c < channels->size(); ++c) {
      const Json& ch = (*channels)[c];
      int smp = sampler_index(ch);
      if (smp < 0 || size_t(smp) >= n_samplers) continue;
      if (!has_node(ch) && channel_path(ch) != "pointer") continue;
      const Json* in = member((*samplers)[size_t(smp)], "input");
      if (!in || !in->is_number_unsigned()) continue;
      int acc = in->get<int>();
      auto it = input_range.find(acc);
      if (it == input_range.end()) {
        std::vector<float> t = io::read_accessor_floats(d, acc);
        if (t.empty()) continue;
        it = input_range.emplace(acc, std::make_pair(t.front(), t.back())).first;
      }
      clip_start = any ? std::min(clip_start, double(it->second.first)) : it->second.first;
      clip_end = any ? std::max(clip_end, double(it->second.second)) : it->second.second;
      any = true;
    }
    double start = s.has_range ? s.range_start : clip_start;
    double end = s.has_range ? s.range_end : clip_end;
    if (!s.has_range && s.curves.loop == anim::CurveSettings::Loop::On && s.curves.loop_period > 0)
      end = std::max(end, clip_start + s.curves.loop_period);
    const double shift = s.has_range && !s.keep_times ? s.range_start : 0;
    ar.start = start;
    ar.end = end;
    ar.time_shift = shift;

    Grid grid;
    std::span<const float> grid_times;
    if (!s.keep_keys && any) {
      if (std::string why = check_frame_count(start, end, s.fps); !why.empty())
        io::fail(file, "animations[" + std::to_string(a) + "]", why);
      grid = make_grid(start, end, s.fps, shift);
      r.storage.emplace_back(grid.times);
      grid_times = r.storage.back();
      ar.frames = grid.times.size();
    }

    // Pass 2: one channel at a time.
    anim::Targets targets;  // duplicates are found across the animation's channels
    for (size_t c = 0; c < channels->size(); ++c) {
      const Json& ch = (*channels)[c];
      const std::string cplace = aplace + " channels[" + std::to_string(c) + "]";
      std::vector<anim::Problem> problems;
      anim::Track track;
      const bool read = anim::read_track(d, int(a), int(c), &targets, &track, &problems);
      bool failed = false;
      std::string warning;
      for (const anim::Problem& p : problems) {
        if (p.error) {
          errors.push_back(p.message);
          failed = true;
        } else {
          r.warnings.push_back(p.message);
          warning = p.message;
        }
      }
      if (s.progress) s.progress(++done_channels, total_channels);
      if (failed) continue;
      if (!read) {
        // Not an error but nothing to reinterpret (e.g. no target node): keep it as it was.
        keep_channel(c, warning.empty() ? "not readable as a track" : warning, channel_path(ch));
        continue;
      }
      if (track.path == anim::Path::Pointer) {
        keep_channel(c, "KHR_animation_pointer channels are kept as they were (not reinterpreted yet)", "pointer");
        ar.channels.back().pointer = track.pointer;
        ar.channels.back().source_keys = ar.channels.back().output_keys = track.key_count();
        if (s.has_range) ar.channels.back().note += "; not trimmed by --range";
        continue;
      }

      const bool explicit_mode = chosen_mode(s.curves, track.path).has_value();
      const bool step_as_is = !explicit_mode && track.interpolation == anim::Interpolation::Step;
      // The faithful path: the sampler's own interpolation evaluated straight from its keys,
      // without preparing a curve over every key of a long clip. Looping changes nothing inside
      // the key range for step, linear and authored tangents, and the bake clamps outside it.
      const bool direct = !explicit_mode && !s.keep_keys && !s.measure && s.curves.loop != anim::CurveSettings::Loop::On &&
                          (step_as_is || s.output != Output::CubicSpline);
      interp::Curve curve;
      std::string why = direct ? "" : anim::build_track_curve(track, s.curves, &curve);
      if (!why.empty()) {
        std::string msg = io::where(file, cplace + " (" + anim::path_name(track.path) + ")", why);
        if (explicit_mode || s.curves.loop == anim::CurveSettings::Loop::On) {
          if (why.find("period") != std::string::npos) msg += "; give --loop-period SECONDS or use --loop auto";
          throw UsageError(msg);
        }
        io::fail(file, cplace, why);
      }
      const interp::Mode mode = anim::resolve_mode(track, s.curves);
      const bool rotation = track.path == anim::Path::Rotation;
      const bool weights = track.path == anim::Path::Weights;
      const bool looped = direct ? s.curves.loop == anim::CurveSettings::Loop::Auto && track.key_count() > 1 &&
                                       anim::closes_loop(track)
                                 : curve.loop;
      const double c_start = direct ? double(track.times.front()) : interp::curve_start(curve);
      const double c_end = direct ? double(track.times.back()) : interp::curve_end(curve);

      ChannelReport cr;
      cr.channel = int(c);
      cr.node = track.node;
      cr.path = anim::path_name(track.path);
      cr.mode = interp::mode_name(mode);
      if (rotation && mode == interp::Mode::Linear) cr.mode = "slerp";
      cr.source_interpolation = anim::interpolation_name(track.interpolation);
      cr.source_keys = track.key_count();
      cr.looped = looped;
      cr.deviation_unit = rotation ? "degrees" : "units";

      // Where this channel is written: the shared grid, or its own keys (STEP under auto, keep-keys).
      Output output = s.output;
      Grid own;
      if (step_as_is || s.keep_keys) {
        std::vector<float> key_times;
        if (step_as_is) {
          key_times = track.times;
          output = Output::Step;
        } else {
          for (double t : interp::key_times(curve)) key_times.push_back(float(t));
          interp::Mode exact = interp::Mode::CubicSpline;
          interp::exact_gltf_mode(curve, &exact);
          output = exact == interp::Mode::Step ? Output::Step : exact == interp::Mode::Linear ? Output::Linear : Output::CubicSpline;
          if (!exact_at_keys(curve, output)) cr.note = "keep-keys: this mode is not a glTF curve; tangents are the curve's derivative";
        }
        double ks = s.has_range ? start : double(key_times.front());
        double ke = s.has_range ? end : std::max(double(key_times.back()), c_end);
        own = key_grid(key_times, ks, ke, shift);
      }
      const Grid& g = (step_as_is || s.keep_keys) ? own : grid;
      if (output == Output::CubicSpline && g.times.size() < 2) {
        output = Output::Linear;
        cr.note = "one key: written LINEAR (CUBICSPLINE needs two)";
      }

      // A looped curve repeats outside its range, but the source clamps there (glTF): so does the bake.
      std::vector<double> samples = g.samples;
      if (looped)
        for (double& t : samples) t = std::clamp(t, c_start, c_end);

      const bool close_loop = looped && g.samples.size() > 1 && g.samples.front() == c_start && g.samples.back() == c_end;
      if (direct) {
        KeysJob job;
        job.keys = {track.times, track.values, track.in_tangents, track.out_tangents, track.width,
                    rotation ? interp::Kind::Rotation : interp::Kind::Vector};
        job.interpolation = track.interpolation == anim::Interpolation::Step     ? Output::Step
                          : track.interpolation == anim::Interpolation::Linear ? Output::Linear
                                                                               : Output::CubicSpline;
        r.storage.emplace_back(samples.size() * size_t(track.width));
        job.times = samples;
        job.values = r.storage.back();
        if (!job.run()) io::fail(file, cplace, "internal: resampling failed");
        if (close_loop)
          std::memcpy(r.storage.back().data() + (samples.size() - 1) * size_t(track.width), r.storage.back().data(),
                      sizeof(float) * size_t(track.width));
      } else {
        ResampleJob job;
        job.curve = &curve;
        job.times = samples;
        job.output = output;
        job.raw_rotation_tangents = true;
        job.close_loop = close_loop;
        r.storage.emplace_back(job.expected_size());
        job.values = r.storage.back();
        if (!job.run()) io::fail(file, cplace, "internal: resampling failed");
      }
      std::vector<float>& values = r.storage.back();
      if (looped && output == Output::CubicSpline) {
        // Frames held by the clamp above do not move: zero tangents there.
        const size_t w = size_t(track.width);
        for (size_t i = 0; i < samples.size(); ++i)
          if (g.samples[i] < c_start || g.samples[i] > c_end) {
            std::fill_n(&values[(3 * i) * w], w, 0.f);
            std::fill_n(&values[(3 * i + 2) * w], w, 0.f);
          }
      }

      io::Storage storage = io::Storage::Float;
      if (s.quantize_bits && (rotation || weights) && output != Output::CubicSpline) {
        bool unit = std::all_of(values.begin(), values.end(), [](float v) { return v >= 0 && v <= 1; });
        bool signed_unit = std::all_of(values.begin(), values.end(), [](float v) { return v >= -1 && v <= 1; });
        bool is_signed = rotation || !unit;
        if (rotation || signed_unit) {
          quantize_in_place(values, s.quantize_bits, is_signed);
          storage = s.quantize_bits == 16 ? (is_signed ? io::Storage::Short : io::Storage::UnsignedShort)
                                          : (is_signed ? io::Storage::Byte : io::Storage::UnsignedByte);
        } else {
          cr.note = "weights outside [-1, 1]: kept as float";
        }
      }

      if (s.measure) {
        DeviationJob dev;
        dev.curve = &curve;
        dev.times = samples;
        dev.values = values;
        dev.output = output;
        dev.weights = weights;
        dev.result = &cr.max_deviation;
        if (!dev.run()) cr.max_deviation = -1;
      }

      const size_t w = size_t(track.width);
      const size_t n_out = g.times.size();
      const float* first = output == Output::CubicSpline ? &values[w] : &values[0];
      const float* last = output == Output::CubicSpline ? &values[(3 * (n_out - 1) + 1) * w] : &values[(n_out - 1) * w];
      cr.loop_closed = n_out > 1 && std::memcmp(first, last, sizeof(float) * w) == 0;
      cr.output_keys = n_out;
      cr.output_interpolation = output_name(output);

      io::SamplerOut so;
      so.interpolation = output_name(output);
      if (&g == &grid) {
        so.times = grid_times;
      } else {
        r.storage.emplace_back(own.times);
        so.times = r.storage.back();
      }
      so.values = values;
      so.width = weights ? 1 : track.width;
      so.storage = storage;
      out.channels.push_back({int(c), int(out.samplers.size())});
      out.samplers.push_back(so);
      ar.channels.push_back(std::move(cr));
    }
    r.report.animations.push_back(std::move(ar));
    if (!out.channels.empty()) r.animations.push_back(std::move(out));
  }
  if (!errors.empty()) {
    std::string msg = errors.front();
    if (errors.size() > 1) {
      for (size_t i = 1; i < errors.size() && i < 10; ++i) msg += "\n  " + errors[i];
      if (errors.size() > 10) msg += "\n  ... and " + std::to_string(errors.size() - 10) + " more";
    }
    throw io::Error(msg);
  }
}

}  // namespace bake
