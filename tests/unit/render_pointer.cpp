// What render draws of KHR_animation_pointer channels (pointers/tint.gltf from gltf-bake-gen): an
// unlit slab's animated baseColorFactor and alphaCutoff, and KHR_node_visibility hiding a node
// with its child.
// Expectations come from the key values, LINEAR interpolation and the sRGB transfer function,
// written here independently of render's shader.
#include <cmath>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "render/job.h"
#include "render_util.h"

namespace {

using rendertest::Asset;

bool load_tint(Asset* a) { return rendertest::load_asset("pointers/tint.gltf", a); }

// One row of tiles of clip `clip` at `times`, looking straight down -Z at the slab.
render::Image render_row(const Asset& a, int clip, const std::vector<double>& times, int tile) {
  std::vector<int> idx(times.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = int(i);
  render::SheetJob job;
  job.subjects.push_back({&a.doc, &a.rig, &a.meshes, &a.anims.clips.at(clip), a.doc.path});
  job.times = times;
  job.frames = idx;
  job.columns = int(times.size());
  job.tile_width = job.tile_height = tile;
  job.labels = job.grid = false;
  job.camera.kind = render::CameraSpec::Kind::Orbit;
  job.camera.azimuth = job.camera.elevation = 0;
  render::Image im;
  EXPECT_EQ(job.run(&im), "");
  return im;
}

const uint8_t* centre(const render::Image& im, int tile, int i) {
  return &im.rgba[(size_t(tile / 2) * im.width + i * tile + tile / 2) * 4];
}

// IEC 61966-2-1, linear 0..1 to an sRGB byte.
int srgb_byte(double c) {
  const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
  return int(std::lround(255 * s));
}

void expect_colour(const uint8_t* p, double r, double g, double b, const char* what) {
  EXPECT_NEAR(p[0], srgb_byte(r), 3) << what;
  EXPECT_NEAR(p[1], srgb_byte(g), 3) << what;
  EXPECT_NEAR(p[2], srgb_byte(b), 3) << what;
}

TEST(RenderPointer, AnimatedBaseColourFollowsTheCurve) {
  Asset a;
  if (!load_tint(&a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  const std::vector<double> times = {0, 0.5, 1, 2};
  const render::Image im = render_row(a, 0, times, tile);
  for (size_t i = 0; i < times.size(); ++i) {
    // Keys (1,0,0,1) at 0 and (0,0,1,1) at 2, LINEAR: red falls and blue rises with t / 2.
    const double u = times[i] / 2;
    expect_colour(centre(im, tile, int(i)), 1 - u, 0, u, ("t = " + std::to_string(times[i])).c_str());
  }
}

TEST(RenderPointer, HiddenHolderHidesItsChildSlab) {
  Asset a;
  if (!load_tint(&a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  // visible: true at 0, false at 1, true at 2 (STEP); the slab keeps its static (0.2, 0.6, 0.2).
  const render::Image im = render_row(a, 1, {0, 1.5, 2}, tile);
  expect_colour(centre(im, tile, 0), 0.2, 0.6, 0.2, "t = 0, shown");
  const uint8_t* hidden = centre(im, tile, 1);
  EXPECT_EQ(hidden[0], 255);  // the default white background
  EXPECT_EQ(hidden[1], 255);
  EXPECT_EQ(hidden[2], 255);
  expect_colour(centre(im, tile, 2), 0.2, 0.6, 0.2, "t = 2, shown again");
}

TEST(RenderPointer, AnimatedAlphaCutoffDiscardsTheSlab) {
  Asset a;
  if (!load_tint(&a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  // alphaCutoff 0.5 + t / 2 under MASK, the slab's alpha 1: kept at t = 0.5 (0.75), discarded at
  // t = 1.5 (1.25).
  const render::Image im = render_row(a, 2, {0.5, 1.5}, tile);
  expect_colour(centre(im, tile, 0), 0.2, 0.6, 0.2, "t = 0.5, cutoff 0.75");
  const uint8_t* cut = centre(im, tile, 1);
  EXPECT_EQ(cut[0], 255);
  EXPECT_EQ(cut[1], 255);
  EXPECT_EQ(cut[2], 255);
}

}  // namespace
