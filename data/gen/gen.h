#pragma once
// gltf-bake-gen: writes the project's own test assets. Every key value comes from a formula or a
// listed number kept next to it, and the manifest records the exact floats a loader must decode,
// so tests compare against the generator's source values, never against the loader's output.
// Output is byte-for-byte deterministic: no clocks, no random seeds, fixed key order in JSON.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gen {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// glTF componentType values (glTF 2.0, 3.6.2.2).
enum ComponentType : int {
  kByte = 5120,
  kUByte = 5121,
  kShort = 5122,
  kUShort = 5123,
  kUInt = 5125,
  kFloat = 5126,
};
enum BufferTarget : int { kArrayBuffer = 34962, kElementArrayBuffer = 34963 };

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// A document being built: its JSON and the bytes of buffer 0.
struct Asset {
  Json json = Json::object();
  std::vector<uint8_t> bin;
};

Asset new_asset();  // "asset" block only; arrays appear when their first item is added

// Appends bytes to buffer 0 at a 4-byte aligned offset (zero padding); returns that offset.
size_t append_bytes(Asset& a, const void* data, size_t size);
template <class T>
size_t append(Asset& a, const std::vector<T>& v) {
  return append_bytes(a, v.data(), v.size() * sizeof(T));
}

int push(Asset& a, const char* array, Json item);  // a.json[array] += item; returns its index
int add_view(Asset& a, size_t offset, size_t length, int stride = 0, int target = 0);
template <class T>
int add_view_of(Asset& a, const std::vector<T>& v, int target = 0) {
  size_t offset = append(a, v);
  return add_view(a, offset, v.size() * sizeof(T), 0, target);
}

int type_components(const std::string& type);  // SCALAR 1, VEC2 2, VEC3 3, VEC4 4, MAT4 16
int component_size(int component_type);
Json min_of(const std::vector<float>& v, int components);
Json max_of(const std::vector<float>& v, int components);

// A tightly packed FLOAT accessor over new data; bounds adds min/max (required on animation
// inputs and on POSITION).
int add_floats(Asset& a, const std::vector<float>& v, const char* type, bool bounds, int target = 0);

// A sparse VEC3 float accessor: dense (or, with view = false, zeros) with the elements listed in
// indices (written as index_type) replaced by replaced (xyz each).
int sparse_output(Asset& a, const std::vector<float>& dense, bool view, const std::vector<uint32_t>& indices,
                  const std::vector<float>& replaced, int index_type);

void use_extension(Asset& a, const char* name, bool required);

// ---------------------------------------------------------------------------------------------
// Scene pieces.
struct MeshData {
  std::vector<float> positions, normals;  // xyz per vertex
  std::vector<uint16_t> indices;
  // skinning, when set: 4 joints and 4 weights per vertex
  std::vector<uint8_t> joints;
  std::vector<float> weights;
};

MeshData make_box(float hx, float hy, float hz, float cx = 0, float cy = 0, float cz = 0);
MeshData make_sphere(float radius, int rings, int segments);
void append_mesh(MeshData& to, const MeshData& from);

int add_material(Asset& a, const char* name, float r, float g, float b, bool double_sided = false);
// targets: per morph target, xyz displacement per vertex (POSITION only).
int add_mesh(Asset& a, const char* name, const MeshData& m, int material,
             const std::vector<std::vector<float>>& targets = {});
int add_node(Asset& a, Json node);
void set_scene(Asset& a, const std::vector<int>& roots);

// ---------------------------------------------------------------------------------------------
// Animation keys and the channels that carry them.
struct Keys {
  std::vector<float> times;
  std::vector<float> values;                     // n * width
  std::vector<float> in_tangents, out_tangents;  // n * width, CUBICSPLINE only
};

struct ChannelSpec {
  int node = -1;
  std::string path;     // translation, rotation, scale, weights, pointer
  std::string pointer;  // KHR_animation_pointer JSON pointer when path == "pointer"
  std::string interpolation = "LINEAR";
  int width = 3;  // floats per key
  Keys keys;      // source values; integer outputs are replaced by their decoded values
  int component = kFloat;  // output componentType (integer types are normalized)
  std::string formula;     // how the keys were made, for the manifest
};

ChannelSpec channel(int node, std::string path, std::string interpolation, int width);

struct AnimBuilder {
  std::string name;
  Json channels = Json::array(), samplers = Json::array();
  Json records = Json::array();  // manifest entries of the channels, in channel order
};

// The float a normalized integer decodes to (glTF 2.0, 3.11 "Animations" and
// KHR_mesh_quantization): max(c / 127, -1), c / 255, max(c / 32767, -1), c / 65535.
float decode_normalized(int64_t c, int component_type);
int64_t encode_normalized(float f, int component_type);  // round(f * scale), clamped

// The output accessor's floats in file order (CUBICSPLINE: in-tangent, value, out-tangent per key).
std::vector<float> output_floats(const ChannelSpec& s);

// Writes spec's keys as a tight input (with bounds) and output accessor, quantizing integer
// outputs, and adds sampler, channel and manifest record. Returns the channel index.
int add_channel(Asset& a, AnimBuilder& anim, ChannelSpec spec);
// Same for accessors already written by hand; output_form/input_form describe them in the manifest.
int add_channel_accessors(Asset& a, AnimBuilder& anim, const ChannelSpec& spec, int input, int output,
                          Json output_form, Json input_form = Json::object());
// Adds the animation to the document; appends its manifest entry to anims.
void add_animation(Asset& a, AnimBuilder& anim, Json& anims);

// ---------------------------------------------------------------------------------------------
// Small math for key values.
struct Quat {
  float x, y, z, w;
};
Quat axis_angle(double ax, double ay, double az, double radians);  // normalized axis
void push_quat(std::vector<float>& v, Quat q);
void push3(std::vector<float>& v, float x, float y, float z);
std::vector<float> uniform_times(int n, double step, double start = 0);  // start + k * step
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));  // snprintf to a string

// ---------------------------------------------------------------------------------------------
// Output.
Json finished_json(const Asset& a, const std::string& uri, bool glb);  // canonical key order
std::vector<uint8_t> glb_bytes(const Json& json, const std::vector<uint8_t>& bin);
std::string base64(const std::vector<uint8_t>& bytes);
std::string percent_encode(const std::string& utf8);

void write_bytes(const fs::path& path, const void* data, size_t size);
void write_text(const fs::path& path, const std::string& text);
std::vector<uint8_t> rgb_png(int width, int height, const std::vector<uint8_t>& rgb);  // rows top first
std::string pretty(const Json& j);  // the .gltf text layout: 1-space indent, newline at end

// folder/stem.gltf + folder/bin_name, uri = percent_encode(bin_name)
void write_gltf(const fs::path& gltf, const Asset& a, const std::string& bin_name);
void write_embedded(const fs::path& gltf, const Asset& a);  // base64 data URI
void write_glb(const fs::path& glb, const Asset& a);

// ---------------------------------------------------------------------------------------------
// The asset families, each writing its files under dir and appending manifest entries.
struct Out {
  fs::path dir;
  Json manifest = Json::array();
};

// A file's manifest entry: name (relative to the output folder, '/' separated), validator
// verdict, whether our loader must read it, and its animations.
Json file_entry(const std::string& file, bool valid, bool loads);
// The entry of a generated .gltf that loads, with its .bin beside it: file_entry plus the purpose,
// the dependency and the animations.
Json asset_entry(const std::string& file, bool valid, const char* purpose, const std::string& bin, Json anims);

void write_accessor_assets(Out& out);
void write_draco_assets(Out& out);
void write_render_scenes(Out& out);
void write_loop_assets(Out& out);
void write_playback_assets(Out& out);  // playback/: hemisphere flips, spins, loops, an image
void write_reduce_assets(Out& out);    // reduce/: key reduction (bake --max-error)
void write_pointer_assets(Out& out);   // pointers/: KHR_animation_pointer of every kind
void write_clip_assets(Out& out);      // clips/: --split, --loop-blend, --root-motion
void write_bad_assets(Out& out);
void write_samples(Out& out, const fs::path& folder, const std::string& prefix);

struct BenchOptions {
  int nodes = 100;
  int keys = 12000;
  int fps = 120;
};
void write_bench(const fs::path& file, const BenchOptions& options);

// 64-bit splitmix: a fixed-seed generator for pseudo-noise that is the same on every machine.
struct Rng {
  uint64_t state;
  uint64_t next();
  double uniform(double lo, double hi);  // [lo, hi)
};

}  // namespace gen
