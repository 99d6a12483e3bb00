// gltf-bake-gen --out DIR | --samples DIR | --bench FILE [--nodes N] [--keys N] [--fps N]
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "gen.h"

namespace {

const char* kUsage =
    "usage: gltf-bake-gen --out DIR                 every test asset and DIR/manifest.json\n"
    "       gltf-bake-gen --samples DIR             only the bundled samples (data/samples/)\n"
    "       gltf-bake-gen --bench FILE [--nodes 100] [--keys 12000] [--fps 120]\n"
    "                                               only the benchmark GLB\n";

struct UsageError {
  std::string message;
};

int positive(const std::string& flag, const char* text) {
  char* end = nullptr;
  long v = std::strtol(text, &end, 10);
  if (*text == '\0' || *end != '\0' || v <= 0 || v > 10000000)
    throw UsageError{flag + " needs a positive integer, got '" + text + "'"};
  return int(v);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string mode, target;
    gen::BenchOptions bench;
    bool bench_flags = false;
    for (int i = 1; i < argc; ++i) {
      std::string flag = argv[i];
      if (flag == "-h" || flag == "--help") {
        std::fputs(kUsage, stdout);
        return 0;
      }
      if (i + 1 >= argc) throw UsageError{flag == "--out" || flag == "--samples" || flag == "--bench" ||
                                                  flag == "--nodes" || flag == "--keys" || flag == "--fps"
                                              ? flag + " needs a value"
                                              : "unknown argument '" + flag + "'"};
      const char* value = argv[++i];
      if (flag == "--out" || flag == "--samples" || flag == "--bench") {
        if (!mode.empty()) throw UsageError{"give only one of --out, --samples, --bench"};
        mode = flag;
        target = value;
      } else if (flag == "--nodes") {
        bench.nodes = positive(flag, value), bench_flags = true;
      } else if (flag == "--keys") {
        bench.keys = positive(flag, value), bench_flags = true;
      } else if (flag == "--fps") {
        bench.fps = positive(flag, value), bench_flags = true;
      } else {
        throw UsageError{"unknown argument '" + flag + "'"};
      }
    }
    if (mode.empty()) throw UsageError{"give one of --out DIR, --samples DIR, --bench FILE"};
    if (bench_flags && mode != "--bench") throw UsageError{"--nodes, --keys and --fps go with --bench"};
    if (target.empty()) throw UsageError{mode + " needs a non-empty path"};

    if (mode == "--bench") {
      if (bench.keys < 2) throw UsageError{"--keys needs at least 2"};
      gen::write_bench(target, bench);
      return 0;
    }
    gen::Out out;
    out.dir = target;
    if (mode == "--samples") {
      gen::fs::create_directories(out.dir);
      gen::write_samples(out, out.dir, "");
      return 0;
    }
    gen::fs::create_directories(out.dir / "bad");
    gen::fs::create_directories(out.dir / "samples");
    gen::write_accessor_assets(out);
    gen::write_draco_assets(out);
    gen::write_render_scenes(out);
    gen::write_loop_assets(out);
    gen::write_playback_assets(out);
    gen::write_reduce_assets(out);
    gen::write_pointer_assets(out);
    gen::write_clip_assets(out);
    gen::write_bad_assets(out);
    gen::write_samples(out, out.dir / "samples", "samples/");
    gen::write_text(out.dir / "manifest.json", gen::pretty(out.manifest));
    return 0;
  } catch (const UsageError& e) {
    std::fprintf(stderr, "gltf-bake-gen: %s (see --help)\n", e.message.c_str());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gltf-bake-gen: %s\n", e.what());
    return 1;
  }
}
