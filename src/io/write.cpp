// The glTF writer: edits the loaded JSON (animations, their accessors and views), lays every kept
// bufferView and the new key data out in one buffer, and streams the file through an atomic rename.
#include "io/write.h"

#include "io/uri.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <map>
#include <set>

#include "io/error.h"

namespace fs = std::filesystem;

namespace io {

namespace {

constexpr int kFloat = 5126, kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123;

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
};

size_t align4(size_t n) { return (n + 3) & ~size_t(3); }

bool is_int(const Json& j) { return j.is_number_integer() || j.is_number_unsigned(); }

Json* child(Json& j, const char* key) {
  if (!j.is_object()) return nullptr;
  auto it = j.find(key);
  return it == j.end() ? nullptr : &*it;
}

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

template <class F>
void for_each_view_ref_of_accessor(Json& accessor, F&& f) {
  if (Json* v = child(accessor, "bufferView"); v && is_int(*v)) f(*v);
  if (Json* sparse = child(accessor, "sparse")) {
    if (Json* idx = child(*sparse, "indices"))
      if (Json* v = child(*idx, "bufferView"); v && is_int(*v)) f(*v);
    if (Json* val = child(*sparse, "values"))
      if (Json* v = child(*val, "bufferView"); v && is_int(*v)) f(*v);
  }
}

const Json* animations_of(const Document& doc) {
  auto it = doc.json.find("animations");
  return it != doc.json.end() && it->is_array() ? &*it : nullptr;
}

int component_type(Storage s) {
  switch (s) {
    case Storage::Float: return kFloat;
    case Storage::Short: return kShort;
    case Storage::UnsignedShort: return kUnsignedShort;
    case Storage::Byte: return kByte;
    case Storage::UnsignedByte: return kUnsignedByte;
  }
  return kFloat;
}

size_t component_size(Storage s) {
  switch (s) {
    case Storage::Float: return 4;
    case Storage::Short: case Storage::UnsignedShort: return 2;
    case Storage::Byte: case Storage::UnsignedByte: return 1;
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
      case Storage::Short: {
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

// Relative image URIs keep naming the same file when the output lands in another folder.
void rebase_image_uris(Json& root, const std::string& from_dir, const fs::path& to_dir) {
  Json* images = child(root, "images");
  if (!images || !images->is_array()) return;
  fs::path from = absolute_dir(from_dir);
  if (from == to_dir) return;
  for (Json& image : *images) {
    Json* uri = child(image, "uri");
    if (!uri || !uri->is_string()) continue;
    std::string u = uri->get<std::string>(), decoded;
    if (u.rfind("data:", 0) == 0 || has_scheme(u) || !percent_decode(u, &decoded) || fs::path(decoded).is_absolute())
      continue;
    fs::path target = (from / decoded).lexically_normal();
    *uri = percent_encode_path(target.lexically_relative(to_dir).generic_string());
  }
}


// A file being written: a temporary beside the target until commit() renames it into place.
struct TempFile {
  std::string path, tmp;
  int fd = -1;
  bool to_stdout = false;

  explicit TempFile(const std::string& target) : path(target) {
    if (target == "-") {
      to_stdout = true;
      fd = 1;
      return;
    }
    fs::path p(target);
    fs::path dir = p.parent_path();
    std::string name = p.filename().string();
    if (name.empty()) fail(target, "", "is not a file name");
    tmp = ((dir.empty() ? fs::path(".") : dir) / ("." + name + ".tmp-XXXXXX")).string();
    fd = ::mkstemp(tmp.data());
    if (fd < 0) {
      tmp.clear();
      fail(target, "", std::string("cannot create a temporary file beside it: ") + std::strerror(errno));
    }
    mode_t mask = ::umask(0);
    ::umask(mask);
    ::fchmod(fd, 0666 & ~mask);
  }
  ~TempFile() {
    if (!to_stdout && fd >= 0) ::close(fd);
    if (!tmp.empty()) ::unlink(tmp.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  void write(const void* data, size_t size) {
    const char* p = static_cast<const char*>(data);
    while (size > 0) {
      ssize_t n = ::write(fd, p, size);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail(path, "", std::string("write failed: ") + std::strerror(errno));
      }
      p += n;
      size -= size_t(n);
    }
  }
  void zeros(size_t n, char c = 0) {
    char pad[8];
    std::memset(pad, c, sizeof pad);
    while (n > 0) {
      size_t k = std::min(n, sizeof pad);
      write(pad, k);
      n -= k;
    }
  }
  // Data reaches the disk before the name does, so a crash leaves the old file or the new one.
  void sync() {
    if (to_stdout) return;
    if (::fsync(fd) != 0) fail(path, "", std::string("fsync failed: ") + std::strerror(errno));
  }
  void commit() {
    if (to_stdout) return;
    if (::close(fd) != 0) {
      fd = -1;
      fail(path, "", std::string("close failed: ") + std::strerror(errno));
    }
    fd = -1;
    if (::rename(tmp.c_str(), path.c_str()) != 0) fail(path, "", std::string("cannot replace: ") + std::strerror(errno));
    tmp.clear();
  }
};

void write_pieces(TempFile& f, const Layout& layout) {
  size_t at = 0;
  for (const Piece& p : layout.pieces) {
    f.zeros(p.offset - at);
    f.write(p.data, p.size);
    at = p.offset + p.size;
  }
}

void put_u32(uint8_t* p, uint32_t v) {
  p[0] = uint8_t(v);
  p[1] = uint8_t(v >> 8);
  p[2] = uint8_t(v >> 16);
  p[3] = uint8_t(v >> 24);
}

uint64_t fnv1a(std::span<const float> v) {
  uint64_t h = 1469598103934665603ull;
  const uint8_t* p = reinterpret_cast<const uint8_t*>(v.data());
  for (size_t i = 0; i < v.size_bytes(); ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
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

void write_file_atomic(const std::string& path, std::span<const uint8_t> bytes) {
  TempFile f(path);
  f.write(bytes.data(), bytes.size());
  f.sync();
  f.commit();
}

std::string validate(const Document& doc, std::span<const AnimationOut> animations, const WriteOptions&) {
  const Json* source = animations_of(doc);
  size_t source_count = source ? source->size() : 0;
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
      std::string interp = smp.interpolation ? smp.interpolation : "";
      bool cubic = interp == "CUBICSPLINE";
      if (interp != "LINEAR" && interp != "STEP" && !cubic) return sp + ": unknown interpolation " + interp;
      if (smp.times.empty()) return sp + ": no keys";
      if (cubic && smp.times.size() < 2) return sp + ": CUBICSPLINE needs at least 2 keys";
      if (smp.width < 1 || smp.width > 4) return sp + ": components per element must be 1 to 4";
      for (size_t k = 0; k < smp.times.size(); ++k) {
        if (!std::isfinite(smp.times[k]) || smp.times[k] < 0) return sp + ": key time is negative or not finite";
        if (k > 0 && !(smp.times[k] > smp.times[k - 1])) return sp + ": key times are not strictly increasing";
      }
      size_t per_key = size_t(smp.width) * (cubic ? 3 : 1);
      if (smp.values.size() % (smp.times.size() * per_key) != 0) return sp + ": output count does not match the keys";
      // Exponent bits all ones: infinite or NaN. Integer OR without early exit, so it vectorizes.
      uint32_t non_finite = 0;
      for (float v : smp.values) {
        uint32_t bits;
        std::memcpy(&bits, &v, 4);
        non_finite |= uint32_t((bits & 0x7f800000u) == 0x7f800000u);
      }
      if (non_finite) return sp + ": output value is not finite";
      if (smp.storage != Storage::Float) {
        if (cubic) return sp + ": normalized integer storage needs LINEAR or STEP keys";
        bool is_signed = smp.storage == Storage::Short || smp.storage == Storage::Byte;
        for (float v : smp.values)
          if (v > 1.f || v < (is_signed ? -1.f : 0.f)) return sp + ": value outside the normalized range";
      }
    }
  }
  return "";
}

WriteResult write(const Document& doc, std::span<const AnimationOut> animations, const std::string& path,
                  const WriteOptions& options) {
  std::string problem = validate(doc, animations, options);
  if (!problem.empty()) fail(path, "", "internal: " + problem);

  WriteResult result;
  Json out = doc.json;
  out.erase("animations");
  const Json* source_anims = animations_of(doc);

  Json empty_array = Json::array();
  Json& accessors = out.contains("accessors") && out["accessors"].is_array() ? out["accessors"] : empty_array;
  Json& views = out.contains("bufferViews") && out["bufferViews"].is_array() ? out["bufferViews"] : empty_array;
  size_t n_acc = accessors.size(), n_view = views.size();

  // Cautious mode: an extension we do not know might index accessors or views; then nothing is
  // renumbered and old animation data stays in the file, unreferenced.
  bool cautious = false;
  if (const Json* used = child(out, "extensionsUsed"); used && used->is_array())
    for (const Json& e : *used) {
      bool known = false;
      if (e.is_string())
        for (const char* k : kKnownExtensions) known = known || e.get<std::string>() == k;
      if (!known) {
        cautious = true;
        result.notes.push_back("extension " + e.dump() + " is not known to the writer: old animation data is kept, unreferenced");
      }
    }

  // Which accessors stay: everything except accessors that only old animation samplers used.
  std::vector<char> keep_acc(n_acc, 1);
  if (!cautious && source_anims) {
    for (const Json& anim : *source_anims)
      if (anim.contains("samplers") && anim["samplers"].is_array())
        for (const Json& s : anim["samplers"])
          for (const char* key : {"input", "output"})
            if (s.contains(key) && is_int(s[key]) && s[key].get<int64_t>() >= 0 && size_t(s[key].get<int64_t>()) < n_acc)
              keep_acc[size_t(s[key].get<int64_t>())] = 0;
    for_each_accessor_ref(out, [&](Json& v) {
      int64_t i = v.get<int64_t>();
      if (i >= 0 && size_t(i) < n_acc) keep_acc[size_t(i)] = 1;
    });
    for (const AnimationOut& anim : animations)
      for (const SamplerOut& s : anim.samplers)
        if (s.keep >= 0) {
          const Json& src = (*source_anims)[size_t(anim.source)]["samplers"][size_t(s.keep)];
          for (const char* key : {"input", "output"})
            if (src.contains(key) && is_int(src[key]) && src[key].get<int64_t>() >= 0 && size_t(src[key].get<int64_t>()) < n_acc)
              keep_acc[size_t(src[key].get<int64_t>())] = 1;
        }
  }

  // Which views stay: all but those that only removed accessors used.
  std::vector<char> keep_view(n_view, 1);
  if (!cautious) {
    std::vector<char> used_by_removed(n_view, 0), used_by_kept(n_view, 0);
    for (size_t i = 0; i < n_acc; ++i)
      for_each_view_ref_of_accessor(accessors[i], [&](Json& v) {
        int64_t b = v.get<int64_t>();
        if (b >= 0 && size_t(b) < n_view) (keep_acc[i] ? used_by_kept : used_by_removed)[size_t(b)] = 1;
      });
    for_each_view_ref_outside_accessors(out, [&](Json& v) {
      int64_t b = v.get<int64_t>();
      if (b >= 0 && size_t(b) < n_view) used_by_kept[size_t(b)] = 1;
    });
    for (size_t b = 0; b < n_view; ++b) keep_view[b] = !(used_by_removed[b] && !used_by_kept[b]);
  }

  std::vector<int64_t> acc_map(n_acc, -1), view_map(n_view, -1);
  Json new_accessors = Json::array(), new_views = Json::array();
  Layout layout;

  // Views used only by skins' inverse bind matrices must not have byteStride (validator error
  // SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE); a stride of exactly 64 bytes means the same data without it.
  std::vector<int> ibm_only(n_view, 0);
  {
    std::vector<char> ibm_acc(n_acc, 0);
    if (Json* skins = child(out, "skins"); skins && skins->is_array())
      for (Json& skin : *skins)
        if (Json* ibm = child(skin, "inverseBindMatrices"); ibm && is_int(*ibm) && ibm->get<int64_t>() >= 0 &&
                                                          size_t(ibm->get<int64_t>()) < n_acc)
          ibm_acc[size_t(ibm->get<int64_t>())] = 1;
    for (size_t i = 0; i < n_acc; ++i)
      if (keep_acc[i])
        for_each_view_ref_of_accessor(accessors[i], [&](Json& v) {
          int64_t b = v.get<int64_t>();
          if (b >= 0 && size_t(b) < n_view) ibm_only[size_t(b)] = ibm_acc[i] && ibm_only[size_t(b)] >= 0 ? 1 : -1;
        });
  }

  for (size_t b = 0; b < n_view; ++b) {
    if (!keep_view[b]) {
      result.removed_buffer_views++;
      continue;
    }
    Json view = views[b];
    if (view.contains("extensions") && view["extensions"].contains("EXT_meshopt_compression"))
      fail(display_name(doc), "bufferViews[" + std::to_string(b) + "]", "EXT_meshopt_compression is not supported by the writer yet");
    size_t buffer = view.value("buffer", size_t(0));
    size_t offset = view.value("byteOffset", size_t(0));
    size_t length = view.value("byteLength", size_t(0));
    if (buffer >= doc.buffers.size() || offset + length > doc.buffers[buffer].size())
      fail(display_name(doc), "bufferViews[" + std::to_string(b) + "]", "lies outside its buffer");
    size_t at = layout.add(doc.buffers[buffer].data() + offset, length);
    view["buffer"] = 0;
    if (at == 0 && !view.contains("byteOffset")) {
    } else {
      view["byteOffset"] = at;
    }
    if (ibm_only[b] == 1 && view.contains("byteStride") && view["byteStride"] == 64) {
      view.erase("byteStride");
      result.notes.push_back("bufferViews[" + std::to_string(b) +
                             "]: byteStride 64 dropped (inverse bind matrices must be tightly packed; same data)");
    }
    view_map[b] = int64_t(new_views.size());
    new_views.push_back(std::move(view));
  }

  for (size_t i = 0; i < n_acc; ++i) {
    if (!keep_acc[i]) {
      result.removed_accessors++;
      continue;
    }
    Json acc = accessors[i];
    for_each_view_ref_of_accessor(acc, [&](Json& v) {
      int64_t b = v.get<int64_t>();
      if (b >= 0 && size_t(b) < n_view) v = view_map[size_t(b)];
    });
    acc_map[i] = int64_t(new_accessors.size());
    new_accessors.push_back(std::move(acc));
  }

  auto remap_acc = [&](Json& v) {
    int64_t i = v.get<int64_t>();
    if (i >= 0 && size_t(i) < n_acc) v = acc_map[i];
  };
  for_each_accessor_ref(out, remap_acc);
  for_each_view_ref_outside_accessors(out, [&](Json& v) {
    int64_t b = v.get<int64_t>();
    if (b >= 0 && size_t(b) < n_view) v = view_map[size_t(b)];
  });

  // New key data: one tightly packed view per accessor (animation accessors may not have a stride),
  // identical input arrays shared, so one timeline per animation is written once.
  bool quantized = false;
  std::map<uint64_t, std::vector<std::pair<std::span<const float>, int64_t>>> inputs_seen;
  std::map<std::pair<const float*, size_t>, int64_t> inputs_by_address;
  auto add_accessor = [&](const uint8_t* data, size_t bytes, size_t count, int components, Storage storage,
                          const Json* min, const Json* max) {
    Json view = Json::object();
    view["buffer"] = 0;
    view["byteOffset"] = layout.add(data, bytes);
    view["byteLength"] = bytes;
    int64_t view_index = int64_t(new_views.size());
    new_views.push_back(std::move(view));
    Json acc = Json::object();
    acc["bufferView"] = view_index;
    acc["componentType"] = component_type(storage);
    if (storage != Storage::Float) acc["normalized"] = true;
    acc["count"] = count;
    acc["type"] = type_name(components);
    if (min) acc["min"] = *min;
    if (max) acc["max"] = *max;
    new_accessors.push_back(std::move(acc));
    return int64_t(new_accessors.size() - 1);
  };

  Json new_anims = Json::array();
  for (const AnimationOut& anim : animations) {
    const Json& src = (*source_anims)[size_t(anim.source)];
    Json a = src;
    Json samplers = Json::array(), channels = Json::array();
    for (const SamplerOut& s : anim.samplers) {
      if (s.keep >= 0) {
        Json smp = src["samplers"][size_t(s.keep)];
        for (const char* key : {"input", "output"})
          if (smp.contains(key) && is_int(smp[key])) remap_acc(smp[key]);
        samplers.push_back(std::move(smp));
        continue;
      }
      int64_t input = -1;
      // The same array (one timeline per animation) is found by address; equal copies by content.
      if (auto it = inputs_by_address.find({s.times.data(), s.times.size()}); it != inputs_by_address.end())
        input = it->second;
      uint64_t h = input < 0 ? fnv1a(s.times) : 0;
      if (input < 0)
        for (auto& [span, index] : inputs_seen[h])
          if (span.size() == s.times.size() && std::memcmp(span.data(), s.times.data(), s.times.size_bytes()) == 0)
            input = index;
      if (input >= 0) inputs_by_address[{s.times.data(), s.times.size()}] = input;
      if (input < 0) {
        Json min = Json::array({s.times.front()}), max = Json::array({s.times.back()});
        input = add_accessor(reinterpret_cast<const uint8_t*>(s.times.data()), s.times.size_bytes(), s.times.size(), 1,
                             Storage::Float, &min, &max);
        inputs_seen[h].push_back({s.times, input});
        inputs_by_address[{s.times.data(), s.times.size()}] = input;
      }
      const uint8_t* data = reinterpret_cast<const uint8_t*>(s.values.data());
      size_t bytes = s.values.size_bytes();
      if (s.storage != Storage::Float) {
        layout.owned.push_back(quantize(s.values, s.storage));
        data = layout.owned.back().data();
        bytes = layout.owned.back().size();
        quantized = true;
      }
      int64_t output = add_accessor(data, bytes, s.values.size() / size_t(s.width), s.width, s.storage, nullptr, nullptr);
      Json smp = Json::object();
      smp["input"] = input;
      smp["interpolation"] = s.interpolation;
      smp["output"] = output;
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

  if (quantized) {
    for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
      Json& list = out[key];
      if (!list.is_array()) list = Json::array();
      if (std::find(list.begin(), list.end(), Json("KHR_mesh_quantization")) == list.end()) list.push_back("KHR_mesh_quantization");
    }
  }

  // Assemble the document; empty arrays are left out (glTF forbids them).
  auto set_or_erase = [&](const char* key, Json&& value) {
    if (value.empty()) {
      out.erase(key);
    } else {
      out[key] = std::move(value);
    }
  };
  set_or_erase("accessors", std::move(new_accessors));
  set_or_erase("bufferViews", std::move(new_views));
  set_or_erase("animations", std::move(new_anims));

  fs::path out_abs = path == "-" ? fs::current_path() : fs::absolute(path);
  fs::path out_dir = path == "-" ? absolute_dir(".") : absolute_dir(out_abs.parent_path().string());
  rebase_image_uris(out, doc.base_dir, out_dir);

  std::string bin_name;
  Json buffer = Json::object();
  if (Json* old = child(out, "buffers"); old && old->is_array() && !old->empty()) {
    if ((*old)[0].contains("name")) buffer["name"] = (*old)[0]["name"];
  }
  buffer["byteLength"] = layout.size;
  std::string embedded;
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

  if (!out.contains("asset") || !out["asset"].is_object()) out["asset"] = Json::object({{"version", "2.0"}});
  out["asset"]["generator"] = options.generator;

  std::string text;
  try {
    text = options.container == Container::Glb ? out.dump() : out.dump(2) + "\n";
  } catch (const std::exception& e) {
    fail(path, "", std::string("cannot serialize the JSON: ") + e.what());
  }

  if (options.container == Container::Glb) {
    size_t json_len = align4(text.size()), bin_len = align4(layout.size);
    size_t total = 12 + 8 + json_len + (layout.size > 0 ? 8 + bin_len : 0);
    if (total > 0xFFFFFFFFu) fail(path, "", "the GLB would exceed 4 GiB");
    TempFile f(path);
    uint8_t header[20];
    put_u32(header, 0x46546C67);
    put_u32(header + 4, 2);
    put_u32(header + 8, uint32_t(total));
    put_u32(header + 12, uint32_t(json_len));
    put_u32(header + 16, 0x4E4F534A);
    f.write(header, 20);
    f.write(text.data(), text.size());
    f.zeros(json_len - text.size(), ' ');
    if (layout.size > 0) {
      put_u32(header, uint32_t(bin_len));
      put_u32(header + 4, 0x004E4942);
      f.write(header, 8);
      write_pieces(f, layout);
      f.zeros(bin_len - layout.size);
    }
    f.sync();
    f.commit();
    result.files.push_back(path);
    result.bytes = total;
  } else {
    std::unique_ptr<TempFile> bin;
    if (options.container == Container::Gltf && layout.size > 0) {
      std::string bin_path = (out_abs.parent_path() / bin_name).string();
      bin = std::make_unique<TempFile>(bin_path);
      write_pieces(*bin, layout);
      bin->sync();
    }
    TempFile f(path);
    f.write(text.data(), text.size());
    f.sync();
    if (bin) {
      bin->commit();
      result.files.push_back(bin->path);
    }
    f.commit();
    result.files.insert(result.files.begin(), path);
    result.bytes = text.size();
  }
  return result;
}

}  // namespace io
