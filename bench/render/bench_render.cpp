// A 16-frame contact sheet of a 100k-triangle skinned mesh: milliseconds per tile (reported as the
// counter ms_per_tile), and the PNG encoding of the sheet on its own. The mesh is made here: a
// cylinder along x, 250 rings of 200 vertices, skinned to a chain of 4 joints that bends over 1 s.
#include <chrono>
#include <cmath>

#include <benchmark/benchmark.h>

#include "anim/pose.h"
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

void BM_SkinnedSheet16(benchmark::State& state) {
  static const Scene scene = make_scene();
  const std::vector<double> times = render::even_times(0, 1, 16);
  std::vector<int> frames(16);
  for (int i = 0; i < 16; ++i) frames[i] = i;
  render::SheetJob job;
  job.subjects.push_back({&scene.doc, &scene.rig, &scene.meshes, &scene.clip, "100k-triangle skinned cylinder"});
  job.times = times;
  job.frames = frames;
  job.tile_width = job.tile_height = int(state.range(0));
  job.title = {"bench"};
  render::Image im;
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::string e = job.run(&im);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!e.empty()) {
      state.SkipWithError(e.c_str());
      break;
    }
    benchmark::DoNotOptimize(im.rgba.data());
  }
  // The whole job (context, upload, bounds over all frames, 16 tiles, labels) per tile.
  state.counters["ms_per_tile"] = 1e3 * seconds / (16.0 * double(state.iterations()));
  state.counters["triangles"] = double(scene.meshes.primitives[0].indices.size() / 3);
}
BENCHMARK(BM_SkinnedSheet16)->Arg(256)->Unit(benchmark::kMillisecond)->UseRealTime();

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
