// The glTF writer: edits the loaded JSON (animations, their accessors and views), lays every kept
// bufferView and the new key data out in one buffer, and streams the file through an atomic rename.
#include "io/write.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <set>

#include "io/error.h"
#include "io/json_util.h"
#include "io/meshopt.h"
#include "io/output.h"
#include "io/uri.h"
#include "math/floats.h"

namespace fs = std::filesystem;

namespace io {

namespace {

// Extensions known to hold no accessor or bufferView index we would not remap. With any other
// extension in use, old accessors and views are kept (unreferenced) rather than renumbered under it.
const char* const kKnownExtensions[] = {
    "KHR_animation_pointer", "KHR_draco_mesh_compression", "KHR_lights_punctual", "KHR_materials_anisotropy",
    "KHR_materials_clearcoat", "KHR_materials_diffuse_transmission", "KHR_materials_dispersion",
    "KHR_materials_emissive_strength", "KHR_materials_ior", "KHR_materials_iridescence", "KHR_materials_pbrSpecularGlossiness",
    "KHR_materials_sheen", "KHR_materials_specular", "KHR_materials_transmission", "KHR_materials_unlit",
    "KHR_materials_variants", "KHR_materials_volume", "KHR_mesh_quantization", "KHR_node_hoverability",
    "KHR_node_selectability", "KHR_node_visibility", "KHR_texture_basisu", "KHR_texture_transform", "KHR_xmp_json_ld",
    "EXT_lights_image_based", "EXT_mesh_gpu_instancing", "EXT_texture_avif", "EXT_texture_webp",
    "KHR_interactivity", "KHR_implicit_shapes", "KHR_physics_rigid_bodies", "KHR_audio_emitter",
    "EXT_meshopt_compression", "KHR_meshopt_compression",  // views decoded on load; kept ones renumbered
};

size_t align4(size_t n) { return (n + 3) & ~size_t(3); }

// About the JSON a compressed view adds (its extension object): compress only when the stream
// saves more than that, so channels of a few keys do not grow.
constexpr size_t kViewJsonCost = 128;

bool is_int(const Json& j) { return j.is_number_integer() || j.is_number_unsigned(); }

Json* child(Json& j, const char* key) { return member(j, key); }

// Calls f(int_json) for every accessor index outside animations, the same sites for marking and
// remapping so the two can never disagree.
template <class F>
void for_each_accessor_ref(Json& root, F&& f) {
  auto each_value = [&](Json* obj) {
    if (obj && obj->is_object())
      for (auto& [k, v] : obj->items())
        if (is_int(v)) f(v);
  };
  if (Json* meshes = child(root, "meshes"); meshes && meshes->is_array())
    for (Json& mesh : *meshes)
      if (Json* prims = child(mesh, "primitives"); prims && prims->is_array())
        for (Json& prim : *prims) {
          each_value(child(prim, "attributes"));
          if (Json* idx = child(prim, "indices"); idx && is_int(*idx)) f(*idx);
          if (Json* targets = child(prim, "targets"); targets && targets->is_array())
            for (Json& t : *targets) each_value(&t);
        }
  if (Json* skins = child(root, "skins"); skins && skins->is_array())
    for (Json& skin : *skins)
      if (Json* ibm = child(skin, "inverseBindMatrices"); ibm && is_int(*ibm)) f(*ibm);
  if (Json* nodes = child(root, "nodes"); nodes && nodes->is_array())
    for (Json& node : *nodes)
      if (Json* ext = child(node, "extensions"))
        if (Json* inst = child(*ext, "EXT_mesh_gpu_instancing")) each_value(child(*inst, "attributes"));
}

// Same for bufferView indices outside accessors (images, Draco streams).
template <class F>
void for_each_view_ref_outside_accessors(Json& root, F&& f) {
  if (Json* images = child(root, "images"); images && images->is_array())
    for (Json& image : *images)
      if (Json* v = child(image, "bufferView"); v && is_int(*v)) f(*v);
  if (Json* meshes = child(root, "meshes"); meshes && meshes->is_array())
    for (Json& mesh : *meshes)
      if (Json* prims = child(mesh, "primitives"); prims && prims->is_array())
        for (Json& prim : *prims)
          if (Json* ext = child(prim, "extensions"))
            if (Json* draco = child(*ext, "KHR_draco_mesh_compression"))
              if (Json* v = child(*draco, "bufferView"); v && is_int(*v)) f(*v);
}

// J is Json or const Json: liveness only reads, renumbering rewrites.
template <class J, class F>
void for_each_view_ref_of_accessor(J& accessor, F&& f) {
  if (auto* v = member(accessor, "bufferView"); v && is_int(*v)) f(*v);
  if (auto* sparse = member(accessor, "sparse")) {
    if (auto* idx = member(*sparse, "indices"))
      if (auto* v = member(*idx, "bufferView"); v && is_int(*v)) f(*v);
    if (auto* val = member(*sparse, "values"))
      if (auto* v = member(*val, "bufferView"); v && is_int(*v)) f(*v);
  }
}

const Json* animations_of(const Document& doc) {
  auto it = doc.json.find("animations");
  return it != doc.json.end() && it->is_array() ? &*it : nullptr;
}

int component_type(Storage s) {
  switch (s) {
    case Storage::Float: return kFloat;
    case Storage::Short: case Storage::QuatFilter: return kShort;
    case Storage::UnsignedShort: return kUnsignedShort;
    case Storage::Byte: return kByte;
    case Storage::UnsignedByte: case Storage::Bool: return kUnsignedByte;
  }
  return kFloat;
}

size_t component_size(Storage s) {
  switch (s) {
    case Storage::Float: return 4;
    case Storage::Short: case Storage::UnsignedShort: case Storage::QuatFilter: return 2;
    case Storage::Byte: case Storage::UnsignedByte: case Storage::Bool: return 1;
  }
  return 4;
}

const char* type_name(int components) {
  switch (components) {
    case 1: return "SCALAR";
    case 2: return "VEC2";
    case 3: return "VEC3";
    case 4: return "VEC4";
  }
  return "SCALAR";
}

// KHR_mesh_quantization encodings, the inverse of its decode rules: round(f * (2^(n-1) - 1)) for
// signed, round(f * (2^n - 1)) for unsigned normalized integers.
std::vector<uint8_t> quantize(std::span<const float> v, Storage s) {
  std::vector<uint8_t> out(v.size() * component_size(s));
  for (size_t i = 0; i < v.size(); ++i) {
    float f = v[i];
    switch (s) {
      case Storage::Short: case Storage::QuatFilter: {
        int16_t q = int16_t(std::lround(std::clamp(f, -1.f, 1.f) * 32767.f));
        std::memcpy(&out[2 * i], &q, 2);
        break;
      }
      case Storage::UnsignedShort: {
        uint16_t q = uint16_t(std::lround(std::clamp(f, 0.f, 1.f) * 65535.f));
        std::memcpy(&out[2 * i], &q, 2);
        break;
      }
      case Storage::Byte: out[i] = uint8_t(int8_t(std::lround(std::clamp(f, -1.f, 1.f) * 127.f))); break;
      case Storage::UnsignedByte: out[i] = uint8_t(std::lround(std::clamp(f, 0.f, 1.f) * 255.f)); break;
      case Storage::Bool: out[i] = uint8_t(std::lround(std::clamp(f, 0.f, 255.f))); break;
      case Storage::Float: std::memcpy(&out[4 * i], &f, 4); break;
    }
  }
  return out;
}

// One stretch of the output buffer: bytes borrowed from the input or the caller, or owned here.
struct Piece {
  const uint8_t* data;
  size_t size;
  size_t offset;
};

struct Layout {
  std::vector<Piece> pieces;
  std::deque<std::vector<uint8_t>> owned;  // deque: growing it never moves earlier storage
  size_t size = 0;

  size_t add(const uint8_t* data, size_t size_bytes) {
    size_t offset = align4(size);
    pieces.push_back({data, size_bytes, offset});
    size = offset + size_bytes;
    return offset;
  }
};

fs::path absolute_dir(const std::string& dir) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(dir.empty() ? fs::path(".") : fs::path(dir)), ec);
  return ec ? fs::absolute(dir.empty() ? fs::path(".") : fs::path(dir)).lexically_normal() : p;
}

// The whole file at p, or false.
bool read_whole(const fs::path& p, std::vector<uint8_t>* out) {
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  if (ec) return false;
  out->resize(size_t(size));
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (!f) return false;
  const bool ok = std::fread(out->data(), 1, out->size(), f) == out->size();
  std::fclose(f);
  return ok;
}

// The image type by its magic bytes (glTF allows PNG and JPEG; the texture extensions add WebP,
// KTX2 and AVIF); nullptr when it is none of them.
const char* sniff_mime(std::span<const uint8_t> b) {
  auto starts = [&](std::initializer_list<uint8_t> magic, size_t at = 0) {
    if (b.size() < at + magic.size()) return false;
    return std::equal(magic.begin(), magic.end(), b.begin() + at);
  };
  if (starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'})) return "image/png";
  if (starts({0xFF, 0xD8, 0xFF})) return "image/jpeg";
  if (starts({'R', 'I', 'F', 'F'}) && starts({'W', 'E', 'B', 'P'}, 8)) return "image/webp";
  if (starts({0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB})) return "image/ktx2";
  if (starts({'f', 't', 'y', 'p', 'a', 'v', 'i', 'f'}, 4)) return "image/avif";
  return nullptr;
}

uint64_t fnv1a_bytes(std::span<const uint8_t> v) {
  uint64_t h = 1469598103934665603ull;
  for (uint8_t c : v) h = (h ^ c) * 1099511628211ull;
  return h;
}

// The buffer's pieces where they lie, with the zeros that align each to 4 bytes between them.
void write_pieces(OutputFile& f, const Layout& layout) {
  static const uint8_t kZeros[4] = {0, 0, 0, 0};
  std::vector<std::span<const uint8_t>> parts;
  parts.reserve(2 * layout.pieces.size());
  size_t at = 0;
  for (const Piece& p : layout.pieces) {
    if (p.offset > at) parts.emplace_back(kZeros, p.offset - at);
    parts.emplace_back(p.data, p.size);
    at = p.offset + p.size;
  }
  f.write_pieces(parts);
}

void put_u32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
  p[2] = uint8_t(v >> 16);
  p[3] = uint8_t(v >> 24);
}

uint64_t fnv1a(std::span<const float> v) {
  return fnv1a_bytes(std::span<const uint8_t>(reinterpret_cast<const uint8_t*>(v.data()), v.size_bytes()));
}

}  // namespace

Container container_for(const std::string& path, bool embed) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  if (path != "-" && ext == ".gltf") return embed ? Container::GltfEmbedded : Container::Gltf;
  return Container::Glb;
}

std::string depfile_rule(const std::string& target, std::span<const std::string> deps) {
  auto escape = [](const std::string& s) {
    std::string out;
    for (char c : s) {
      if (c == ' ' || c == '#' || c == '\\') out.push_back('\\');
      if (c == '$') out.push_back('$');
      out.push_back(c);
    }
    return out;
  };
  // Appends only: GCC 12 warns falsely (-Wrestrict) on operator+ with a temporary here.
  std::string line = escape(target);
  line += ':';
  for (const std::string& d : deps) {
    line += ' ';
    line += escape(d);
  }
  line += '\n';
  return line;
}

std::string validate(const Document& doc, std::span<const AnimationOut> animations, const WriteOptions& options) {
  const Json* source = animations_of(doc);
  size_t source_count = source ? source->size() : 0;
  std::span<const float> checked_times;
  for (size_t a = 0; a < animations.size(); ++a) {
    const AnimationOut& anim = animations[a];
    std::string place = "animation " + std::to_string(a);
    if (anim.source < 0 || size_t(anim.source) >= source_count) return place + ": no source animation " + std::to_string(anim.source);
    const Json& src = (*source)[size_t(anim.source)];
    size_t src_channels = src.contains("channels") ? src["channels"].size() : 0;
    size_t src_samplers = src.contains("samplers") ? src["samplers"].size() : 0;
    if (anim.channels.empty()) return place + ": no channels (glTF needs at least one)";
    for (const ChannelOut& c : anim.channels) {
      if (c.source_channel < 0 || size_t(c.source_channel) >= src_channels) return place + ": bad source channel";
      if (c.sampler < 0 || size_t(c.sampler) >= anim.samplers.size()) return place + ": bad sampler index";
    }
    for (size_t s = 0; s < anim.samplers.size(); ++s) {
      const SamplerOut& smp = anim.samplers[s];
      std::string sp = place + " sampler " + std::to_string(s);
      if (smp.keep >= 0) {
        if (size_t(smp.keep) >= src_samplers) return sp + ": kept sampler out of range";
        continue;
      }
      const bool cubic = smp.interpolation == Interpolation::CubicSpline;
      if (smp.times.empty()) return sp + ": no keys";
      if (cubic && smp.times.size() < 2) return sp + ": CUBICSPLINE needs at least 2 keys";
      if (smp.width < 1 || smp.width > 4) return sp + ": components per element must be 1 to 4";
      // Samplers of one animation mostly share one timeline: it is checked once.
      const bool checked = smp.times.data() == checked_times.data() && smp.times.size() == checked_times.size();
      for (size_t k = 0; k < smp.times.size() && !checked; ++k) {
        if (!std::isfinite(smp.times[k]) || smp.times[k] < 0) return sp + ": key time is negative or not finite";
        if (k > 0 && !(smp.times[k] > smp.times[k - 1])) return sp + ": key times are not strictly increasing";
      }
      checked_times = smp.times;
      size_t per_key = size_t(smp.width) * (cubic ? 3 : 1);
      if (smp.values.size() % (smp.times.size() * per_key) != 0) return sp + ": output count does not match the keys";
      if (!math::all_finite(smp.values)) return sp + ": output value is not finite";
      if (smp.storage == Storage::Bool) {
        if (smp.interpolation != Interpolation::Step) return sp + ": bool output needs STEP keys";
        for (float v : smp.values)
          if (!(v >= 0 && v <= 255 && v == std::floor(v))) return sp + ": bool output value is not a byte";
      } else if (smp.storage != Storage::Float) {
        if (cubic) return sp + ": normalized integer storage needs LINEAR or STEP keys";
        if (smp.storage == Storage::QuatFilter && (!options.compress_meshopt || smp.width != 4))
          return sp + ": the quaternion filter needs compressed output and quaternions";
        if (smp.storage == Storage::QuatFilter && (smp.filter_bits < 4 || smp.filter_bits > 16))
          return sp + ": the quaternion filter takes 4 to 16 bits";
        bool is_signed = smp.storage == Storage::Short || smp.storage == Storage::Byte || smp.storage == Storage::QuatFilter;
        for (float v : smp.values)
          if (v > 1.f || v < (is_signed ? -1.f : 0.f)) return sp + ": value outside the normalized range";
      }
    }
  }
  return "";
}

namespace {

// Step 1, liveness: which old accessors and bufferViews stay. Everything stays except what only
// old animation samplers used. Under an extension the writer does not know (it might index
// accessors or views) nothing is removed or renumbered: old animation data stays, unreferenced.
struct Liveness {
  std::vector<char> accessors, views;
};

Liveness find_live(const Document& doc, Json& out, std::span<const AnimationOut> animations, const Json& accessors,
                   const Json& views, std::vector<std::string>* notes) {
  const size_t n_acc = accessors.size(), n_view = views.size();
  Liveness live{std::vector<char>(n_acc, 1), std::vector<char>(n_view, 1)};
  bool cautious = false;
  if (const Json* used = child(out, "extensionsUsed"); used && used->is_array())
    for (const Json& e : *used) {
      bool known = false;
      if (e.is_string())
        for (const char* k : kKnownExtensions) known = known || e.get<std::string>() == k;
      if (!known) {
        cautious = true;
        notes->push_back("extension " + e.dump() + " is not known to the writer: old animation data is kept, unreferenced");
      }
    }
  if (cautious) return live;

  const Json* source_anims = animations_of(doc);
  auto mark = [&](const Json& sampler, char value) {
    for (const char* key : {"input", "output"})
      if (sampler.contains(key) && is_int(sampler[key]) && sampler[key].get<int64_t>() >= 0 &&
          size_t(sampler[key].get<int64_t>()) < n_acc)
        live.accessors[size_t(sampler[key].get<int64_t>())] = value;
  };
  if (source_anims) {
    for (const Json& anim : *source_anims)
      if (anim.contains("samplers") && anim["samplers"].is_array())
        for (const Json& s : anim["samplers"]) mark(s, 0);
    for_each_accessor_ref(out, [&](Json& v) {
      int64_t i = v.get<int64_t>();
      if (i >= 0 && size_t(i) < n_acc) live.accessors[size_t(i)] = 1;
    });
    for (const AnimationOut& anim : animations)
      for (const SamplerOut& s : anim.samplers)
        if (s.keep >= 0) mark((*source_anims)[size_t(anim.source)]["samplers"][size_t(s.keep)], 1);
  }

  // A view stays unless only removed accessors used it.
  std::vector<char> used_by_removed(n_view, 0), used_by_kept(n_view, 0);
  for (size_t i = 0; i < n_acc; ++i)
    for_each_view_ref_of_accessor(accessors[i], [&](const Json& v) {
      int64_t b = v.get<int64_t>();
      if (b >= 0 && size_t(b) < n_view) (live.accessors[i] ? used_by_kept : used_by_removed)[size_t(b)] = 1;
    });
  for_each_view_ref_outside_accessors(out, [&](Json& v) {
    int64_t b = v.get<int64_t>();
    if (b >= 0 && size_t(b) < n_view) used_by_kept[size_t(b)] = 1;
  });
  for (size_t b = 0; b < n_view; ++b) live.views[b] = !(used_by_removed[b] && !used_by_kept[b]);
  return live;
}

// Views whose byteStride the spec forbids and that can lose it without a byte moving: every live
// accessor on the view is an inverse-bind-matrix or animation-sampler accessor (glTF 2.0, 3.6.2.4:
// those views must not define byteStride) and the stride is each one's element size (tightly
// packed already). Exporters write such strides (Fox.gltf: 64 for its matrices, 4 and 16 for its
// keys); a file written by us validates even where the animations are kept as they were.
std::vector<char> views_to_unstride(const Document& doc, Json& out, const Json& accessors, const Json& views,
                                    const Liveness& live) {
  const size_t n_acc = accessors.size(), n_view = live.views.size();
  std::vector<char> tight_user(n_acc, 0);  // an IBM or sampler accessor
  auto mark = [&](const Json* index) {
    if (index && is_int(*index) && index->get<int64_t>() >= 0 && size_t(index->get<int64_t>()) < n_acc)
      tight_user[size_t(index->get<int64_t>())] = 1;
  };
  if (Json* skins = child(out, "skins"); skins && skins->is_array())
    for (Json& skin : *skins) mark(child(skin, "inverseBindMatrices"));
  if (const Json* anims = animations_of(doc))
    for (const Json& a : *anims)
      if (const Json* samplers = member(a, "samplers"); samplers && samplers->is_array())
        for (const Json& sm : *samplers) mark(member(sm, "input")), mark(member(sm, "output"));
  auto element_size = [](const Json& acc) -> size_t {
    static const std::pair<const char*, size_t> kTypes[] = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT4", 16}};
    const size_t c = io::component_size(acc.value("componentType", 0));
    const std::string type = acc.value("type", std::string());
    for (const auto& [name, n] : kTypes)
      if (type == name && (n != 16 || c == 4)) return n * c;  // MAT4 of bytes or shorts has padded columns
    return 0;
  };
  std::vector<int> only(n_view, 0);  // 0 unused, 1 only by such accessors at the stride, -1 otherwise
  for (size_t i = 0; i < n_acc; ++i)
    if (live.accessors[i])
      for_each_view_ref_of_accessor(accessors[i], [&](const Json& v) {
        const int64_t b = v.get<int64_t>();
        if (b < 0 || size_t(b) >= n_view) return;
        const Json* stride = member(views[size_t(b)], "byteStride");
        const bool fits = tight_user[i] && stride && is_int(*stride) && stride->get<int64_t>() > 0 &&
                          size_t(stride->get<int64_t>()) == element_size(accessors[i]);
        only[size_t(b)] = fits && only[size_t(b)] >= 0 ? 1 : -1;
      });
  std::vector<char> out_flags(n_view);
  for (size_t b = 0; b < n_view; ++b) out_flags[b] = only[b] == 1;
  return out_flags;
}

// The new accessor and bufferView arrays under construction, and the old -> new index maps.
struct Renumbered {
  Json accessors = Json::array(), views = Json::array();
  std::vector<int64_t> accessor_map, view_map;
  bool compress = false;      // new views through EXT_meshopt_compression
  size_t fallback_size = 0;   // bytes of the fallback buffer (buffer 1) that compressed views stand for
  std::vector<std::string> compressed_with;  // the extensions compressed views carry

  // The uncompressed view's place in the fallback buffer, which holds no data.
  size_t fallback(size_t bytes) {
    const size_t at = align4(fallback_size);
    fallback_size = at + bytes;
    return at;
  }

  // A new tightly packed view (animation accessors may not have a stride): in the buffer, or
  // compressed with its elements of `stride` bytes (QUATERNION filter for filtered quaternions).
  Json new_view(Layout& layout, const uint8_t* data, size_t bytes, size_t stride, bool quaternion_filter) {
    Json view = Json::object();
    if (!compress || bytes == 0 || stride == 0 || stride % 4 != 0 || stride > 256 || bytes % stride != 0) {
      view["buffer"] = 0;
      view["byteOffset"] = layout.add(data, bytes);
      view["byteLength"] = bytes;
      return view;
    }
    std::vector<uint8_t> packed = encode_meshopt_attributes(std::span<const uint8_t>(data, bytes), bytes / stride, stride);
    if (!quaternion_filter && packed.size() + kViewJsonCost >= bytes) {
      view["buffer"] = 0;
      view["byteOffset"] = layout.add(data, bytes);
      view["byteLength"] = bytes;
      return view;
    }
    layout.owned.push_back(std::move(packed));
    Json ext = Json::object();
    ext["buffer"] = 0;
    ext["byteOffset"] = layout.add(layout.owned.back().data(), layout.owned.back().size());
    ext["byteLength"] = layout.owned.back().size();
    ext["byteStride"] = stride;
    ext["count"] = bytes / stride;
    ext["mode"] = "ATTRIBUTES";
    if (quaternion_filter) ext["filter"] = "QUATERNION";
    view["buffer"] = 1;
    view["byteOffset"] = fallback(bytes);
    view["byteLength"] = bytes;
    view["extensions"] = Json::object({{"EXT_meshopt_compression", std::move(ext)}});
    if (std::find(compressed_with.begin(), compressed_with.end(), "EXT_meshopt_compression") == compressed_with.end())
      compressed_with.push_back("EXT_meshopt_compression");
    return view;
  }

  // A new view and accessor over the bytes; returns the accessor's index. Elements are
  // compressed at their own size when that is a multiple of 4, else as 4-byte words.
  int64_t add_accessor(Layout& layout, const uint8_t* data, size_t bytes, size_t count, int components, Storage storage,
                       const Json* min, const Json* max) {
    const size_t element = size_t(components) * component_size(storage);
    const size_t stride = element % 4 == 0 ? element : bytes % 4 == 0 ? 4 : 0;
    Json view = new_view(layout, data, bytes, stride, storage == Storage::QuatFilter);
    const int64_t view_index = int64_t(views.size());
    views.push_back(std::move(view));
    Json acc = Json::object();
    acc["bufferView"] = view_index;
    acc["componentType"] = component_type(storage);
    if (storage != Storage::Float && storage != Storage::Bool) acc["normalized"] = true;
    acc["count"] = count;
    acc["type"] = type_name(components);
    if (min) acc["min"] = *min;
    if (max) acc["max"] = *max;
    accessors.push_back(std::move(acc));
    return int64_t(accessors.size() - 1);
  }
};

// A compressed input view stays compressed: its compressed bytes move into the one buffer, the
// view itself into the fallback buffer (which holds no data). False for a plain view.
bool keep_compressed(const Document& doc, size_t b, Json* view, Layout* layout, Renumbered* r) {
  Json* exts = child(*view, "extensions");
  for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"}) {
    Json* ext = exts ? child(*exts, name) : nullptr;
    if (!ext) continue;
    MeshoptView mv;
    const std::string place = "bufferViews[" + std::to_string(b) + "].extensions." + name;
    if (std::string why = parse_meshopt_view(*ext, &mv); !why.empty()) fail(display_name(doc), place, why);
    if (mv.buffer >= doc.buffers.size() || mv.offset > doc.buffers[mv.buffer].size() ||
        mv.length > doc.buffers[mv.buffer].size() - mv.offset)
      fail(display_name(doc), place, "lies outside its buffer");
    (*ext)["buffer"] = 0;
    (*ext)["byteOffset"] = layout->add(doc.buffers[mv.buffer].data() + mv.offset, mv.length);
    (*view)["buffer"] = 1;
    (*view)["byteOffset"] = r->fallback(view->value("byteLength", size_t(0)));
    if (std::find(r->compressed_with.begin(), r->compressed_with.end(), name) == r->compressed_with.end())
      r->compressed_with.push_back(name);
    return true;
  }
  return false;
}

// Step 2, renumbering: kept views (their bytes laid out in the one buffer) and kept accessors get
// new indices, and every reference outside animations follows.
Renumbered renumber(const Document& doc, Json& out, const Json& accessors, const Json& views, const Liveness& live,
                    Layout* layout, bool compress, WriteResult* result) {
  const size_t n_acc = accessors.size(), n_view = views.size();
  Renumbered r;
  r.compress = compress;
  r.accessor_map.assign(n_acc, -1);
  r.view_map.assign(n_view, -1);
  const std::vector<char> unstride = views_to_unstride(doc, out, accessors, views, live);
  for (size_t b = 0; b < n_view; ++b) {
    if (!live.views[b]) {
      result->removed_buffer_views++;
      continue;
    }
    Json view = views[b];
    if (keep_compressed(doc, b, &view, layout, &r)) {
      r.view_map[b] = int64_t(r.views.size());
      r.views.push_back(std::move(view));
      continue;
    }
    size_t buffer = view.value("buffer", size_t(0));
    size_t offset = view.value("byteOffset", size_t(0));
    size_t length = view.value("byteLength", size_t(0));
    if (buffer >= doc.buffers.size() || offset + length > doc.buffers[buffer].size())
      fail(display_name(doc), "bufferViews[" + std::to_string(b) + "]", "lies outside its buffer");
    size_t at = layout->add(doc.buffers[buffer].data() + offset, length);
    view["buffer"] = 0;
    if (at != 0 || view.contains("byteOffset")) view["byteOffset"] = at;
    if (unstride[b]) {
      result->notes.push_back("bufferViews[" + std::to_string(b) + "]: byteStride " + view["byteStride"].dump() +
                              " dropped (inverse bind matrices and animation keys must be tightly packed; same data)");
      view.erase("byteStride");
    }
    r.view_map[b] = int64_t(r.views.size());
    r.views.push_back(std::move(view));
  }
  auto remap_view = [&](Json& v) {
    int64_t b = v.get<int64_t>();
    if (b >= 0 && size_t(b) < n_view) v = r.view_map[size_t(b)];
  };
  for (size_t i = 0; i < n_acc; ++i) {
    if (!live.accessors[i]) {
      result->removed_accessors++;
      continue;
    }
    Json acc = accessors[i];
    for_each_view_ref_of_accessor(acc, remap_view);
    r.accessor_map[i] = int64_t(r.accessors.size());
    r.accessors.push_back(std::move(acc));
  }
  for_each_accessor_ref(out, [&](Json& v) {
    int64_t i = v.get<int64_t>();
    if (i >= 0 && size_t(i) < n_acc) v = r.accessor_map[size_t(i)];
  });
  for_each_view_ref_outside_accessors(out, remap_view);
  return r;
}

// The new samplers' input accessors: identical arrays found by address, equal copies by content,
// so one timeline per animation is written once.
struct SharedInputs {
  Renumbered* r;
  Layout* layout;
  std::map<uint64_t, std::vector<std::pair<std::span<const float>, int64_t>>> by_hash;
  std::map<std::pair<const float*, size_t>, int64_t> by_address;

  int64_t accessor(std::span<const float> times) {
    if (auto it = by_address.find({times.data(), times.size()}); it != by_address.end()) return it->second;
    const uint64_t h = fnv1a(times);
    int64_t input = -1;
    for (auto& [span, index] : by_hash[h])
      if (span.size() == times.size() && std::memcmp(span.data(), times.data(), times.size_bytes()) == 0) input = index;
    if (input < 0) {
      Json min = Json::array({times.front()}), max = Json::array({times.back()});
      input = r->add_accessor(*layout, reinterpret_cast<const uint8_t*>(times.data()), times.size_bytes(), times.size(), 1,
                              Storage::Float, &min, &max);
      by_hash[h].push_back({times, input});
    }
    by_address[{times.data(), times.size()}] = input;
    return input;
  }
};

// A new sampler's output accessor in its storage: float, normalized integers, or shorts through
// the quaternion filter when that encodes the values back exactly and pays for its view.
int64_t output_accessor(const SamplerOut& s, Renumbered* r, Layout* layout) {
  const uint8_t* data = reinterpret_cast<const uint8_t*>(s.values.data());
  size_t bytes = s.values.size_bytes();
  Storage storage = s.storage;
  if (storage == Storage::QuatFilter) {
    // The values are what the filter decodes to; encoding them again must give them back.
    std::vector<float> again(s.values.begin(), s.values.end());
    std::vector<int16_t> shorts;
    quaternion_filter_round_trip(again, s.filter_bits, &shorts);
    // A stream costs at least 33 bytes and its view's JSON more: a few keys go as plain shorts.
    const std::span<const uint8_t> raw(reinterpret_cast<const uint8_t*>(shorts.data()), shorts.size() * 2);
    const bool pays = encode_meshopt_attributes(raw, shorts.size() / 4, 8).size() + kViewJsonCost < raw.size();
    if (pays && std::memcmp(again.data(), s.values.data(), s.values.size_bytes()) == 0) {
      layout->owned.emplace_back(raw.begin(), raw.end());
      data = layout->owned.back().data();
      bytes = layout->owned.back().size();
    } else {
      storage = Storage::Short;  // plain normalized shorts of the same values
    }
  }
  if (storage != Storage::Float && storage != Storage::QuatFilter) {
    layout->owned.push_back(quantize(s.values, storage));
    data = layout->owned.back().data();
    bytes = layout->owned.back().size();
  }
  return r->add_accessor(*layout, data, bytes, s.values.size() / size_t(s.width), s.width, storage, nullptr, nullptr);
}

// Step 3, the new animations: kept samplers renumbered, new key data laid out with shared inputs.
// Normalized rotation and weights outputs need no extension: glTF 2.0 3.11 allows them.
Json add_animations(const Document& doc, std::span<const AnimationOut> animations, Renumbered* r, Layout* layout) {
  const Json* source_anims = animations_of(doc);
  const size_t n_acc = r->accessor_map.size();
  SharedInputs inputs{r, layout, {}, {}};
  Json new_anims = Json::array();
  for (const AnimationOut& anim : animations) {
    const Json& src = (*source_anims)[size_t(anim.source)];
    Json a = src;
    Json samplers = Json::array(), channels = Json::array();
    for (const SamplerOut& s : anim.samplers) {
      if (s.keep >= 0) {
        Json smp = src["samplers"][size_t(s.keep)];
        for (const char* key : {"input", "output"})
          if (smp.contains(key) && is_int(smp[key]))
            if (const int64_t i = smp[key].get<int64_t>(); i >= 0 && size_t(i) < n_acc) smp[key] = r->accessor_map[size_t(i)];
        samplers.push_back(std::move(smp));
        continue;
      }
      Json smp = Json::object();
      smp["input"] = inputs.accessor(s.times);
      smp["interpolation"] = interpolation_name(s.interpolation);
      smp["output"] = output_accessor(s, r, layout);
      samplers.push_back(std::move(smp));
    }
    for (const ChannelOut& c : anim.channels) {
      Json ch = src["channels"][size_t(c.source_channel)];
      ch["sampler"] = c.sampler;
      channels.push_back(std::move(ch));
    }
    a["channels"] = std::move(channels);
    a["samplers"] = std::move(samplers);
    new_anims.push_back(std::move(a));
  }
  return new_anims;
}

// An image file a .gltf output needs beside it.
struct ImageCopy {
  std::string to;
  std::vector<uint8_t> bytes;
};

// The bytes of images[i]'s URI (a data URI, or a file beside the source), or false.
bool image_bytes(const Document& doc, const std::string& uri, std::vector<uint8_t>* out, std::string* mime) {
  if (is_data_uri(uri)) {
    const size_t comma = uri.find(',');
    if (comma == std::string::npos || uri.compare(comma - 7, 7, ";base64") != 0) return false;
    *mime = uri.substr(5, uri.find_first_of(";,", 5) - 5);
    return base64_decode(std::string_view(uri).substr(comma + 1), out);
  }
  std::string decoded;
  if (has_scheme(uri) || !percent_decode(uri, &decoded)) return false;
  const fs::path p = fs::path(decoded).is_absolute() ? fs::path(decoded) : fs::path(doc.base_dir) / decoded;
  return read_whole(p, out);
}

// Step 4, images. A GLB (and an embedded .gltf) carries every image in its buffer, so it stands
// alone; the bytes are the source's, unchanged. A .gltf keeps its images as URIs: beside its
// source they stay as they are; in another folder each relative image is copied to the same
// relative place beside the output (a different file already there gets a name with the
// content's hash), so gltf-bake and every viewer read the output without leaving its folder.
void place_images(const Document& doc, Json& out, Renumbered* r, Layout* layout, const WriteOptions& options,
                  const fs::path& out_dir, std::vector<ImageCopy>* copies, std::vector<std::string>* notes) {
  Json* images = child(out, "images");
  if (!images || !images->is_array()) return;
  const fs::path from = absolute_dir(doc.base_dir);
  std::map<std::string, std::string> copied;  // source URI -> URI in the output
  for (size_t i = 0; i < images->size(); ++i) {
    Json& image = (*images)[i];
    Json* uri = child(image, "uri");
    if (!uri || !uri->is_string()) continue;
    const std::string u = uri->get<std::string>(), place = "images[" + std::to_string(i) + "]";
    std::string decoded;
    if (options.container != Container::Gltf) {
      std::vector<uint8_t> bytes;
      std::string mime = image.value("mimeType", std::string());
      if (!image_bytes(doc, u, &bytes, &mime)) {
        notes->push_back(place + ": " + u.substr(0, 64) + " cannot be read; kept as a URI");
        continue;
      }
      if (const char* sniffed = sniff_mime(bytes); sniffed && mime.rfind("image/", 0) != 0) mime = sniffed;
      if (mime.rfind("image/", 0) != 0) {
        notes->push_back(place + ": not a PNG, JPEG, WebP, KTX2 or AVIF image; kept as a URI");
        continue;
      }
      layout->owned.push_back(std::move(bytes));
      Json view = Json::object();
      view["buffer"] = 0;
      view["byteOffset"] = layout->add(layout->owned.back().data(), layout->owned.back().size());
      view["byteLength"] = layout->owned.back().size();
      r->views.push_back(std::move(view));
      image.erase("uri");
      image["bufferView"] = r->views.size() - 1;
      image["mimeType"] = mime;
      continue;
    }
    if (is_data_uri(u) || has_scheme(u) || !percent_decode(u, &decoded) || fs::path(decoded).is_absolute()) continue;
    if (from == out_dir) continue;
    const fs::path rel = fs::path(decoded).lexically_normal();
    if (rel.empty() || *rel.begin() == "..") {
      // An external image (read with --allow-external-uris): named from the output's folder.
      *uri = percent_encode_path((from / rel).lexically_normal().lexically_relative(out_dir).generic_string());
      continue;
    }
    if (auto it = copied.find(u); it != copied.end()) {
      *uri = it->second;
      continue;
    }
    ImageCopy copy;
    if (!read_whole(from / rel, &copy.bytes)) {
      notes->push_back(place + ": " + u + " cannot be read; its URI is kept");
      continue;
    }
    fs::path to = rel;
    std::vector<uint8_t> there;
    if (read_whole(out_dir / to, &there) && there != copy.bytes) {
      char hash[17];
      std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(fnv1a_bytes(copy.bytes)));
      to = rel.parent_path() / (rel.stem().string() + "-" + std::string(hash, 8) + rel.extension().string());
    }
    copied[u] = *uri = percent_encode_path(to.generic_string());
    copy.to = (out_dir / to).string();
    if (!read_whole(copy.to, &there) || there != copy.bytes) copies->push_back(std::move(copy));
  }
}

// Step 5, the document: new arrays in (empty ones left out: glTF forbids them), extensions,
// image URIs that keep resolving from the output's folder, the one buffer, the generator.
// Returns the .bin file name for a .gltf with its buffer beside it.
std::string finish_document(Json& out, Renumbered&& r, Json&& animations, const Layout& layout, const std::string& path,
                            const WriteOptions& options) {
  auto set_or_erase = [&](const char* key, Json&& value) {
    if (value.empty()) {
      out.erase(key);
    } else {
      out[key] = std::move(value);
    }
  };
  set_or_erase("accessors", std::move(r.accessors));
  set_or_erase("bufferViews", std::move(r.views));
  set_or_erase("animations", std::move(animations));

  const fs::path out_abs = path == "-" ? fs::current_path() : fs::absolute(path);
  std::string bin_name;
  Json buffer = Json::object();
  if (Json* old = child(out, "buffers"); old && old->is_array() && !old->empty())
    if ((*old)[0].contains("name")) buffer["name"] = (*old)[0]["name"];
  buffer["byteLength"] = layout.size;
  if (options.container == Container::Gltf) {
    bin_name = out_abs.stem().string() + ".bin";
    buffer["uri"] = percent_encode_path(bin_name);
  } else if (options.container == Container::GltfEmbedded) {
    std::vector<uint8_t> bytes(layout.size, 0);
    for (const Piece& p : layout.pieces)
      if (p.size) std::memcpy(bytes.data() + p.offset, p.data, p.size);
    buffer["uri"] = "data:application/octet-stream;base64," + base64_encode(bytes);
  }
  if (layout.size > 0) {
    out["buffers"] = Json::array({std::move(buffer)});
  } else {
    out.erase("buffers");
  }
  if (r.fallback_size == 0)  // no view stays compressed: a player needs no meshopt decoder
    for (const char* key : {"extensionsUsed", "extensionsRequired"})
      if (Json* list = child(out, key); list && list->is_array()) {
        for (const char* name : kMeshoptExtensions) list->erase(std::remove(list->begin(), list->end(), Json(name)), list->end());
        if (list->empty()) out.erase(key);
      }
  if (r.fallback_size > 0) {
    // The buffer compressed views stand for; it holds no data, so the extension is required.
    Json fallback = {{"byteLength", r.fallback_size}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}};
    out["buffers"].push_back(std::move(fallback));
    std::vector<std::string> names = r.compressed_with;
    if (std::find(names.begin(), names.end(), "EXT_meshopt_compression") == names.end()) names.push_back("EXT_meshopt_compression");
    for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
      Json& list = out[key];
      if (!list.is_array()) list = Json::array();
      for (const std::string& n : names)
        if (std::find(list.begin(), list.end(), Json(n)) == list.end()) list.push_back(n);
    }
  }
  if (!out.contains("asset") || !out["asset"].is_object()) out["asset"] = Json::object({{"version", "2.0"}});
  out["asset"]["generator"] = options.generator;
  return bin_name;
}

// Step 6, the container: a GLB (header, JSON chunk, BIN chunk), or a .gltf with its .bin beside
// it (the .bin renamed into place first, so the .gltf never names a missing buffer).
void write_container(const std::string& text, const Layout& layout, const std::string& path, const std::string& bin_name,
                     const WriteOptions& options, WriteResult* result) {
  if (options.container == Container::Glb) {
    const size_t json_len = align4(text.size()), bin_len = align4(layout.size);
    const size_t total = 12 + 8 + json_len + (layout.size > 0 ? 8 + bin_len : 0);
    if (total > 0xFFFFFFFFu) fail(path, "", "the GLB would exceed 4 GiB");
    OutputFile f(path);
    uint8_t header[20];
    put_u32(header, 0x46546C67);  // "glTF"
    put_u32(header + 4, 2);
    put_u32(header + 8, uint32_t(total));
    put_u32(header + 12, uint32_t(json_len));
    put_u32(header + 16, 0x4E4F534A);  // "JSON"
    f.write(header, 20);
    f.write(text.data(), text.size());
    f.fill(json_len - text.size(), ' ');
    if (layout.size > 0) {
      put_u32(header, uint32_t(bin_len));
      put_u32(header + 4, 0x004E4942);  // "BIN\0"
      f.write(header, 8);
      write_pieces(f, layout);
      f.fill(bin_len - layout.size);
    }
    f.sync();
    f.commit();
    result->files.push_back(path);
    result->bytes = total;
    return;
  }
  std::unique_ptr<OutputFile> bin;
  if (options.container == Container::Gltf && layout.size > 0) {
    bin = std::make_unique<OutputFile>((fs::absolute(path).parent_path() / bin_name).string());
    write_pieces(*bin, layout);
    bin->sync();
  }
  OutputFile f(path);
  f.write(text.data(), text.size());
  f.sync();
  if (bin) {
    bin->commit();
    result->files.push_back(bin->path);
  }
  f.commit();
  result->files.insert(result->files.begin(), path);
  result->bytes = text.size();
}

}  // namespace

WriteResult write(const Document& doc, std::span<const AnimationOut> animations, const std::string& path,
                  const WriteOptions& options) {
  if (std::string problem = validate(doc, animations, options); !problem.empty()) fail(path, "", "internal: " + problem);
  WriteResult result;
  Json out = doc.json;
  out.erase("animations");
  static const Json kNone = Json::array();
  const Json* acc = child(out, "accessors");
  const Json* views = child(out, "bufferViews");
  const Json& accessors = acc && acc->is_array() ? *acc : kNone;
  const Json& view_list = views && views->is_array() ? *views : kNone;

  const Liveness live = find_live(doc, out, animations, accessors, view_list, &result.notes);
  Layout layout;
  Renumbered r = renumber(doc, out, accessors, view_list, live, &layout, options.compress_meshopt, &result);
  Json new_animations = add_animations(doc, animations, &r, &layout);
  const fs::path out_dir = absolute_dir(path == "-" ? "." : fs::absolute(path).parent_path().string());
  std::vector<ImageCopy> copies;
  place_images(doc, out, &r, &layout, options, out_dir, &copies, &result.notes);
  const std::string bin_name = finish_document(out, std::move(r), std::move(new_animations), layout, path, options);

  std::string text;
  try {
    text = options.container == Container::Glb ? out.dump() : out.dump(2) + "\n";
  } catch (const std::exception& e) {
    fail(path, "", std::string("cannot serialize the JSON: ") + e.what());
  }
  // Images first, so the .gltf never names a file that is not there yet.
  for (const ImageCopy& c : copies) {
    std::error_code ec;
    fs::create_directories(fs::path(c.to).parent_path(), ec);
    write_file_atomic(c.to, c.bytes);
    result.files.push_back(c.to);
  }
  write_container(text, layout, path, bin_name, options, &result);
  return result;
}

}  // namespace io
