// A 16-frame contact sheet of a 100k-triangle skinned mesh at 256x256, against the bare llvmpipe
// cost of drawing that mesh once in the same GL state (posed and uploaded beforehand, nothing read
// back, glFinish to wait for the rasterizer threads), alternated in one benchmark so that both see
// the same machine load; and the PNG encoding of a sheet on its own. Counters, per tile:
// tile_ms / bare_ms (wall, medians over the iterations), tile_cpu_ms / bare_cpu_ms (CPU time of
// every thread of the process, less sensitive to other load), and their ratios. A bare draw that
// waits for itself leaves the rasterizer threads idle while this thread shades and bins the next,
// which the sheet does not: bare_piped_ms is the same 16 draws each only flushed, one glFinish at
// the end, the stricter yardstick (ratio_piped). The mesh is made here: a cylinder along x, 250
// rings of 200 vertices, skinned to a chain of 4 joints that bends over 1 s.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include <benchmark/benchmark.h>

#include "anim/pose.h"
#include "render/context.h"
#include "render/draw.h"
#include "render/gl.h"
#include "render/job.h"
#include "render/mesh.h"

namespace {

constexpr int kRings = 251, kSegments = 200, kJoints = 4;  // 250 * 200 * 2 = 100 000 triangles
constexpr float kLength = 4.0f, kRadius = 0.25f;
constexpr double kPi = 3.14159265358979323846;

struct Scene {
  io::Document doc;
  anim::Rig rig;
  render::Meshes meshes;
  anim::Clip clip;
};

Scene make_scene() {
  Scene s;
  s.doc.path = "bench_skinned_cylinder";
  s.doc.json = io::Json::object();
  render::Primitive p;
  p.vertex_count = kRings * kSegments;
  p.influences = 4;
  for (int r = 0; r < kRings; ++r) {
    const float x = kLength * r / (kRings - 1);
    // Each vertex blends the two joints around it, linearly along the bone (joint j sits at x = j).
    const float bone = std::min(x, kJoints - 1.0001f);
    const int j = int(bone);
    const float w = bone - j;
    for (int k = 0; k < kSegments; ++k) {
      const float a = float(2 * kPi * k / kSegments);
      p.positions.insert(p.positions.end(), {x, kRadius * std::cos(a), kRadius * std::sin(a)});
      p.normals.insert(p.normals.end(), {0, std::cos(a), std::sin(a)});
      p.joints.insert(p.joints.end(), {uint32_t(j), uint32_t(j + 1), 0, 0});
      p.weights.insert(p.weights.end(), {1 - w, w, 0, 0});
    }
  }
  for (int r = 0; r + 1 < kRings; ++r)
    for (int k = 0; k < kSegments; ++k) {
      const uint32_t a = r * kSegments + k, b = r * kSegments + (k + 1) % kSegments;
      const uint32_t c = a + kSegments, d = b + kSegments;
      p.indices.insert(p.indices.end(), {a, c, b, b, c, d});
    }
  p.min = glm::vec3(0, -kRadius, -kRadius);
  p.max = glm::vec3(kLength, kRadius, kRadius);
  render::Material m;
  m.base_color = glm::vec4(0.8f, 0.45f, 0.1f, 1.0f);
  p.material = 0;
  s.meshes.materials.push_back(m);
  s.meshes.primitives.push_back(std::move(p));
  s.meshes.by_mesh = {{0}};

  // Nodes: 0 holds the mesh and the skin; 1..4 the joint chain, one unit apart along x.
  s.rig.nodes.resize(1 + kJoints);
  s.rig.nodes[0].mesh = 0;
  s.rig.nodes[0].skin = 0;
  anim::Rig::Skin skin;
  for (int j = 0; j < kJoints; ++j) {
    anim::Rig::Node& n = s.rig.nodes[1 + j];
    n.parent = j == 0 ? -1 : j;
    n.rest.translation = glm::vec3(j == 0 ? 0.0f : 1.0f, 0, 0);
    skin.joints.push_back(1 + j);
    // Inverse bind: the joint sits at x = j in the bind pose.
    skin.inverse_bind.push_back(glm::mat4(glm::vec4(1, 0, 0, 0), glm::vec4(0, 1, 0, 0), glm::vec4(0, 0, 1, 0),
                                          glm::vec4(-float(j), 0, 0, 1)));
  }
  s.rig.skins.push_back(skin);
  s.rig.order = {0, 1, 2, 3, 4};
  s.rig.roots = {0, 1};

  // Every joint after the first bends 30 degrees about z over 1 s (LINEAR, three keys).
  s.clip.index = 0;
  s.clip.name = "bend";
  s.clip.start = 0;
  s.clip.end = 1;
  for (int j = 1; j < kJoints; ++j) {
    anim::Track t;
    t.animation = 0;
    t.channel = j - 1;
    t.node = 1 + j;
    t.path = anim::Path::Rotation;
    t.interpolation = anim::Interpolation::Linear;
    t.width = 4;
    t.times = {0, 0.5f, 1};
    for (float deg : {0.0f, 15.0f, 30.0f}) {
      const float h = float(deg * kPi / 360);
      t.values.insert(t.values.end(), {0, 0, std::sin(h), std::cos(h)});
    }
    s.clip.tracks.push_back(std::move(t));
  }
  return s;
}

constexpr int kTiles = 16, kTile = 256;

const Scene& scene() {
  static const Scene s = make_scene();
  return s;
}

struct Sheet {
  std::vector<double> times = render::even_times(0, 1, kTiles);
  std::vector<int> frames;
  render::SheetJob job;
  Sheet() {
    for (int i = 0; i < kTiles; ++i) frames.push_back(i);
    const Scene& s = scene();
    job.subjects.push_back({&s.doc, &s.rig, &s.meshes, &s.clip, "100k-triangle skinned cylinder"});
    job.times = times;
    job.frames = frames;
    job.tile_width = job.tile_height = kTile;
    job.title = {"bench"};
  }
};

double cpu_seconds() {  // every thread of the process: llvmpipe rasterizes on its own threads
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

double wall_seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The mesh drawn once as the sheet draws a tile: the sheet's camera (bounds over every frame) and
// key light, posed at each tile's time and uploaded beforehand, one model per time (so the bare
// draws cover the same triangles as the sheet's 16 tiles, not the middle pose 16 times); a draw
// is begin_tile (clear and state) and draw_primitive, then glFinish waits for the rasterizer.
struct BareDraw {
  render::Context context;
  render::Renderer renderer;
  std::vector<render::GpuModel> gpus;  // per tile time
  render::View view;
  std::string error;

  explicit BareDraw(const std::vector<double>& times) {
    const Scene& s = scene();
    std::vector<anim::Sampled> sampled;
    std::vector<anim::Pose> poses(times.size());
    if (!(error = anim::sample_clip(s.clip, {}, times, &sampled)).empty()) return;
    anim::PoseJob pose_job{&s.rig, sampled, poses};
    if (!(error = pose_job.validate()).empty()) return;
    pose_job.run();
    const std::vector<render::Instance> instances = render::scene_instances(s.rig, s.meshes);
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const anim::Pose& p : poses) render::grow_bounds(s.rig, s.meshes, instances, p, &lo, &hi);
    const render::Framing f = render::orbit_camera(lo, hi, 30, 20, 1.0f);
    const glm::mat4 inv = glm::inverse(f.view);  // as render/job.cpp's key_light
    view = {f.view, f.projection,
            glm::normalize(-0.45f * glm::vec3(inv[0]) + 0.75f * glm::vec3(inv[1]) + 0.5f * glm::vec3(inv[2]))};
    if (!(error = render::create_context(&context)).empty()) return;
    if (!(error = render::create_renderer(kTile, kTile, 1, 1, &renderer)).empty()) return;
    gpus.resize(times.size());
    for (size_t i = 0; i < times.size(); ++i) {
      render::Posed posed;
      render::pose_instances(s.rig, s.meshes, instances, poses[i], &posed);
      if (!(error = render::upload_model(s.meshes, &gpus[i])).empty()) return;
      render::upload_posed(gpus[i].prims[0], posed[0]);
    }
    draw(0);  // llvmpipe compiles its shader variants on the first draw
  }
  ~BareDraw() {
    if (!context.handle) return;
    render::make_current(context);
    for (render::GpuModel& g : gpus) render::destroy_model(g);
    if (renderer.program) render::destroy_renderer(renderer);
    render::destroy_context(context);
  }
  void draw(size_t tile, bool wait = true) {
    render::begin_tile(renderer, view, glm::vec4(1.0f));
    render::draw_primitive(renderer, scene().meshes, gpus[tile % gpus.size()], 0, false, 1.0f);
    if (wait) glFinish();
    else glFlush();
  }
};

// The whole job per tile, as before the bare-draw comparison existed (and a short run for callgrind).
void BM_SkinnedSheet16(benchmark::State& state) {
  Sheet sheet;
  render::Image im;
  double seconds = 0;
  for (auto _ : state) {
    const double w0 = wall_seconds();
    if (std::string e = sheet.job.run(&im); !e.empty()) {
      state.SkipWithError(e.c_str());
      return;
    }
    seconds += wall_seconds() - w0;
    benchmark::DoNotOptimize(im.rgba.data());
  }
  state.counters["ms_per_tile"] = 1e3 * seconds / (double(kTiles) * double(state.iterations()));
}
BENCHMARK(BM_SkinnedSheet16)->Unit(benchmark::kMillisecond)->UseRealTime();

// One iteration: a whole 16-tile sheet (context, upload, bounds over all frames, 16 tiles, labels),
// then 16 bare draws, then 16 pipelined ones; per-tile figures are medians over the iterations.
void BM_SheetVsBareDraw(benchmark::State& state) {
  Sheet sheet;
  std::vector<double> tile_wall, tile_cpu, bare_wall, bare_cpu, piped_wall;
  render::Image im;
  for (auto _ : state) {
    double w0 = wall_seconds(), c0 = cpu_seconds();
    if (std::string e = sheet.job.run(&im); !e.empty()) {
      state.SkipWithError(e.c_str());
      return;
    }
    tile_wall.push_back((wall_seconds() - w0) / kTiles);
    tile_cpu.push_back((cpu_seconds() - c0) / kTiles);
    benchmark::DoNotOptimize(im.rgba.data());

    static BareDraw bare(sheet.times);  // its own context, made after the sheet's first one is gone
    if (!bare.error.empty()) {
      state.SkipWithError(bare.error.c_str());
      return;
    }
    render::make_current(bare.context);
    w0 = wall_seconds(), c0 = cpu_seconds();
    for (int i = 0; i < kTiles; ++i) bare.draw(size_t(i));
    bare_wall.push_back((wall_seconds() - w0) / kTiles);
    bare_cpu.push_back((cpu_seconds() - c0) / kTiles);
    w0 = wall_seconds();
    for (int i = 0; i < kTiles; ++i) bare.draw(size_t(i), false);
    glFinish();
    piped_wall.push_back((wall_seconds() - w0) / kTiles);
  }
  std::vector<double> ratios, cpu_ratios, piped_ratios;  // per iteration: all saw about the same load
  for (size_t i = 0; i < tile_wall.size(); ++i) {
    ratios.push_back(tile_wall[i] / bare_wall[i]);
    cpu_ratios.push_back(tile_cpu[i] / bare_cpu[i]);
    piped_ratios.push_back(tile_wall[i] / piped_wall[i]);
  }
  state.counters["tile_ms"] = 1e3 * median(tile_wall);
  state.counters["bare_ms"] = 1e3 * median(bare_wall);
  state.counters["ratio"] = median(ratios);
  state.counters["tile_cpu_ms"] = 1e3 * median(tile_cpu);
  state.counters["bare_cpu_ms"] = 1e3 * median(bare_cpu);
  state.counters["cpu_ratio"] = median(cpu_ratios);
  state.counters["bare_piped_ms"] = 1e3 * median(piped_wall);
  state.counters["ratio_piped"] = median(piped_ratios);
}
BENCHMARK(BM_SheetVsBareDraw)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(11);

// The bare draw alone (for instruction counts: callgrind counts llvmpipe's threads too).
void BM_BareDraw(benchmark::State& state) {
  Sheet sheet;
  BareDraw bare(sheet.times);
  if (!bare.error.empty()) {
    state.SkipWithError(bare.error.c_str());
    return;
  }
  size_t tile = 0;
  for (auto _ : state) bare.draw(tile++);
}
BENCHMARK(BM_BareDraw)->Unit(benchmark::kMillisecond)->UseRealTime();

// Posing the mesh at one frame on the CPU: morph, skin (two joints per vertex), normals. Arg 0:
// the bench mesh, whose rings share their influences (a skin matrix per ring); arg 1: every
// vertex's weights nudged apart, so each vertex blends its own matrix.
void BM_PoseInstances(benchmark::State& state) {
  const Scene& s = scene();
  render::Meshes meshes = s.meshes;
  if (state.range(0))
    for (size_t v = 0; v < size_t(meshes.primitives[0].vertex_count); ++v)
      meshes.primitives[0].weights[v * 4] *= 1.0f - 1e-6f * float(v % 64);
  const anim::Pose pose = anim::rest_pose(s.rig);
  const std::vector<render::Instance> instances = render::scene_instances(s.rig, meshes);
  render::Posed posed;
  for (auto _ : state) {
    render::pose_instances(s.rig, meshes, instances, pose, &posed);
    benchmark::DoNotOptimize(posed[0].positions.data());
  }
  state.counters["vertices_per_s"] =
      benchmark::Counter(double(meshes.primitives[0].vertex_count), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_PoseInstances)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_EncodePng(benchmark::State& state) {
  // A rendered-looking 2048x2048 image: a smooth gradient with a few flat areas.
  render::Image im = render::make_image(int(state.range(0)), int(state.range(0)), {255, 255, 255, 255});
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width / 2; ++x) {
      uint8_t* p = &im.rgba[(size_t(y) * im.width + x) * 4];
      p[0] = uint8_t(x * 255 / im.width);
      p[1] = uint8_t(y * 255 / im.height);
      p[2] = uint8_t((x ^ y) & 255);
    }
  for (auto _ : state) benchmark::DoNotOptimize(render::encode_png(im).size());
}
BENCHMARK(BM_EncodePng)->Arg(2048)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
