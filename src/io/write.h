#pragma once
// Writing a document back with new animations: the loaded JSON is edited in place of a model
// rebuild, so nodes, meshes, materials, extensions, extras, image bytes and Draco streams leave as
// they came; only animations, their accessors and their bufferViews change. All binary data goes
// into one buffer (the GLB BIN chunk, a .bin beside a .gltf, or a data URI), and the file appears
// by an atomic rename, so after any error the old output is untouched.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "io/document.h"
#include "io/gltf.h"
#include "io/output.h"

namespace io {

// How new output keys are stored. Normalized integers follow KHR_mesh_quantization's decode rules
// (signed: max(c / 32767, -1); unsigned: c / 65535) and are only allowed for LINEAR and STEP keys.
// QuatFilter: unit quaternions written through EXT_meshopt_compression's QUATERNION filter (16-bit,
// SHORT normalized as decoded); values are what the filter decodes to
// (io::quaternion_filter_round_trip), and only compressed output may use it.
// Bool: unsigned bytes, not normalized, STEP only (a KHR_animation_pointer bool: 0 false, else true).
enum class Storage { Float, Short, UnsignedShort, Byte, UnsignedByte, QuatFilter, Bool };

// One sampler of a rewritten animation.
struct SamplerOut {
  int keep = -1;                  // >= 0: the source animation's sampler `keep`, kept as it was
  Interpolation interpolation = Interpolation::Linear;
  std::span<const float> times;   // strictly increasing key times
  std::span<const float> values;  // keys * width floats; CUBICSPLINE: per key in-tangent, value, out-tangent
  int width = 0;                  // floats per element: 3, 4, or the morph target count
  Storage storage = Storage::Float;
  int filter_bits = 16;           // QuatFilter: the filter's bits per component (4..16)
};

struct ChannelOut {
  int source_channel = -1;  // the source animation's channel whose JSON (target, extras) is kept
  int sampler = -1;         // index into AnimationOut::samplers
};

struct AnimationOut {
  int source = -1;  // source animation index: its name, extras and extensions are kept
  std::vector<SamplerOut> samplers;
  std::vector<ChannelOut> channels;
};

enum class Container { Glb, Gltf, GltfEmbedded };

struct WriteOptions {
  Container container = Container::Glb;
  // New animation data (key times and values) as EXT_meshopt_compression bufferViews (ATTRIBUTES
  // mode) with a fallback buffer that holds no data, so the extension becomes required.
  bool compress_meshopt = false;
  std::string generator;  // asset.generator, e.g. "gltf-bake 0.1.0"
};

struct WriteResult {
  std::vector<std::string> files;  // what was written (OUT, and its .bin)
  size_t bytes = 0;                // size of OUT (JSON + binary for a GLB)
  int removed_accessors = 0, removed_buffer_views = 0;
  std::vector<std::string> notes;  // repairs and cautious choices the user should hear about
};

// Checks the animations against the document (indices, counts, layouts) and returns "" or a reason.
std::string validate(const Document& doc, std::span<const AnimationOut> animations, const WriteOptions& options);

// Writes doc with its animations replaced by `animations` to path ("-" = GLB on standard output).
// Throws io::Error naming path on any failure, leaving no partial file and any old file as it was.
WriteResult write(const Document& doc, std::span<const AnimationOut> animations, const std::string& path,
                  const WriteOptions& options);

// The container that path's extension asks for (".gltf" -> Gltf, else Glb).
Container container_for(const std::string& path, bool embed);

// Make-style rule "target: dep dep ..." with spaces and '$' escaped as make wants them.
std::string depfile_rule(const std::string& target, std::span<const std::string> deps);


}  // namespace io
