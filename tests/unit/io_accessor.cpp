// Accessor decoding of packed floats: the usual aligned case is one copy of the file's bytes, an
// accessor whose floats sit at an odd address in memory goes through memcpy; both must give the
// floats as written (expected values are the ones this test puts into the buffer).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "io/document.h"
#include "files.h"

using io::Json;
using namespace testfiles;

TEST(Accessor, PackedFloatsAlignedOrNot) {
  const std::vector<float> want = {1.5f, -2.25f, 1e-30f, 3.0e30f, -0.0f, 7.0f};
  std::vector<uint8_t> bin;
  for (float v : want) put(bin, v);  // at byte 0: aligned
  put(bin, uint8_t(0));
  for (float v : want) put(bin, v);  // at byte 25: one byte past a multiple of 4
  while (bin.size() % 4) put(bin, uint8_t(0));
  Json j;
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 24}}, {{"buffer", 0}, {"byteOffset", 25}, {"byteLength", 24}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}},
                                {{"bufferView", 0}, {"byteOffset", 12}, {"componentType", 5126}, {"count", 1}, {"type", "VEC3"}}});
  const io::Document doc = io::load(write_gltf("packed_floats", j, bin));
  for (int a : {0, 1}) {
    const std::vector<float> got = io::read_accessor_floats(doc, a);
    ASSERT_EQ(got.size(), want.size()) << a;
    for (size_t i = 0; i < want.size(); ++i) {
      EXPECT_EQ(got[i], want[i]) << a << " " << i;
      EXPECT_EQ(std::signbit(got[i]), std::signbit(want[i])) << a << " " << i;
    }
  }
  EXPECT_EQ(io::read_accessor_floats(doc, 2), (std::vector<float>{3.0e30f, -0.0f, 7.0f}));
}
