// Rendering through OSMesa: checks that hold whatever the rasterizer's details (a box moving right
// moves right in the image, a growing morph grows, a bending arm leaves its rest row), byte
// determinism, the GALLIUM_DRIVER guard, and golden images of the project's own assets compared
// with a tolerance. Assets come from gltf-bake-gen (GB_TESTDATA); tests skip without them.
// GB_UPDATE_GOLDEN=1 rewrites tests/golden/render/*.png instead of comparing.
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <stb_image.h>
#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "render/context.h"
#include "render/job.h"
#include "files.h"
#include "render_util.h"

namespace {

namespace fs = std::filesystem;

using rendertest::Asset;
using rendertest::load_asset;

// One row of `frames` tiles over the first clip, no labels or grid: pixels are the model's only.
render::Image render_row(const Asset& a, int frames, int tile, bool decorations = false,
                         size_t posed_bytes = size_t(256) << 20) {
  const anim::Clip& clip = a.anims.clips.at(0);
  std::vector<double> times = render::even_times(clip.start, clip.end, frames);
  std::vector<int> idx(times.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = int(i);
  render::SheetJob job;
  job.subjects.push_back({&a.doc, &a.rig, &a.meshes, &clip, a.doc.path});
  job.times = times;
  job.frames = idx;
  job.columns = decorations ? 2 : frames;
  job.tile_width = job.tile_height = tile;
  job.labels = job.grid = decorations;
  if (decorations) job.title = {fs::path(a.doc.path).filename().string()};
  job.posed_bytes = posed_bytes;
  render::Image im;
  const std::string e = job.run(&im);
  EXPECT_EQ(e, "");
  return im;
}

struct Stats {
  size_t count = 0;
  double cx = 0, cy = 0;
  int top = 1 << 30;  // smallest y with a matching pixel
};

template <class Pred>
Stats tile_stats(const render::Image& im, int tile, int index, Pred match) {
  Stats s;
  for (int y = 0; y < tile; ++y)
    for (int x = 0; x < tile; ++x) {
      const uint8_t* p = &im.rgba[(size_t(y) * im.width + index * tile + x) * 4];
      if (!match(p[0], p[1], p[2])) continue;
      ++s.count;
      s.cx += x;
      s.cy += y;
      s.top = std::min(s.top, y);
    }
  if (s.count) s.cx /= s.count, s.cy /= s.count;
  return s;
}

TEST(Render, RedBoxCentroidMovesRight) {
  Asset a;
  if (!load_asset("red_box_moves_right.glb", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 96, frames = 5;
  render::Image im = render_row(a, frames, tile);
  auto red = [](int r, int g, int b) { return r > g + 50 && r > b + 50; };
  double last = -1;
  for (int i = 0; i < frames; ++i) {
    Stats s = tile_stats(im, tile, i, red);
    ASSERT_GT(s.count, 100u) << "tile " << i;
    EXPECT_GT(s.cx, last + 3) << "tile " << i;
    last = s.cx;
  }
  // From x = -1 to +1 with the whole path framed: the box crosses a good part of the tile.
  EXPECT_GT(last - tile_stats(im, tile, 0, red).cx, tile * 0.3);
}

TEST(Render, MorphTargetGrowsTheSilhouette) {
  Asset a;
  if (!load_asset("morph_grows.glb", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 96, frames = 4;
  render::Image im = render_row(a, frames, tile);
  auto green = [](int r, int g, int b) { return g > r + 40 && g > b + 40; };
  size_t last = 0;
  for (int i = 0; i < frames; ++i) {
    const size_t n = tile_stats(im, tile, i, green).count;
    EXPECT_GT(n, last) << "tile " << i;
    last = n;
  }
  // The edge doubles (1 -> 2): the projected area grows about four times.
  EXPECT_GT(double(last), 2.5 * double(tile_stats(im, tile, 0, green).count));
}

TEST(Render, SkinnedArmBendsUpward) {
  Asset a;
  if (!load_asset("skinned_arm.glb", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 96, frames = 4;
  render::Image im = render_row(a, frames, tile);
  // The arm is any saturated, non-grey pixel (the background is white).
  auto arm = [](int r, int g, int b) { return std::max({r, g, b}) - std::min({r, g, b}) > 60; };
  const Stats rest = tile_stats(im, tile, 0, arm);
  ASSERT_GT(rest.count, 50u);
  // Rows clearly above the resting arm: empty at rest, filled as the forearm turns to +y.
  const int above = rest.top - 4;
  size_t last = 0;
  for (int i = 0; i < frames; ++i) {
    size_t high = 0;
    for (int y = 0; y < above; ++y)
      for (int x = 0; x < tile; ++x) {
        const uint8_t* p = &im.rgba[(size_t(y) * im.width + i * tile + x) * 4];
        high += arm(p[0], p[1], p[2]);
      }
    if (i == 0) EXPECT_EQ(high, 0u);
    else EXPECT_GE(high, last) << "tile " << i;
    last = high;
  }
  EXPECT_GT(last, 100u);
}

TEST(Render, SameJobSameBytes) {
  Asset a;
  if (!load_asset("skinned_arm.glb", &a)) GTEST_SKIP() << "no generated assets";
  const render::Image x = render_row(a, 3, 64, true), y = render_row(a, 3, 64, true);
  EXPECT_EQ(render::encode_png(x), render::encode_png(y));
}

// Frames posed once and kept, or posed again at each draw when over the memory budget: the same
// vertices either way, so the same bytes.
TEST(Render, KeptAndRedonePosesDrawTheSame) {
  Asset a;
  if (!load_asset("skinned_arm.glb", &a)) GTEST_SKIP() << "no generated assets";
  const render::Image kept = render_row(a, 5, 48, true), redone = render_row(a, 5, 48, true, 0);
  ASSERT_EQ(kept.width, redone.width);
  EXPECT_TRUE(kept.rgba == redone.rgba);
}

TEST(Render, RefusesGalliumDriversThatCrashOSMesa) {
  const char* old = std::getenv("GALLIUM_DRIVER");
  const std::string saved = old ? old : "";
  setenv("GALLIUM_DRIVER", "zink", 1);
  render::Context ctx;
  const std::string e = render::create_context(&ctx);
  if (old) setenv("GALLIUM_DRIVER", saved.c_str(), 1);
  else unsetenv("GALLIUM_DRIVER");
  EXPECT_NE(e.find("GALLIUM_DRIVER=zink"), std::string::npos) << e;
  EXPECT_EQ(ctx.handle, nullptr);
}

TEST(Render, ContextIsCoreProfileOnLlvmpipe) {
  render::Context ctx;
  ASSERT_EQ(render::create_context(&ctx), "");
  EXPECT_TRUE(ctx.core);
  EXPECT_FALSE(ctx.version.empty());
  render::destroy_context(ctx);
}

// Points and lines with glTF's default material (white) must show on the default white background.
TEST(Render, DefaultMaterialPointsAndLinesShowOnWhite) {
  for (int mode : {0, 1}) {  // POINTS, LINES
    std::vector<uint8_t> bin;
    for (float v : {-1.f, -1.f, 0.f, 1.f, -1.f, 0.f, 1.f, 1.f, 0.f, -1.f, 1.f, 0.f}) testfiles::put(bin, v);
    for (float t : {0.f, 1.f}) testfiles::put(bin, t);
    for (float v : {0.f, 0.f, 0.f, 0.5f, 0.f, 0.f}) testfiles::put(bin, v);
    io::Json j;
    j["meshes"] = io::Json::array({{{"primitives", io::Json::array({{{"attributes", {{"POSITION", 0}}}, {"mode", mode}}})}}});
    j["nodes"] = io::Json::array({{{"mesh", 0}}});
    j["bufferViews"] = io::Json::array({{{"buffer", 0}, {"byteLength", 48}}, {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 8}},
                                        {{"buffer", 0}, {"byteOffset", 56}, {"byteLength", 24}}});
    j["accessors"] = io::Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"},
                                       {"min", {-1, -1, 0}}, {"max", {1, 1, 0}}},
                                      {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}},
                                      {{"bufferView", 2}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}}});
    j["animations"] = io::Json::array({{{"samplers", io::Json::array({{{"input", 1}, {"output", 2}}})},
                                        {"channels", io::Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}})}}});
    const std::string path = testfiles::write_gltf("prims" + std::to_string(mode), j, bin);
    Asset a;
    io::LoadOptions o;
    o.meshes = true;
    a.doc = io::load(path, o);
    a.anims = anim::read_animations(a.doc);
    a.rig = anim::read_rig(a.doc);
    a.meshes = render::read_meshes(*a.doc.model, path);
    const render::Image im = render_row(a, 1, 96);
    const Stats dark = tile_stats(im, 96, 0, [](int r, int g, int b) { return r < 200 && g < 200 && b < 200; });
    EXPECT_GT(dark.count, mode == 0 ? 12u : 60u) << "mode " << mode;
  }
}

render::Image load_png(const fs::path& p) {
  render::Image im;
  int n = 0;
  uint8_t* px = stbi_load(p.string().c_str(), &im.width, &im.height, &n, 4);
  if (!px) return im;
  im.rgba.assign(px, px + size_t(im.width) * im.height * 4);
  stbi_image_free(px);
  return im;
}

class Golden : public ::testing::TestWithParam<const char*> {};

TEST_P(Golden, MatchesWithinTolerance) {
  Asset a;
  if (!load_asset(GetParam(), &a)) GTEST_SKIP() << "no generated assets";
  const render::Image im = render_row(a, 4, 96, true);
  const fs::path golden = fs::path(GB_SOURCE_DIR) / "tests/golden/render" / (fs::path(GetParam()).stem().string() + ".png");
  if (std::getenv("GB_UPDATE_GOLDEN")) {
    fs::create_directories(golden.parent_path());
    const std::vector<uint8_t> png = render::encode_png(im);
    std::ofstream(golden, std::ios::binary).write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    GTEST_SKIP() << "wrote " << golden;
  }
  const render::Image want = load_png(golden);
  ASSERT_GT(want.width, 0) << "missing golden " << golden << " (GB_UPDATE_GOLDEN=1 writes it)";
  ASSERT_EQ(want.width, im.width);
  ASSERT_EQ(want.height, im.height);
  // Edges may move by a pixel between rasterizer versions; shapes, colours and labels may not.
  const rendertest::ImageDiff d = rendertest::compare_images(im, want, 24);
  const size_t allowed = size_t(im.width) * im.height / 200;  // 0.5 %
  EXPECT_LE(d.differing_pixels, allowed) << "largest difference " << d.max_difference;
  RecordProperty("max_difference", d.max_difference);
  RecordProperty("differing_pixels", int(d.differing_pixels));
}

INSTANTIATE_TEST_SUITE_P(Assets, Golden,
                         ::testing::Values("red_box_moves_right.glb", "morph_grows.glb", "skinned_arm.glb",
                                           "hierarchy.glb", "draco.gltf"),
                         [](const auto& info) { return fs::path(info.param).stem().string(); });

}  // namespace
