// The bake of a whole document: per animation a plan (range and frame grid), then one channel at
// a time read, curved, resampled, quantized, measured and dropped again, so a long clip's decoded
// keys never all sit in memory beside the file (only the baked output accumulates).
#include "bake/bake.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "anim/read.h"
#include "io/error.h"
#include "io/text.h"

namespace bake {

namespace {

// What one animation's bake accumulates: the writer's animation and the report's.
struct AnimationBake {
  io::AnimationOut out;
  AnimationReport report;
  std::map<int, int> kept_sampler;  // source sampler -> its index in out.samplers
};

// How one track is baked, decided before anything is sampled.
struct Choice {
  interp::Mode mode = interp::Mode::Linear;
  bool explicit_mode = false;  // the user named a mode for this path
  bool step_as_is = false;     // a STEP sampler under auto: its own keys, exact edges
  // The faithful path: the sampler's own interpolation played straight from its keys, without
  // preparing a curve over every key of a long clip. Looping changes nothing inside the key
  // range for step, linear and authored tangents, and the bake clamps outside it.
  bool direct = false;
};

// Where and how one track is written: its key times (shared grid or its own) and interpolation.
struct Placement {
  const Grid* grid = nullptr;
  Grid own;  // STEP under auto and keep-keys: the track's own keys
  Interpolation output = Interpolation::Linear;
  std::string note;
};

// A channel written as it was keeps its sampler (one copy however many channels share it).
void keep_channel(const anim::ChannelOutline& c, int index, const std::string& why, const std::string& path,
                  const std::string& cplace, const std::string& file, AnimationBake* ab,
                  std::vector<std::string>* errors) {
  if (c.sampler < 0) {
    errors->push_back(io::where(file, cplace, "sampler index is missing or out of range"));
    return;
  }
  auto [it, fresh] = ab->kept_sampler.emplace(c.sampler, int(ab->out.samplers.size()));
  if (fresh) {
    io::SamplerOut keep;
    keep.keep = c.sampler;
    ab->out.samplers.push_back(keep);
  }
  ab->out.channels.push_back({index, it->second});
  ChannelReport cr;
  cr.channel = index;
  cr.path = path;
  cr.node = c.node;
  cr.kept = true;
  cr.note = why;
  cr.source_interpolation = cr.output_interpolation = c.interpolation;
  ab->report.channels.push_back(std::move(cr));
}

Plan plan_animation(const anim::ClipOutline& clip, const Settings& s, const std::string& file, Result* r) {
  Plan p;
  p.start = s.has_range ? s.range_start : clip.start;
  p.end = s.has_range ? s.range_end : clip.end;
  if (!s.has_range && s.curves.loop == anim::CurveSettings::Loop::On && s.curves.loop_period > 0)
    p.end = std::max(p.end, clip.start + s.curves.loop_period);
  p.shift = s.has_range && !s.keep_times ? s.range_start : 0;
  if (!s.keep_keys && clip.has_times) {
    if (std::string why = check_frame_count(p.start, p.end, s.fps); !why.empty())
      io::fail(file, "animations[" + std::to_string(clip.index) + "]", why);
    p.grid = make_grid(p.start, p.end, s.fps, p.shift);
    r->storage.emplace_back(p.grid.times);
    p.grid_times = r->storage.back();
  }
  return p;
}

Choice choose(const anim::Track& track, const Settings& s) {
  Choice c;
  c.explicit_mode = anim::chosen_mode(s.curves, track.path).has_value();
  c.step_as_is = !c.explicit_mode && track.interpolation == Interpolation::Step;
  // Not a function of s.measure: asking for a report never changes a byte of the output.
  c.direct = !c.explicit_mode && !s.keep_keys && s.curves.loop != anim::CurveSettings::Loop::On &&
             (c.step_as_is || s.output != Interpolation::CubicSpline);
  c.mode = anim::resolve_mode(track, s.curves);
  return c;
}

// The track's curve, unless the faithful path plays its keys directly. A mode or loop the user
// asked for that does not fit the track is a usage error; anything else is the file's fault.
void build_curve(const anim::Track& track, const Choice& c, const Settings& s, const std::string& file,
                 const std::string& cplace, interp::Curve* curve) {
  if (c.direct) return;
  const std::string why = anim::build_track_curve(track, s.curves, curve);
  if (why.empty()) return;
  const bool loop_on = s.curves.loop == anim::CurveSettings::Loop::On;
  if (!c.explicit_mode && !loop_on) io::fail(file, cplace, why);
  std::string msg = io::where(file, cplace + " (" + anim::path_name(track.path) + ")", why);
  if (loop_on && s.curves.loop_period == 0 && !anim::closes_loop(track))
    msg += "; give --loop-period SECONDS or use --loop auto";
  throw io::UsageError(msg);
}

Placement place(const anim::Track& track, const interp::Curve& curve, const Choice& c, const Plan& plan,
                const Settings& s, double c_end) {
  Placement p;
  p.output = s.output;
  p.grid = &plan.grid;
  if (c.step_as_is || s.keep_keys) {
    std::vector<float> key_times;
    if (c.step_as_is) {
      key_times = track.times;
      p.output = Interpolation::Step;
    } else {
      for (double t : interp::key_times(curve)) key_times.push_back(float(t));
      interp::Mode exact = interp::Mode::CubicSpline;
      if (!interp::exact_gltf_mode(curve, &exact))
        p.note = "keep-keys: this mode is not a glTF curve; tangents are the curve's derivative";
      p.output = exact == interp::Mode::Step     ? Interpolation::Step
               : exact == interp::Mode::Linear ? Interpolation::Linear
                                               : Interpolation::CubicSpline;
    }
    const double ks = s.has_range ? plan.start : double(key_times.front());
    const double ke = s.has_range ? plan.end : std::max(double(key_times.back()), c_end);
    p.own = key_grid(key_times, ks, ke, plan.shift);
    p.grid = &p.own;
  }
  if (p.output == Interpolation::CubicSpline && p.grid->times.size() < 2) {
    p.output = Interpolation::Linear;
    p.note = "one key: written LINEAR (CUBICSPLINE needs two)";
  }
  return p;
}

// The track's values at the placement's samples, as glTF sampler output.
std::vector<float> resample(const anim::Track& track, const interp::Curve& curve, const Choice& c, const Placement& p,
                            bool looped, double c_start, double c_end, const std::string& file, const std::string& cplace) {
  const Grid& g = *p.grid;
  const size_t w = size_t(track.width), n = g.samples.size();
  const bool close_loop = looped && n > 1 && g.samples.front() == c_start && g.samples.back() == c_end;
  std::vector<float> values;
  if (c.direct) {
    KeysJob job;
    job.keys = {track.times, track.values, track.in_tangents, track.out_tangents, track.width,
                track.path == anim::Path::Rotation ? interp::Kind::Rotation : interp::Kind::Vector};
    job.interpolation = track.interpolation;
    job.times = g.samples;
    values.resize(n * w);
    job.values = values;
    if (!job.run()) io::fail(file, cplace, "internal: resampling failed");
    if (close_loop) std::memcpy(values.data() + (n - 1) * w, values.data(), sizeof(float) * w);
    return values;
  }
  const std::vector<double> samples = anim::held_times(curve, g.samples);
  ResampleJob job;
  job.curve = &curve;
  job.times = samples;
  job.output = p.output;
  job.raw_rotation_tangents = true;
  job.close_loop = close_loop;
  values.resize(job.expected_size());
  job.values = values;
  if (!job.run()) io::fail(file, cplace, "internal: resampling failed");
  return values;
}

// Rotations and weights as KHR_mesh_quantization normalized integers when asked and possible:
// values are rounded in place to what the integers decode to, so report and writer agree.
io::Storage quantize(const anim::Track& track, Interpolation output, int bits, std::vector<float>* values,
                     std::string* note) {
  const bool rotation = track.path == anim::Path::Rotation, weights = track.path == anim::Path::Weights;
  if (!bits || !(rotation || weights) || output == Interpolation::CubicSpline) return io::Storage::Float;
  const bool unit = std::all_of(values->begin(), values->end(), [](float v) { return v >= 0 && v <= 1; });
  const bool signed_unit = std::all_of(values->begin(), values->end(), [](float v) { return v >= -1 && v <= 1; });
  if (!rotation && !signed_unit) {
    *note = "weights outside [-1, 1]: kept as float";
    return io::Storage::Float;
  }
  const bool is_signed = rotation || !unit;
  quantize_in_place(*values, bits, is_signed);
  return bits == 16 ? (is_signed ? io::Storage::Short : io::Storage::UnsignedShort)
                    : (is_signed ? io::Storage::Byte : io::Storage::UnsignedByte);
}

// How far a player of the written keys is from the chosen curve (the faithful path's curve is
// built here only for this, so measuring never changes what is written).
double measure(const anim::Track& track, const interp::Curve& built, const Choice& c, const Settings& s,
               const Placement& p, const Plan& plan, std::span<const float> values) {
  interp::Curve own;
  if (c.direct && !anim::build_track_curve(track, s.curves, &own).empty()) return -1;
  const interp::Curve& curve = c.direct ? own : built;
  const std::vector<double> source_keys(track.times.begin(), track.times.end());
  double deviation = -1;
  DeviationJob dev;
  dev.curve = &curve;
  dev.key_times = p.grid->times;
  dev.values = values;
  dev.output = p.output;
  dev.shift = plan.shift;
  dev.extra = source_keys;
  dev.weights = track.path == anim::Path::Weights;
  dev.result = &deviation;
  return dev.run() ? deviation : -1;
}

// One track through the steps: choose, curve, place, resample, quantize, measure, report.
void bake_track(const anim::Track& track, const Plan& plan, const Settings& s, const std::string& file,
                const std::string& cplace, AnimationBake* ab, Result* r) {
  const Choice c = choose(track, s);
  interp::Curve curve;
  build_curve(track, c, s, file, cplace, &curve);
  const bool looped = c.direct ? anim::loops(track, s.curves) : curve.loop;
  const double c_start = c.direct ? double(track.times.front()) : interp::curve_start(curve);
  const double c_end = c.direct ? double(track.times.back()) : interp::curve_end(curve);
  Placement p = place(track, curve, c, plan, s, c_end);

  ChannelReport cr;
  cr.channel = track.channel;
  cr.node = track.node;
  cr.path = anim::path_name(track.path);
  cr.mode = interp::mode_name(c.mode);
  if (track.path == anim::Path::Rotation && c.mode == interp::Mode::Linear) cr.mode = "slerp";
  cr.source_interpolation = io::interpolation_name(track.interpolation);
  cr.source_keys = track.key_count();
  cr.looped = looped;
  cr.deviation_unit = track.path == anim::Path::Rotation ? "degrees" : "units";

  r->storage.push_back(resample(track, curve, c, p, looped, c_start, c_end, file, cplace));
  std::vector<float>& values = r->storage.back();
  const io::Storage storage = quantize(track, p.output, s.quantize_bits, &values, &p.note);
  // Continuity wins over a source key's sign: negation is exact and the same rotation.
  const bool closes_negated = track.path == anim::Path::Rotation && align_rotations(values, p.output);
  if (s.measure) cr.max_deviation = measure(track, curve, c, s, p, plan, values);

  const size_t w = size_t(track.width), n_out = p.grid->times.size();
  const bool cubic = p.output == Interpolation::CubicSpline;
  const float* first = cubic ? &values[w] : &values[0];
  const float* last = cubic ? &values[(3 * (n_out - 1) + 1) * w] : &values[(n_out - 1) * w];
  cr.loop_closed = n_out > 1 && (closes_negated || std::memcmp(first, last, sizeof(float) * w) == 0);
  if (closes_negated && looped) cr.loop_sign = -1;
  cr.output_keys = n_out;
  cr.output_interpolation = io::interpolation_name(p.output);
  cr.note = p.note;
  if (cr.loop_sign < 0)
    cr.note += std::string(cr.note.empty() ? "" : "; ") +
               "the loop closes on the other hemisphere: the last key is the first one negated, the same rotation";

  io::SamplerOut so;
  so.interpolation = p.output;
  if (p.grid == &plan.grid) {
    so.times = plan.grid_times;
  } else {
    r->storage.emplace_back(p.own.times);
    so.times = r->storage.back();
  }
  so.values = values;
  so.width = track.path == anim::Path::Weights ? 1 : track.width;
  so.storage = storage;
  ab->out.channels.push_back({track.channel, int(ab->out.samplers.size())});
  ab->out.samplers.push_back(so);
  ab->report.channels.push_back(std::move(cr));
}

// Reads channel c; bakes it, keeps it as it was, or records why it cannot be read.
void bake_channel(const io::Document& d, const anim::ClipOutline& clip, int c, const Plan& plan, const Settings& s,
                  anim::Targets* targets, AnimationBake* ab, Result* r, std::vector<std::string>* errors) {
  const std::string file = io::display_name(d);
  const std::string cplace = anim::animation_place(clip.index, clip.name) + " channels[" + std::to_string(c) + "]";
  const anim::ChannelOutline& co = clip.channels[size_t(c)];
  std::vector<anim::Problem> problems;
  anim::Track track;
  const bool read = anim::read_track(d, clip.index, c, targets, &track, &problems);
  bool failed = false;
  std::string warning;
  for (const anim::Problem& p : problems) {
    (p.error ? *errors : r->warnings).push_back(p.message);
    failed = failed || p.error;
    if (!p.error) warning = p.message;
  }
  if (failed) return;
  if (!read) {
    // Not an error but nothing to reinterpret (e.g. no target node): keep it as it was.
    keep_channel(co, c, warning.empty() ? "not readable as a track" : warning, co.path, cplace, file, ab, errors);
    return;
  }
  if (track.is_pointer()) {
    keep_channel(co, c, "KHR_animation_pointer channels are kept as they were (not reinterpreted yet)", "pointer", cplace,
                 file, ab, errors);
    ChannelReport& cr = ab->report.channels.back();
    cr.node = -1;
    cr.pointer = track.pointer;
    cr.source_keys = cr.output_keys = track.key_count();
    if (s.has_range) cr.note += "; not trimmed by --range";
    return;
  }
  bake_track(track, plan, s, file, cplace, ab, r);
}

}  // namespace

std::string BakeJob::validate() const {
  const Settings& s = settings;
  if (!doc) return "no document";
  if (!result) return "no result";
  if (!(s.fps > 0) || !std::isfinite(s.fps) || s.fps > 1000) return "--fps must be a number in (0, 1000], got " + io::number(s.fps);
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
  if (std::string p = validate(); !p.empty()) throw io::UsageError(p);
  const io::Document& d = *doc;
  const Settings& s = settings;
  Result& r = *result;
  const std::string file = io::display_name(d);
  r.report.fps = s.keep_keys ? 0 : s.fps;
  r.report.output_interpolation = s.keep_keys ? "keys" : io::interpolation_name(s.output);

  // Select: the animations asked for; the others are written as they were.
  if (!d.json.contains("animations")) {
    r.report.notes.push_back("the file has no animations; written unchanged otherwise");
    return;
  }
  const std::vector<anim::ClipOutline> clips = anim::outline_animations(d);
  std::vector<std::string> names;
  for (const anim::ClipOutline& c : clips) names.push_back(c.name);
  std::vector<char> selected(clips.size(), 0);
  size_t total_channels = 0, done_channels = 0;
  for (int a : anim::select_animations(names, s.animations, file)) {
    selected[size_t(a)] = 1;
    total_channels += clips[size_t(a)].channels.size();
  }

  std::vector<std::string> errors;
  for (const anim::ClipOutline& clip : clips) {
    AnimationBake ab;
    ab.out.source = clip.index;
    ab.report.index = clip.index;
    ab.report.name = clip.name;
    const std::string aplace = anim::animation_place(clip.index, clip.name);
    if (clip.channels.empty()) {
      r.report.notes.push_back(aplace + " has no channels; left out");
    } else if (!selected[size_t(clip.index)]) {
      for (size_t c = 0; c < clip.channels.size(); ++c)
        keep_channel(clip.channels[c], int(c), "animation not selected", clip.channels[c].path,
                     aplace + " channels[" + std::to_string(c) + "]", file, &ab, &errors);
    } else {
      // Plan the grid, then one channel at a time.
      const Plan plan = plan_animation(clip, s, file, &r);
      ab.report.baked = true;
      ab.report.start = plan.start;
      ab.report.end = plan.end;
      ab.report.time_shift = plan.shift;
      ab.report.frames = plan.grid.times.size();
      anim::Targets targets;  // duplicates are found across the animation's channels
      for (size_t c = 0; c < clip.channels.size(); ++c) {
        bake_channel(d, clip, int(c), plan, s, &targets, &ab, &r, &errors);
        if (s.progress) s.progress(++done_channels, total_channels);
      }
    }
    r.report.animations.push_back(std::move(ab.report));
    if (!ab.out.channels.empty()) r.animations.push_back(std::move(ab.out));
  }
  if (!errors.empty()) throw io::Error(anim::error_list(errors));
}

}  // namespace bake
