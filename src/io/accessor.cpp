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

// Validation and decoding share one path, so what check_accessor accepts is exactly what
// read_accessor_floats can read; check_only stops before anything is allocated.
std::vector<float> decode_accessor(const Document& doc, int accessor, bool check_only) {
  std::string place = "accessors[" + std::to_string(accessor) + "]";
  const Json& a = accessor_json(doc, accessor, place);
  Layout l = layout(doc, a, place);
  const uint64_t csize = component_size(l.component_type);
  const uint64_t elem = csize * l.components;

  // Validate every range first: nothing is allocated for a count the bytes cannot back.
  View view;
  uint64_t offset = get_uint(a, "byteOffset", display_name(doc), place, false);
  uint64_t stride = elem;
  const Json* bv = member(a, "bufferView");
  if (bv) {
    if (!bv->is_number_unsigned()) fail(display_name(doc), place + ".bufferView", "must be a non-negative integer");
    view = buffer_view(doc, bv->get<uint64_t>(), place + ".bufferView");
    if (view.stride) {
      if (view.stride < elem) fail(display_name(doc), place, "byteStride " + std::to_string(view.stride) + " is smaller than one element");
      stride = view.stride;
    }
    check_fits(doc, view, offset, stride, l.count, elem, place);
  } else if (l.count * l.components > (uint64_t(1) << 24)) {
    // No bytes back these zeros: refuse a claim that would only allocate.
    fail(display_name(doc), place, "count " + std::to_string(l.count) + " without a bufferView is implausibly large");
  }

  const Json* sparse = member(a, "sparse");
  uint64_t sparse_count = 0;
  View idx_view, val_view;
  uint64_t idx_offset = 0, val_offset = 0;
  int idx_type = 0;
  if (sparse) {
    std::string sp = place + ".sparse";
    sparse_count = get_uint(*sparse, "count", display_name(doc), sp, true);
    if (sparse_count == 0 || sparse_count > l.count)
      fail(display_name(doc), sp + ".count", std::to_string(sparse_count) + " must be from 1 to the accessor's count " + std::to_string(l.count));
    const Json* ind = member(*sparse, "indices");
    const Json* val = member(*sparse, "values");
    if (!ind || !val) fail(display_name(doc), sp, "needs indices and values");
    idx_type = int(get_uint(*ind, "componentType", display_name(doc), sp + ".indices", true));
    if (idx_type != kUnsignedByte && idx_type != kUnsignedShort && idx_type != kUnsignedInt)
      fail(display_name(doc), sp + ".indices.componentType", "must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT");
    idx_view = buffer_view(doc, get_uint(*ind, "bufferView", display_name(doc), sp + ".indices", true), sp + ".indices.bufferView");
    idx_offset = get_uint(*ind, "byteOffset", display_name(doc), sp + ".indices", false);
    check_fits(doc, idx_view, idx_offset, component_size(idx_type), sparse_count, component_size(idx_type), sp + ".indices");
    val_view = buffer_view(doc, get_uint(*val, "bufferView", display_name(doc), sp + ".values", true), sp + ".values.bufferView");
    val_offset = get_uint(*val, "byteOffset", display_name(doc), sp + ".values", false);
    check_fits(doc, val_view, val_offset, elem, sparse_count, elem, sp + ".values");
  }

  if (check_only) return {};
  spend_floats(doc, l.count * l.components * sizeof(float), place);
  const uint64_t floats = l.count * l.components;
  const uint8_t* base = bv ? view.bytes.data() + offset : nullptr;
  // Packed, aligned floats (the usual case: the spec aligns accessors to their component size):
  // one copy of the file's floats, without zeroing the vector first.
  const bool packed = bv && l.component_type == kFloat && stride == elem && reinterpret_cast<uintptr_t>(base) % alignof(float) == 0;
  std::vector<float> out;
  if (packed) {
    const float* first = reinterpret_cast<const float*>(base);
    out.assign(first, first + floats);
  } else {
    out.assign(floats, 0.0f);
  }
  if (bv && !packed) {
    if (l.component_type == kFloat && stride == elem) {
      std::memcpy(out.data(), base, l.count * elem);
    } else {
      float* o = out.data();
      for (uint64_t i = 0; i < l.count; ++i)
        for (int c = 0; c < l.components; ++c) *o++ = decode(base + i * stride + c * csize, l.component_type, l.normalized);
    }
  }
  if (sparse) {
    const uint8_t* ip = idx_view.bytes.data() + idx_offset;
    const uint8_t* vp = val_view.bytes.data() + val_offset;
    uint64_t previous = 0;
    for (uint64_t s = 0; s < sparse_count; ++s) {
      uint64_t index = uint64_t(decode(ip + s * component_size(idx_type), idx_type, false));
      if (idx_type == kUnsignedInt) {  // a float cannot hold every 32-bit index exactly
        uint32_t v;
        std::memcpy(&v, ip + s * 4, 4);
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
        out[index * l.components + c] = decode(vp + s * elem + c * csize, l.component_type, l.normalized);
    }
  }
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

void check_accessor(const Document& doc, int accessor) { decode_accessor(doc, accessor, true); }

}  // namespace io
