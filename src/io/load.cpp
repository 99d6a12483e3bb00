// Reading a glTF asset: the file (or stdin), the GLB container, the JSON, every buffer, and, on
// request, tinygltf's model for meshes. Every size and index is checked before it is used, so a
// malformed file gets one clear line instead of a crash or a huge allocation.
#include <tiny_gltf.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <draco/compression/decode.h>

#include "io/document.h"
#include "io/error.h"
#include "io/json_util.h"
#include "io/uri.h"

namespace fs = std::filesystem;

namespace io {

namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942;   // "BIN\0"

uint32_t read_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

std::vector<uint8_t> read_stream(FILE* f, const std::string& shown) {
  std::vector<uint8_t> bytes;
  uint8_t chunk[1 << 16];
  size_t got;
  while ((got = std::fread(chunk, 1, sizeof chunk, f)) > 0) bytes.insert(bytes.end(), chunk, chunk + got);
  if (std::ferror(f)) fail(shown, "", "read error");
  return bytes;
}

// The file's bytes and what keeps them alive. A regular file is mapped read-only: the loader and
// the writer only ever read the input, and a mapping spares zero-filling and copying a large
// file (a tenth of a 46 MiB bake). Anything else (stdin, a pipe) is read into memory.
std::span<const uint8_t> read_file(const std::string& path, const std::string& shown, std::shared_ptr<const void>* keep,
                                   size_t limit = SIZE_MAX) {
  if (path == "-") {
    auto bytes = std::make_shared<std::vector<uint8_t>>(read_stream(stdin, shown));
    *keep = bytes;
    return *bytes;
  }
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail(shown, "", "is a directory, not a glTF file");
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(shown, "", std::strerror(errno));
  struct stat st;
  if (::fstat(fd, &st) != 0) {
    ::close(fd);
    fail(shown, "", std::strerror(errno));
  }
  if (S_ISREG(st.st_mode) && st.st_size > 0) {
    size_t size = std::min(size_t(st.st_size), limit);  // a buffer maps only its byteLength
    void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
    ::close(fd);
    if (map == MAP_FAILED) fail(shown, "", std::string("cannot map the file: ") + std::strerror(errno));
    *keep = std::shared_ptr<const void>(map, [size](const void* p) { ::munmap(const_cast<void*>(p), size); });
    return std::span<const uint8_t>(static_cast<const uint8_t*>(map), size);
  }
  FILE* f = ::fdopen(fd, "rb");
  if (!f) {
    ::close(fd);
    fail(shown, "", std::strerror(errno));
  }
  auto bytes = std::make_shared<std::vector<uint8_t>>(read_stream(f, shown));
  std::fclose(f);
  *keep = bytes;
  return *bytes;
}

struct Loader {
  Document& doc;
  const LoadOptions& options;
  std::string file;  // the name shown in messages
  // tinygltf's path for each external file (base_dir joined with the raw URI) -> resolved path.
  // For buffers, the bytes already read (tinygltf gets exactly byteLength of them).
  struct External {
    std::string path;
    std::span<const uint8_t> bytes;
    bool read = false;
  };
  std::map<std::string, External> external = {};

  // Decodes, checks and resolves an external URI; returns the path to read.
  std::string resolve(const std::string& uri, const std::string& place) {
    std::string decoded;
    if (!percent_decode(uri, &decoded)) fail(file, place, "malformed percent-escape in URI \"" + uri + "\"");
    if (decoded.find('\0') != std::string::npos) fail(file, place, "URI contains a NUL byte");
    if (has_scheme(decoded) && !options.allow_external_uris)
      fail(file, place, "URI \"" + uri + "\" has a scheme; only relative file paths are read (--allow-external-uris to read it anyway)");
    if (decoded.rfind("file://", 0) == 0) decoded = decoded.substr(7);
    fs::path p(decoded);
    if (p.is_absolute()) {
      if (!options.allow_external_uris)
        fail(file, place, "URI \"" + uri + "\" is an absolute path; refused (--allow-external-uris to read it anyway)");
      return p.string();
    }
    fs::path base = doc.base_dir.empty() ? fs::path(".") : fs::path(doc.base_dir);
    fs::path full = base / p;
    if (!options.allow_external_uris) {
      std::error_code ec;
      fs::path root = fs::weakly_canonical(base, ec);
      fs::path target = fs::weakly_canonical(full, ec);
      auto rel = target.lexically_relative(root);
      if (ec || rel.empty() || *rel.begin() == "..")
        fail(file, place, "URI \"" + uri + "\" leaves the asset's folder; refused (--allow-external-uris to read it anyway)");
    }
    return full.string();
  }

  // tinygltf asks for external files by base_dir joined with the URI, decoded or not depending
  // on the version: answer to both spellings.
  void remember_external(const std::string& uri, const std::string& path, std::span<const uint8_t> bytes = {},
                         bool read = false) {
    External e{path, bytes, read};
    external[tinygltf_path(uri)] = e;
    std::string decoded;
    if (!percent_decode(uri, &decoded)) return;
    external[tinygltf_path(decoded)] = e;
    std::replace(decoded.begin(), decoded.end(), '+', ' ');  // tinygltf decodes '+' as a space too
    external[tinygltf_path(decoded)] = e;
  }

  std::string tinygltf_path(const std::string& uri) const {
    if (doc.base_dir.empty()) return uri;
    return doc.base_dir.back() == '/' ? doc.base_dir + uri : doc.base_dir + "/" + uri;
  }

  void split_glb() {
    const auto& b = doc.file_bytes;
    const size_t n = b.size();
    if (n < 12) fail(file, "GLB header", "truncated: 12 bytes needed, the file has " + std::to_string(n));
    uint32_t version = read_u32(&b[4]);
    uint32_t length = read_u32(&b[8]);
    if (version != 2) fail(file, "GLB header", "container version " + std::to_string(version) + ", only 2 is read");
    if (length > n)
      fail(file, "GLB header", "declares " + std::to_string(length) + " bytes but the file has " + std::to_string(n) + " (truncated?)");
    if (n < 20) fail(file, "GLB JSON chunk", "truncated: the chunk header needs 8 bytes after the 12-byte header");
    uint32_t json_len = read_u32(&b[12]);
    if (read_u32(&b[16]) != kChunkJson) fail(file, "GLB JSON chunk", "the first chunk is not of type JSON");
    if (uint64_t(20) + json_len > length)
      fail(file, "GLB JSON chunk", "length " + std::to_string(json_len) + " runs past the end of the file (" + std::to_string(length) + " bytes)");
    if (json_len % 4 != 0)
      fail(file, "GLB JSON chunk", "length " + std::to_string(json_len) + " is not a multiple of 4 (GLB chunks are padded)");
    parse_json(reinterpret_cast<const char*>(&b[20]), json_len);
    uint64_t off = 20 + uint64_t(json_len);
    off = (off + 3) & ~uint64_t(3);
    bool have_bin = false;
    while (off < length) {
      if (off + 8 > length) fail(file, "GLB chunk at byte " + std::to_string(off), "truncated chunk header");
      uint32_t clen = read_u32(&b[off]);
      uint32_t ctype = read_u32(&b[off + 4]);
      if (off + 8 + clen > length)
        fail(file, "GLB chunk at byte " + std::to_string(off),
             "length " + std::to_string(clen) + " runs past the end of the file (" + std::to_string(length) + " bytes)");
      if (ctype == kChunkBin) {
        if (have_bin) fail(file, "GLB chunk at byte " + std::to_string(off), "a second BIN chunk");
        have_bin = true;
        glb_bin = std::span<const uint8_t>(&b[off + 8], clen);
      }
      off += 8 + uint64_t(clen);
      off = (off + 3) & ~uint64_t(3);
    }
    has_glb_bin = have_bin;
  }

  std::span<const uint8_t> glb_bin = {};
  bool has_glb_bin = false;

  void parse_json(const char* text, size_t size) {
    try {
      doc.json = Json::parse(text, text + size);
    } catch (const Json::parse_error& e) {
      // Turn nlohmann's byte offset into a line and column a user can jump to.
      size_t byte = std::min<size_t>(e.byte, size), line = 1, col = 1;
      for (size_t i = 0; i + 1 < byte; ++i) {
        if (text[i] == '\n') { ++line; col = 1; } else { ++col; }
      }
      std::string what = e.what();
      size_t cut = what.find("syntax error");
      fail(file, "JSON line " + std::to_string(line) + " column " + std::to_string(col),
           cut == std::string::npos ? what : what.substr(cut));
    } catch (const Json::exception& e) {
      fail(file, "JSON", e.what());  // e.g. a number too large for a double
    }
    if (!doc.json.is_object()) fail(file, "JSON", "the top level is not an object");
  }

  void check_asset() {
    const Json* asset = member(doc.json, "asset");
    if (!asset || !asset->is_object()) fail(file, "asset", "missing (every glTF needs asset.version)");
    const Json* version = member(*asset, "version");
    if (!version || !version->is_string()) fail(file, "asset.version", "missing or not a string");
    std::string v = version->get<std::string>();
    if (v.rfind("2.", 0) != 0) fail(file, "asset.version", "\"" + v + "\" is not glTF 2.x");
  }

  // A required extension changes how the file must be read. gltf-bake reads the geometry and
  // animation ones it knows; one that compresses buffer data would be read as garbage, so it is
  // refused; any other is passed through as it is, with a warning.
  void check_required_extensions() {
    static const char* const kRead[] = {"KHR_draco_mesh_compression", "KHR_mesh_quantization", "KHR_texture_transform",
                                        "KHR_animation_pointer", "KHR_materials_unlit", "KHR_lights_punctual"};
    const Json* req = member(doc.json, "extensionsRequired");
    if (!req) return;
    if (!req->is_array()) fail(file, "extensionsRequired", "not an array");
    for (size_t i = 0; i < req->size(); ++i) {
      const Json& e = (*req)[i];
      if (!e.is_string()) fail(file, "extensionsRequired[" + std::to_string(i) + "]", "not a string");
      const std::string name = e.get<std::string>();
      if (name == "EXT_meshopt_compression" || name == "KHR_meshopt_compression")
        fail(file, "extensionsRequired[" + std::to_string(i) + "]",
             name + " compresses buffer data, which gltf-bake cannot read (decode it first, e.g. gltfpack without -c)");
      bool known = name.rfind("KHR_materials_", 0) == 0;
      for (const char* k : kRead) known = known || name == k;
      if (!known)
        doc.warnings.push_back(where(file, "extensionsRequired[" + std::to_string(i) + "]",
                                     name + " is not interpreted by gltf-bake; its data is kept as it is"));
    }
  }

  void read_buffers() {
    const Json* buffers = member(doc.json, "buffers");
    size_t count = buffers ? array_size(*buffers, file, "buffers") : 0;
    doc.buffers.resize(count);
    for (size_t i = 0; i < count; ++i) {
      std::string place = "buffers[" + std::to_string(i) + "]";
      const Json& buf = (*buffers)[i];
      if (!buf.is_object()) fail(file, place, "not an object");
      uint64_t byte_length = get_uint(buf, "byteLength", file, place, true);
      const Json* uri = member(buf, "uri");
      std::span<const uint8_t> bytes;
      if (!uri) {
        if (!(doc.glb && i == 0 && has_glb_bin))
          fail(file, place, doc.glb && i == 0 ? "the GLB has no BIN chunk for this buffer" : "has no uri");
        bytes = glb_bin;
      } else {
        if (!uri->is_string()) fail(file, place + ".uri", "not a string");
        std::string u = uri->get<std::string>();
        if (is_data_uri(u)) {
          size_t comma = u.find(',');
          if (comma == std::string::npos || comma < 12 || u.compare(comma - 7, 7, ";base64") != 0)
            fail(file, place + ".uri", "data URI is not base64");
          doc.owned.emplace_back();
          if (!base64_decode(std::string_view(u).substr(comma + 1), &doc.owned.back()))
            fail(file, place + ".uri", "invalid base64 in data URI");
          bytes = std::span<const uint8_t>(doc.owned.back());
        } else {
          std::string path = resolve(u, place + ".uri");
          std::error_code ec;
          if (!fs::exists(path, ec)) fail(file, place + ".uri", "\"" + u + "\" not found (looked for " + path + ")");
          doc.storage.emplace_back();
          bytes = read_file(path, file + ": " + place + ".uri \"" + u + "\"", &doc.storage.back(), byte_length);
          doc.dependencies.push_back(path);
          remember_external(u, path, bytes.first(std::min<size_t>(byte_length, bytes.size())), true);
        }
      }
      if (bytes.size() < byte_length)
        fail(file, place, "byteLength " + std::to_string(byte_length) + " but only " + std::to_string(bytes.size()) + " bytes are there");
      doc.buffers[i] = bytes.first(byte_length);
    }
  }

  // bufferViews must lie inside their buffers; checked once for all so readers only add offsets.
  void check_buffer_views() {
    const Json* views = member(doc.json, "bufferViews");
    size_t count = views ? array_size(*views, file, "bufferViews") : 0;
    for (size_t i = 0; i < count; ++i) {
      std::string place = "bufferViews[" + std::to_string(i) + "]";
      const Json& v = (*views)[i];
      if (!v.is_object()) fail(file, place, "not an object");
      uint64_t buffer = get_uint(v, "buffer", file, place, true);
      if (buffer >= doc.buffers.size()) fail(file, place + ".buffer", "index " + std::to_string(buffer) + " is out of range");
      uint64_t offset = get_uint(v, "byteOffset", file, place, false);
      uint64_t length = get_uint(v, "byteLength", file, place, true);
      if (offset > doc.buffers[buffer].size() || length > doc.buffers[buffer].size() - offset)
        fail(file, place, "bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) + " run past the end of buffer " +
                              std::to_string(buffer) + " (" + std::to_string(doc.buffers[buffer].size()) + " bytes)");
      if (const Json* stride = member(v, "byteStride")) {
        if (!stride->is_number_unsigned() || stride->get<uint64_t>() < 4 || stride->get<uint64_t>() > 252)
          fail(file, place + ".byteStride", "must be an integer from 4 to 252");
      }
    }
  }

  void read_images() {
    const Json* images = member(doc.json, "images");
    size_t count = images ? array_size(*images, file, "images") : 0;
    for (size_t i = 0; i < count; ++i) {
      const Json* uri = member((*images)[i], "uri");
      if (!uri || !uri->is_string()) continue;
      std::string u = uri->get<std::string>();
      if (is_data_uri(u)) continue;
      std::string place = "images[" + std::to_string(i) + "].uri";
      std::string path = resolve(u, place);
      doc.dependencies.push_back(path);
      remember_external(u, path);
    }
  }

  // tinygltf dereferences Draco attribute ids without checking them; decode once here so a
  // broken primitive is reported instead of crashing inside it.
  void check_draco() {
    const Json* meshes = member(doc.json, "meshes");
    const Json* views = member(doc.json, "bufferViews");
    size_t count = meshes ? array_size(*meshes, file, "meshes") : 0;
    for (size_t m = 0; m < count; ++m) {
      const Json* prims = member((*meshes)[m], "primitives");
      if (!prims || !prims->is_array()) continue;
      for (size_t p = 0; p < prims->size(); ++p) {
        const Json* ext = member((*prims)[p], "extensions");
        const Json* draco_ext = ext ? member(*ext, "KHR_draco_mesh_compression") : nullptr;
        if (!draco_ext) continue;
        std::string place = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "].extensions.KHR_draco_mesh_compression";
        uint64_t bv = get_uint(*draco_ext, "bufferView", file, place, true);
        if (!views || bv >= views->size()) fail(file, place + ".bufferView", "index out of range");
        const Json& view = (*views)[bv];
        auto data = doc.buffers[get_uint(view, "buffer", file, "", true)].subspan(
            get_uint(view, "byteOffset", file, "", false), get_uint(view, "byteLength", file, "", true));
        draco::DecoderBuffer in;
        in.Init(reinterpret_cast<const char*>(data.data()), data.size());
        draco::Decoder decoder;
        auto result = decoder.DecodeMeshFromBuffer(&in);
        if (!result.ok()) fail(file, place, std::string("Draco decoding failed: ") + result.status().error_msg());
        const Json* attrs = member(*draco_ext, "attributes");
        const Json* prim_attrs = member((*prims)[p], "attributes");
        if (!attrs || !attrs->is_object()) fail(file, place + ".attributes", "missing or not an object");
        for (auto it = attrs->begin(); it != attrs->end(); ++it) {
          if (!it.value().is_number_unsigned() || !result.value()->GetAttributeByUniqueId(it.value().get<uint32_t>()))
            fail(file, place + ".attributes." + it.key(), "no such attribute id in the Draco data");
          if (!prim_attrs || !member(*prim_attrs, it.key().c_str()))
            fail(file, place + ".attributes." + it.key(), "the primitive has no attribute of that name");
        }
      }
    }
  }

  void build_model() {
    // tinygltf's own messages name no place: check every accessor our way first.
    if (const Json* accessors = member(doc.json, "accessors"))
      for (size_t i = 0; i < array_size(*accessors, file, "accessors"); ++i) check_accessor(doc, int(i));
    auto model = std::make_shared<tinygltf::Model>();
    tinygltf::TinyGLTF gltf;
    tinygltf::FsCallbacks cb;
    cb.user_data = this;
    cb.FileExists = [](const std::string& path, void* self) {
      return static_cast<Loader*>(self)->external.count(path) > 0;
    };
    cb.ExpandFilePath = [](const std::string& path, void*) { return path; };
    cb.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& path, void* self) {
      auto& ext = static_cast<Loader*>(self)->external;
      auto it = ext.find(path);
      if (it == ext.end()) {
        if (err) *err = "not an allowed external file: " + path;
        return false;
      }
      if (it->second.read) {
        out->assign(it->second.bytes.begin(), it->second.bytes.end());
        return true;
      }
      std::error_code ec;
      if (!fs::is_regular_file(it->second.path, ec)) {
        if (err) *err = "not a regular file: " + it->second.path;
        return false;
      }
      std::ifstream in(it->second.path, std::ios::binary);
      if (!in) {
        if (err) *err = "cannot read " + it->second.path;
        return false;
      }
      try {
        out->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      } catch (const std::exception& e) {
        if (err) *err = "cannot read " + it->second.path + ": " + e.what();
        return false;
      }
      return true;
    };
    cb.WriteWholeFile = nullptr;
    gltf.SetFsCallbacks(cb);
    if (!options.images) {
      gltf.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                             void*) { return true; }, nullptr);
    }
    std::string err, warn;
    bool ok;
    if (doc.glb) {
      ok = gltf.LoadBinaryFromMemory(model.get(), &err, &warn, doc.file_bytes.data(), unsigned(doc.file_bytes.size()), doc.base_dir);
    } else {
      ok = gltf.LoadASCIIFromString(model.get(), &err, &warn, reinterpret_cast<const char*>(doc.file_bytes.data()),
                                    unsigned(doc.file_bytes.size()), doc.base_dir);
    }
    if (!ok) {
      while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
      for (auto& c : err) if (c == '\n') c = ';';
      fail(file, "", "tinygltf: " + err);
    }
    // tinygltf ignores a failed Draco decode; a decoded attribute gets a fresh bufferView.
    for (size_t m = 0; m < model->meshes.size(); ++m)
      for (size_t p = 0; p < model->meshes[m].primitives.size(); ++p) {
        const auto& prim = model->meshes[m].primitives[p];
        if (!prim.extensions.count("KHR_draco_mesh_compression")) continue;
        for (const auto& [name, acc] : prim.attributes)
          if (acc < 0 || size_t(acc) >= model->accessors.size() || model->accessors[acc].bufferView < 0)
            fail(file, "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]",
                 "Draco decoding failed for attribute " + name);
      }
    doc.model = std::move(model);
  }
};

}  // namespace

Document load(const std::string& path, const LoadOptions& options) {
  Document doc;
  doc.path = path;
  Loader loader{doc, options, path == "-" ? "<stdin>" : path};
  doc.storage.emplace_back();
  doc.file_bytes = read_file(path, loader.file, &doc.storage.back());
  if (path == "-") {
    doc.base_dir = fs::current_path().string();
  } else {
    doc.base_dir = fs::path(path).parent_path().string();
    if (doc.base_dir.empty()) doc.base_dir = ".";
  }
  const auto& b = doc.file_bytes;
  doc.glb = b.size() >= 4 && read_u32(b.data()) == kGlbMagic;
  if (doc.glb) {
    loader.split_glb();
  } else {
    if (b.empty()) fail(loader.file, "", "the file is empty");
    loader.parse_json(reinterpret_cast<const char*>(b.data()), b.size());
  }
  loader.check_asset();
  loader.check_required_extensions();
  loader.read_buffers();
  loader.check_buffer_views();
  loader.read_images();
  // Every command checks Draco data, even those that copy it untouched: a broken stream is a
  // broken file, and tinygltf would skip it silently.
  loader.check_draco();
  if (options.meshes) loader.build_model();
  return doc;
}

}  // namespace io
