#pragma once
// A loaded glTF asset: the JSON as written (key order kept, so a writer can edit it and leave the
// rest alone), the raw bytes of every buffer, and, when asked for, tinygltf's decoded model for
// meshes (Draco, images) that rendering and bounds need.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tinygltf { class Model; }

namespace io {

using Json = nlohmann::ordered_json;

struct LoadOptions {
  bool allow_external_uris = false;  // let URIs be absolute or leave the asset's folder
  bool meshes = false;               // also build tinygltf's model (Draco is checked either way)
  bool images = false;               // with meshes: decode images too (render needs them)
};

struct Document {
  std::string path;      // as given; "-" for standard input
  std::string base_dir;  // folder that relative URIs resolve against
  bool glb = false;

  std::span<const uint8_t> file_bytes;  // the whole input file (mapped, or in owned_file)
  Json json;                            // the document, keys in file order

  // buffers[i] is glTF buffer i's bytes (the GLB BIN chunk is a view into file_bytes).
  std::vector<std::span<const uint8_t>> buffers;
  std::vector<std::vector<uint8_t>> owned;  // decoded data URIs
  std::vector<std::shared_ptr<const void>> storage;  // keeps file_bytes and external files alive

  // The memory bound (tests/fuzz/README.md): a run may take 64 MiB + 8 x input_bytes, the bytes
  // of the file and of every external file read. The loader's JSON tree and every float that
  // read_accessor_floats hands out count in `spent` against budget(), 48 MiB + 7 x input_bytes,
  // which leaves the rest for the mapped file and the command's own work.
  uint64_t input_bytes = 0;
  mutable uint64_t spent = 0;  // changed through spend(), atomically: readers may run in threads
  uint64_t budget() const { return (uint64_t(48) << 20) + 7 * input_bytes; }

  std::vector<std::string> dependencies;  // external files read (buffers, images), for depfiles
  std::vector<std::string> warnings;      // non-fatal problems found while loading

  std::shared_ptr<tinygltf::Model> model;  // set when LoadOptions::meshes
};

// The name messages give the document: its path, or "<stdin>".
inline std::string display_name(const Document& doc) { return doc.path == "-" ? "<stdin>" : doc.path; }

// Reads path ("-" = stdin). Throws io::Error with "FILE: PLACE: problem" on anything malformed.
Document load(const std::string& path, const LoadOptions& options = {});

// Counts bytes against doc.budget(); false, and nothing counted, when they would pass it.
bool spend(const Document& doc, uint64_t bytes);
// spend(), or io::Error "FILE: PLACE: WHAT would need X MiB, past the memory bound for a file of N
// bytes (48 MiB + 7 x its size): REMEDY". bytes is a double so a product of file counts cannot wrap.
void spend_or_fail(const Document& doc, double bytes, const std::string& place, const std::string& what,
                   const std::string& remedy);

// Accessor decoding, bounds-checked against bufferView and buffer before any read, applying
// byteStride, byteOffset, normalized integer decoding (KHR_mesh_quantization formulas) and sparse
// substitution. Returns count * components floats. Throws io::Error naming "accessors[i]".
std::vector<float> read_accessor_floats(const Document& doc, int accessor);
// The accessor's floats read in place, when the file stores them as they are handed out (FLOAT,
// tightly packed, 4-byte aligned, backed by a bufferView, not sparse): a view into doc's buffers,
// valid while doc lives, checked and counted against the memory bound like read_accessor_floats.
// Empty when they need decoding (then read_accessor_floats copies them). Throws as it does.
std::span<const float> view_accessor_floats(const Document& doc, int accessor);
// Every check of read_accessor_floats, without reading or allocating.
void check_accessor(const Document& doc, int accessor);
int accessor_count(const Document& doc, int accessor);       // validated "count"
int accessor_components(const Document& doc, int accessor);  // 1 SCALAR .. 16 MAT4
int accessor_component_type(const Document& doc, int accessor, bool* normalized);  // 5120 .. 5126

}  // namespace io
