#include "io/meshopt.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>
#include <map>

#include "io/error.h"
#include "io/json_util.h"

namespace io {

std::string parse_meshopt_view(const Json& e, MeshoptView* v) {
  if (!e.is_object()) return "is not an object";
  auto number = [&](const char* key, size_t* out, bool required) {
    const Json* j = member(e, key);
    if (!j) return !required;
    if (!j->is_number_unsigned()) return false;
    *out = j->get<size_t>();
    return true;
  };
  if (!number("buffer", &v->buffer, true) || !number("byteOffset", &v->offset, false) ||
      !number("byteLength", &v->length, true) || !number("byteStride", &v->stride, true) || !number("count", &v->count, true))
    return "needs buffer, byteLength, byteStride and count as non-negative integers";
  const Json* mode = member(e, "mode");
  const Json* filter = member(e, "filter");
  if (!mode || !mode->is_string()) return "needs mode as a string (ATTRIBUTES, TRIANGLES or INDICES)";
  if (filter && !filter->is_string()) return "filter is not a string";
  v->mode = mode->get<std::string>();
  v->filter = filter ? filter->get<std::string>() : "NONE";
  if (v->mode == "ATTRIBUTES") {
    if (v->stride == 0 || v->stride % 4 != 0 || v->stride > 256) return "ATTRIBUTES needs a byteStride that is a multiple of 4, at most 256";
  } else if (v->mode == "TRIANGLES" || v->mode == "INDICES") {
    if (v->stride != 2 && v->stride != 4) return v->mode + " needs a byteStride of 2 or 4";
    if (v->mode == "TRIANGLES" && v->count % 3 != 0) return "TRIANGLES needs a count that is a multiple of 3";
    if (v->filter != "NONE") return "filters apply to ATTRIBUTES only";
  } else {
    return "mode \"" + v->mode + "\" is not ATTRIBUTES, TRIANGLES or INDICES";
  }
  if (v->filter == "OCTAHEDRAL" && v->stride != 4 && v->stride != 8) return "OCTAHEDRAL needs a byteStride of 4 or 8";
  if (v->filter == "QUATERNION" && v->stride != 8) return "QUATERNION needs a byteStride of 8";
  if (v->filter != "NONE" && v->filter != "OCTAHEDRAL" && v->filter != "QUATERNION" && v->filter != "EXPONENTIAL")
    return "filter \"" + v->filter + "\" is unknown";
  return "";
}

uint64_t meshopt_min_bytes(const MeshoptView& v) {
  const uint64_t n = v.count;
  if (v.mode == "TRIANGLES") return 1 + n / 3 + 16;  // header, a code byte per triangle, the 16-byte codeaux table
  if (v.mode == "INDICES") return 1 + n + 4;         // header, a varint per index, 4 reserved bytes
  // ATTRIBUTES: header, and per block, for each byte of the element, 2 header bits per group of 16
  // elements rounded up to whole bytes (a group of zero deltas takes nothing more); then the
  // baseline element padded to 32 bytes. Blocks hold min((8192 / byteStride) & ~15, 256) elements.
  const uint64_t block = std::min<uint64_t>((8192 / v.stride) & ~uint64_t(15), 256);
  auto header_bytes = [](uint64_t elements) { return ((elements + 15) / 16 + 3) / 4; };
  const uint64_t full = n / block, rest = n % block;
  const uint64_t per_lane = full * header_bytes(block) + (rest ? header_bytes(rest) : 0);
  return 1 + v.stride * per_lane + std::max<uint64_t>(v.stride, 32);
}

namespace {

// The K-bit encoding of 1.0 that the octahedral and quaternion filters carry: (1 << (K - 1)) - 1,
// for K from 2 to max_bits.
bool is_one(int v, int max_bits) {
  for (int k = 2; k <= max_bits; ++k)
    if (v == (1 << (k - 1)) - 1) return true;
  return false;
}

template <class T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Appendix B: decoding input outside what each filter specifies is undefined (a division by a
// zero "one", a component past 1.0), so such an element is refused, not decoded into garbage.
// Exponents: the spec asks encoders for [-100, 100], but libmeshoptimizer 0.18's own encoder
// writes down to -123 for zeros and tiny values; refused are those whose 2^e has no float
// exponent, which the decoder would wrap into unrelated values.
std::string check_filter_input(const MeshoptView& v, std::span<const uint8_t> data) {
  for (size_t i = 0; i < v.count; ++i) {
    const uint8_t* p = data.data() + i * v.stride;
    const std::string at = "element " + std::to_string(i) + " is not " + v.filter + " filter input: ";
    if (v.filter == "QUATERNION") {
      const int one = load<int16_t>(p + 6) | 3;
      if (!is_one(one, 16)) return at + "its 4th component does not encode 1.0 (2^(K-1) - 1 with 2 index bits)";
      for (int c = 0; c < 3; ++c)
        if (std::abs(load<int16_t>(p + 2 * c)) > one) return at + "a component lies outside [-1, 1]";
    } else if (v.filter == "OCTAHEDRAL") {
      const bool wide = v.stride == 8;
      auto component = [&](int c) { return wide ? int(load<int16_t>(p + 2 * c)) : int(int8_t(p[c])); };
      const int one = component(2);
      if (!is_one(one, wide ? 16 : 8)) return at + "its 3rd component does not encode 1.0 (2^(K-1) - 1)";
      if (std::abs(component(0)) > one || std::abs(component(1)) > one) return at + "a component lies outside [-1, 1]";
    } else if (v.filter == "EXPONENTIAL") {
      for (size_t c = 0; c < v.stride / 4; ++c) {
        const int e = load<int32_t>(p + 4 * c) >> 24;
        if (e < -127 || e > 127) return at + "an exponent lies outside [-127, 127]";
      }
    }
  }
  return "";
}

}  // namespace

std::string decode_meshopt(const MeshoptView& v, std::span<const uint8_t> in, std::span<uint8_t> out) {
  if (out.size() != v.count * v.stride) return "internal: the decoded size is not count x byteStride";
  int rc = 0;
  if (v.mode == "ATTRIBUTES") rc = meshopt_decodeVertexBuffer(out.data(), v.count, v.stride, in.data(), in.size());
  else if (v.mode == "TRIANGLES") rc = meshopt_decodeIndexBuffer(out.data(), v.count, v.stride, in.data(), in.size());
  else rc = meshopt_decodeIndexSequence(out.data(), v.count, v.stride, in.data(), in.size());
  if (rc == -1)
    return "the compressed data's header byte " + std::to_string(in.empty() ? 0 : in[0]) + " is not one libmeshoptimizer " +
           std::to_string(MESHOPTIMIZER_VERSION / 100) + "." + std::to_string(MESHOPTIMIZER_VERSION % 100) + " reads for " +
           v.mode;
  if (rc == -2) return "the compressed data ends before " + std::to_string(v.count) + " elements are decoded (truncated, or a wrong count or byteStride)";
  if (rc == -3)
    return "the compressed data's length does not match " + std::to_string(v.count) + " elements (truncated, or a wrong count or byteLength)";
  if (rc != 0) return "the compressed data does not decode (meshopt error " + std::to_string(rc) + ")";
  if (std::string why = check_filter_input(v, out); !why.empty()) return why;
  if (v.filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out.data(), v.count, v.stride);
  else if (v.filter == "QUATERNION") meshopt_decodeFilterQuat(out.data(), v.count, v.stride);
  else if (v.filter == "EXPONENTIAL") meshopt_decodeFilterExp(out.data(), v.count, v.stride);
  return "";
}

namespace {

// One compressed bufferView: its extension object and the range of its plain view, where the
// decoded data goes.
struct Compressed {
  size_t view = 0;
  std::string place;  // "bufferViews[i].extensions.NAME"
  MeshoptView mv;
  size_t target = 0, offset = 0, length = 0;
};

// Reads and checks every compressed view: the compressed range inside a buffer with data, the
// plain view's stride and length agreeing with count x byteStride, and enough compressed bytes
// for count. Plain views may not name a buffer without data.
std::vector<Compressed> find_compressed(const Document& doc, std::span<const char> no_data) {
  const std::string file = display_name(doc);
  const Json* views = member(doc.json, "bufferViews");
  std::vector<Compressed> found;
  for (size_t i = 0; views && i < views->size(); ++i) {
    const Json& view = (*views)[i];
    const std::string at = "bufferViews[" + std::to_string(i) + "]";
    Compressed c;
    c.view = i;
    c.target = get_uint(view, "buffer", file, at, true);
    c.offset = get_uint(view, "byteOffset", file, at, false);
    c.length = get_uint(view, "byteLength", file, at, true);
    const Json* exts = member(view, "extensions");
    const char* name = nullptr;
    for (const char* n : kMeshoptExtensions)
      if (!name && exts && member(*exts, n)) name = n;
    if (!name) {
      if (no_data[c.target])
        fail(file, at, "names buffer " + std::to_string(c.target) + ", a fallback buffer without data, but is not compressed");
      continue;
    }
    c.place = at + ".extensions." + name;
    if (std::string why = parse_meshopt_view(*member(*exts, name), &c.mv); !why.empty()) fail(file, c.place, why);
    const MeshoptView& mv = c.mv;
    if (mv.buffer >= doc.buffers.size()) fail(file, c.place + ".buffer", "index " + std::to_string(mv.buffer) + " is out of range");
    if (no_data[mv.buffer])
      fail(file, c.place + ".buffer", "names buffer " + std::to_string(mv.buffer) + ", a fallback buffer, for the compressed data");
    const size_t size = doc.buffers[mv.buffer].size();
    if (mv.offset > size || mv.length > size - mv.offset)
      fail(file, c.place, "compressed bytes " + std::to_string(mv.offset) + ".." + std::to_string(uint64_t(mv.offset) + mv.length) +
                              " run past the end of buffer " + std::to_string(mv.buffer) + " (" + std::to_string(size) + " bytes)");
    if (const Json* stride = member(view, "byteStride"); stride && stride->get<uint64_t>() != mv.stride)
      fail(file, c.place + ".byteStride", std::to_string(mv.stride) + " differs from the bufferView's byteStride " + stride->dump());
    if (c.length % mv.stride != 0 || c.length / mv.stride != mv.count)
      fail(file, c.place + ".count", std::to_string(mv.count) + " elements of " + std::to_string(mv.stride) +
                                          " bytes are not the bufferView's byteLength " + std::to_string(c.length));
    if (const uint64_t least = meshopt_min_bytes(mv); mv.length < least)
      fail(file, c.place + ".byteLength", std::to_string(mv.length) + " compressed bytes cannot hold " + std::to_string(mv.count) +
                                               " elements of " + std::to_string(mv.stride) + " bytes (at least " + std::to_string(least) +
                                               " needed: truncated, or a wrong count)");
    found.push_back(std::move(c));
  }
  return found;
}

// Decoded ranges of one buffer may not overlap one another or the compressed bytes the buffer
// holds: each view decodes into a place of its own, and compressed data stays readable (the
// writer copies it as it was).
void check_overlaps(const Document& doc, std::vector<const Compressed*>& into, const std::vector<Compressed>& all, size_t buffer) {
  std::sort(into.begin(), into.end(), [](const Compressed* a, const Compressed* b) { return a->offset < b->offset; });
  for (size_t k = 1; k < into.size(); ++k)
    if (into[k]->offset < into[k - 1]->offset + into[k - 1]->length)
      fail(display_name(doc), into[k]->place,
           "decodes into bytes that bufferViews[" + std::to_string(into[k - 1]->view) + "] also decodes into");
  for (const Compressed& c : all) {
    if (c.mv.buffer != buffer) continue;
    for (const Compressed* d : into)
      if (d->offset < c.mv.offset + c.mv.length && c.mv.offset < d->offset + d->length)
        fail(display_name(doc), d->place, "decodes over the compressed bytes of bufferViews[" + std::to_string(c.view) + "]");
  }
}

}  // namespace

void decode_meshopt_views(Document& doc, std::span<const char> no_data) {
  const std::string file = display_name(doc);
  const std::vector<Compressed> all = find_compressed(doc, no_data);
  std::map<size_t, std::vector<const Compressed*>> by_buffer;
  for (const Compressed& c : all) by_buffer[c.target].push_back(&c);
  std::vector<std::pair<size_t, std::vector<uint8_t>>> decoded;
  for (auto& [buffer, into] : by_buffer) {
    check_overlaps(doc, into, all, buffer);
    // A fallback buffer holds only what its views decode to; a buffer with data keeps the rest.
    uint64_t size = doc.buffers[buffer].size(), charged = 0;
    if (no_data[buffer]) {
      size = 0;
      for (const Compressed* c : into) size = std::max<uint64_t>(size, uint64_t(c->offset) + c->length);
    }
    for (const Compressed* c : into) {
      if (!spend(doc, c->length))
        fail(file, c->place, "decoding it would bring what this file takes in memory past " + std::to_string(doc.budget() >> 20) +
                                 " MiB (48 MiB + 7 x its " + std::to_string(doc.input_bytes) + " bytes)");
      charged += c->length;
    }
    if (size > charged && !spend(doc, size - charged))
      fail(file, "buffers[" + std::to_string(buffer) + "]",
           "its decoded bufferViews span " + std::to_string(size) + " bytes, past what this file may take in memory (" +
               std::to_string(doc.budget() >> 20) + " MiB)");
    std::vector<uint8_t> bytes(size);
    if (!no_data[buffer] && size > 0) std::memcpy(bytes.data(), doc.buffers[buffer].data(), size);
    for (const Compressed* c : into) {
      const auto compressed = doc.buffers[c->mv.buffer].subspan(c->mv.offset, c->mv.length);
      if (std::string why = decode_meshopt(c->mv, compressed, std::span<uint8_t>(bytes).subspan(c->offset, c->length)); !why.empty())
        fail(file, c->place, why);
    }
    decoded.emplace_back(buffer, std::move(bytes));
  }
  // Only now: every compressed view above read its bytes from the buffers as loaded.
  for (auto& [buffer, bytes] : decoded) {
    doc.owned.push_back(std::move(bytes));
    doc.buffers[buffer] = std::span<const uint8_t>(doc.owned.back());
  }
}

std::vector<uint8_t> encode_meshopt_attributes(std::span<const uint8_t> data, size_t count, size_t stride) {
  meshopt_encodeVertexVersion(0);  // the version every decoder reads
  std::vector<uint8_t> out(meshopt_encodeVertexBufferBound(count, stride));
  out.resize(meshopt_encodeVertexBuffer(out.data(), out.size(), data.data(), count, stride));
  return out;
}

void quaternion_filter_round_trip(std::span<float> quats, int bits, std::vector<int16_t>* shorts) {
  const size_t n = quats.size() / 4;
  shorts->assign(n * 4, 0);
  meshopt_encodeFilterQuat(shorts->data(), n, 8, bits, quats.data());
  std::vector<int16_t> decoded(*shorts);
  meshopt_decodeFilterQuat(decoded.data(), n, 8);
  // KHR_mesh_quantization: a signed normalized short decodes as max(c / 32767, -1).
  for (size_t i = 0; i < n * 4; ++i) quats[i] = std::max(float(decoded[i]) / 32767.f, -1.f);
}

}  // namespace io
