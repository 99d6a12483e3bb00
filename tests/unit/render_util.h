#pragma once
// Test-only helpers of the render tests: a generated asset loaded for drawing, and the per-pixel
// comparison behind the golden images.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <tiny_gltf.h>

#include "anim/pose.h"
#include "anim/read.h"
#include "io/document.h"
#include "render/mesh.h"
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

// A file of gltf-bake-gen's output (GB_TESTDATA) with everything a SheetJob reads.
struct Asset {
  io::Document doc;
  anim::Animations anims;
  anim::Rig rig;
  render::Meshes meshes;
};

// Loads GB_TESTDATA/name; false when the generated assets are absent (the test skips).
inline bool load_asset(const std::string& name, Asset* a) {
  const std::filesystem::path path = std::filesystem::path(GB_TESTDATA) / name;
  if (!std::filesystem::exists(path)) return false;
  io::LoadOptions o;
  o.meshes = true;
  o.images = true;
  a->doc = io::load(path.string(), o);
  a->anims = anim::read_animations(a->doc);
  a->rig = anim::read_rig(a->doc);
  a->meshes = render::read_meshes(*a->doc.model, path.string());
  return true;
}

}  // namespace rendertest
