// gltf-bake bake IN -o OUT: reinterpret, loop, trim and resample the animations, write glTF back.
// Only flag parsing here; the work is bake::BakeJob (src/bake/) and io::write (src/io/write.*).
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "bake/bake.h"
#include "cli/command.h"
#include "cli/interp_flags.h"
#include "io/error.h"
#include "io/json_util.h"
#include "io/write.h"

namespace cli {
namespace {

struct Flags {
  std::string in, out;
  double fps = 30;
  InterpFlags interp;
  std::vector<std::string> animations;
  std::string range;
  std::string output = "linear";
  bool keep_keys = false, keep_times = false, embed = false, allow_external = false;
  int quantize = 0;
  std::string max_error;
  double max_error_weights = -1;  // unset: 1e-4, or 0 with --max-error 0
  bool drop_constant = false;
  std::string report, depfile;
  bool quiet = false, verbose = false;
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

// A progress line for long jobs on a terminal; nothing when stderr is a pipe or a file.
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

// The bake settings the flags ask for; every usage error is found here, before anything is read.
bake::Settings settings_from(const Flags& f) {
  bake::Settings s;
  s.curves = curve_settings(f.interp);
  s.fps = f.fps;
  if (f.output == "linear") s.output = io::Interpolation::Linear;
  else if (f.output == "step") s.output = io::Interpolation::Step;
  else if (f.output == "cubicspline") s.output = io::Interpolation::CubicSpline;
  else throw UsageError("--output " + f.output + ": choose linear, step or cubicspline");
  s.keep_keys = f.keep_keys;
  if (!f.range.empty()) {
    s.has_range = true;
    parse_range(f.range, &s.range_start, &s.range_end);
  } else if (f.keep_times) {
    throw UsageError("--keep-times only applies with --range");
  }
  s.keep_times = f.keep_times;
  s.animations = f.animations;
  s.quantize_bits = f.quantize;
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
  s.measure = !f.report.empty() || f.verbose;
  if (f.out.empty()) throw UsageError("-o OUT is required");
  std::string ext = f.out == "-" ? ".glb" : std::filesystem::path(f.out).extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".glb" && ext != ".gltf") throw UsageError("-o " + f.out + ": OUT must end in .glb or .gltf (or be - for GLB on stdout)");
  if (f.embed && ext != ".gltf") throw UsageError("--embed applies to .gltf output only");
  if (f.out == "-" && f.report == "-") throw UsageError("-o - and --report - both want standard output");
  if (f.out == "-" && !f.depfile.empty()) throw UsageError("--depfile needs -o FILE (a make target)");
  if (f.quiet && f.verbose) throw UsageError("-q and -v contradict each other");
  return s;
}

void run(const Flags& f, int* exit_code) {
  bake::Settings s = settings_from(f);

  // Channels come and go one at a time with buffers of similar sizes: keep freed memory for the
  // next one instead of returning it to the kernel and faulting fresh zeroed pages back in.
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);

  io::LoadOptions lo;
  lo.allow_external_uris = f.allow_external;
  io::Document doc = io::load(f.in, lo);  // decodes Draco streams once to check them; copies them as they are

  bake::Result result;
  Progress progress;
  progress.on = !f.quiet && ::isatty(2);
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

  io::WriteOptions wo;
  wo.container = io::container_for(f.out, f.embed);
  wo.generator = std::string("gltf-bake ") + GLTF_BAKE_VERSION;
  io::WriteResult written = io::write(doc, result.animations, f.out, wo);

  result.report.input = f.in;
  result.report.output = f.out == "-" ? "<stdout>" : f.out;
  for (const std::string& n : written.notes) result.report.notes.push_back(n);
  if (!f.report.empty()) {
    std::string json = bake::report_json(result.report);
    if (f.report == "-") {
      std::fwrite(json.data(), 1, json.size(), stdout);
      std::fflush(stdout);
    } else {
      io::write_file_atomic(f.report, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(json.data()), json.size()));
    }
  }
  if (!f.depfile.empty()) {
    std::vector<std::string> deps{f.in};
    deps.insert(deps.end(), doc.dependencies.begin(), doc.dependencies.end());
    std::string rule = io::depfile_rule(f.out, deps);
    io::write_file_atomic(f.depfile, std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(rule.data()), rule.size()));
  }
  if (!f.quiet) {
    for (const std::string& w : doc.warnings) std::fprintf(stderr, "gltf-bake: warning: %s\n", w.c_str());
    for (const std::string& w : result.warnings) std::fprintf(stderr, "gltf-bake: warning: %s\n", w.c_str());
    std::string summary = bake::report_summary(result.report, f.verbose);
    std::fputs(summary.c_str(), stderr);
  }
  *exit_code = kOk;
}

void add_bake(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand(
      "bake", "Reinterpret the animations with the curves you choose, loop, trim and bake them at a frame rate; write glTF");
  cmd->footer(
      "Examples:\n"
      "  gltf-bake bake walk.glb -o walk30.glb                      faithful resample at 30 fps\n"
      "  gltf-bake bake walk.glb -o out.glb --rotation bezier-sphere --interp catmull-rom --fps 60\n"
      "  gltf-bake bake walk.glb -o out.glb --loop on --report -    seamless loop, report on stdout\n"
      "  gltf-bake bake anim.gltf -o cut.gltf --animation Run --range 0.5:1.5\n"
      "  gltf-bake bake anim.glb -o keys.glb --interp kochanek-bartels --tension 0.3 --keep-keys\n"
      "Exit codes: 0 written, 1 bad input (OUT untouched), 2 usage error. See docs/cli-bake.md.");
  cmd->add_option("IN", f->in, "The .gltf or .glb to read ('-' for standard input)")->required();
  cmd->add_option("-o,--out", f->out, "Output file: .glb or .gltf by extension; '-' writes GLB to standard output")
      ->type_name("OUT")->required();
  cmd->add_option("--fps", f->fps, "Frames per second of the baked grid; the end time is always a frame")
      ->type_name("FPS")->default_str("30");
  add_interp_flags(cmd, &f->interp);
  cmd->add_option("--animation", f->animations,
                  "Bake only this animation (name, else index; repeatable); the others are written as they were")
      ->type_name("NAME|INDEX")->take_all()->expected(1)->group("Selection");
  cmd->add_option("--range", f->range, "Trim to START:END seconds (exact values at both cuts); the clip then starts at 0")
      ->type_name("START:END")->group("Selection");
  cmd->add_flag("--keep-times", f->keep_times, "With --range: keep the source times instead of starting at 0")->group("Selection");
  cmd->add_option("--output", f->output,
                  "Output samplers on the frame grid: linear, step, or cubicspline (tangents = the curve's derivative)")
      ->type_name("linear|step|cubicspline")->default_str("linear")->group("Output");
  cmd->add_flag("--keep-keys", f->keep_keys,
                "Write the chosen curve at the source key times only (CUBICSPLINE for Hermite modes): no densification")
      ->group("Output");
  cmd->add_option("--quantize", f->quantize,
                  "Store LINEAR/STEP rotations and weights as normalized 16- or 8-bit integers (KHR_mesh_quantization)")
      ->type_name("BITS")->group("Output");
  cmd->add_option("--max-error", f->max_error,
                  "Write the fewest keys whose playback keeps every node's world-space virtual points within D of the "
                  "chosen curve: D in scene units, or P% of the rest-pose scene size; 0 = lossless")
      ->type_name("D|P%")->group("Reduction");
  cmd->add_option("--max-error-weights", f->max_error_weights, "With --max-error: the bound for morph weights (default 1e-4)")
      ->type_name("W")->group("Reduction");
  cmd->add_flag("--drop-constant", f->drop_constant,
                "With --max-error: leave out channels that hold the node's rest value within the bound")
      ->group("Reduction");
  cmd->add_flag("--embed", f->embed, "With .gltf output: embed the binary data as a data URI instead of a .bin beside it")
      ->group("Output");
  cmd->add_flag("--allow-external-uris", f->allow_external,
                "Read buffers and images whose URIs are absolute or leave the asset's folder");
  cmd->add_option("--report", f->report,
                  "Write a JSON report (per channel: mode, key counts, loop, max deviation between frames); '-' = stdout")
      ->type_name("FILE|-")->group("Reporting");
  cmd->add_option("--depfile", f->depfile, "Write a make rule: OUT depends on IN and every buffer and image it read")
      ->type_name("FILE")->group("Reporting");
  cmd->add_flag("-q,--quiet", f->quiet, "No summary, warnings or progress on stderr")->group("Reporting");
  cmd->add_flag("-v,--verbose", f->verbose, "Per-channel summary on stderr, deviations included")->group("Reporting");
  cmd->callback([f, exit_code] {
    if (f->out.empty()) throw UsageError("-o OUT is required");
    run(*f, exit_code);
  });
}

Command bake_command(20, add_bake);

}  // namespace
}  // namespace cli
