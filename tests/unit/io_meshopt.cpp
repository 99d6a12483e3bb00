// EXT_meshopt_compression input: the size floor against streams the library's encoder writes, the
// filters against the extension spec's own decode formulas (Appendix B, written out here), and
// loading hand-built files (fallback buffers without data, plain views on them, overlaps, the
// memory bound), whose expected floats come from the spec, not from the loader.
#include <gtest/gtest.h>
#include <meshoptimizer.h>

#include <cmath>
#include <cstring>
#include <random>

#include "files.h"
#include "io/document.h"
#include "io/error.h"
#include "io/meshopt.h"

using io::Json;
using namespace testfiles;

namespace {

io::MeshoptView view(const char* mode, size_t count, size_t stride, const char* filter = "NONE") {
  io::MeshoptView v;
  v.mode = mode;
  v.filter = filter;
  v.count = count;
  v.stride = stride;
  return v;
}

std::vector<uint8_t> encode_vertices(const void* data, size_t count, size_t stride) {
  return io::encode_meshopt_attributes(std::span(static_cast<const uint8_t*>(data), count * stride), count, stride);
}

std::string decode(const io::MeshoptView& v, const std::vector<uint8_t>& in, std::vector<uint8_t>* out) {
  out->assign(v.count * v.stride, 0xCD);
  return io::decode_meshopt(v, in, *out);
}

std::string load_error(const std::string& path) {
  try {
    io::load(path);
  } catch (const io::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A stream of zeros costs exactly the fixed parts: every group's 2 header bits say "all deltas 0".
TEST(MeshoptSize, ZeroStreamsAreExactlyTheFloor) {
  for (size_t stride : {4, 8, 12, 16, 20, 64, 128, 256})
    for (size_t count : {1, 15, 16, 17, 63, 64, 65, 255, 256, 257, 1000, 4099}) {
      std::vector<uint8_t> zeros(count * stride, 0);
      EXPECT_EQ(encode_vertices(zeros.data(), count, stride).size(), io::meshopt_min_bytes(view("ATTRIBUTES", count, stride)))
          << "stride " << stride << " count " << count;
    }
  for (size_t count : {1, 2, 100, 1000}) {
    std::vector<uint32_t> same(count, 0);
    std::vector<uint8_t> out(meshopt_encodeIndexSequenceBound(count, 1));
    out.resize(meshopt_encodeIndexSequence(out.data(), out.size(), same.data(), count));
    EXPECT_EQ(out.size(), io::meshopt_min_bytes(view("INDICES", count, 4)));
  }
}

// Any data the encoder writes is at least the floor, in every mode.
TEST(MeshoptSize, EncodedStreamsNeverUndercutTheFloor) {
  std::mt19937 rng(7);
  for (size_t stride : {4, 8, 16, 48}) {
    std::vector<uint8_t> data(777 * stride);
    for (auto& b : data) b = uint8_t(rng() % 3);  // small deltas: near the floor
    EXPECT_GE(encode_vertices(data.data(), 777, stride).size(), io::meshopt_min_bytes(view("ATTRIBUTES", 777, stride)));
  }
  std::vector<uint32_t> tris;  // a strip of a grid: the triangle codec's best case, one byte per triangle
  for (uint32_t i = 0; i < 300; ++i) tris.insert(tris.end(), {i, i + 1, i + 2});
  std::vector<uint8_t> out(meshopt_encodeIndexBufferBound(tris.size(), 302));
  out.resize(meshopt_encodeIndexBuffer(out.data(), out.size(), tris.data(), tris.size()));
  EXPECT_GE(out.size(), io::meshopt_min_bytes(view("TRIANGLES", tris.size(), 4)));
}

TEST(MeshoptDecode, EveryModeRoundTrips) {
  std::mt19937 rng(3);
  std::vector<uint8_t> data(301 * 12);
  for (auto& b : data) b = uint8_t(rng());
  std::vector<uint8_t> out;
  EXPECT_EQ(decode(view("ATTRIBUTES", 301, 12), encode_vertices(data.data(), 301, 12), &out), "");
  EXPECT_EQ(out, data);

  std::vector<uint16_t> tris;
  for (uint16_t i = 0; i < 90; ++i) tris.insert(tris.end(), {i, uint16_t(i + 1), uint16_t(i + 2)});
  std::vector<uint8_t> enc(meshopt_encodeIndexBufferBound(tris.size(), 92));
  enc.resize(meshopt_encodeIndexBuffer(enc.data(), enc.size(), tris.data(), tris.size()));
  EXPECT_EQ(decode(view("TRIANGLES", tris.size(), 2), enc, &out), "");
  // The triangle codec keeps each triangle's winding but may start it at another corner.
  for (size_t t = 0; t < tris.size(); t += 3) {
    uint16_t got[3];
    std::memcpy(got, out.data() + t * 2, 6);
    bool same = false;
    for (int r = 0; r < 3; ++r) same = same || (got[r] == tris[t] && got[(r + 1) % 3] == tris[t + 1] && got[(r + 2) % 3] == tris[t + 2]);
    EXPECT_TRUE(same) << "triangle " << t / 3;
  }

  std::vector<uint32_t> seq = {5, 9, 9, 2, 70000, 3, 1};
  enc.assign(meshopt_encodeIndexSequenceBound(seq.size(), 70001), 0);
  enc.resize(meshopt_encodeIndexSequence(enc.data(), enc.size(), seq.data(), seq.size()));
  EXPECT_EQ(decode(view("INDICES", seq.size(), 4), enc, &out), "");
  EXPECT_EQ(0, std::memcmp(out.data(), seq.data(), out.size()));
}

// Every cut of a stream, and a count that changes its header bytes, is a message, never a crash or
// a silent success. (The bitstream cannot tell 100 from 128 elements: 7 and 8 groups of 16 both
// take 2 header bytes a lane. The loader checks count against the bufferView's byteLength.)
TEST(MeshoptDecode, TruncatedStreamsAndWrongCountsAreErrors) {
  std::vector<float> times;
  for (int i = 0; i < 100; ++i) times.push_back(float(i) / 30.0f);
  const std::vector<uint8_t> enc = encode_vertices(times.data(), times.size(), 4);
  std::vector<uint8_t> out;
  for (size_t cut = 0; cut < enc.size(); ++cut) {
    const std::vector<uint8_t> part(enc.begin(), enc.begin() + long(cut));
    EXPECT_NE(decode(view("ATTRIBUTES", 100, 4), part, &out), "") << "cut at " << cut;
  }
  EXPECT_NE(decode(view("ATTRIBUTES", 129, 4), enc, &out), "");  // 9 groups: 3 header bytes a lane, not 2
  EXPECT_NE(decode(view("ATTRIBUTES", 64, 4), enc, &out), "");
  EXPECT_NE(decode(view("ATTRIBUTES", 50, 8), enc, &out), "");
  std::vector<uint8_t> bad = enc;
  bad[0] = 0xA1;  // a codec version 0.18 does not read
  EXPECT_NE(decode(view("ATTRIBUTES", 100, 4), bad, &out).find("header byte 161"), std::string::npos);
}

// Appendix B, filter 2, as the spec writes it.
void spec_quaternion(const int16_t in[4], int16_t out[4]) {
  const float range = 1.0f / std::sqrt(2.0f);
  const float one = float(in[3] | 3);
  const float x = in[0] / one * range, y = in[1] / one * range, z = in[2] / one * range;
  const float w = std::sqrt(std::max(0.0f, 1.0f - x * x - y * y - z * z));
  const int maxcomp = in[3] & 3;
  out[(maxcomp + 1) % 4] = int16_t(std::round(x * 32767.0f));
  out[(maxcomp + 2) % 4] = int16_t(std::round(y * 32767.0f));
  out[(maxcomp + 3) % 4] = int16_t(std::round(z * 32767.0f));
  out[(maxcomp + 0) % 4] = int16_t(std::round(w * 32767.0f));
}

// Filter 1 (octahedral), for 8- or 16-bit components.
template <class T>
void spec_octahedral(const T in[4], T out[4], float max) {
  const float one = in[2];
  float x = in[0] / one, y = in[1] / one;
  const float z = 1.0f - std::abs(x) - std::abs(y);
  const float t = std::min(z, 0.0f);
  x -= std::copysign(t, x);
  y -= std::copysign(t, y);
  const float len = std::sqrt(x * x + y * y + z * z);
  out[0] = T(std::round(x / len * max));
  out[1] = T(std::round(y / len * max));
  out[2] = T(std::round(z / len * max));
  out[3] = in[3];
}

std::vector<float> unit_vectors(size_t n, int dims, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> g;
  std::vector<float> v(n * 4);
  for (size_t i = 0; i < n; ++i) {
    float len = 0;
    for (int c = 0; c < dims; ++c) len += (v[i * 4 + c] = g(rng)) * v[i * 4 + c];
    for (int c = 0; c < dims; ++c) v[i * 4 + c] /= std::sqrt(len);
    if (dims == 3) v[i * 4 + 3] = 1.0f;
  }
  return v;
}

// The spec allows decoders one unit in the last place of the decoded integers.
TEST(MeshoptFilters, QuaternionAndOctahedralMatchTheSpec) {
  for (int bits : {16, 12, 6}) {
    const auto q = unit_vectors(500, 4, uint32_t(bits));
    std::vector<int16_t> enc(q.size());
    meshopt_encodeFilterQuat(enc.data(), 500, 8, bits, q.data());
    std::vector<uint8_t> out;
    ASSERT_EQ(decode(view("ATTRIBUTES", 500, 8, "QUATERNION"), encode_vertices(enc.data(), 500, 8), &out), "");
    for (size_t i = 0; i < 500; ++i) {
      int16_t want[4], got[4];
      spec_quaternion(&enc[i * 4], want);
      std::memcpy(got, out.data() + i * 8, 8);
      for (int c = 0; c < 4; ++c) EXPECT_LE(std::abs(got[c] - want[c]), 1) << "bits " << bits << " element " << i;
    }
  }
  const auto n = unit_vectors(300, 3, 11);
  std::vector<int8_t> narrow(n.size());
  meshopt_encodeFilterOct(narrow.data(), 300, 4, 8, n.data());
  std::vector<int16_t> wide(n.size());
  meshopt_encodeFilterOct(wide.data(), 300, 8, 12, n.data());
  std::vector<uint8_t> out8, out16;
  ASSERT_EQ(decode(view("ATTRIBUTES", 300, 4, "OCTAHEDRAL"), encode_vertices(narrow.data(), 300, 4), &out8), "");
  ASSERT_EQ(decode(view("ATTRIBUTES", 300, 8, "OCTAHEDRAL"), encode_vertices(wide.data(), 300, 8), &out16), "");
  for (size_t i = 0; i < 300; ++i) {
    int8_t want8[4], got8[4];
    int16_t want16[4], got16[4];
    spec_octahedral(&narrow[i * 4], want8, 127.0f);
    spec_octahedral(&wide[i * 4], want16, 32767.0f);
    std::memcpy(got8, out8.data() + i * 4, 4);
    std::memcpy(got16, out16.data() + i * 8, 8);
    for (int c = 0; c < 4; ++c) {
      EXPECT_LE(std::abs(got8[c] - want8[c]), 1) << "element " << i;
      EXPECT_LE(std::abs(got16[c] - want16[c]), 1) << "element " << i;
    }
  }
}

// The round trip the bake measures with (--max-error picks K): what it returns is what the spec's
// decoder makes of its shorts, and within the K-bit filter's bound of the input: the three smaller
// components stored times sqrt 2 as K-bit integers, off by half a step each (|dxyz| <= sqrt 3 of
// that), the largest moving by at most sqrt 3 times |dxyz|, all rounded to 1/32767 after.
TEST(MeshoptFilters, QuaternionRoundTripStaysWithinItsBits) {
  for (int bits : {8, 10, 12, 14, 16}) {
    const auto q = unit_vectors(400, 4, uint32_t(100 + bits));
    std::vector<float> got(q);
    std::vector<int16_t> shorts;
    io::quaternion_filter_round_trip(got, bits, &shorts);
    ASSERT_EQ(shorts.size(), q.size());
    const double dxyz = std::sqrt(3.0) * 0.5 / double((1 << (bits - 1)) - 1) / std::sqrt(2.0);
    const double bound = ((1 + std::sqrt(3.0)) * dxyz + 1 / 32767.0) * 1.001;  // on the unit sphere
    for (size_t i = 0; i < 400; ++i) {
      int16_t want[4];
      spec_quaternion(&shorts[i * 4], want);
      double same = 0, opposite = 0;
      for (int c = 0; c < 4; ++c) {
        EXPECT_NEAR(got[i * 4 + c], std::max(want[c] / 32767.0, -1.0), 1.5 / 32767) << "bits " << bits << " key " << i;
        same += (double(got[i * 4 + c]) - q[i * 4 + c]) * (double(got[i * 4 + c]) - q[i * 4 + c]);
        opposite += (double(got[i * 4 + c]) + q[i * 4 + c]) * (double(got[i * 4 + c]) + q[i * 4 + c]);
      }
      EXPECT_LE(std::sqrt(std::min(same, opposite)), bound) << "bits " << bits << " key " << i;  // q and -q: one rotation
    }
  }
}

// Filter 3: 2^e * m, exact in float for every e the spec allows.
TEST(MeshoptFilters, ExponentialIsTwoToTheEtimesM) {
  std::vector<int32_t> in;
  for (int e : {-100, -30, -1, 0, 1, 20, 100})
    for (int m : {-8388608, -5, 0, 1, 777, 8388607}) in.push_back(int32_t(uint32_t(e) << 24 | (uint32_t(m) & 0xFFFFFF)));
  std::vector<uint8_t> out;
  ASSERT_EQ(decode(view("ATTRIBUTES", in.size() / 2, 8, "EXPONENTIAL"), encode_vertices(in.data(), in.size() / 2, 8), &out), "");
  for (size_t i = 0; i < in.size(); ++i) {
    float got;
    std::memcpy(&got, out.data() + 4 * i, 4);
    EXPECT_EQ(got, std::ldexp(float((in[i] << 8) >> 8), in[i] >> 24)) << i;
  }
  // Whatever the library's own encoder writes passes the input check (zeros, denormals, extremes):
  // 0.18 writes exponents down to -123 for zeros, past the [-100, 100] the spec asks encoders for.
  std::vector<float> values = {0.0f, -0.0f, 1e-45f, 1e-38f, 3.0e38f, -1.0f, 0.1f, 12345.678f};
  for (int bits : {1, 8, 15, 23, 24}) {
    if (bits == 1) values[4] = 1e30f;  // see below
    std::vector<uint32_t> enc(values.size());
    meshopt_encodeFilterExp(enc.data(), values.size(), 4, bits, values.data());
    EXPECT_EQ(decode(view("ATTRIBUTES", values.size(), 4, "EXPONENTIAL"), encode_vertices(enc.data(), values.size(), 4), &out), "")
        << "bits " << bits;
  }
  // At 1 bit the encoder overflows on 3e38 (e = -128, m = 1): the decoder would give -inf.
  const float huge = 3.0e38f;
  uint32_t wrapped;
  meshopt_encodeFilterExp(&wrapped, 1, 4, 1, &huge);
  EXPECT_NE(decode(view("ATTRIBUTES", 1, 4, "EXPONENTIAL"), encode_vertices(&wrapped, 1, 4), &out).find("exponent"), std::string::npos);
}

// Input a filter is not specified for (a zero "one", an exponent past 100) is refused by name.
TEST(MeshoptFilters, InputOutsideTheSpecIsRefused) {
  std::vector<uint8_t> out;
  const int16_t quat[8] = {0, 0, 0, 32767, 100, 0, 0, 0};  // element 1's 4th component encodes no 1.0
  std::string why = decode(view("ATTRIBUTES", 2, 8, "QUATERNION"), encode_vertices(quat, 2, 8), &out);
  EXPECT_NE(why.find("element 1 is not QUATERNION filter input"), std::string::npos) << why;
  const int16_t big[4] = {32000, 0, 0, 4095};  // K = 13, a component past its 1.0
  EXPECT_NE(decode(view("ATTRIBUTES", 1, 8, "QUATERNION"), encode_vertices(big, 1, 8), &out), "");
  const int8_t oct[4] = {3, 4, 0, 0};  // "one" is 0: the formula would divide by it
  EXPECT_NE(decode(view("ATTRIBUTES", 1, 4, "OCTAHEDRAL"), encode_vertices(oct, 1, 4), &out), "");
  const int32_t exp[1] = {int32_t(uint32_t(-128) << 24 | 5)};  // 2^-128 is no float exponent
  EXPECT_NE(decode(view("ATTRIBUTES", 1, 4, "EXPONENTIAL"), encode_vertices(exp, 1, 4), &out).find("exponent"), std::string::npos);
}

TEST(MeshoptView, ParseChecksTheSpecsRules) {
  io::MeshoptView v;
  auto ext = [](Json extra) {  // parsed from text, as the loader's JSON is (numbers >= 0 unsigned)
    Json e = Json::parse(R"({"buffer": 0, "byteLength": 40, "byteStride": 8, "count": 3, "mode": "ATTRIBUTES"})");
    for (auto& [k, val] : extra.items()) e[k] = val;
    return e;
  };
  EXPECT_EQ(io::parse_meshopt_view(ext({}), &v), "");
  EXPECT_EQ(io::parse_meshopt_view(ext({{"filter", "QUATERNION"}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"byteStride", 6u}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"byteStride", 260u}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"mode", "TRIANGLES"}}), &v), "");  // 3 elements of 8 bytes
  EXPECT_NE(io::parse_meshopt_view(ext({{"mode", "TRIANGLES"}, {"byteStride", 2u}, {"count", 4u}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"mode", "INDICES"}, {"byteStride", 4u}, {"filter", "EXPONENTIAL"}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"filter", "QUATERNION"}, {"byteStride", 16u}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"filter", "OCTAHEDRAL"}, {"byteStride", 12u}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"filter", "BOGUS"}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"filter", 2}}), &v), "");
  EXPECT_NE(io::parse_meshopt_view(ext({{"count", -1}}), &v), "");
  Json no_mode = ext({});
  no_mode.erase("mode");
  EXPECT_NE(io::parse_meshopt_view(no_mode, &v), "");
}

namespace {

// An animation-shaped file: times (plain floats, compressed) and rotations through the
// quaternion filter, decoded into a fallback buffer that has no URI.
struct Compressed {
  Json json;
  std::vector<uint8_t> bin;
  std::vector<float> times;
  std::vector<int16_t> filtered;  // the filter's input
};

Compressed animation_file(size_t keys) {
  Compressed c;
  for (size_t i = 0; i < keys; ++i) c.times.push_back(float(i) / 24.0f);
  const auto q = unit_vectors(keys, 4, 5);
  c.filtered.resize(keys * 4);
  meshopt_encodeFilterQuat(c.filtered.data(), keys, 8, 16, q.data());
  const auto t = encode_vertices(c.times.data(), keys, 4), r = encode_vertices(c.filtered.data(), keys, 8);
  c.bin = t;
  while (c.bin.size() % 4) c.bin.push_back(0);
  const size_t r_at = c.bin.size();
  c.bin.insert(c.bin.end(), r.begin(), r.end());
  auto ext = [](size_t at, size_t len, size_t stride, size_t count, const char* filter) {
    Json e = {{"buffer", 0}, {"byteOffset", at}, {"byteLength", len}, {"byteStride", stride}, {"count", count}, {"mode", "ATTRIBUTES"}};
    if (filter) e["filter"] = filter;
    return Json{{"EXT_meshopt_compression", e}};
  };
  c.json["extensionsUsed"] = Json::array({"EXT_meshopt_compression"});
  c.json["extensionsRequired"] = Json::array({"EXT_meshopt_compression"});
  c.json["bufferViews"] = Json::array({
      {{"buffer", 1}, {"byteLength", keys * 4}, {"extensions", ext(0, t.size(), 4, keys, nullptr)}},
      {{"buffer", 1}, {"byteOffset", keys * 4}, {"byteLength", keys * 8}, {"extensions", ext(r_at, r.size(), 8, keys, "QUATERNION")}},
  });
  c.json["accessors"] = Json::array({
      {{"bufferView", 0}, {"componentType", 5126}, {"count", keys}, {"type", "SCALAR"}},
      {{"bufferView", 1}, {"componentType", 5122}, {"normalized", true}, {"count", keys}, {"type", "VEC4"}},
  });
  return c;
}

// write_gltf with the fallback buffer appended as buffers[1].
std::string write_with_fallback(const std::string& name, const Compressed& c, Json fallback) {
  Json j = c.json;
  write_bytes(temp_dir() / (name + ".bin"), c.bin);
  j["asset"] = {{"version", "2.0"}};
  j["buffers"] = Json::array({{{"uri", name + ".bin"}, {"byteLength", c.bin.size()}}, fallback});
  return write_text(name + ".gltf", j.dump());
}

}  // namespace

TEST(MeshoptLoad, FallbackWithoutDataDecodesToTheSpecsValues) {
  const size_t keys = 90;
  Compressed c = animation_file(keys);
  for (Json fallback : {Json{{"byteLength", keys * 12}},
                        Json{{"byteLength", keys * 12}, {"uri", "absent.bin"}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}}}) {
    io::Document d = io::load(write_with_fallback("fallback", c, fallback));
    EXPECT_GE(d.spent, keys * 12);  // the decoded bytes count against the memory bound
    EXPECT_EQ(io::read_accessor_floats(d, 0), c.times);
    const std::vector<float> r = io::read_accessor_floats(d, 1);
    for (size_t i = 0; i < keys; ++i) {
      int16_t want[4];
      spec_quaternion(&c.filtered[i * 4], want);
      for (int k = 0; k < 4; ++k) EXPECT_NEAR(r[i * 4 + k], want[k] / 32767.0f, 1.0f / 32767.0f + 1e-7f) << i;
    }
  }
}

TEST(MeshoptLoad, BadViewsNameTheirPlace) {
  const size_t keys = 40;
  const Json fallback = {{"byteLength", keys * 12}};
  Compressed c = animation_file(keys);
  c.json["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 4}});  // plain, on the fallback
  std::string why = load_error(write_with_fallback("plain", c, fallback));
  EXPECT_NE(why.find("bufferViews[2]: names buffer 1, a fallback buffer without data"), std::string::npos) << why;

  c = animation_file(keys);
  c.json["bufferViews"][1]["byteOffset"] = keys * 4 - 8;  // decodes over view 0's last two times
  why = load_error(write_with_fallback("overlap", c, fallback));
  EXPECT_NE(why.find("bufferViews[1].extensions.EXT_meshopt_compression: decodes into bytes that bufferViews[0]"),
            std::string::npos) << why;

  c = animation_file(keys);
  c.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = keys + 1;
  why = load_error(write_with_fallback("count", c, fallback));
  EXPECT_NE(why.find("bufferViews[0].extensions.EXT_meshopt_compression.count"), std::string::npos) << why;

  c = animation_file(keys);
  c.json["bufferViews"][0]["byteStride"] = 8;
  why = load_error(write_with_fallback("stride", c, fallback));
  EXPECT_NE(why.find("bufferViews[0].extensions.EXT_meshopt_compression.byteStride"), std::string::npos) << why;

  c = animation_file(keys);
  c.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] = 20;
  why = load_error(write_with_fallback("short", c, fallback));
  EXPECT_NE(why.find("bufferViews[0].extensions.EXT_meshopt_compression.byteLength: 20 compressed bytes cannot hold 40"),
            std::string::npos) << why;

  c = animation_file(keys);
  c.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["buffer"] = 1;
  why = load_error(write_with_fallback("source", c, fallback));
  EXPECT_NE(why.find("a fallback buffer, for the compressed data"), std::string::npos) << why;
}

// A small file claiming a huge decoded size: refused by the memory bound before it is allocated.
TEST(MeshoptLoad, ClaimsPastTheMemoryBoundAreRefused) {
  // All-zero ATTRIBUTES data, built from the spec's layout: header 0xa0, 2 header bits per group
  // of 16 (all 0: "deltas are 0"), a 32-byte zero baseline. 64 decoded bytes per stored byte.
  const size_t count = size_t(20) << 20;  // 80 MiB decoded, past 48 MiB + 7 x ~1.3 MiB
  const io::MeshoptView v = view("ATTRIBUTES", count, 4);
  std::vector<uint8_t> bin(io::meshopt_min_bytes(v), 0);
  bin[0] = 0xA0;
  Json j;
  j["extensionsUsed"] = Json::array({"EXT_meshopt_compression"});
  j["bufferViews"] = Json::array({{{"buffer", 1},
                                   {"byteLength", count * 4},
                                   {"extensions", {{"EXT_meshopt_compression",
                                                    {{"buffer", 0}, {"byteLength", bin.size()}, {"byteStride", 4}, {"count", count}, {"mode", "ATTRIBUTES"}}}}}}});
  Compressed c;
  c.json = j;
  c.bin = bin;
  const std::string why = load_error(write_with_fallback("huge", c, {{"byteLength", count * 4}}));
  EXPECT_NE(why.find("bufferViews[0].extensions.EXT_meshopt_compression: decoding it would bring"), std::string::npos) << why;

  // The same stream at a size the bound allows decodes to zeros.
  const size_t small = 4096;
  std::vector<uint8_t> b2(io::meshopt_min_bytes(view("ATTRIBUTES", small, 4)), 0);
  b2[0] = 0xA0;
  c.json["bufferViews"][0]["byteLength"] = small * 4;
  c.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["count"] = small;
  c.json["bufferViews"][0]["extensions"]["EXT_meshopt_compression"]["byteLength"] = b2.size();
  c.json["accessors"] = Json::array({{{"bufferView", 0}, {"componentType", 5126}, {"count", small}, {"type", "SCALAR"}}});
  c.bin = b2;
  io::Document d = io::load(write_with_fallback("zeros", c, {{"byteLength", small * 4}}));
  EXPECT_EQ(io::read_accessor_floats(d, 0), std::vector<float>(small, 0.0f));
}
