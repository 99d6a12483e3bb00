// The loader against the generator's manifest: every channel of every valid generated asset must
// decode to exactly the floats the generator wrote (from its own source values and the spec's
// decode formulas), whatever the accessor form.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "anim/read.h"
#include "io/document.h"

using io::Json;

namespace {

Json read_manifest() {
  std::ifstream in(std::string(GB_TESTDATA) + "/manifest.json");
  if (!in) return Json();
  return Json::parse(in);
}

std::vector<float> floats(const Json& a) {
  std::vector<float> v;
  for (const Json& x : a) v.push_back(x.get<float>());
  return v;
}

// glTF wants unit quaternions; compare rotations as directions (the loader may normalize).
void expect_rotations(std::span<const float> got, const std::vector<float>& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t k = 0; k + 3 < want.size(); k += 4) {
    double n = std::sqrt(double(want[k]) * want[k] + double(want[k + 1]) * want[k + 1] + double(want[k + 2]) * want[k + 2] +
                         double(want[k + 3]) * want[k + 3]);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[k + c], want[k + c] / n, 2e-7) << what << " key " << k / 4;
  }
}

}  // namespace

TEST(Manifest, EveryValidChannelDecodesToTheGeneratorsFloats) {
  Json manifest = read_manifest();
  if (manifest.is_null()) GTEST_SKIP() << "no generated test data (run through ctest)";
  int channels = 0;
  for (const Json& entry : manifest) {
    if (!entry.value("loads", false) || !entry.contains("animations")) continue;
    std::string file = entry["file"].get<std::string>();
    io::Document doc = io::load(std::string(GB_TESTDATA) + "/" + file);
    anim::Animations anims = anim::read_animations(doc);
    for (const Json& ja : entry["animations"]) {
      const anim::Clip& clip = anims.clips.at(ja["index"].get<size_t>());
      for (const Json& jc : ja["channels"]) {
        std::string what = file + " animation " + ja["name"].get<std::string>() + " channel " + std::to_string(jc["channel"].get<int>());
        const anim::Track* t = nullptr;
        for (const anim::Track& tr : clip.tracks)
          if (tr.channel == jc["channel"].get<int>()) t = &tr;
        ASSERT_NE(t, nullptr) << what;
        // A node pointer reads as the node path it drives; its pointer string stays.
        EXPECT_EQ(t->is_pointer() ? std::string("pointer") : anim::path_name(t->path), jc["path"].get<std::string>()) << what;
        if (t->is_pointer()) {
          EXPECT_EQ(t->pointer, jc["pointer"].get<std::string>()) << what;
        }
        EXPECT_EQ(io::interpolation_name(t->interpolation), jc["interpolation"].get<std::string>()) << what;
        EXPECT_EQ(t->width, jc["width"].get<int>()) << what;
        EXPECT_EQ(t->times, floats(jc["times"])) << what;
        bool cubic = t->interpolation == anim::Interpolation::CubicSpline;
        std::vector<float> want = floats(cubic ? jc["values"] : jc["output_floats"]);
        if (entry.contains("normalized_values")) want = floats(entry["normalized_values"]);
        if (t->path == anim::Path::Rotation) expect_rotations(t->values, want, what);
        else EXPECT_EQ(t->values, want) << what;
        if (cubic) {
          EXPECT_EQ(t->in_tangents, floats(jc["in_tangents"])) << what;
          EXPECT_EQ(t->out_tangents, floats(jc["out_tangents"])) << what;
        }
        ++channels;
      }
    }
  }
  EXPECT_GT(channels, 30);
}
