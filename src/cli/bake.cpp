// gltf-bake bake IN -o OUT, or IN... --out-dir DIR: reinterpret, loop, trim and resample the
// animations, write glTF back. Flag parsing, file naming and the all-or-nothing write here; the
// work is bake::BakeJob (src/bake/) and io::write (src/io/write.*).
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <optional>

#include "anim/read.h"
#include "bake/bake.h"
#include "cli/command.h"
#include "cli/common.h"
#include "cli/interp_flags.h"
#include "io/error.h"
#include "io/json_util.h"
#include "io/output.h"
#include "io/write.h"

namespace fs = std::filesystem;

namespace cli {
namespace {

struct Flags {
  std::vector<std::string> inputs;
  std::string out, out_dir, out_ext;
  int jobs = 0;
  double fps = 30;
  InterpFlags interp;
  std::vector<std::string> animations;
  std::string range;
  std::string interpolation = "linear";  // --output-interpolation
  std::string old_output;                // --output, its deprecated spelling
  bool keep_keys = false, keep_times = false, embed = false, allow_external = false, no_sync = false;
  std::string quantize;  // 8, 16, float (or unset)
  std::string max_error;
  double max_error_weights = -1;  // unset: 1e-4, or 0 with --max-error 0
  bool drop_constant = false;
  std::string compress = "none";
  std::string report, depfile;
  Verbosity verbosity;
  // Clip tools (bake/clip.h).
  std::vector<std::string> splits;
  std::string split_file, root_motion = "keep", root, root_motion_out;
  bool keep_source = false;
  double loop_blend = 0;
};

// "1.5:3" -> 1.5, 3 (seconds).
void parse_range(const std::string& text, double* start, double* end) {
  size_t colon = text.find(':');
  auto number = [&](const std::string& s, double* v) {
    size_t used = 0;
    try {
      *v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    return used > 0 && used == s.size();
  };
  if (colon == std::string::npos || !number(text.substr(0, colon), start) || !number(text.substr(colon + 1), end))
    throw UsageError("--range " + text + ": expected START:END in seconds, e.g. --range 0.5:2");
}

// A progress line for a long single-file job on a terminal; nothing when stderr is a pipe or a file.
struct Progress {
  bool on = false;
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now(), last;
  bool shown = false;
  void operator()(size_t done, size_t total) {
    if (!on) return;
    auto now = std::chrono::steady_clock::now();
    if (now - start < std::chrono::milliseconds(700) || (shown && now - last < std::chrono::milliseconds(100) && done < total))
      return;
    last = now;
    shown = true;
    std::fprintf(stderr, "\rgltf-bake: baking channel %zu of %zu", done, total);
    std::fflush(stderr);
  }
  void finish() {
    if (shown) std::fprintf(stderr, "\r\033[K");
  }
};

const std::string& output_interpolation(const Flags& f) { return f.old_output.empty() ? f.interpolation : f.old_output; }

// --split, --split-file, --keep-source, --loop-blend, --root-motion, --root (bake/clip.h).
void clip_settings(const Flags& f, bake::Settings* s) {
  for (const std::string& text : f.splits) s->clip.splits.push_back(bake::parse_split(text, f.fps));
  if (!f.split_file.empty())
    for (bake::Split& sp : bake::read_split_file(f.split_file, f.fps)) s->clip.splits.push_back(std::move(sp));
  s->clip.keep_source = f.keep_source;
  s->clip.loop_blend = f.loop_blend;
  check_choice("--root-motion", f.root_motion, {"keep", "in-place", "in-place-yaw"});
  s->clip.root_motion = f.root_motion == "in-place" ? bake::RootMotion::InPlace
                        : f.root_motion == "in-place-yaw" ? bake::RootMotion::InPlaceYaw : bake::RootMotion::Keep;
  s->clip.root = f.root;
  if (!f.root_motion_out.empty() && s->clip.root_motion == bake::RootMotion::Keep)
    throw UsageError("--root-motion-out goes with --root-motion in-place or in-place-yaw");
  // The clip tools cut at float times (glTF's), so a closed seam is exact where the clip is written.
  if (s->has_range && (f.loop_blend > 0 || s->clip.root_motion != bake::RootMotion::Keep))
    s->range_start = bake::float_time(s->range_start), s->range_end = bake::float_time(s->range_end);
}

// The bake settings the flags ask for, every usage error found before anything is read. New
// bake flags map here, one line each.
bake::Settings settings_from(const Flags& f) {
  bake::Settings s;
  s.curves = curve_settings(f.interp);
  check_fps(f.fps);
  s.fps = f.fps;
  if (!f.old_output.empty() && f.interpolation != "linear" && f.interpolation != f.old_output)
    throw UsageError("--output " + f.old_output + " and --output-interpolation " + f.interpolation + " disagree");
  const std::string& interp = output_interpolation(f);
  check_choice(f.old_output.empty() ? "--output-interpolation" : "--output", interp, {"linear", "step", "cubicspline"});
  s.output = interp == "step" ? io::Interpolation::Step : interp == "cubicspline" ? io::Interpolation::CubicSpline
                                                                                  : io::Interpolation::Linear;
  s.keep_keys = f.keep_keys;
  if (!f.range.empty()) {
    s.has_range = true;
    parse_range(f.range, &s.range_start, &s.range_end);
  } else if (f.keep_times) {
    throw UsageError("--keep-times only applies with --range");
  }
  s.keep_times = f.keep_times;
  s.animations = f.animations;
  if (!f.quantize.empty()) {
    check_choice("--quantize", f.quantize, {"8", "16", "float"});
    s.quantize_bits = f.quantize == "float" ? 32 : std::stoi(f.quantize);  // 32: floats, also under --max-error
  }
  if (!f.max_error.empty()) {
    std::string text = f.max_error;
    s.max_error_percent = !text.empty() && text.back() == '%';
    if (s.max_error_percent) text.pop_back();
    size_t used = 0;
    double v = -1;
    try {
      v = std::stod(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text.size() || !(v >= 0) || !std::isfinite(v))
      throw UsageError("--max-error " + f.max_error + ": expected a distance in scene units (0.001) or a percentage of the scene size (0.01%)");
    s.max_error = v;
    s.max_error_weights = f.max_error_weights >= 0 ? f.max_error_weights : v == 0 ? 0 : 1e-4;
  } else if (f.max_error_weights >= 0) {
    throw UsageError("--max-error-weights goes with --max-error");
  }
  s.drop_constant = f.drop_constant;
  check_choice("--compress", f.compress, {"none", "meshopt"});
  s.compress_meshopt = f.compress == "meshopt";
  s.measure = !f.report.empty() || f.verbosity.verbose;
  s.grid_miss = !f.report.empty() || !f.verbosity.quiet;  // the report's figure, or the warning made from it
  clip_settings(f, &s);
  // The settings' own checks need no file: run them once here, not once per input.
  io::Document none;
  bake::Result scratch;
  if (std::string problem = bake::BakeJob{&none, s, &scratch}.validate(); !problem.empty()) throw UsageError(problem);
  return s;
}

// One input of the run and every file it writes.
struct Target {
  std::string in, out, report, depfile, root_motion;
  io::Container container = io::Container::Glb;
  int turn = -1;  // >= 0: a .gltf in a shared folder, written in input order (see WriteOrder)
};

void check_out_name(const Flags& f, Target* t) {
  std::string ext = t->out == "-" ? ".glb" : fs::path(t->out).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  // A device, FIFO, socket or descriptor has no extension to go by: it gets GLB.
  const bool in_place = t->out != "-" && ext != ".glb" && ext != ".gltf" &&
                        io::resolve_output(t->out).kind != io::OutputTarget::Kind::Replace;
  if (in_place) ext = ".glb";
  if (ext != ".glb" && ext != ".gltf")
    throw UsageError("-o " + t->out + ": OUT must end in .glb or .gltf (or be - for GLB on stdout)" +
                     (f.out_dir.empty() ? "" : "; --out-ext glb or gltf names batch outputs"));
  if (f.embed && ext != ".gltf") throw UsageError("--embed applies to .gltf output only (" + t->out + ")");
  t->container = in_place ? io::Container::Glb : io::container_for(t->out, f.embed);
}

// Whether writing out would replace the file `in` (false when in is not a file: its own error comes later).
bool replaces(const std::string& in, const std::string& out) {
  try {
    return io::same_output(in, out);
  } catch (const io::Error&) {
    return false;
  }
}

// Where every input goes; every naming mistake is a usage error before anything is read.
std::vector<Target> plan_files(const Flags& f) {
  const bool batch = !f.out_dir.empty();
  const size_t n = f.inputs.size();
  if (batch && !f.out.empty()) throw UsageError("-o and --out-dir exclude each other (-o names one output)");
  if (!batch && f.out.empty()) throw UsageError("-o OUT is required (or --out-dir DIR for several inputs)");
  if (!batch && n > 1) throw UsageError(std::to_string(n) + " inputs need --out-dir DIR (-o names one output)");
  if (!f.out_ext.empty() && !batch) throw UsageError("--out-ext applies with --out-dir");
  if (!f.out_ext.empty()) check_choice("--out-ext", f.out_ext, {"glb", "gltf"});
  for (const std::string* side : {&f.report, &f.depfile, &f.root_motion_out}) {
    const char* flag = side == &f.report ? "--report" : side == &f.depfile ? "--depfile" : "--root-motion-out";
    if (n > 1 && *side == "-") throw UsageError(std::string(flag) + " - with several inputs: use a path with {}, e.g. {}.json");
    if (n > 1 && !side->empty() && side->find("{}") == std::string::npos)
      throw UsageError(std::string(flag) + " " + *side + " with several inputs: every file would write it; put {} (the output's path) in it, e.g. " +
                       flag + " {}." + (side == &f.depfile ? "d" : "json"));
  }
  std::vector<Target> targets;
  int turns = 0;
  for (const std::string& in : f.inputs) {
    Target t;
    t.in = in;
    if (batch && in == "-") throw UsageError("standard input needs -o OUT, not --out-dir");
    t.out = batch ? out_dir_path(f.out_dir, in, f.out_ext.empty() ? "" : "." + f.out_ext) : f.out;
    check_out_name(f, &t);
    if (!f.report.empty()) t.report = expand(f.report, t.out);
    if (!f.depfile.empty()) t.depfile = expand(f.depfile, t.out);
    if (!f.root_motion_out.empty()) t.root_motion = expand(f.root_motion_out, t.out);
    if (t.out == "-" && !t.depfile.empty()) throw UsageError("--depfile needs -o FILE (a make target)");
    // Files that would land on each other (-o - and --report - both on stdout, --report {}).
    const std::pair<const std::string*, const char*> named[] = {
        {&t.out, "-o"}, {&t.report, "--report"}, {&t.depfile, "--depfile"}, {&t.root_motion, "--root-motion-out"}};
    for (size_t a = 0; a < 4; ++a)
      for (size_t b = a + 1; b < 4; ++b)
        if (!named[a].first->empty() && !named[b].first->empty() && io::same_output(*named[a].first, *named[b].first))
          throw UsageError(std::string(named[a].second) + " " + *named[a].first + " and " + named[b].second + " " +
                           *named[b].first + " name the same file");
    if (batch && replaces(in, t.out))
      throw UsageError("--out-dir " + f.out_dir + " would replace the input " + in + "; choose another folder");
    for (const Target& o : targets)
      if (o.out == t.out) throw UsageError(o.in + " and " + in + " would both write " + t.out);
    // .gltf outputs of a batch share a folder into which their images are copied: one after
    // another in input order, the choices (a name taken by another image) do not depend on -j.
    if (batch && n > 1 && t.container == io::Container::Gltf) t.turn = turns++;
    targets.push_back(std::move(t));
  }
  return targets;
}

// The .gltf outputs of a batch are written in input order: output k waits until every one
// before it has been written or has failed. Inputs are taken in order, so the earliest
// unfinished one never waits: no deadlock.
struct WriteOrder {
  std::mutex m;
  std::condition_variable cv;
  std::vector<char> done;
  void wait_for(int k) {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return std::all_of(done.begin(), done.begin() + k, [](char d) { return d != 0; }); });
  }
  void finish(int k) {
    std::lock_guard<std::mutex> lock(m);
    done[size_t(k)] = 1;
    cv.notify_all();
  }
};

struct Turn {
  WriteOrder* order;
  int k;
  ~Turn() {
    if (k >= 0) order->finish(k);
  }
};

// The depfile: "OUT: IN DEP..." and, as gcc -MP writes, an empty rule per prerequisite, so a
// texture deleted or renamed does not stop make with "No rule to make target".
std::string depfile_text(const Target& t, const io::Document& doc) {
  std::vector<std::string> deps;
  if (t.in != "-") deps.push_back(t.in);
  for (const std::string& d : doc.dependencies)
    if (std::find(deps.begin(), deps.end(), d) == deps.end()) deps.push_back(d);
  std::string text = io::depfile_rule(t.out, deps);
  for (const std::string& d : deps) text += "\n" + io::depfile_rule(d, {});
  return text;
}

void warn_ranges(const bake::Settings& s, const io::Document& doc, const bake::Result& result, std::vector<std::string>* out) {
  if (!s.has_range) return;
  const std::vector<anim::ClipOutline> clips = anim::outline_animations(doc);
  for (const bake::AnimationReport& a : result.report.animations)
    if (a.baked && a.index >= 0 && size_t(a.index) < clips.size() && clips[size_t(a.index)].has_times) {
      const anim::ClipOutline& c = clips[size_t(a.index)];
      std::string w = range_warning(io::display_name(doc), a.index, a.name, s.range_start, s.range_end, c.start, c.end);
      if (!w.empty()) out->push_back(w);
    }
}

std::string headline(const Target& t, const io::Document& doc, const io::CommitGroup& written) {
  const size_t in_files = 1 + doc.dependencies.size(), out_files = written.files.size();
  return (t.in == "-" ? "<stdin>" : t.in) + " (" + bytes_text(asset_bytes(doc)) +
         (in_files > 1 ? " in " + std::to_string(in_files) + " files" : "") + ") -> " + (t.out == "-" ? "<stdout>" : t.out) +
         " (" + bytes_text(written.bytes()) + (out_files > 1 ? " in " + std::to_string(out_files) + " files" : "") + ")";
}

// One input: load, bake, write OUT (and its .bin and images), the report and the depfile, all
// renamed into place together at the end or none of them.
void bake_file(const Flags& f, bake::Settings s, const Target& t, WriteOrder* order, bool alone, FileRun* run) {
  Turn turn{order, t.turn};
  // Sidecars first: a folder that does not exist fails here, before anything is read.
  io::CommitGroup sidecars, outputs;
  std::optional<io::OutputFile> report, depfile, root_motion;
  if (!t.report.empty()) report.emplace(t.report, &sidecars);
  if (!t.depfile.empty()) depfile.emplace(t.depfile, &sidecars);
  if (!t.root_motion.empty()) root_motion.emplace(t.root_motion, &sidecars);

  io::LoadOptions lo;
  lo.allow_external_uris = f.allow_external;
  io::Document doc = io::load(t.in, lo);  // decodes Draco streams once to check them; copies them as they are
  bake::Result result;
  Progress progress;
  progress.on = alone && !f.verbosity.quiet && ::isatty(2);
  s.progress = [&progress](size_t done, size_t total) { progress(done, total); };
  bake::BakeJob job{&doc, s, &result};
  if (std::string problem = job.validate(); !problem.empty()) throw UsageError(problem);
  try {
    job.run();
  } catch (...) {
    progress.finish();
    throw;
  }
  progress.finish();
  warn_ranges(s, doc, result, &result.warnings);
  bake::name_splits(&doc, &result);  // after the bake: the writer names each split's animation

  if (t.turn >= 0) order->wait_for(t.turn);
  io::WriteOptions wo;
  wo.container = t.container;
  wo.compress_meshopt = f.compress == "meshopt";
  wo.generator = std::string("gltf-bake ") + GLTF_BAKE_VERSION;
  io::WriteResult written;
  {
    io::DeferCommits defer(&outputs);
    written = io::write(doc, result.animations, io::output_path(t.out), wo);
  }
  result.report.input = t.in;
  result.report.output = t.out == "-" ? "<stdout>" : t.out;
  for (const std::string& n : written.notes) result.report.notes.push_back(n);
  if (report) {
    const std::string json = bake::report_json(result.report);
    report->write(json.data(), json.size());
    report->sync();
    report->commit();
  }
  if (root_motion) {
    const std::string json = bake::root_motion_json(result.report);
    root_motion->write(json.data(), json.size());
    root_motion->sync();
    root_motion->commit();
  }
  if (depfile) {
    const std::string rule = depfile_text(t, doc);
    depfile->write(rule.data(), rule.size());
    depfile->sync();
    depfile->commit();
  }
  io::CommitGroup* groups[] = {&sidecars, &outputs};  // OUT last: make never sees it beside an old depfile
  io::commit_all(groups);

  run->bytes_in = asset_bytes(doc);
  run->bytes_out = outputs.bytes();
  if (f.verbosity.quiet) return;
  for (const std::string& w : doc.warnings) run->err += "gltf-bake: warning: " + w + "\n";
  for (const std::string& w : result.warnings) run->err += "gltf-bake: warning: " + w + "\n";
  bake::Report shown = result.report;
  shown.output = headline(t, doc, outputs);  // report_summary heads its first line with Report::output
  run->err += bake::report_summary(shown, f.verbosity.verbose);
}

void run(const Flags& f, int* exit_code) {
  check_verbosity(f.verbosity);
  io::set_sync(!f.no_sync);
  const bake::Settings s = settings_from(f);
  const std::vector<Target> targets = plan_files(f);
  refuse_terminal(f.out, "binary GLB");
  const int jobs = jobs_for(f.jobs, targets.size());
  if (!f.old_output.empty() && !f.verbosity.quiet)
    std::fprintf(stderr, "gltf-bake: warning: --output is deprecated (it names the output samplers, not the file): "
                         "use --output-interpolation; --output goes away in the next release\n");
  if (!f.out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(f.out_dir, ec);
    if (ec || !fs::is_directory(f.out_dir)) io::fail(f.out_dir, "", "cannot make the output folder: " + (ec ? ec.message() : "not a folder"));
  }

  // Channels come and go one at a time with buffers of similar sizes: keep freed memory for the
  // next one instead of returning it to the kernel and faulting fresh zeroed pages back in.
  // (Process-wide, set once before any worker starts.)
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);

  WriteOrder order;
  order.done.assign(targets.size(), 0);
  std::vector<std::string> inputs;
  for (const Target& t : targets) inputs.push_back(t.in);
  const bool alone = targets.size() == 1;
  const std::vector<FileRun> runs = run_files(inputs, jobs, [&](size_t i, FileRun* r) {
    bake_file(f, s, targets[i], &order, alone, r);
  });
  if (!alone && !f.verbosity.quiet) std::fprintf(stderr, "gltf-bake: %s\n", total_line(inputs, runs, "baked").c_str());
  *exit_code = worst_code(runs);
}

void add_bake(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "bake", "Reinterpret the animations with the curves you choose, loop, trim and bake them at a frame rate; write glTF");
  cmd->footer(
      "Examples:\n"
      "    gltf-bake bake walk.glb -o walk30.glb                      faithful resample at 30 fps\n"
      "    gltf-bake bake walk.glb -o out.glb --rotation bezier-sphere --interp catmull-rom --fps 60\n"
      "    gltf-bake bake walk.glb -o out.glb --loop on --report -    seamless loop, report on stdout\n"
      "    gltf-bake bake anim.gltf -o cut.gltf --animation Run --range 0.5:1.5\n"
      "    gltf-bake bake anim.glb -o cs.glb --interp catmull-rom --output-interpolation cubicspline\n"
      "    gltf-bake bake take.glb -o clips.glb --split idle=0:2 --split run=60-90f --loop-blend 0.25\n"
      "    gltf-bake bake in.gltf -o out/in.glb --depfile {}.d        for make and Ninja (deps = gcc)\n"
      "    gltf-bake bake assets/*.glb --out-dir baked -j 4 --report {}.json\n"
      "Exit codes: 0 written; 1 bad input (OUT and every sidecar untouched); 2 usage error.\n"
      "Manual: cli-bake.md in the gltf-bake documentation (share/doc/gltf-bake/docs).");
  cmd->add_option("IN", f->inputs, "The .gltf or .glb files to read ('-' for standard input); several need --out-dir")
      ->type_name("IN")->required();
  cmd->add_option("-o,--out", f->out, "Output file: .glb or .gltf by extension; '-' writes GLB to standard output")
      ->type_name("OUT");
  cmd->add_option("--fps", f->fps, "Frames per second of the baked grid, in (0, 1000]; the end time is always a frame")
      ->type_name("FPS")->default_str("30");
  add_interp_flags(cmd, &f->interp);
  cmd->add_option("--animation", f->animations,
                  "Bake only this animation (name, else index; repeatable); the others are written as they were")
      ->type_name("NAME|INDEX")->take_all()->expected(1)->group("Selection");
  cmd->add_option("--range", f->range,
                  "Trim to START:END seconds (exact values at both cuts); the clip then starts at 0. A range past the clip's keys warns")
      ->type_name("START:END")->group("Selection");
  cmd->add_flag("--keep-times", f->keep_times, "With --range: keep the source times instead of starting at 0")->group("Selection");
  cmd->add_option("--output-interpolation", f->interpolation,
                  "Output samplers on the frame grid: linear, step, or cubicspline (tangents = the curve's derivative)")
      ->type_name("linear|step|cubicspline")->default_str("linear")->group("Output");
  cmd->add_option("--output", f->old_output, "Deprecated spelling of --output-interpolation")->group("");
  cmd->add_flag("--keep-keys", f->keep_keys,
                "Write the chosen curve at the source key times only (CUBICSPLINE for Hermite modes): no densification")
      ->group("Output");
  cmd->add_option("--quantize", f->quantize,
                  "Store LINEAR/STEP rotations and weights as normalized 16- or 8-bit integers (glTF 2.0 core, no extension); "
                  "float keeps them float (by default --max-error picks the narrowest encoding within its bound)")
      ->type_name("8|16|float")->group("Output");
  cmd->add_option("--max-error", f->max_error,
                  "Write the fewest keys whose playback keeps every node's world-space virtual points within D of the "
                  "chosen curve: D in scene units, or P% of the rest-pose scene size; 0 = lossless")
      ->type_name("D|P%")->group("Reduction");
  cmd->add_option("--max-error-weights", f->max_error_weights, "With --max-error: the bound for morph weights (default 1e-4)")
      ->type_name("W")->group("Reduction");
  cmd->add_option("--compress", f->compress,
                  "meshopt: write the new key times and values as EXT_meshopt_compression bufferViews (with --quantize "
                  "16, rotations through its quaternion filter); the extension becomes required")
      ->type_name("none|meshopt")->default_str("none")->group("Output");
  cmd->add_flag("--drop-constant", f->drop_constant,
                "With --max-error: leave out channels that hold the node's rest value within the bound")
      ->group("Reduction");
  cmd->add_flag("--embed", f->embed, "With .gltf output: embed the binary data as a data URI instead of a .bin beside it")
      ->group("Output");
  add_no_sync(cmd, &f->no_sync);
  cmd->add_flag("--allow-external-uris", f->allow_external,
                "Read buffers and images whose URIs are absolute or leave the asset's folder");
  cmd->add_option("--out-dir", f->out_dir,
                  "Write each input's output into DIR (made if missing), named as the input; instead of -o")
      ->type_name("DIR")->group("Batch");
  cmd->add_option("--out-ext", f->out_ext, "With --out-dir: give the outputs this extension (default: the input's)")
      ->type_name("glb|gltf")->group("Batch");
  add_jobs(cmd, &f->jobs);
  cmd->add_option("--report", f->report,
                  "Write a JSON report (per channel: mode, key counts, loop, max deviation between frames); '-' = stdout; "
                  "{} = the output's path")
      ->type_name("FILE|-")->group("Reporting");
  cmd->add_option("--depfile", f->depfile,
                  "Write a make rule: OUT depends on IN and every buffer and image it read, with an empty rule for each; "
                  "{} = the output's path")
      ->type_name("FILE")->group("Reporting");
  cmd->add_option("--split", f->splits,
                  "Cut the selected animation into a clip NAME from START to END seconds (or F1-F2f: frames of --fps), "
                  "exact at both cuts, starting at 0; repeatable, one output animation each; docs: clips.md")
      ->type_name("NAME=START:END")->take_all()->expected(1)->group("Clips");
  cmd->add_option("--split-file", f->split_file, "Splits from a CSV (name,start,end per line) or JSON ([{name, start, end}]) file")
      ->type_name("FILE")->group("Clips");
  cmd->add_flag("--keep-source", f->keep_source, "With --split: keep the source animation too")->group("Clips");
  cmd->add_option("--loop-blend", f->loop_blend,
                  "Close a clip that does not loop: spread its end-start difference (value and slope) over the last SECONDS")
      ->type_name("SECONDS")->group("Clips");
  cmd->add_option("--root-motion", f->root_motion,
                  "in-place: take the root's horizontal travel out (+Y up); in-place-yaw: also its turn about +Y; keep (default)")
      ->type_name("keep|in-place|in-place-yaw")->default_str("keep")->group("Clips");
  cmd->add_option("--root", f->root,
                  "The root-motion node (name, else index); default: the top joint of the first skin that the animation moves, else the top animated node")
      ->type_name("NODE")->group("Clips");
  cmd->add_option("--root-motion-out", f->root_motion_out,
                  "Write the removed root motion per frame as JSON (for engines that drive it); {} = the output's path")
      ->type_name("FILE")->group("Clips");
  add_verbosity(cmd, &f->verbosity, "Per-channel summary on stderr, deviations included");
  cmd->callback([f, exit_code] { run(*f, exit_code); });
}

Command bake_command(20, add_bake);

}  // namespace
}  // namespace cli
