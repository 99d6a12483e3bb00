// Accessor decoding for animation data: every form the spec allows (float, normalized integers per
// KHR_mesh_quantization, sparse, byteStride, byteOffset), with all ranges checked in 64-bit
// arithmetic before a single byte is read or a single float allocated.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "io/document.h"
#include "io/error.h"
#include "io/gltf.h"
#include "io/json_util.h"
#include "io/text.h"

namespace io {

namespace {

int type_components(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4") return 4;
  if (type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

// One component as float. Normalized decoding per the glTF 2.0 spec (3.11, KHR_mesh_quantization):
// byte max(c/127, -1), ubyte c/255, short max(c/32767, -1), ushort c/65535.
float decode(const uint8_t* p, int type, bool normalized) {
  switch (type) {
    case kFloat: { float f; std::memcpy(&f, p, 4); return f; }
    case kByte: { int8_t c; std::memcpy(&c, p, 1); return normalized ? std::max(c / 127.0f, -1.0f) : float(c); }
    case kUnsignedByte: return normalized ? p[0] / 255.0f : float(p[0]);
    case kShort: { int16_t c; std::memcpy(&c, p, 2); return normalized ? std::max(c / 32767.0f, -1.0f) : float(c); }
    case kUnsignedShort: { uint16_t c; std::memcpy(&c, p, 2); return normalized ? c / 65535.0f : float(c); }
    case kUnsignedInt: { uint32_t c; std::memcpy(&c, p, 4); return normalized ? float(c / 4294967295.0) : float(c); }
  }
  return 0;
}

struct View {
  std::span<const uint8_t> bytes;  // the bufferView's bytes
  uint64_t stride = 0;             // 0: tightly packed
};

View buffer_view(const Document& doc, uint64_t index, const std::string& place) {
  const Json* views = member(doc.json, "bufferViews");
  if (!views || index >= views->size()) fail(display_name(doc), place, "bufferView " + std::to_string(index) + " is out of range");
  const Json& v = (*views)[index];
  // Ranges were checked against the buffer at load time (check_buffer_views).
  uint64_t buffer = get_uint(v, "buffer", display_name(doc), "", true);
  View out;
  out.bytes = doc.buffers[buffer].subspan(get_uint(v, "byteOffset", display_name(doc), "", false), get_uint(v, "byteLength", display_name(doc), "", true));
  out.stride = get_uint(v, "byteStride", display_name(doc), "", false);
  return out;
}

struct Layout {
  int component_type = 0;
  int components = 0;
  bool normalized = false;
  uint64_t count = 0;
};

const Json& accessor_json(const Document& doc, int accessor, const std::string& place) {
  const Json* accessors = member(doc.json, "accessors");
  if (accessor < 0 || !accessors || !accessors->is_array() || size_t(accessor) >= accessors->size())
    fail(display_name(doc), place, "accessor index " + std::to_string(accessor) + " is out of range");
  const Json& a = (*accessors)[accessor];
  if (!a.is_object()) fail(display_name(doc), place, "not an object");
  return a;
}

Layout layout(const Document& doc, const Json& a, const std::string& place) {
  Layout l;
  l.component_type = int(get_uint(a, "componentType", display_name(doc), place, true));
  if (!component_size(l.component_type))
    fail(display_name(doc), place + ".componentType", std::to_string(l.component_type) + " is not a glTF component type");
  l.components = type_components(get_string(a, "type"));
  if (!l.components) fail(display_name(doc), place + ".type", "missing or not a glTF accessor type");
  l.count = get_uint(a, "count", display_name(doc), place, true);
  if (l.count == 0) fail(display_name(doc), place + ".count", "must be at least 1");
  if (l.count > uint64_t(INT32_MAX)) fail(display_name(doc), place + ".count", std::to_string(l.count) + " is too large");
  const Json* norm = member(a, "normalized");
  if (norm && !norm->is_boolean()) fail(display_name(doc), place + ".normalized", "must be true or false");
  l.normalized = norm && norm->get<bool>();
  return l;
}

// Checks that `count` elements of `elem_size` bytes at `offset` with `stride` fit in view.
// Written so that no sum or product can wrap around in 64 bits, whatever the file claims.
void check_fits(const Document& doc, const View& view, uint64_t offset, uint64_t stride, uint64_t count, uint64_t elem_size,
                const std::string& place) {
  const uint64_t size = view.bytes.size();
  const bool fits = offset <= size && elem_size <= size - offset && count - 1 <= (size - offset - elem_size) / stride;
  if (!fits) {
    // The bytes needed, saturated at the 64-bit maximum for the message.
    const long double need = (long double)offset + (long double)stride * (long double)(count - 1) + elem_size;
    const std::string shown = need < 1.8e19L ? std::to_string(uint64_t(need)) : "more than 2^64";
    fail(display_name(doc), place, std::to_string(count) + " elements need " + shown + " bytes but the bufferView has " +
                              std::to_string(size));
  }
}

// Every float handed out counts against the document's budget: a real file reads each accessor
// once or twice, while a small file whose thousands of accessors cover the same bytes would
// otherwise decode them thousands of times.
void spend_floats(const Document& doc, uint64_t bytes, const std::string& place) {
  if (!spend(doc, bytes))
    fail(display_name(doc), place, "reading it would bring what this file takes in memory past " +
                                       std::to_string(doc.budget() >> 20) + " MiB, more than its " +
                                       std::to_string(doc.input_bytes) +
                                       " bytes can need (48 MiB + 7 x its size): its accessors read the same data over and over");
}

}  // namespace

int accessor_components(const Document& doc, int accessor) {
  std::string place = "accessors[" + std::to_string(accessor) + "]";
  return layout(doc, accessor_json(doc, accessor, place), place).components;
}

int accessor_count(const Document& doc, int accessor) {
  std::string place = "accessors[" + std::to_string(accessor) + "]";
  return int(layout(doc, accessor_json(doc, accessor, place), place).count);  // layout caps it at INT32_MAX
}

int accessor_component_type(const Document& doc, int accessor, bool* normalized) {
  std::string place = "accessors[" + std::to_string(accessor) + "]";
  Layout l = layout(doc, accessor_json(doc, accessor, place), place);
  if (normalized) *normalized = l.normalized;
  return l.component_type;
}

namespace {

// Where an accessor's elements and its sparse substitutes lie, every range checked against its
// bufferViews: what decoding reads needs no further check.
struct Located {
  Layout l;
  uint64_t elem = 0;                // bytes per element
  uint64_t stride = 0;              // bytes from one element to the next
  const uint8_t* base = nullptr;    // the first element; null without a bufferView (all zeros)
  uint64_t sparse_count = 0;        // 0: not sparse
  int idx_type = 0;
  const uint8_t* indices = nullptr;  // sparse_count indices of idx_type
  const uint8_t* values = nullptr;   // sparse_count packed elements
};

void locate_sparse(const Document& doc, const Json& sparse, const std::string& place, Located* at) {
  const std::string sp = place + ".sparse";
  const Layout& l = at->l;
  at->sparse_count = get_uint(sparse, "count", display_name(doc), sp, true);
  if (at->sparse_count == 0 || at->sparse_count > l.count)
    fail(display_name(doc), sp + ".count", std::to_string(at->sparse_count) + " must be from 1 to the accessor's count " + std::to_string(l.count));
  const Json* ind = member(sparse, "indices");
  const Json* val = member(sparse, "values");
  if (!ind || !val) fail(display_name(doc), sp, "needs indices and values");
  at->idx_type = int(get_uint(*ind, "componentType", display_name(doc), sp + ".indices", true));
  if (at->idx_type != kUnsignedByte && at->idx_type != kUnsignedShort && at->idx_type != kUnsignedInt)
    fail(display_name(doc), sp + ".indices.componentType", "must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
  const uint64_t isize = component_size(at->idx_type);
  const View idx_view = buffer_view(doc, get_uint(*ind, "bufferView", display_name(doc), sp + ".indices", true), sp + ".indices.bufferView");
  const uint64_t idx_offset = get_uint(*ind, "byteOffset", display_name(doc), sp + ".indices", false);
  check_fits(doc, idx_view, idx_offset, isize, at->sparse_count, isize, sp + ".indices");
  const View val_view = buffer_view(doc, get_uint(*val, "bufferView", display_name(doc), sp + ".values", true), sp + ".values.bufferView");
  const uint64_t val_offset = get_uint(*val, "byteOffset", display_name(doc), sp + ".values", false);
  check_fits(doc, val_view, val_offset, at->elem, at->sparse_count, at->elem, sp + ".values");
  at->indices = idx_view.bytes.data() + idx_offset;
  at->values = val_view.bytes.data() + val_offset;
}

// Validates every range first: nothing is allocated for a count the bytes cannot back.
Located locate(const Document& doc, int accessor, const std::string& place) {
  const Json& a = accessor_json(doc, accessor, place);
  Located at;
  at.l = layout(doc, a, place);
  const Layout& l = at.l;
  at.elem = component_size(l.component_type) * l.components;
  at.stride = at.elem;
  const uint64_t offset = get_uint(a, "byteOffset", display_name(doc), place, false);
  if (const Json* bv = member(a, "bufferView")) {
    if (!bv->is_number_unsigned()) fail(display_name(doc), place + ".bufferView", "must be a non-negative integer");
    const View view = buffer_view(doc, bv->get<uint64_t>(), place + ".bufferView");
    if (view.stride) {
      if (view.stride < at.elem) fail(display_name(doc), place, "byteStride " + std::to_string(view.stride) + " is smaller than one element");
      at.stride = view.stride;
    }
    check_fits(doc, view, offset, at.stride, l.count, at.elem, place);
    at.base = view.bytes.data() + offset;
  } else if (l.count * l.components > (uint64_t(1) << 24)) {
    // No bytes back these zeros: refuse a claim that would only allocate.
    fail(display_name(doc), place, "count " + std::to_string(l.count) + " without a bufferView is implausibly large");
  }
  if (const Json* sparse = member(a, "sparse")) locate_sparse(doc, *sparse, place, &at);
  return at;
}

// The dense elements as floats (zeros without a bufferView).
std::vector<float> decode_dense(const Located& at) {
  const Layout& l = at.l;
  const uint64_t floats = l.count * l.components, csize = component_size(l.component_type);
  // Packed, aligned floats (the usual case: the spec aligns accessors to their component size):
  // one copy of the file's floats, without zeroing the vector first.
  const bool packed_floats = at.base && l.component_type == kFloat && at.stride == at.elem;
  if (packed_floats && reinterpret_cast<uintptr_t>(at.base) % alignof(float) == 0) {
    const float* first = reinterpret_cast<const float*>(at.base);
    return std::vector<float>(first, first + floats);
  }
  std::vector<float> out(floats, 0.0f);
  if (packed_floats) {
    std::memcpy(out.data(), at.base, l.count * at.elem);
  } else if (at.base) {
    float* o = out.data();
    for (uint64_t i = 0; i < l.count; ++i)
      for (int c = 0; c < l.components; ++c) *o++ = decode(at.base + i * at.stride + c * csize, l.component_type, l.normalized);
  }
  return out;
}

// Writes the sparse substitutes over the dense elements; the indices must strictly increase.
void apply_sparse(const Document& doc, const Located& at, const std::string& place, std::vector<float>* out) {
  const Layout& l = at.l;
  const uint64_t csize = component_size(l.component_type), isize = component_size(at.idx_type);
  uint64_t previous = 0;
  for (uint64_t s = 0; s < at.sparse_count; ++s) {
    uint64_t index = uint64_t(decode(at.indices + s * isize, at.idx_type, false));
    if (at.idx_type == kUnsignedInt) {  // a float cannot hold every 32-bit index exactly
      uint32_t v;
      std::memcpy(&v, at.indices + s * 4, 4);
      index = v;
    }
    if (index >= l.count)
      fail(display_name(doc), place + ".sparse.indices", "index " + std::to_string(index) + " at " + std::to_string(s) +
                                                    " is out of range (count " + std::to_string(l.count) + ")");
    if (s > 0 && index <= previous)
      fail(display_name(doc), place + ".sparse.indices", "indices must strictly increase (" + std::to_string(index) + " after " +
                                                    std::to_string(previous) + ")");
    previous = index;
    for (int c = 0; c < l.components; ++c)
      (*out)[index * l.components + c] = decode(at.values + s * at.elem + c * csize, l.component_type, l.normalized);
  }
}

// Validation and decoding share one path, so what check_accessor accepts is exactly what
// read_accessor_floats can read; check_only stops before anything is allocated.
std::vector<float> decode_accessor(const Document& doc, int accessor, bool check_only) {
  const std::string place = "accessors[" + std::to_string(accessor) + "]";
  const Located at = locate(doc, accessor, place);
  if (check_only) return {};
  spend_floats(doc, at.l.count * at.l.components * sizeof(float), place);
  std::vector<float> out = decode_dense(at);
  if (at.sparse_count) apply_sparse(doc, at, place, &out);
  return out;
}

}  // namespace

bool spend(const Document& doc, uint64_t bytes) {
  std::atomic_ref<uint64_t> spent(doc.spent);
  uint64_t before = spent.load(std::memory_order_relaxed);
  do {
    if (bytes > doc.budget() || before > doc.budget() - bytes) return false;
  } while (!spent.compare_exchange_weak(before, before + bytes, std::memory_order_relaxed));
  return true;
}

void spend_or_fail(const Document& doc, double bytes, const std::string& place, const std::string& what,
                   const std::string& remedy) {
  if (bytes < 1e18 && spend(doc, uint64_t(bytes))) return;
  fail(display_name(doc), place,
       what + " would need " + number(bytes / (1 << 20), 4) + " MiB, past the memory bound for a file of " +
           std::to_string(doc.input_bytes) + " bytes (48 MiB + 7 x its size): " + remedy);
}

std::vector<float> read_accessor_floats(const Document& doc, int accessor) { return decode_accessor(doc, accessor, false); }

std::span<const float> view_accessor_floats(const Document& doc, int accessor) {
  const std::string place = "accessors[" + std::to_string(accessor) + "]";
  const Located at = locate(doc, accessor, place);
  const uint64_t floats = at.l.count * at.l.components;
  // What decode_dense copies as it is: the file's floats, one after another.
  const bool in_place = at.base && at.l.component_type == kFloat && at.stride == at.elem && at.sparse_count == 0 &&
                        reinterpret_cast<uintptr_t>(at.base) % alignof(float) == 0;
  if (!in_place) return {};
  spend_floats(doc, floats * sizeof(float), place);  // as a copy would: the same bound, the same errors
  return {reinterpret_cast<const float*>(at.base), size_t(floats)};
}

void check_accessor(const Document& doc, int accessor) { decode_accessor(doc, accessor, true); }

}  // namespace io
