// Sheet pieces without GL: colours, blending, text, PNG, tile times, camera framing.
#include <array>
#include <cmath>

#include <glm/glm.hpp>
#include <gtest/gtest.h>
#include <stb_image.h>

#include "render/job.h"
#include "render/sheet.h"
#include "render_util.h"

namespace {

TEST(Sheet, ParsesColours) {
  render::Rgba c;
  ASSERT_TRUE(render::parse_color("#ff8000", &c));
  EXPECT_EQ(c.r, 255); EXPECT_EQ(c.g, 128); EXPECT_EQ(c.b, 0); EXPECT_EQ(c.a, 255);
  ASSERT_TRUE(render::parse_color("10203040", &c));
  EXPECT_EQ(c.r, 0x10); EXPECT_EQ(c.a, 0x40);
  ASSERT_TRUE(render::parse_color("#abc", &c));
  EXPECT_EQ(c.r, 0xaa); EXPECT_EQ(c.g, 0xbb); EXPECT_EQ(c.b, 0xcc);
  ASSERT_TRUE(render::parse_color("1,2,3", &c));
  EXPECT_EQ(c.b, 3); EXPECT_EQ(c.a, 255);
  ASSERT_TRUE(render::parse_color("Transparent", &c));
  EXPECT_EQ(c.a, 0);
  for (const char* bad : {"", "#12", "#12345", "zz0000", "1,2", "1,2,3,4,5", "256,0,0", "red-ish", "1,,2"})
    EXPECT_FALSE(render::parse_color(bad, &c)) << bad;
}

TEST(Sheet, FillRectBlendsAndClips) {
  render::Image im = render::make_image(4, 4, {0, 0, 0, 255});
  render::fill_rect(im, 2, 2, 10, 10, {255, 255, 255, 255});
  EXPECT_EQ(im.rgba[(3 * 4 + 3) * 4], 255);
  EXPECT_EQ(im.rgba[(1 * 4 + 1) * 4], 0);
  // Half-transparent white over black: (255 * 128 + 0 * 127 + 127) / 255 = 128.
  render::fill_rect(im, 0, 0, 1, 1, {255, 255, 255, 128});
  EXPECT_EQ(im.rgba[0], 128);
}

// A block of one image into another, clipped on both sides: pixel (x, y) of the source holds
// (x, y, 7, 255), so every copied pixel says where it came from.
TEST(Sheet, BlitCopiesABlockClippedToBothImages) {
  render::Image src = render::make_image(5, 4, {});
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 5; ++x) std::copy_n(std::array<uint8_t, 4>{uint8_t(x), uint8_t(y), 7, 255}.data(), 4, &src.rgba[(y * 5 + x) * 4]);
  render::Image dst = render::make_image(4, 3, {200, 200, 200, 255});
  // The 3x3 block at source (1, 2) put at (2, -1): its first row falls above the destination, its
  // last below the source, its last column right of the destination; source row 3, columns 1..2,
  // lands on row 0, columns 2..3.
  render::blit(dst, 2, -1, src, 1, 2, 3, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 4; ++x) {
      const uint8_t* p = &dst.rgba[(y * 4 + x) * 4];
      if (x >= 2 && y == 0) {
        EXPECT_EQ(p[0], x - 1) << x << "," << y;
        EXPECT_EQ(p[1], 3) << x << "," << y;
        EXPECT_EQ(p[2], 7);
      } else {
        EXPECT_EQ(p[0], 200) << x << "," << y;
      }
    }
  render::blit(dst, 0, 0, src, 6, 0, 2, 2);  // entirely outside the source: nothing
  EXPECT_EQ(dst.rgba[0], 200);
}

TEST(Sheet, TextStaysInsideItsBox) {
  render::Image im = render::make_image(200, 40, {255, 255, 255, 255});
  const std::string text = "#12  0.250 s";
  render::draw_text(im, 10, 10, text, 2, {0, 0, 0, 255});
  const int w = render::text_width(text, 2), h = render::text_height(2);
  size_t inside = 0, outside = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      const bool ink = im.rgba[(size_t(y) * im.width + x) * 4] < 128;
      const bool in_box = x >= 10 && x < 10 + w && y >= 10 && y < 10 + h;
      (in_box ? inside : outside) += ink;
    }
  EXPECT_GT(inside, 50u);
  EXPECT_EQ(outside, 0u);
}

TEST(Sheet, PngRoundTripsAndIsDeterministic) {
  render::Image im = render::make_image(7, 5, {10, 20, 30, 255});
  render::fill_rect(im, 1, 1, 3, 2, {200, 100, 50, 255});
  im.rgba[3] = 77;  // alpha survives
  const std::vector<uint8_t> a = render::encode_png(im), b = render::encode_png(im);
  EXPECT_EQ(a, b);
  int w = 0, h = 0, n = 0;
  uint8_t* px = stbi_load_from_memory(a.data(), int(a.size()), &w, &h, &n, 4);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 7);
  EXPECT_EQ(h, 5);
  EXPECT_TRUE(std::equal(im.rgba.begin(), im.rgba.end(), px));
  stbi_image_free(px);
}

TEST(Times, EvenTimesIncludeBothEnds) {
  const std::vector<double> t = render::even_times(0.5, 2.5, 5);
  EXPECT_EQ(t, (std::vector<double>{0.5, 1.0, 1.5, 2.0, 2.5}));
  EXPECT_EQ(render::even_times(1, 3, 1), (std::vector<double>{1}));
  EXPECT_TRUE(render::even_times(0, 1, 0).empty());
}

TEST(Times, FpsTimesSitOnTheGrid) {
  const std::vector<double> t = render::fps_times(0, 1, 4);
  EXPECT_EQ(t, (std::vector<double>{0, 0.25, 0.5, 0.75, 1.0}));
  // 1/3 s at 10 fps: frames 0, 0.1, 0.2, 0.3 (0.333 is not on the grid).
  EXPECT_EQ(render::fps_times(0, 1.0 / 3.0, 10).size(), 4u);
  // A clip of 2.0 s stored as a float still has its last frame at 60 fps.
  EXPECT_EQ(render::fps_times(0, double(2.0f * (1 + 1e-7f)), 60).size(), 121u);
}

TEST(Camera, OrbitFramesEveryCornerTightly) {
  const glm::vec3 lo(-1, 0, -0.5f), hi(3, 2, 0.5f);
  for (double az : {0.0, 30.0, 90.0, 200.0})
    for (double el : {0.0, 20.0, 60.0, 90.0}) {
      for (float aspect : {1.0f, 2.0f}) {
        const render::Framing f = render::orbit_camera(lo, hi, az, el, aspect);
        float extent = 0;
        for (int i = 0; i < 8; ++i) {
          const glm::vec3 p((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
          const glm::vec4 c = f.projection * f.view * glm::vec4(p, 1);
          ASSERT_GT(c.w, 0) << az << " " << el;
          const glm::vec3 ndc = glm::vec3(c) / c.w;
          EXPECT_LE(std::abs(ndc.x), 1.0f);
          EXPECT_LE(std::abs(ndc.y), 1.0f);
          EXPECT_GT(ndc.z, -1.0f);  // inside near and far
          EXPECT_LT(ndc.z, 1.0f);
          extent = std::max({extent, std::abs(ndc.x), std::abs(ndc.y)});
        }
        // Tight: the farthest corner reaches the 10 % margin.
        EXPECT_GT(extent, 0.85f) << az << " " << el << " " << aspect;
      }
    }
}

TEST(Camera, AzimuthZeroLooksDownMinusZ) {
  const render::Framing f = render::orbit_camera(glm::vec3(-1), glm::vec3(1), 0, 0, 1);
  EXPECT_NEAR(f.eye.x, 0, 1e-5f);
  EXPECT_NEAR(f.eye.y, 0, 1e-5f);
  EXPECT_GT(f.eye.z, 1);
  // +x world appears to the right of the centre.
  const glm::vec4 c = f.projection * f.view * glm::vec4(1, 0, 0, 1);
  EXPECT_GT(c.x / c.w, 0);
}

TEST(Compare, CountsDifferingPixels) {
  render::Image a = render::make_image(4, 4, {0, 0, 0, 255}), b = a;
  b.rgba[0] = 10;
  b.rgba[4 * 5 + 1] = 100;
  const rendertest::ImageDiff d = rendertest::compare_images(a, b, 16);
  EXPECT_EQ(d.max_difference, 100);
  EXPECT_EQ(d.differing_pixels, 1u);
  EXPECT_EQ(rendertest::compare_images(a, render::make_image(3, 4, {}), 0).max_difference, 255);
}


// stb_easy_font only has printable ASCII; a UTF-8 name must not index outside its glyph table.
TEST(Sheet, NonAsciiTextIsDrawnAsQuestionMarks) {
  EXPECT_EQ(render::text_width("W\xc3\xa9lk\x01", 1), render::text_width("W?lk?", 1));
  render::Image a, b;
  a.width = b.width = 64;
  a.height = b.height = 16;
  a.rgba.assign(64 * 16 * 4, 0);
  b.rgba = a.rgba;
  render::draw_text(a, 0, 0, "\xe2\x82\xac" "1", 1, {255, 255, 255, 255});
  render::draw_text(b, 0, 0, "?1", 1, {255, 255, 255, 255});
  EXPECT_EQ(a.rgba, b.rgba);
}

// A scene collapsed to one point far from the origin still gets a finite view.
TEST(Sheet, PointScenesFarFromTheOriginFrame) {
  for (float at : {0.0f, 1.0f, 1000.0f, 1e6f}) {
    const render::Framing f = render::orbit_camera(glm::vec3(at), glm::vec3(at), 30, 20, 1);
    const glm::vec4 clip = f.projection * f.view * glm::vec4(glm::vec3(at), 1);
    for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isfinite(clip[i])) << at;
    EXPECT_NEAR(clip.x / clip.w, 0, 1e-2) << at;  // the point is in the middle of the tile
    EXPECT_NEAR(clip.y / clip.w, 0, 1e-2) << at;
  }
}

TEST(Sheet, TooManyFramesGiveNoTimes) {
  EXPECT_TRUE(render::fps_times(0, 10, 1e12).empty());
  EXPECT_TRUE(render::fps_times(0, 10, 1e3).empty());  // 10001 tiles
  EXPECT_EQ(render::fps_times(0, 1, 4).size(), 5u);
}
}  // namespace
