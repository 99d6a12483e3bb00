#pragma once
// EXT_meshopt_compression (and KHR_meshopt_compression, the same bitstream) through Debian's
// libmeshoptimizer: decoding every compressed bufferView when a file is loaded, encoding new
// animation data for writing, and the quaternion filter's exact round trip so a bake can measure
// what players decode.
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

// The extension names that carry this bitstream, in the order a view's extensions are searched.
inline constexpr const char* kMeshoptExtensions[] = {"EXT_meshopt_compression", "KHR_meshopt_compression"};

// Reads the extension object of bufferViews[index] ("" on success, else the problem).
std::string parse_meshopt_view(const Json& extension, MeshoptView* out);

// The fewest compressed bytes that can hold view.count elements in view.mode (the bitstream's
// header, fixed tail and the least each element or group costs, Appendix A of the extension), so a
// count is checked against the bytes the file holds before anything is allocated.
uint64_t meshopt_min_bytes(const MeshoptView& view);

// Decodes view.count * view.stride bytes into out (exactly that size) and applies the filter
// after checking that its input is what the filter is specified for. "" on success, else the
// problem (never a crash: the decoder checks its input).
std::string decode_meshopt(const MeshoptView& view, std::span<const uint8_t> compressed, std::span<uint8_t> out);

// Load step, after buffers and plain bufferView ranges are checked: every compressed bufferView
// is decoded into the buffer its plain view names, at its byteOffset, so accessors, meshes and
// the writer read decoded data as from any buffer. no_data[i] marks buffers left unread (fallback
// buffers, which only compressed views may name; the loader checked plain views' ranges against
// their declared byteLength). Each decoded buffer counts against doc's memory bound. Throws
// io::Error naming bufferViews[i].
void decode_meshopt_views(Document& doc, std::span<const char> no_data);

// ATTRIBUTES-mode encoding of count elements of stride bytes (stride a multiple of 4, at most 256).
std::vector<uint8_t> encode_meshopt_attributes(std::span<const uint8_t> data, size_t count, size_t stride);

// Unit quaternions (x, y, z, w floats) through the QUATERNION filter at `bits` (4..16) and back:
// the values a player decodes, as normalized shorts (c / 32767). The filter keeps the largest
// component positive, so the result may be a key's negation. *shorts gets the filtered shorts.
void quaternion_filter_round_trip(std::span<float> quats, int bits, std::vector<int16_t>* shorts);

}  // namespace io
