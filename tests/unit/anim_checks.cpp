// The key checks that run four keys at a time (anim/read.cpp's finite and unit-length screens,
// interp/curve.cpp's time, finiteness and zero-quaternion checks) find a bad key wherever it
// sits: in a full block of four, in the tail, first or last. Expected outcomes come from the
// rules themselves (glTF: finite keys, increasing times; players normalize off-unit rotations).
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "anim/curves.h"
#include "anim/read.h"
#include "files.h"

using io::Json;
using namespace testfiles;

namespace {

// A file with one rotation channel of these keys at times 0, 1, 2, ...
std::string rotation_file(const std::string& name, const std::vector<float>& quats) {
  const size_t n = quats.size() / 4;
  std::vector<uint8_t> bin;
  for (size_t k = 0; k < n; ++k) put(bin, float(k));
  for (float v : quats) put(bin, v);
  Json j;
  j["nodes"] = Json::array({Json::object()});
  j["bufferViews"] = Json::array({{{"buffer", 0}, {"byteLength", 4 * n}}, {{"buffer", 0}, {"byteOffset", 4 * n}, {"byteLength", 16 * n}}});
  j["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", n}, {"type", "SCALAR"}},
                                {{"bufferView", 1}, {"componentType", 5126}, {"count", n}, {"type", "VEC4"}}});
  j["animations"] = Json::array({{{"samplers", Json::array({{{"input", 0}, {"output", 1}}})},
                                  {"channels", Json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}})}}});
  return write_gltf(name, j, bin);
}

std::vector<float> identities(size_t n) {
  std::vector<float> q;
  for (size_t k = 0; k < n; ++k) q.insert(q.end(), {0, 0, 0, 1});
  return q;
}

anim::Track rotation_track(std::vector<float> quats) {
  anim::Track t;
  t.path = anim::Path::Rotation;
  t.width = 4;
  std::vector<float> times;
  for (size_t k = 0; k < quats.size() / 4; ++k) times.push_back(float(k));
  t.times = std::move(times);
  t.values = std::move(quats);
  return t;
}

}  // namespace

// |q| within 1e-6 of 1 is kept bit for bit, past it normalized, at every place of 9 keys (two
// blocks of four and a tail). 1 + 1.5e-6 in w is the case the float screen leaves to the double
// pass (its squared length is 1 + 3e-6 > the screen's 0.9e-6, yet |q| - 1 is 1.5e-6: normalized).
TEST(Checks, OffUnitRotationsAreFoundInEveryLane) {
  for (size_t at = 0; at < 9; ++at)
    for (float w : {1.0f + 4e-7f, 1.0f + 1.5e-6f, 1.5f}) {
      std::vector<float> q = identities(9);
      q[at * 4 + 3] = w;
      const io::Document doc = io::load(rotation_file("unit_" + std::to_string(at), q));
      const anim::Animations a = anim::read_animations(doc);
      ASSERT_EQ(a.clips.at(0).tracks.size(), 1u);
      const anim::Floats& v = a.clips[0].tracks[0].values;
      const bool kept = std::fabs(double(w) - 1) <= 1e-6;
      EXPECT_EQ(v[at * 4 + 3], kept ? w : 1.0f) << "key " << at << " w " << w;
    }
}

// A NaN or infinite value anywhere is an error naming its index.
TEST(Checks, NonFiniteValuesAreFoundInEveryLane) {
  for (size_t i : {size_t(0), size_t(5), size_t(15), size_t(33), size_t(35)}) {
    std::vector<float> q = identities(9);
    q[i] = i % 2 ? INFINITY : NAN;
    const io::Document doc = io::load(rotation_file("finite_" + std::to_string(i), q));
    const anim::Animations a = anim::read_animations(doc);
    ASSERT_EQ(a.problems.size(), 1u) << i;
    EXPECT_NE(a.problems[0].message.find("output value " + std::to_string(i) + " of accessor 1 is not finite"), std::string::npos)
        << a.problems[0].message;
  }
}

// build_curve refuses a zero quaternion, a time that does not increase and a non-finite time,
// wherever they are among 9 keys.
TEST(Checks, CurveKeyChecksFindEveryKey) {
  anim::CurveSettings s;
  for (size_t at = 0; at < 9; ++at) {
    interp::Curve c;
    std::vector<float> q = identities(9);
    q[at * 4 + 3] = -0.0f;
    EXPECT_EQ(anim::build_track_curve(rotation_track(q), s, &c), "rotation key " + std::to_string(at) + " is the zero quaternion");
    if (at == 0) continue;
    anim::Track late = rotation_track(identities(9));
    std::vector<float> times(late.times.begin(), late.times.end());
    times[at] = times[at - 1];
    late.times = times;
    EXPECT_EQ(anim::build_track_curve(late, s, &c), "key times must increase strictly (key " + std::to_string(at) + ")");
    times[at] = NAN;
    late.times = times;
    EXPECT_EQ(anim::build_track_curve(late, s, &c), "key " + std::to_string(at) + " has a non-finite time");
  }
  interp::Curve c;
  EXPECT_EQ(anim::build_track_curve(rotation_track(identities(9)), s, &c), "");
}

// Keys read from a file arrive checked (times finite and increasing, values finite), so the curve
// does not read them all again; a key changed afterwards (edit(), a clip tool) is checked again.
TEST(Checks, CheckedKeysStayCheckedUntilChanged) {
  const io::Document doc = io::load(rotation_file("checked", identities(9)));
  anim::Animations a = anim::read_animations(doc);
  ASSERT_EQ(a.clips.at(0).tracks.size(), 1u);
  anim::Track t = a.clips[0].tracks[0];  // a copy keeps what the original knows
  EXPECT_TRUE(t.times.checked());
  EXPECT_TRUE(t.values.checked());
  EXPECT_FALSE(t.values.owns());  // in place: read where the file holds it
  anim::CurveSettings s;
  interp::Curve c;
  EXPECT_EQ(anim::build_track_curve(t, s, &c), "");
  t.values.edit()[9] = NAN;
  EXPECT_FALSE(t.values.checked());
  EXPECT_EQ(anim::build_track_curve(t, s, &c), "key 2 has a non-finite value or tangent");
  anim::Track late = a.clips[0].tracks[0];
  std::span<float> times = late.times.edit();
  times[4] = times[3];
  EXPECT_FALSE(late.times.checked());
  EXPECT_EQ(anim::build_track_curve(late, s, &c), "key times must increase strictly (key 4)");
  anim::Floats moved = std::move(a.clips[0].tracks[0].values);
  EXPECT_TRUE(moved.checked());
  anim::Floats built = std::vector<float>{0, 0, 0, 1};
  EXPECT_FALSE(built.checked());  // owned floats made by code have been checked by no one
}
