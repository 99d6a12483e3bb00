#pragma once
// EXT_meshopt_compression (and KHR_meshopt_compression, the same bitstream) through Debian's
// libmeshoptimizer: decoding a compressed bufferView for reading, encoding new animation data for
// writing, and the quaternion filter's exact round trip so a bake can measure what players decode.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/document.h"

namespace io {

// A compressed bufferView's extension object as the file gives it.
struct MeshoptView {
  size_t buffer = 0, offset = 0, length = 0;  // where the compressed bytes are
  size_t stride = 0, count = 0;               // elements of the decoded data
  std::string mode = "ATTRIBUTES";            // ATTRIBUTES, TRIANGLES or INDICES
  std::string filter = "NONE";                // NONE, OCTAHEDRAL, QUATERNION or EXPONENTIAL
};

// Reads the extension object of bufferViews[index] ("" on success, else the problem).
std::string parse_meshopt_view(const Json& extension, MeshoptView* out);

// Decodes count * stride bytes into *out. "" on success, else the problem (never a crash: the
// decoder checks its input). The decoded size is bounded by the caller before allocating.
std::string decode_meshopt(const MeshoptView& view, std::span<const uint8_t> compressed, std::vector<uint8_t>* out);

// ATTRIBUTES-mode encoding of count elements of stride bytes (stride a multiple of 4, at most 256).
std::vector<uint8_t> encode_meshopt_attributes(std::span<const uint8_t> data, size_t count, size_t stride);

// Unit quaternions (x, y, z, w floats) through the QUATERNION filter at `bits` (4..16) and back:
// the values a player decodes, as normalized shorts (c / 32767). The filter keeps the largest
// component positive, so the result may be a key's negation. *shorts gets the filtered shorts.
void quaternion_filter_round_trip(std::span<float> quats, int bits, std::vector<int16_t>* shorts);

}  // namespace io
