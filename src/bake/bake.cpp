// The bake of a whole document: per animation a plan (range and frame grid), then one channel at
// a time read, curved, resampled, quantized, measured and dropped again, so a long clip's decoded
// keys never all sit in memory beside the file (only the baked output accumulates).
#include "bake/bake.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <exception>
#include <functional>
#include <map>

#include "anim/pointer.h"
#include "anim/pose.h"
#include "anim/read.h"
#include "bake/pointer.h"
#include "bake/queue.h"
#include "bake/reduce.h"
#include "io/error.h"
#include "io/text.h"
#include "math/quat.h"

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
};

// Where and how one track is written: its key times (shared grid or its own) and interpolation.
struct Placement {
  const Grid* shared = nullptr;  // the animation's frame grid
  Grid own;                      // STEP under auto, keep-keys, reduction's candidates
  bool use_own = false;
  Interpolation output = Interpolation::Linear;
  std::string note;
  const Grid& grid() const { return use_own ? own : *shared; }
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

// What a bake allocates for its keys counts against the document's memory bound (io::spend: 48
// MiB + 7 x the input's bytes), so a tiny file that claims a clip of a million seconds gets an
// error instead of gigabytes of frames.
void spend(const io::Document& d, double bytes, const std::string& place) {
  io::spend_or_fail(d, bytes, place, "its keys", "lower --fps or trim with --range");
}

Plan plan_animation(const io::Document& d, const anim::ClipOutline& clip, const Settings& s, Result* r) {
  const std::string file = io::display_name(d);
  Plan p;
  p.start = s.has_range ? s.range_start : clip.start;
  p.end = s.has_range ? s.range_end : clip.end;
  if (!s.has_range && s.curves.loop == anim::CurveSettings::Loop::On && s.curves.loop_period > 0)
    p.end = std::max(p.end, clip.start + s.curves.loop_period);
  p.shift = s.has_range && !s.keep_times ? s.range_start : 0;
  if (!s.keep_keys && clip.has_times) {
    if (std::string why = check_frame_count(p.start, p.end, s.fps); !why.empty())
      io::fail(file, "animations[" + std::to_string(clip.index) + "]", why);
    spend(d, frame_count(p.start, p.end, s.fps) * (sizeof(float) + sizeof(double)), anim::animation_place(clip.index, clip.name));
    p.grid = make_grid(p.start, p.end, s.fps, p.shift);
    r->storage.emplace_back(p.grid.times);
    p.grid_times = r->storage.back();
  }
  p.clip = plan_clip(d, clip, s);
  return p;
}

Choice choose(const anim::Track& track, const Settings& s) {
  Choice c;
  // A bool pointer property is STEP only: it keeps its own keys whatever the flags say.
  c.explicit_mode = anim::chosen_mode(s.curves, track.path).has_value() && !track.property.step_only();
  c.step_as_is = !c.explicit_mode && track.interpolation == Interpolation::Step;
  c.mode = anim::resolve_mode(track, s.curves);
  return c;
}

// The track's curve (for auto, the sampler's own interpolation: glTF Appendix C playback). A mode
// or loop the user asked for that does not fit the track is a usage error; anything else is the
// file's fault. Nothing here depends on --report: measuring never changes a byte of the output.
void build_curve(const anim::Track& track, const Choice& c, const Settings& s, const std::string& file,
                 const std::string& cplace, interp::Curve* curve) {
  anim::CurveSettings curves = s.curves;
  // Frames per second of curve time, so bezier-sphere and euler fit only segments that repay it
  // (CUBICSPLINE output samples each frame twice: value and left derivative).
  curves.options.sample_rate = s.keep_keys ? 0 : s.fps * (s.output == Interpolation::CubicSpline ? 2 : 1);
  // LINEAR and STEP output: rotation keys come out as authored; CUBICSPLINE's tangents across
  // keys need the keys on one hemisphere. align_rotations makes the written keys continuous.
  curves.options.keep_key_signs = s.output != Interpolation::CubicSpline;
  const std::string why = anim::build_track_curve(track, curves, curve);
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
  p.shared = &plan.grid;
  if (c.step_as_is || s.keep_keys) {
    std::vector<float> key_times;
    if (c.step_as_is) {
      key_times.assign(track.times.begin(), track.times.end());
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
    p.use_own = true;
  }
  if (s.max_error && *s.max_error > 0 && !c.step_as_is) {
    // Reduction's candidates: the frame grid and the track's own key times (its corners). A
    // lossless reduction (--max-error 0) keeps to the grid: it leaves out only frames the
    // written interpolation reproduces bit for bit.
    p.own = merge_grids(plan.grid, key_grid(track.times, plan.start, plan.end, plan.shift));
    p.use_own = true;
  }
  if (p.output == Interpolation::CubicSpline && p.grid().times.size() < 2) {
    p.output = Interpolation::Linear;
    p.note = "one key: written LINEAR (CUBICSPLINE needs two)";
  }
  return p;
}

// The track's values at the placement's samples, as glTF sampler output.
std::vector<float> resample(const interp::Curve& curve, const Placement& p,
                            bool looped, double c_start, double c_end, const std::string& file, const std::string& cplace) {
  const Grid& g = p.grid();
  const size_t n = g.samples.size();
  const bool close_loop = looped && n > 1 && g.samples.front() == c_start && g.samples.back() == c_end;
  std::vector<float> values;
  // A looped curve's times held to its range; an open curve's as they are (no copy).
  const std::vector<double> held = curve.loop ? anim::held_times(curve, g.samples) : std::vector<double>();
  ResampleJob job;
  job.curve = &curve;
  job.times = curve.loop ? std::span<const double>(held) : std::span<const double>(g.samples);
  job.output = p.output;
  job.raw_rotation_tangents = true;
  job.close_loop = close_loop;
  values.resize(job.expected_size());
  job.values = values;
  if (!job.run()) io::fail(file, cplace, "internal: resampling failed");
  return values;
}

// Rotations and weights as KHR_mesh_quantization normalized integers when asked and possible;
// the values' range decides signed or not.
io::Storage storage_for(const anim::Track& track, Interpolation output, int bits, std::span<const float> values,
                        std::string* note) {
  const bool rotation = track.path == anim::Path::Rotation, weights = track.path == anim::Path::Weights;
  if (!bits || !(rotation || weights) || output == Interpolation::CubicSpline) return io::Storage::Float;
  const bool unit = std::all_of(values.begin(), values.end(), [](float v) { return v >= 0 && v <= 1; });
  const bool signed_unit = std::all_of(values.begin(), values.end(), [](float v) { return v >= -1 && v <= 1; });
  if (!rotation && !signed_unit) {
    *note = "weights outside [-1, 1]: kept as float";
    return io::Storage::Float;
  }
  const bool is_signed = rotation || !unit;
  return bits == 16 ? (is_signed ? io::Storage::Short : io::Storage::UnsignedShort)
                    : (is_signed ? io::Storage::Byte : io::Storage::UnsignedByte);
}

// A pointer property's output (anim/pointer.h): bool as plain unsigned bytes (KHR_animation_pointer),
// the rest float (--quantize covers the KHR_mesh_quantization paths: node rotations and weights).
io::Storage pointer_storage(const anim::Track& track, const Settings& s, std::string* note) {
  auto add = [&](const char* what) { *note += std::string(note->empty() ? "" : "; ") + what; };
  if (track.property.step_only()) {
    if (s.curves.pointer && *s.curves.pointer != interp::Mode::Step) add("bool: STEP only, its own keys (--interp does not apply)");
    return io::Storage::Bool;
  }
  if (s.quantize_bits % 32) add("kept as float (--quantize covers rotations and weights)");
  return io::Storage::Float;
}

// The filter is only for compressed 16-bit rotations; emit or the reduction falls back to plain
// shorts where it would break continuity.
io::Storage with_filter(const anim::Track& track, io::Storage st, const Settings& s) {
  return s.compress_meshopt && st == io::Storage::Short && track.path == anim::Path::Rotation ? io::Storage::QuatFilter : st;
}

int storage_bits(io::Storage st) {
  return st == io::Storage::Float ? 0 : st == io::Storage::Byte || st == io::Storage::UnsignedByte ? 8 : 16;
}
bool storage_signed(io::Storage st) { return st != io::Storage::UnsignedShort && st != io::Storage::UnsignedByte; }

// The figures measured beside the bake (bake/queue.h) are filed under the report channel's index
// and which figure it is.
size_t figure_tag(size_t report_channel, bool deviation) { return 2 * report_channel + (deviation ? 1 : 0); }

void file_figures(FigureQueue& figures, AnimationReport* report) {
  for (const auto& [tag, figure] : figures.finish()) {
    ChannelReport& cr = report->channels[tag / 2];
    (tag % 2 ? cr.max_deviation : cr.grid_miss) = figure;
  }
}

// One track made ready to write: its curve, where its keys go, their values (not yet quantized)
// and its report entry so far.
struct Prepared {
  anim::Track track;
  Choice choice;
  interp::Curve curve;
  Placement place;
  bool looped = false;
  double c_start = 0, c_end = 0;
  std::vector<float> values;
  io::Storage storage = io::Storage::Float;
  io::Storage choosable = io::Storage::Float;  // --max-error without --quantize: its 16-bit form, if any
  int filter_bits = 16;                         // QuatFilter: the bits the reduction chose
  ChannelReport report;
};

// --max-error without --quantize: the reduction picks each rotation's and weights' encoding
// (bake/reduce.h). --quantize float (32) keeps them float.
bool chooses_encoding(const Settings& s) { return s.max_error && *s.max_error > 0 && s.quantize_bits == 0; }

// What the reduction chose: the 16-bit form's signedness at 8 or 16 bits, or float.
io::Storage chosen_storage(io::Storage sixteen, int bits, bool filter) {
  const bool is_signed = sixteen == io::Storage::Short;
  if (bits == 0) return io::Storage::Float;
  if (bits == 8) return is_signed ? io::Storage::Byte : io::Storage::UnsignedByte;
  return filter ? io::Storage::QuatFilter : sixteen;
}

// Choose, curve, place, resample: everything up to the values at the placement's times.
void prepare(anim::Track&& track, const Plan& plan, const Settings& settings, const io::Document& d, const std::string& cplace,
             Prepared* out) {
  const std::string file = io::display_name(d);
  ClipEdit edit;  // bake/clip.h: loop blend and root motion change the track; s follows
  std::optional<Settings> own;
  const Settings& s = clip_track(&track, plan, settings, d, cplace, &edit, &own);
  Prepared& b = *out;
  b.track = std::move(track);
  b.choice = choose(b.track, s);
  build_curve(b.track, b.choice, s, file, cplace, &b.curve);
  b.looped = b.curve.loop;
  b.c_start = interp::curve_start(b.curve);
  b.c_end = interp::curve_end(b.curve);
  b.place = place(b.track, b.curve, b.choice, plan, s, b.c_end);
  // The values, and for CUBICSPLINE the derivatives and scratch ResampleJob holds beside them.
  const double n = double(b.place.grid().samples.size());
  spend(d, n * (sizeof(double) + sizeof(float) * b.track.width * (b.place.output == Interpolation::CubicSpline ? 7 : 1)),
        cplace);
  b.values = resample(b.curve, b.place, b.looped, b.c_start, b.c_end, file, cplace);
  b.storage = with_filter(b.track, storage_for(b.track, b.place.output, s.quantize_bits % 32, b.values, &b.place.note), s);
  std::string unused;
  if (chooses_encoding(s) && !b.track.is_property()) b.choosable = storage_for(b.track, b.place.output, 16, b.values, &unused);
  if (b.track.is_property()) b.storage = pointer_storage(b.track, s, &b.place.note);
  b.report.clamped = anim::clamp_to_property(b.track.property, b.track.values, b.track.width, b.place.output,
                                             b.place.grid().times, b.values);

  ChannelReport& cr = b.report;
  cr.channel = b.track.channel;
  cr.node = b.track.node;
  cr.path = anim::path_name(b.track.path);
  cr.pointer = b.track.pointer;
  if (b.track.is_pointer()) cr.pointer_type = anim::pointer_type_name(b.track.property.type);
  cr.mode = interp::mode_name(b.choice.mode);
  if (b.track.path == anim::Path::Rotation && b.choice.mode == interp::Mode::Linear) cr.mode = "slerp";
  cr.source_interpolation = io::interpolation_name(b.track.interpolation);
  cr.source_keys = b.track.key_count();
  cr.looped = b.looped;
  cr.deviation_unit = b.track.path == anim::Path::Rotation ? "degrees" : "units";
  finish_clip_report(edit, &cr, &b.place.note);
}

// How far a player of the written sampler is from the chosen curve, as a task for the queue: it
// takes the curve (emit is the last to need it) and reads the sampler in Result::storage.
DeviationTask deviation_task(Prepared& b, const io::SamplerOut& so, const Plan& plan) {
  DeviationTask t;
  t.curve = std::move(b.curve);
  t.key_times = so.times;
  t.values = so.values;
  t.output = so.interpolation;
  t.shift = plan.shift;
  t.extra.assign(b.track.times.begin(), b.track.times.end());
  t.weights = b.track.path == anim::Path::Weights || b.track.path == anim::Path::Pointer;
  return t;
}

// Quantize, align, report and hand the sampler to the writer; with --report the deviation goes
// to `figures`. times and values are what is written (after reduction a subset of the
// placement's; values already quantized when `rounded`); times empty: the animation's frame grid.
void emit(Prepared& b, std::vector<float>&& times, std::vector<float>&& values, bool rounded, const Plan& plan,
          const Settings& s, AnimationBake* ab, Result* r, FigureQueue* figures) {
  const anim::Track& track = b.track;
  ChannelReport& cr = b.report;
  if (!rounded && b.storage == io::Storage::QuatFilter && !quaternion_filter_keys(values, b.place.output))
    b.storage = io::Storage::Short;
  if (!rounded && b.storage != io::Storage::Float && b.storage != io::Storage::QuatFilter && b.storage != io::Storage::Bool)
    quantize_in_place(values, storage_bits(b.storage), storage_signed(b.storage));
  // Continuity wins over a source key's sign: negation is exact and the same rotation. (The
  // quaternion filter's keys are continuous already, and its signs are its own.)
  const bool closes_negated = track.path == anim::Path::Rotation && b.storage != io::Storage::QuatFilter &&
                              align_rotations(values, b.place.output);

  const size_t w = size_t(track.width), n_out = times.empty() ? plan.grid_times.size() : times.size();
  const bool cubic = b.place.output == Interpolation::CubicSpline;
  const float* first = cubic ? &values[w] : &values[0];
  const float* last = cubic ? &values[(3 * (n_out - 1) + 1) * w] : &values[(n_out - 1) * w];
  cr.loop_closed = n_out > 1 && (closes_negated || std::memcmp(first, last, sizeof(float) * w) == 0);
  if (closes_negated && b.looped) cr.loop_sign = -1;
  cr.output_keys = n_out;
  cr.output_interpolation = io::interpolation_name(b.place.output);
  cr.note = b.place.note;
  if (cr.loop_sign < 0)
    cr.note += std::string(cr.note.empty() ? "" : "; ") +
               "the loop closes on the other hemisphere: the last key is the first one negated, the same rotation";

  io::SamplerOut so;
  so.interpolation = b.place.output;
  if (times.empty() ||
      (times.size() == plan.grid_times.size() && std::equal(times.begin(), times.end(), plan.grid_times.begin()))) {
    so.times = plan.grid_times;  // the animation's shared timeline, written once
  } else {
    r->storage.push_back(std::move(times));
    so.times = r->storage.back();
  }
  r->storage.push_back(std::move(values));
  so.values = r->storage.back();
  so.width = track.element_width();
  so.storage = b.storage;
  so.filter_bits = b.filter_bits;
  ab->out.channels.push_back({track.channel, int(ab->out.samplers.size())});
  ab->out.samplers.push_back(so);
  if (s.measure) figures->add(figure_tag(ab->report.channels.size(), true), deviation_task(b, so, plan));
  ab->report.channels.push_back(std::move(cr));
}

// Reads channel c. Returns true with *track filled when it is to be baked; otherwise it was kept
// as it was, or its problems were recorded.
// A channel kept goes into *ab at once: before_keep first emits the channels read before it.
bool read_channel(const io::Document& d, const anim::ClipOutline& clip, int c, const Settings& s, anim::Targets* targets,
                  anim::Track* track, AnimationBake* ab, Result* r, std::vector<std::string>* errors,
                  const std::function<void()>& before_keep = {}) {
  const std::string file = io::display_name(d);
  const std::string cplace = anim::animation_place(clip.index, clip.name) + " channels[" + std::to_string(c) + "]";
  const anim::ChannelOutline& co = clip.channels[size_t(c)];
  std::vector<anim::Problem> problems;
  const bool read = anim::read_track(d, clip.index, c, targets, track, &problems);
  bool failed = false;
  std::string warning;
  for (const anim::Problem& p : problems) {
    (p.error ? *errors : r->warnings).push_back(p.message);
    failed = failed || p.error;
    if (!p.error) warning = p.message;
  }
  if (failed) return false;
  if ((!read || (track->is_property() && !track->property.resolved)) && before_keep) before_keep();
  if (!read) {
    // Not an error but nothing to reinterpret (e.g. no target node): keep it as it was.
    keep_channel(co, c, warning.empty() ? "not readable as a track" : warning, co.path, cplace, file, ab, errors);
    return false;
  }
  if (track->is_property() && !track->property.resolved) {
    keep_channel(co, c, "pointer " + track->property.problem + "; kept as it was", "pointer", cplace, file, ab, errors);
    ChannelReport& cr = ab->report.channels.back();
    cr.node = -1;
    cr.pointer = track->pointer;
    cr.source_keys = cr.output_keys = track->key_count();
    if (s.has_range) cr.note += "; not trimmed by --range";
    return false;
  }
  return true;
}

// A key rate found already: the rate of the `n` key times at `times` (bake_channels finds it once
// per timeline, as an animation's channels usually share theirs).
struct KnownRate {
  const float* times = nullptr;
  size_t n = 0;
  int rate = 0;
};

// The plain bake of one read track: prepare, emit; its figures go to `figures`, the grid miss
// only `with_miss` (not for a property baked inside a reduction, whose keys go where the curve
// needs them).
// Prepares the track; *miss: whether its grid miss is to be measured, then with its key rate.
void prepare_track(anim::Track&& track, const Plan& plan, const Settings& s, const io::Document& d, const std::string& cplace,
                   bool with_miss, Prepared* b, bool* miss, const KnownRate& known = {}) {
  prepare(std::move(track), plan, s, d, cplace, b);
  // A LINEAR source played as LINEAR frames: the grid may cut its corners; the report says how far.
  *miss = with_miss && s.grid_miss && b->track.interpolation == Interpolation::Linear && b->place.output == Interpolation::Linear &&
          !b->place.use_own && (b->choice.mode == interp::Mode::Linear || b->choice.mode == interp::Mode::Slerp) &&
          b->place.grid().times.size() > 1;
  if (*miss)
    b->report.key_rate = known.times == b->track.times.data() && known.n == b->track.times.size() ? known.rate
                                                                                                 : key_rate(b->track.times);
}

// The prepared track emitted, its grid miss queued.
void finish_track(Prepared& b, bool miss, const Plan& plan, const Settings& s, AnimationBake* ab, Result* r,
                  FigureQueue* figures) {
  // On the animation's frame grid the times are its shared ones (emit: empty), else the track's.
  const bool own_times = b.place.use_own || (s.max_error && b.track.is_property());
  std::vector<float> times = own_times ? b.place.grid().times : std::vector<float>();
  std::vector<float> values = std::move(b.values);
  if (s.max_error && b.track.is_property()) {
    // No world-space bound for a colour or a field of view: the weights' absolute bound instead.
    b.report.candidates = times.size();
    b.report.world_error = reduce_property(b.curve, b.place.grid().samples, b.place.output, s.max_error_weights, &times, &values);
    const double e = b.report.world_error;
    b.place.note += std::string(b.place.note.empty() ? "" : "; ") +
                    (e < 0                          ? "not reduced: LINEAR output only"
                     : e <= s.max_error_weights ? "reduced within --max-error-weights"
                                                : "--max-error-weights not held with every candidate (" + io::number(e, 3) + "): raise --fps");
  }
  // The frames as resampled: emit quantizes and sign-aligns rotations in place, so those get a copy.
  const bool edited = b.storage != io::Storage::Float || b.track.path == anim::Path::Rotation;
  std::vector<float> frames = miss && edited ? values : std::vector<float>();
  emit(b, std::move(times), std::move(values), false, plan, s, ab, r, figures);
  if (miss)
    figures->add(figure_tag(ab->report.channels.size() - 1, false), std::move(b.track.times), std::move(b.track.values), b.track.width,
                b.track.path == anim::Path::Rotation  ? Miss::Rotation
                : b.track.path == anim::Path::Weights ? Miss::Largest
                                                       : Miss::Distance,
                plan.shift, ab->out.samplers.back().times,
                edited ? anim::Floats(std::move(frames)) : anim::Floats::in_place(ab->out.samplers.back().values));
}

void bake_track(const io::Document& d, const anim::ClipOutline& clip, anim::Track&& track, const Plan& plan, const Settings& s,
                AnimationBake* ab, Result* r, FigureQueue* figures, bool with_miss) {
  const std::string cplace = anim::animation_place(clip.index, clip.name) + " channels[" + std::to_string(track.channel) + "]";
  Prepared b;
  bool miss = false;
  prepare_track(std::move(track), plan, s, d, cplace, with_miss, &b, &miss);
  finish_track(b, miss, plan, s, ab, r, figures);
}

// One channel of the plain bake's pipeline: read on the main thread, prepared on either.
struct InFlight {
  anim::Track track;  // until prepared
  Prepared b;
  bool miss = false;
  KnownRate rate;            // its key times' rate, when its grid miss may be measured
  std::exception_ptr error;  // prepare's, rethrown when the channel's turn comes
  size_t number = 0;         // its task in the queue
};

// The plain bake of one animation's channels. Reading stays in channel order on this thread
// (anim::Targets finds duplicates across channels; errors and warnings keep their order). With
// `ahead`, up to that many read channels are prepared by either thread while the next are read;
// every channel is emitted in its order (one kept as it was waits for those before it), so the
// output is the same bytes. Preparing out of order may meet a problem or pass the memory bound in
// another channel first than a serial bake: BakeJob::run bakes again with `ahead` 0 then.
void bake_channels(const io::Document& d, const anim::ClipOutline& clip, const Plan& plan, const Settings& s, size_t ahead,
                   AnimationBake* ab, Result* r, std::vector<std::string>* errors, FigureQueue* figures, size_t* done,
                   size_t total) {
  anim::Targets targets;
  std::deque<InFlight> flight;  // deque: the tasks point at their element
  anim::Floats rate_times;      // the last timeline whose key rate was found, and that rate
  int rate = 0;
  auto emit_oldest = [&] {
    InFlight& f = flight.front();
    figures->wait(f.number);
    if (f.error) std::rethrow_exception(f.error);
    finish_track(f.b, f.miss, plan, s, ab, r, figures);
    flight.pop_front();
  };
  const std::function<void()> drain = [&] {
    while (!flight.empty()) emit_oldest();
  };
  try {
    for (size_t c = 0; c < clip.channels.size(); ++c) {
      anim::Track track;
      if (read_channel(d, clip, int(c), s, &targets, &track, ab, r, errors, drain)) {
        const std::string cplace = anim::animation_place(clip.index, clip.name) + " channels[" + std::to_string(track.channel) + "]";
        InFlight& f = flight.emplace_back();
        f.track = std::move(track);
        const anim::Floats& t = f.track.times;
        if (s.grid_miss && f.track.interpolation == Interpolation::Linear && t.size() > 1) {
          if (!(rate_times.size() == t.size() && (rate_times.data() == t.data() || rate_times == t)))
            rate_times = t, rate = key_rate(t);
          f.rate = {t.data(), t.size(), rate};
        }
        f.number = figures->add(kNoFigure, ChannelTask{[&f, &plan, &s, &d, cplace] {
                                  try {
                                    prepare_track(std::move(f.track), plan, s, d, cplace, true, &f.b, &f.miss, f.rate);
                                  } catch (...) {
                                    f.error = std::current_exception();
                                  }
                                }});
        while (flight.size() > ahead) emit_oldest();
      }
      if (s.progress) s.progress(++*done, total);
    }
    drain();
  } catch (...) {
    figures->finish();  // no task may outlive the channels it prepares
    throw;
  }
}

// A prepared channel as the reduction's input: its candidates and the encodings it may choose.
ReduceChannel reduce_input(const Prepared& b, const Settings& s) {
  ReduceChannel rc{};
  rc.track = &b.track;
  rc.curve = &b.curve;
  rc.output = b.place.output;
  rc.samples = b.place.grid().samples;
  rc.times = b.place.grid().times;
  rc.values = b.values;
  rc.quantize_bits = storage_bits(b.storage);
  rc.quantize_signed = storage_signed(b.storage);
  rc.quaternion_filter = b.storage == io::Storage::QuatFilter;
  rc.choose_encoding = b.choosable != io::Storage::Float;
  rc.filter_allowed = s.compress_meshopt;
  // --quantize 16 --compress with a bound: the quaternion filter's bits are the bound's to choose.
  rc.filter_only = rc.quaternion_filter && *s.max_error > 0;
  rc.choose_encoding = rc.choose_encoding || rc.filter_only;
  if (rc.choose_encoding) rc.quantize_signed = storage_signed(b.choosable);
  return rc;
}

// The reduced bake of one animation: every channel prepared on its candidates, reduced together
// against the world-space bound (bake/reduce.h), then emitted with the keys kept.
void reduce_animation(const io::Document& d, const anim::ClipOutline& clip, const Plan& plan, const Settings& s,
                      const anim::Rig& rig, const ReduceSettings& rs, AnimationBake* ab, Result* r,
                      std::vector<std::string>* errors, size_t* done, size_t total) {
  anim::Targets targets;
  FigureQueue figures(s.measure && second_core());  // the figures are the same with or without its thread
  std::deque<Prepared> prepared;  // deque: ReduceChannel points into it
  for (size_t c = 0; c < clip.channels.size(); ++c) {
    anim::Track track;
    const bool read = read_channel(d, clip, int(c), s, &targets, &track, ab, r, errors);
    if (read && track.is_property()) {
      bake_track(d, clip, std::move(track), plan, s, ab, r, &figures, false);  // a material, camera or light: bake/pointer.h
    } else if (read) {
      const std::string cplace = anim::animation_place(clip.index, clip.name) + " channels[" + std::to_string(c) + "]";
      prepare(std::move(track), plan, s, d, cplace, &prepared.emplace_back());
    }
    if (s.progress) s.progress(++*done, total);
  }
  std::vector<ReduceChannel> channels;
  for (const Prepared& b : prepared) channels.push_back(reduce_input(b, s));
  ReduceResult result;
  ReduceJob job{&rig, rs, channels, &result};
  if (std::string why = job.validate(); !why.empty() || !job.run())
    io::fail(io::display_name(d), anim::animation_place(clip.index, clip.name), "internal: reduction failed: " + why);
  ab->report.max_world_error = result.max_error;
  ab->report.worst_node = result.worst_node;
  ab->report.bound_held = result.held;
  for (size_t i = 0; i < prepared.size(); ++i) {
    Prepared& b = prepared[i];
    ReduceChannel& rc = channels[i];
    b.report.candidates = rc.samples.size();
    if (rc.dropped) {
      ChannelReport cr = b.report;
      cr.output_keys = 0;
      cr.output_interpolation = "";
      cr.world_error = rc.error;
      cr.note = "dropped: holds the node's rest value within the bound (--drop-constant)";
      ab->report.channels.push_back(std::move(cr));
      continue;
    }
    std::vector<float> times;
    for (uint32_t k : rc.kept) times.push_back(b.place.grid().times[k]);
    b.report.world_error = rc.error;
    if (rc.filter_only) {
      b.filter_bits = rc.filter_bits;
      if (rc.filtered) b.place.note += std::string(b.place.note.empty() ? "" : "; ") + "values through the " +
                                       std::to_string(rc.filter_bits) + "-bit quaternion filter: the narrowest within --max-error";
    } else if (rc.choose_encoding) {
      b.storage = chosen_storage(b.choosable, rc.quantize_bits, rc.quaternion_filter);
      b.filter_bits = rc.filter_bits;
      const std::string what = rc.quantize_bits == 0 ? "float"
                             : rc.quaternion_filter && rc.filtered ? "through the " + std::to_string(rc.filter_bits) + "-bit quaternion filter"
                                                                   : std::to_string(rc.quantize_bits) + "-bit normalized";
      b.place.note += std::string(b.place.note.empty() ? "" : "; ") + "values " + what + ": the narrowest encoding within --max-error";
    }
    if (b.storage == io::Storage::QuatFilter && !rc.filtered) b.storage = io::Storage::Short;
    emit(b, std::move(times), std::move(rc.written), true, plan, s, ab, r, &figures);
  }
  file_figures(figures, &ab->report);
  // Channels in their source order (those kept as they were came first).
  std::stable_sort(ab->report.channels.begin(), ab->report.channels.end(),
                   [](const ChannelReport& a, const ChannelReport& b) { return a.channel < b.channel; });
  std::stable_sort(ab->out.channels.begin(), ab->out.channels.end(),
                   [](const io::ChannelOut& a, const io::ChannelOut& b) { return a.source_channel < b.source_channel; });
}

// The bound in scene units and the virtual points' distance L (1 % of the rest-pose scene size).
ReduceSettings reduce_settings(const io::Document& d, const anim::Rig& rig, const Settings& s, std::vector<std::string>* notes) {
  glm::dvec3 lo, hi;
  const bool meshes = anim::rest_bounds(d, rig, &lo, &hi);
  double size = glm::length(hi - lo);
  if (!(size > 0)) {
    if (s.max_error_percent)
      throw io::UsageError(io::display_name(d) + ": --max-error " + io::number(*s.max_error) +
                           "%: the scene has no size at rest (no mesh bounds, nodes in one place); give a distance");
    size = 1;
  }
  if (!meshes) notes->push_back("no mesh has POSITION bounds: the scene size is the box of the node origins");
  ReduceSettings rs;
  rs.max_error = s.max_error_percent ? *s.max_error / 100 * size : *s.max_error;
  rs.max_error_weights = s.max_error_weights;
  rs.point_distance = 0.01 * size;
  rs.drop_constant = s.drop_constant;
  return rs;
}

// The plain grid's warning: the channel whose frames play furthest from a LINEAR source's keys
// (relative to what a person would notice: 0.1 degree, 0.01 % of the scene size, 1e-4 of a
// scale or weight), the figure, and the remedies.
void warn_grid_misses(const io::Document& d, const Settings& s, Result* r) {
  const AnimationReport* worst_a = nullptr;
  const ChannelReport* worst = nullptr;
  double worst_ratio = 1, scene = -1;
  size_t over = 0;
  for (const AnimationReport& a : r->report.animations)
    for (const ChannelReport& c : a.channels) {
      if (!(c.grid_miss > 0)) continue;
      if (scene < 0) {
        glm::dvec3 lo, hi;
        anim::rest_bounds(d, anim::read_rig(d), &lo, &hi);
        scene = std::max(glm::length(hi - lo), 1e-9);
      }
      const double limit = c.path == "rotation" ? 0.1 : c.path == "translation" ? 1e-4 * scene : 1e-4;
      const double ratio = c.grid_miss / limit;
      if (ratio <= 1) continue;
      ++over;
      if (ratio > worst_ratio) worst_ratio = ratio, worst = &c, worst_a = &a;
    }
  if (!worst) return;
  std::string msg = "the " + io::number(s.fps, 6) + " fps grid cuts the source's corners: " +
                    anim::animation_place(worst_a->index, worst_a->name) + " channels[" + std::to_string(worst->channel) +
                    "] (" + (worst->node >= 0 ? "node " + std::to_string(worst->node) + " " + worst->path : "pointer " + worst->pointer) +
                    ") plays " + io::number(worst->grid_miss, 3) +
                    (worst->path == "rotation" ? " deg" : " units") + " away from its keys between frames";
  if (over > 1) msg += " (" + std::to_string(over) + " channels are off by more than 0.1 deg or 0.01 % of the scene)";
  msg += "; bake with --max-error 0.01% (keys where the curve needs them), or at a rate whose grid holds the source's keys";
  if (worst->key_rate > 0) msg += " (--fps " + std::to_string(worst->key_rate) + ")";
  r->warnings.push_back(msg);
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
  if (s.quantize_bits != 0 && s.quantize_bits != 8 && s.quantize_bits != 16 && s.quantize_bits != 32)
    return "--quantize takes 8, 16 or float";
  if (std::string why = validate_clip(s); !why.empty()) return why;
  if (s.max_error) {
    if (!(*s.max_error >= 0) || !std::isfinite(*s.max_error)) return "--max-error must be a distance >= 0 (or a percentage, e.g. 0.01%)";
    if (!(s.max_error_weights >= 0) || !std::isfinite(s.max_error_weights)) return "--max-error-weights must be >= 0";
    if (s.keep_keys) return "--keep-keys and --max-error exclude each other: keep-keys writes every key, --max-error the fewest";
  } else if (s.drop_constant) {
    return "--drop-constant goes with --max-error (it drops channels that hold the rest value within the bound)";
  }
  return "";
}

namespace {

// BakeJob::run once; `ahead` as bake_channels'.
void bake_document(const io::Document& d, const Settings& s, Result& r, size_t ahead) {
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
  for (int a : anim::select_animations(names, s.animations, file)) selected[size_t(a)] = 1;
  // One cut per animation, or per --split of the selected one (bake/clip.h), each with its settings.
  std::vector<Settings> split_settings;
  const std::vector<ClipCut> cuts = clip_cuts(d, clips, selected, s, &split_settings);
  for (const ClipCut& cut : cuts)
    if (selected[size_t(cut.clip)]) total_channels += clips[size_t(cut.clip)].channels.size();

  // Reduction composes the hierarchy: the rig and the bound are the document's, once.
  anim::Rig rig;
  ReduceSettings rs;
  if (s.max_error) {
    rig = anim::read_rig(d);
    rs = reduce_settings(d, rig, s, &r.report.notes);
  }
  std::vector<std::string> errors;
  for (const ClipCut& cut : cuts) {
    const anim::ClipOutline& clip = clips[size_t(cut.clip)];
    const Settings& s = *cut.settings;  // a split's range, else the run's settings
    AnimationBake ab;
    ab.out.source = clip.index;
    ab.report.index = clip.index;
    ab.report.name = cut.name;
    ab.report.split_of = cut.split_of;
    const std::string aplace = anim::animation_place(clip.index, clip.name);
    if (clip.channels.empty()) {
      r.report.notes.push_back(aplace + " has no channels; left out");
    } else if (!selected[size_t(clip.index)]) {
      for (size_t c = 0; c < clip.channels.size(); ++c)
        keep_channel(clip.channels[c], int(c), "animation not selected", clip.channels[c].path,
                     aplace + " channels[" + std::to_string(c) + "]", file, &ab, &errors);
    } else {
      // Plan the grid, then one channel at a time.
      const Plan plan = plan_animation(d, clip, s, &r);
      ab.report.baked = true;
      ab.report.start = plan.start;
      ab.report.end = plan.end;
      ab.report.time_shift = plan.shift;
      ab.report.frames = plan.grid.times.size();
      if (s.max_error) {
        rs.shift = plan.shift;
        ab.report.max_error_bound = rs.max_error;
        reduce_animation(d, clip, plan, s, rig, rs, &ab, &r, &errors, &done_channels, total_channels);
        if (!ab.report.bound_held)
          r.warnings.push_back(aplace + ": the bound of " + io::number(rs.max_error, 4) +
                               " cannot be held with keys on this grid (node " + std::to_string(ab.report.worst_node) +
                               " is " + io::number(ab.report.max_world_error, 4) +
                               " off with every candidate kept): raise --fps or use --output cubicspline");
      } else {
        FigureQueue figures(second_core());  // the figures are the same with or without its thread
        bake_channels(d, clip, plan, s, ahead, &ab, &r, &errors, &figures, &done_channels, total_channels);
        file_figures(figures, &ab.report);
      }
    }
    r.report.animations.push_back(std::move(ab.report));
    if (!cut.split_of.empty() && !ab.out.channels.empty()) r.split_names.emplace_back(r.animations.size(), cut.name);
    if (!ab.out.channels.empty()) r.animations.push_back(std::move(ab.out));
  }
  if (!errors.empty()) throw io::Error(anim::error_list(errors));
  warn_grid_misses(d, s, &r);
}

}  // namespace

void BakeJob::run() const {
  if (std::string p = validate(); !p.empty()) throw io::UsageError(p);
  // With two processors the plain bake prepares a few channels ahead (bake_channels). Should it
  // fail, the serial bake runs again from the same memory budget (the attempt's allocations went
  // with it), so the first error is the serial one whatever the thread count. Six ahead keeps the
  // second thread busy (2 left it idle a third of the bake: it woke to find the main thread had
  // taken the one waiting channel); each holds a channel's frames and knots.
  constexpr size_t kAhead = 6;
  if (settings.max_error || !second_core()) return bake_document(*doc, settings, *result, 0);
  std::atomic_ref<uint64_t> spent(doc->spent);
  const uint64_t before = spent.load();
  try {
    bake_document(*doc, settings, *result, kAhead);
  } catch (...) {
    *result = Result();
    spent.store(before);
    bake_document(*doc, settings, *result, 0);
  }
}

}  // namespace bake
