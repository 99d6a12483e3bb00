#include "io/meshopt.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>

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
  v->mode = get_string(e, "mode", "");
  v->filter = get_string(e, "filter", "NONE");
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

std::string decode_meshopt(const MeshoptView& v, std::span<const uint8_t> in, std::vector<uint8_t>* out) {
  out->assign(v.count * v.stride, 0);
  int rc = 0;
  if (v.mode == "ATTRIBUTES") rc = meshopt_decodeVertexBuffer(out->data(), v.count, v.stride, in.data(), in.size());
  else if (v.mode == "TRIANGLES") rc = meshopt_decodeIndexBuffer(out->data(), v.count, v.stride, in.data(), in.size());
  else rc = meshopt_decodeIndexSequence(out->data(), v.count, v.stride, in.data(), in.size());
  if (rc != 0) return "the compressed data does not decode (meshopt error " + std::to_string(rc) + ")";
  if (v.filter == "OCTAHEDRAL") meshopt_decodeFilterOct(out->data(), v.count, v.stride);
  else if (v.filter == "QUATERNION") meshopt_decodeFilterQuat(out->data(), v.count, v.stride);
  else if (v.filter == "EXPONENTIAL") meshopt_decodeFilterExp(out->data(), v.count, v.stride);
  return "";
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
