#pragma once
// Test-only helpers of the render tests: the per-pixel comparison behind the golden images.
#include <algorithm>
#include <cstdlib>

#include "render/sheet.h"

namespace rendertest {

// The largest channel difference, and the number of pixels with any channel differing by more
// than `threshold`; images of different sizes differ everywhere by 255.
struct ImageDiff {
  int max_difference = 0;
  size_t differing_pixels = 0;
};

inline ImageDiff compare_images(const render::Image& a, const render::Image& b, int threshold) {
  ImageDiff d;
  if (a.width != b.width || a.height != b.height) {
    d.max_difference = 255;
    d.differing_pixels = size_t(std::max(a.width, b.width)) * std::max(a.height, b.height);
    return d;
  }
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int m = 0;
    for (int k = 0; k < 4; ++k) m = std::max(m, std::abs(int(a.rgba[i + k]) - int(b.rgba[i + k])));
    d.max_difference = std::max(d.max_difference, m);
    d.differing_pixels += m > threshold;
  }
  return d;
}

}  // namespace rendertest
