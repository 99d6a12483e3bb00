// What render draws of KHR_animation_pointer channels, on gltf-bake-gen's pointers/ files:
// tint.gltf (an unlit slab's animated baseColorFactor and alphaCutoff, KHR_node_visibility hiding
// a node with its child), glow.gltf (emissiveFactor and KHR_materials_emissive_strength), shine.gltf
// (metallic and roughness on a slab facing the key light's half vector), uv.gltf
// (KHR_texture_transform offset, scale and rotation of base colour and emissive textures, and
// animated camera lenses).
// Expectations come from the key values, LINEAR interpolation, the extensions' formulas, the
// shading formula written out here and the sRGB transfer function, independently of render's code.
#include <cmath>

#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "render/job.h"
#include "render_util.h"

namespace {

using rendertest::Asset;

constexpr double kPi = 3.14159265358979323846;

bool load_tint(Asset* a) { return rendertest::load_asset("pointers/tint.gltf", a); }

// The camera straight down -Z at the scene (orbit azimuth 0, elevation 0).
render::CameraSpec front_orbit() {
  render::CameraSpec c;
  c.kind = render::CameraSpec::Kind::Orbit;
  c.azimuth = c.elevation = 0;
  return c;
}

// The glTF camera node called `name`.
render::CameraSpec camera_node(const Asset& a, const char* name) {
  render::CameraSpec c;
  c.kind = render::CameraSpec::Kind::Node;
  const io::Json& nodes = a.doc.json.at("nodes");
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].value("name", "") == name) c.node = int(i);
  return c;
}

// One row of tiles of clip `clip` (-1: none, the file as it is) at `times`.
render::Image render_row(const Asset& a, int clip, const std::vector<double>& times, int tile,
                         render::CameraSpec camera = front_orbit()) {
  std::vector<int> idx(times.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = int(i);
  render::SheetJob job;
  job.subjects.push_back({&a.doc, &a.rig, &a.meshes, clip < 0 ? nullptr : &a.anims.clips.at(clip), a.doc.path});
  job.times = times;
  job.frames = idx;
  job.columns = int(times.size());
  job.tile_width = job.tile_height = tile;
  job.labels = job.grid = false;
  job.camera = camera;
  render::Image im;
  EXPECT_EQ(job.run(&im), "");
  return im;
}

const uint8_t* pixel(const render::Image& im, int tile, int i, int x, int y) {
  return &im.rgba[(size_t(y) * im.width + i * tile + x) * 4];
}

const uint8_t* centre(const render::Image& im, int tile, int i) { return pixel(im, tile, i, tile / 2, tile / 2); }

// IEC 61966-2-1, linear 0..1 to an sRGB byte (clamped first, as a framebuffer does).
int srgb_byte(double c) {
  c = std::clamp(c, 0.0, 1.0);
  const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
  return int(std::lround(255 * s));
}

void expect_colour(const uint8_t* p, double r, double g, double b, const std::string& what) {
  EXPECT_NEAR(p[0], srgb_byte(r), 3) << what;
  EXPECT_NEAR(p[1], srgb_byte(g), 3) << what;
  EXPECT_NEAR(p[2], srgb_byte(b), 3) << what;
}

std::string at(double t) { return "t = " + std::to_string(t); }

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

// glow.gltf: a black metal slab (base 0, metallic 1: no reflection at all), so a pixel is its
// emission alone: emissiveFactor x emissiveStrength (KHR_materials_emissive_strength).
TEST(RenderPointer, StaticEmissiveIsDrawn) {
  Asset a;
  if (!rendertest::load_asset("pointers/glow.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  const render::Image im = render_row(a, -1, {0}, tile);
  expect_colour(centre(im, tile, 0), 0.1, 0.2, 0.3, "static emissiveFactor (0.1, 0.2, 0.3)");
}

TEST(RenderPointer, AnimatedEmissiveFactorAndStrength) {
  Asset a;
  if (!rendertest::load_asset("pointers/glow.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  const std::vector<double> times = {0, 0.5, 1, 2};
  // "glow": (0, 0, 0) at 0 s to (1, 0.5, 0.25) at 2 s, LINEAR; strength 1.
  const render::Image glow = render_row(a, 0, times, tile);
  for (size_t i = 0; i < times.size(); ++i) {
    const double u = times[i] / 2;
    expect_colour(centre(glow, tile, int(i)), u, 0.5 * u, 0.25 * u, "glow " + at(times[i]));
  }
  // "strength": 1 at 0 s to 3 at 2 s over the static (0.1, 0.2, 0.3); past 1 the output clamps.
  const render::Image strong = render_row(a, 1, times, tile);
  for (size_t i = 0; i < times.size(); ++i) {
    const double k = 1 + times[i];
    expect_colour(centre(strong, tile, int(i)), 0.1 * k, 0.2 * k, 0.3 * k, "strength " + at(times[i]));
  }
}

// shine.gltf's slab faces the half vector h of the key light l = normalize(-0.45, 0.75, 0.5) (a
// camera on +Z) and the view v = +Z, so n.h = 1 at the centre. The shading written out: ambient
// base (0.22 + 0.18 sky), sky = (1 + n.y) / 2, plus 0.7 (n.l) [(1 - metallic) base +
// F0 (e + 8) / 8 (n.h)^e], F0 = mix(0.04 (1 - roughness), base, metallic), e = 2 / alpha^2 - 2,
// alpha = r^2, r = max(roughness, 0.2).
struct Shine {
  double key = 0, sky = 0;
  double n[3] = {0, 0, 0}, l[3] = {0, 0, 0};
  Shine() {
    double d[3] = {-0.45, 0.75, 0.5};
    const double ll = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (int k = 0; k < 3; ++k) l[k] = d[k] / ll;
    double h[3] = {l[0], l[1], l[2] + 1};
    const double hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    for (int k = 0; k < 3; ++k) n[k] = h[k] / hl;
    key = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
    sky = 0.5 + 0.5 * n[1];
  }
  // n.h = nh: at the centre 1; off it the view v runs along the pixel's ray.
  double channel(double base, double metallic, double roughness, double nh = 1) const {
    const double r = std::max(roughness, 0.2), alpha = r * r, e = 2 / (alpha * alpha) - 2;
    const double f0 = 0.04 * (1 - roughness) * (1 - metallic) + base * metallic;
    return base * (0.22 + 0.18 * sky) + 0.7 * key * ((1 - metallic) * base + f0 * (e + 8) / 8 * std::pow(nh, e));
  }
  // n.h at tile pixel (x, y) of a square tile `size` wide: the orbit camera's vertical field of
  // view is 35 degrees (render/job.cpp), its axes the world's, so towards the viewer is
  // normalize(-ndc.x t, -ndc.y t, 1) with t = tan(17.5 degrees).
  double nh_at(int x, int y, int size) const {
    const double t = std::tan(17.5 * kPi / 180), nx = (x + 0.5) / (size / 2.0) - 1, ny = 1 - (y + 0.5) / (size / 2.0);
    double v[3] = {-nx * t, -ny * t, 1};
    const double vl = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    double h[3] = {l[0] + v[0] / vl, l[1] + v[1] / vl, l[2] + v[2] / vl};
    const double hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    return (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) / hl;
  }
};

TEST(RenderPointer, RoughnessDownRaisesTheHighlight) {
  Asset a;
  if (!rendertest::load_asset("pointers/shine.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  const std::vector<double> times = {0, 0.5, 1, 1.5, 2};
  const render::Image im = render_row(a, 0, times, tile);  // "polish": roughness 1 at 0 s to 0.4 at 2 s
  const Shine shine;
  int last = -1;
  for (size_t i = 0; i < times.size(); ++i) {
    const double rough = 1 - 0.3 * times[i];
    const uint8_t* p = centre(im, tile, int(i));
    expect_colour(p, shine.channel(0.5, 0, rough), shine.channel(0.2, 0, rough), shine.channel(0.1, 0, rough),
                  "polish " + at(times[i]));
    EXPECT_GT(int(p[1]), last) << "the highlight grows as roughness falls, " << at(times[i]);
    last = p[1];
  }
  // Off the centre the highlight falls off with n.h along each pixel's ray (roughness 0.4).
  for (const auto& [x, y] : {std::pair{14, 32}, std::pair{50, 32}, std::pair{32, 14}, std::pair{32, 50}}) {
    const double nh = shine.nh_at(x, y, tile);
    EXPECT_LT(nh, 0.997);
    expect_colour(pixel(im, tile, 4, x, y), shine.channel(0.5, 0, 0.4, nh), shine.channel(0.2, 0, 0.4, nh),
                  shine.channel(0.1, 0, 0.4, nh), "polish t = 2 at " + std::to_string(x) + "," + std::to_string(y));
  }
  // At roughness 1 there is no highlight: the Lambert shading of earlier releases.
  EXPECT_NEAR(centre(im, tile, 0)[0], srgb_byte(0.5 * (0.22 + 0.18 * shine.sky + 0.7 * shine.key)), 3);
}

TEST(RenderPointer, MetallicTintsTheHighlightAndDropsTheDiffuse) {
  Asset a;
  if (!rendertest::load_asset("pointers/shine.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  const std::vector<double> times = {0, 1, 2};
  const render::Image im = render_row(a, 1, times, tile);  // "metal": metallic 0 to 1 at roughness 0.5
  const Shine shine;
  for (size_t i = 0; i < times.size(); ++i) {
    const double m = times[i] / 2;
    expect_colour(centre(im, tile, int(i)), shine.channel(0.5, m, 0.5), shine.channel(0.2, m, 0.5),
                  shine.channel(0.1, m, 0.5), "metal " + at(times[i]));
  }
}

// uv.gltf through an orthographic camera of xmag = ymag = 0.5 whose slab fills the tile: pixel
// (x, y) shows u = (x + 0.5) / W, v = (y + 0.5) / H; KHR_texture_transform gives
// u' = cos(r) sx u + sin(r) sy v + ox, and the 2 x 1 texture (NEAREST, REPEAT) is red where
// frac(u') < 0.5, else blue. Pixels within 1.5 pixels of a boundary are not checked.
struct Transform {
  double ox = 0, sx = 1, sy = 1, r = 0;
};

// Every 3rd pixel of tile i against the texel the transform puts there; returns how many were checked.
int check_texels(const render::Image& im, int tile, int i, const Transform& t, const std::string& what) {
  const double c = std::cos(t.r), s = std::sin(t.r);
  const double step = (std::abs(c * t.sx) + std::abs(s * t.sy)) / tile;  // |du'| per pixel, at most
  int checked = 0;
  for (int y = 1; y < tile; y += 3)
    for (int x = 1; x < tile; x += 3) {
      const double u = (x + 0.5) / tile, v = (y + 0.5) / tile;
      const double w = c * t.sx * u + s * t.sy * v + t.ox;
      const double f = w - std::floor(w);
      const double to_edge = std::min({f, std::abs(f - 0.5), 1 - f});
      if (to_edge < 1.5 * step) continue;
      const bool red = f < 0.5;
      const uint8_t* p = pixel(im, tile, i, x, y);
      ++checked;
      if (red) EXPECT_TRUE(p[0] > 230 && p[2] < 25) << what << " pixel " << x << "," << y << " should be red";
      else EXPECT_TRUE(p[2] > 230 && p[0] < 25) << what << " pixel " << x << "," << y << " should be blue";
    }
  return checked;
}

TEST(RenderPointer, TextureTransformOffsetScaleRotation) {
  Asset a;
  if (!rendertest::load_asset("pointers/uv.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 48;
  const std::vector<double> times = {0, 0.5, 1.1, 1.5, 2};
  const render::CameraSpec front = camera_node(a, "front");
  const render::Image slide = render_row(a, 0, times, tile, front);    // offset (0,0) to (1,0)
  const render::Image stretch = render_row(a, 1, times, tile, front);  // scale (1,1) to (3,1)
  const render::Image turn = render_row(a, 2, times, tile, front);     // rotation 0 to pi/2
  for (size_t i = 0; i < times.size(); ++i) {
    const double u = times[i] / 2;
    Transform o, s, r;
    o.ox = u;
    s.sx = 1 + 2 * u;
    r.r = kPi / 2 * u;
    EXPECT_GT(check_texels(slide, tile, int(i), o, "offset " + at(times[i])), 100);
    EXPECT_GT(check_texels(stretch, tile, int(i), s, "scale " + at(times[i])), 100);
    EXPECT_GT(check_texels(turn, tile, int(i), r, "rotation " + at(times[i])), 100);
  }
  // The boundary the offset moves: at 0.5 s (offset 0.25) red | blue sits at u = 0.25, pixel 12.
  EXPECT_GT(pixel(slide, tile, 1, 10, 24)[0], 230);
  EXPECT_GT(pixel(slide, tile, 1, 13, 24)[2], 230);
}

TEST(RenderPointer, EmissiveTextureOnItsOwnSetWithAnAnimatedOffset) {
  Asset a;
  if (!rendertest::load_asset("pointers/uv.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 48;
  const std::vector<double> times = {0, 0.5, 1.5};
  // Slab B: black metal, emissive 1 x the texture through TEXCOORD_1 (TEXCOORD_0 is all zero,
  // which would show the red texel everywhere), offset (0,0) to (1,0).
  const render::Image im = render_row(a, 3, times, tile, camera_node(a, "front_b"));
  for (size_t i = 0; i < times.size(); ++i) {
    Transform o;
    o.ox = times[i] / 2;
    EXPECT_GT(check_texels(im, tile, int(i), o, "emissive offset " + at(times[i])), 100);
  }
}

// Pixels of row y in tile i that are not the white background.
int covered(const render::Image& im, int tile, int i, int y) {
  int n = 0;
  for (int x = 0; x < tile; ++x) {
    const uint8_t* p = pixel(im, tile, i, x, y);
    n += std::min({p[0], p[1], p[2]}) < 128;
  }
  return n;
}

TEST(RenderPointer, AnimatedYfovSetsTheProjectedWidth) {
  Asset a;
  if (!rendertest::load_asset("pointers/uv.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 128;
  const std::vector<double> times = {0, 1, 2};
  // "zoom": yfov 0.3 at 0 s to 0.9 at 2 s; the slab's face (half width 0.5) is 4.98 from the eye,
  // so its width on the centre row is tile * (0.5 / 4.98) / tan(yfov / 2) pixels.
  const render::Image im = render_row(a, 4, times, tile, camera_node(a, "lens"));
  for (size_t i = 0; i < times.size(); ++i) {
    const double yfov = 0.3 + 0.3 * times[i];
    EXPECT_NEAR(covered(im, tile, int(i), tile / 2), tile * (0.5 / 4.98) / std::tan(yfov / 2), 2.0) << at(times[i]);
  }
}

TEST(RenderPointer, AnimatedXmagYmagSetTheOrthographicExtent) {
  Asset a;
  if (!rendertest::load_asset("pointers/uv.gltf", &a)) GTEST_SKIP() << "no generated assets";
  const int tile = 64;
  const std::vector<double> times = {0, 1, 2};
  // "ortho_zoom": xmag and ymag 0.5 to 1, so the slab is tile * 0.5 / xmag pixels wide.
  const render::Image im = render_row(a, 5, times, tile, camera_node(a, "front"));
  for (size_t i = 0; i < times.size(); ++i) {
    const double mag = 0.5 + 0.25 * times[i];
    EXPECT_NEAR(covered(im, tile, int(i), tile / 2), tile * 0.5 / mag, 1.5) << at(times[i]);
    int rows = 0;
    for (int y = 0; y < tile; ++y) rows += std::min({pixel(im, tile, int(i), tile / 2, y)[0], pixel(im, tile, int(i), tile / 2, y)[1],
                                                    pixel(im, tile, int(i), tile / 2, y)[2]}) < 128;
    EXPECT_NEAR(rows, tile * 0.5 / mag, 1.5) << "height, " << at(times[i]);
  }
}

}  // namespace
