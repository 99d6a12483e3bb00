// Reading a glTF asset: the file (or stdin), the GLB container, the JSON, every buffer, and, on
// request, tinygltf's model for meshes. Every size and index is checked before it is used, so a
// malformed file gets one clear line instead of a crash or a huge allocation.
#include <tiny_gltf.h>
#include <stb_image.h>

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
#include "io/gltf.h"
#include "io/json_util.h"
#include "io/meshopt.h"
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

// The deepest JSON nesting gltf-bake reads. glTF's own schema nests 7 levels (meshes[].primitives[]
// .extensions.KHR_draco_mesh_compression.attributes), extras written by tools a few dozen. Deeper
// documents are refused before any parser sees them: copying, comparing and dumping an nlohmann
// document recurse once per level, and so does tinygltf's ParseJsonAsValue, so 100k levels
// overflow the stack (and 1M levels cost 100-190 MiB before that).
constexpr int kMaxJsonDepth = 512;

// One pass over the text, the way a JSON tokenizer sees it: brackets count outside strings, and a
// string ends at the first quote not escaped by an odd run of backslashes. Returns the offset of
// the bracket that goes past kMaxJsonDepth, or size. On text that is not JSON the count may be
// off; the parser then reports the syntax error.
size_t too_deep(const char* text, size_t size) {
  int depth = 0;
  for (size_t i = 0; i < size; ++i) {
    const char c = text[i];
    if (c == '"') {
      for (size_t from = i + 1;;) {
        const void* q = std::memchr(text + from, '"', size - from);
        if (!q) return size;  // an unterminated string: a syntax error
        const size_t at = size_t(static_cast<const char*>(q) - text);
        size_t backslashes = 0;
        while (at - backslashes - 1 > i && text[at - backslashes - 1] == '\\') ++backslashes;
        from = at + 1;
        if (backslashes % 2 == 0) {
          i = at;
          break;
        }
      }
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return size;
}

// 1-based line and column of a byte offset.
std::pair<size_t, size_t> line_column(const char* text, size_t byte) {
  size_t line = 1, col = 1;
  for (size_t i = 0; i < byte; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

// Builds the ordered_json tree from nlohmann's SAX events, as its own DOM parser does, with two
// differences. An object's members are gathered first and become its ordered_map in one go at its
// end: nlohmann's ordered_map searches every earlier key before adding one (100k keys in one
// object, 1 MB of text, took 19 s), and grows by copying its members deeply (a const key cannot
// be moved), which briefly doubled large subtrees. Duplicate keys are found once, at the end, and
// refused. And the bytes the tree allocates count against the document's budget as it grows, so
// a text that would take more stops there: a compact glTF's tree is 6-7.5 times its text, one of
// nothing but empty arrays would be 16 times.
struct JsonBuilder {
  Json* root;
  const Document* doc;
  struct Open {
    Json* value;                                        // the container, in its parent
    std::vector<std::pair<std::string, Json>> members;  // an object's members so far
  };
  std::vector<Open> open = {};  // innermost last
  std::string key_text = {};
  std::string problem = {}, error = {};
  size_t error_byte = 0;

  // glibc malloc: 16 bytes of header per block, blocks of at least 32. Containers are shrunk to
  // their size when they close.
  static size_t block(size_t n) { return std::max<size_t>(32, (n + 16 + 15) & ~size_t(15)); }
  static size_t text(size_t length) { return length > 15 ? block(length + 1) : 0; }  // std::string's own buffer

  bool spend(size_t bytes) {
    if (io::spend(*doc, bytes)) return true;
    problem = "the document would take more than " + std::to_string(doc->budget() >> 20) + " MiB in memory, more than " +
              std::to_string(doc->input_bytes) + " bytes of glTF can need (48 MiB + 7 x its size: too many values for its size)";
    return false;
  }

  // Adds v to the innermost container; returns where it now lives.
  Json* add(Json&& v, size_t extra) {
    if (open.empty()) {
      *root = std::move(v);
      return spend(extra) ? root : nullptr;
    }
    Open& top = open.back();
    if (top.value->is_array()) {
      auto& items = top.value->get_ref<Json::array_t&>();
      items.push_back(std::move(v));
      return spend(sizeof(Json) + extra) ? &items.back() : nullptr;
    }
    top.members.emplace_back(std::move(key_text), std::move(v));
    return spend(sizeof(Json::object_t::value_type) + text(top.members.back().first.size()) + extra)
               ? &top.members.back().second
               : nullptr;
  }

  bool value(Json&& v, size_t extra = 0) { return add(std::move(v), extra) != nullptr; }
  bool open_container(Json&& v) {
    Json* at = add(std::move(v), block(sizeof(Json::array_t)) + block(0));
    if (at) open.push_back(Open{at, {}});
    return at != nullptr;
  }

  bool null() { return value(Json(nullptr)); }
  bool boolean(bool v) { return value(Json(v)); }
  bool number_integer(Json::number_integer_t v) { return value(Json(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return value(Json(v)); }
  bool number_float(Json::number_float_t v, const std::string&) { return value(Json(v)); }
  bool string(std::string& v) {
    const size_t bytes = block(sizeof(std::string)) + text(v.size());
    return value(Json(std::move(v)), bytes);
  }
  bool binary(Json::binary_t&) { return false; }  // JSON text has no binary values
  bool start_object(size_t) { return open_container(Json::object()); }
  bool start_array(size_t) { return open_container(Json::array()); }
  bool key(std::string& k) {
    key_text = std::move(k);
    return true;
  }
  bool end_array() {
    open.back().value->get_ref<Json::array_t&>().shrink_to_fit();
    open.pop_back();
    return true;
  }
  bool end_object() {
    Open& top = open.back();
    if (const std::string* twice = duplicate_key(top.members)) {
      problem = "an object has the key \"" + *twice + "\" twice";
      return false;
    }
    auto& map = static_cast<Json::object_t::Container&>(top.value->get_ref<Json::object_t&>());
    map.reserve(top.members.size());
    for (auto& [k, v] : top.members) map.emplace_back(std::move(k), std::move(v));
    open.pop_back();
    return true;
  }
  bool parse_error(size_t byte, const std::string&, const nlohmann::detail::exception& e) {
    error_byte = byte;
    error = e.what();
    return false;
  }

  // The first key that appears twice, or null: pairwise for small objects, sorted for large.
  static const std::string* duplicate_key(const std::vector<std::pair<std::string, Json>>& members) {
    if (members.size() <= 16) {
      for (size_t i = 0; i < members.size(); ++i)
        for (size_t j = i + 1; j < members.size(); ++j)
          if (members[i].first == members[j].first) return &members[i].first;
      return nullptr;
    }
    std::vector<const std::string*> keys;
    keys.reserve(members.size());
    for (const auto& m : members) keys.push_back(&m.first);
    std::sort(keys.begin(), keys.end(), [](const std::string* a, const std::string* b) { return *a < *b; });
    for (size_t i = 1; i < keys.size(); ++i)
      if (*keys[i] == *keys[i - 1]) return keys[i];
    return nullptr;
  }
};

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
    if (size_t at = too_deep(text, size); at != size) {
      auto [line, col] = line_column(text, at);
      fail(file, "JSON", "nests deeper than " + std::to_string(kMaxJsonDepth) + " levels (at line " + std::to_string(line) +
                             " column " + std::to_string(col) + "); gltf-bake reads at most " + std::to_string(kMaxJsonDepth));
    }
    JsonBuilder builder{&doc.json, &doc};
    bool ok = Json::sax_parse(text, text + size, &builder, nlohmann::detail::input_format_t::json, true);
    if (!builder.problem.empty()) fail(file, "JSON", builder.problem);
    if (!ok) {
      // Turn nlohmann's byte offset into a line and column a user can jump to.
      auto [line, col] = line_column(text, std::clamp<size_t>(builder.error_byte, 1, size + 1) - 1);
      // nlohmann quotes the text it last read, raw: a byte that is not UTF-8 would make the message
      // itself unprintable as JSON (inspect --json) and garble a terminal, so such bytes read \xNN.
      std::string what;
      for (unsigned char ch : builder.error) {
        if (ch >= 0x20 && ch < 0x7f) {
          what += char(ch);
        } else {
          static const char kHex[] = "0123456789abcdef";
          what += std::string("\\x") + kHex[ch >> 4] + kHex[ch & 15];
        }
      }
      // ... and all of a long token: its last 40 characters say where, the line and column say the rest.
      if (size_t q = what.find("last read: '"); q != std::string::npos && what.size() > q + 12 + 40 + 1)
        what = what.substr(0, q + 12) + "..." + what.substr(what.size() - 41);
      size_t cut = what.find("syntax error");
      if (cut == std::string::npos) fail(file, "JSON", what);  // e.g. a number too large for a double
      fail(file, "JSON line " + std::to_string(line) + " column " + std::to_string(col), what.substr(cut));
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

  // A required extension changes how the file must be read. gltf-bake reads the geometry,
  // animation and compression ones it knows; any other is passed through as it is, with a warning.
  void check_required_extensions() {
    static const char* const kRead[] = {"KHR_draco_mesh_compression", "KHR_mesh_quantization", "KHR_texture_transform",
                                        "KHR_animation_pointer",      "KHR_materials_unlit",   "KHR_lights_punctual",
                                        "EXT_meshopt_compression",    "KHR_meshopt_compression"};
    const Json* req = member(doc.json, "extensionsRequired");
    if (!req) return;
    if (!req->is_array()) fail(file, "extensionsRequired", "not an array");
    for (size_t i = 0; i < req->size(); ++i) {
      const Json& e = (*req)[i];
      if (!e.is_string()) fail(file, "extensionsRequired[" + std::to_string(i) + "]", "not a string");
      const std::string name = e.get<std::string>();
      bool known = name.rfind("KHR_materials_", 0) == 0;
      for (const char* k : kRead) known = known || name == k;
      if (!known)
        doc.warnings.push_back(where(file, "extensionsRequired[" + std::to_string(i) + "]",
                                     name + " is not interpreted by gltf-bake; its data is kept as it is"));
    }
  }

  // EXT_meshopt_compression's fallback buffers are not read: one flagged `fallback: true`, or one
  // without a URI (outside a GLB's BIN chunk) in a file that uses the extension. Only compressed
  // bufferViews may name them; decode_meshopt_views fills them with what those views decode to.
  std::vector<char> no_data = {};
  std::vector<uint64_t> declared = {};  // every buffer's byteLength

  bool meshopt_fallback(const Json& buf, size_t i) const {
    const Json* exts = member(buf, "extensions");
    for (const char* name : kMeshoptExtensions)
      if (const Json* e = exts ? member(*exts, name) : nullptr)
        if (const Json* flag = member(*e, "fallback"); flag && *flag == true) return true;
    if (member(buf, "uri") || (doc.glb && i == 0 && has_glb_bin)) return false;
    const Json* used = member(doc.json, "extensionsUsed");
    for (const char* name : kMeshoptExtensions)
      if (used && used->is_array() && std::find(used->begin(), used->end(), Json(name)) != used->end()) return true;
    return false;
  }

  void read_buffers() {
    const Json* buffers = member(doc.json, "buffers");
    size_t count = buffers ? array_size(*buffers, file, "buffers") : 0;
    doc.buffers.resize(count);
    no_data.assign(count, 0);
    declared.assign(count, 0);
    for (size_t i = 0; i < count; ++i) {
      std::string place = "buffers[" + std::to_string(i) + "]";
      const Json& buf = (*buffers)[i];
      if (!buf.is_object()) fail(file, place, "not an object");
      uint64_t byte_length = get_uint(buf, "byteLength", file, place, true);
      declared[i] = byte_length;
      const Json* uri = member(buf, "uri");
      std::span<const uint8_t> bytes;
      if (meshopt_fallback(buf, i)) {
        no_data[i] = 1;
        continue;
      }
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
          doc.input_bytes += bytes.size();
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
      const uint64_t size = no_data[buffer] ? declared[buffer] : doc.buffers[buffer].size();
      if (offset > size || length > size - offset)
        fail(file, place, "bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) + " run past the end of buffer " +
                              std::to_string(buffer) + " (" + std::to_string(size) + " bytes)");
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

  // An accessor a Draco primitive decodes into: tinygltf indexes the accessors with it and sizes
  // the decoded buffer by its component type, neither checked (an index past the array, or a type
  // of size -1, is undefined behaviour inside it).
  void check_draco_accessor(const Json& index, const std::string& place, bool indices) {
    const Json* accessors = member(doc.json, "accessors");
    if (!index.is_number_unsigned() || !accessors || !accessors->is_array() || index.get<uint64_t>() >= accessors->size())
      fail(file, place, "accessor index out of range");
    const Json& a = (*accessors)[index.get<size_t>()];
    const Json* type = a.is_object() ? member(a, "componentType") : nullptr;
    const int t = type && type->is_number_unsigned() && type->get<uint64_t>() < 65536 ? type->get<int>() : 0;
    if (indices ? t != kUnsignedByte && t != kUnsignedShort && t != kUnsignedInt : component_size(t) == 0)
      fail(file, "accessors[" + std::to_string(index.get<uint64_t>()) + "].componentType",
           indices ? "must be UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT for indices" : "is not a glTF component type");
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
        const std::string prim_place = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
        // tinygltf sizes the decoded indices by the indices accessor's component type, unchecked.
        if (const Json* ind = member((*prims)[p], "indices")) check_draco_accessor(*ind, prim_place + ".indices", true);
        for (auto it = attrs->begin(); it != attrs->end(); ++it) {
          if (!it.value().is_number_unsigned() || !result.value()->GetAttributeByUniqueId(it.value().get<uint32_t>()))
            fail(file, place + ".attributes." + it.key(), "no such attribute id in the Draco data");
          const Json* target = prim_attrs ? member(*prim_attrs, it.key().c_str()) : nullptr;
          if (!target) fail(file, place + ".attributes." + it.key(), "the primitive has no attribute of that name");
          check_draco_accessor(*target, prim_place + ".attributes." + it.key(), false);
        }
      }
    }
  }

  // tinygltf reads a document made from ours, never the file: only what meshes need (buffers,
  // views, accessors, meshes, materials, textures, images, samplers), without extras and with only
  // the extensions that render reads. So it parses nothing our checks have not passed, and its
  // own tree (a std::map per object, a tinygltf::Value per extension, several times the size of
  // ours) stays the size of the meshes' description. Buffers reach it through the file callbacks
  // as the bytes already read: no second base64 decode of data URIs.
  std::string tinygltf_document() {
    static const char* const kParts[] = {"asset",     "extensionsUsed", "extensionsRequired", "bufferViews", "accessors",
                                         "meshes",    "materials",      "textures",           "images",      "samplers"};
    Json out = Json::object();
    for (const char* part : kParts)
      if (const Json* v = member(doc.json, part)) out[part] = for_tinygltf(*v);
    Json buffers = Json::array();
    for (size_t i = 0; i < doc.buffers.size(); ++i) {
      const std::string name = "gb-buffer-" + std::to_string(i);
      // A fallback buffer no compressed view decodes into has no bytes; tinygltf refuses an
      // empty file, and no view reads it, so one zero byte stands in.
      static const uint8_t kNothing[1] = {0};
      const auto bytes = doc.buffers[i].empty() ? std::span<const uint8_t>(kNothing) : doc.buffers[i];
      external[tinygltf_path(name)] = External{"", bytes, true};
      buffers.push_back({{"byteLength", bytes.size()}, {"uri", name}});
    }
    out["buffers"] = std::move(buffers);
    if (!options.images && out.contains("images"))  // kept for their count; nothing is read
      for (Json& image : out["images"]) image = {{"uri", "gb-no-image"}};
    return out.dump();
  }

  // A copy without "extras" and without extensions render does not read (recursion is bounded by
  // kMaxJsonDepth).
  static Json for_tinygltf(const Json& j) {
    static const char* const kExtensions[] = {"KHR_draco_mesh_compression", "KHR_texture_transform", "KHR_materials_unlit"};
    if (j.is_array()) {
      Json out = Json::array();
      for (const Json& v : j) out.push_back(for_tinygltf(v));
      return out;
    }
    if (!j.is_object()) return j;
    Json out = Json::object();
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (it.key() == "extras") continue;
      if (it.key() == "extensions" && it.value().is_object()) {
        Json kept = Json::object();
        for (const char* name : kExtensions)
          if (const Json* e = member(it.value(), name)) kept[name] = for_tinygltf(*e);
        out["extensions"] = std::move(kept);
        continue;
      }
      out[it.key()] = for_tinygltf(it.value());
    }
    return out;
  }

  // Decoded pixels are bounded by what the file holds: at most 64 MiB plus 16 times the input's
  // bytes over all images (photographs in JPEG take 10-20 times their size decoded; a PNG of one
  // colour can take 1000 times). An image past that is left out with a warning, as one that
  // cannot be decoded is, and render draws its material untextured.
  uint64_t image_budget() const { return (uint64_t(64) << 20) + 16 * doc.input_bytes; }
  uint64_t image_bytes = 0;

  static bool load_image(tinygltf::Image* image, const int index, std::string* err, std::string* warn, int req_width,
                         int req_height, const unsigned char* bytes, int size, void* self) {
    Loader& l = *static_cast<Loader*>(self);
    int w = 0, h = 0, comp = 0;
    const std::string place = "images[" + std::to_string(index) + "]";
    if (!stbi_info_from_memory(bytes, size, &w, &h, &comp)) {
      l.doc.warnings.push_back(where(l.file, place, "not an image stb_image can decode; drawn without it"));
      return true;
    }
    // tinygltf asks stb_image for 4 channels, of 16 bits when the file has them.
    const uint64_t decoded = uint64_t(w) * uint64_t(h) * 4 * (stbi_is_16_bit_from_memory(bytes, size) ? 2 : 1);
    if (decoded > l.image_budget() - l.image_bytes) {
      l.doc.warnings.push_back(where(l.file, place, std::to_string(w) + "x" + std::to_string(h) + " pixels would take " +
                                                        std::to_string(decoded >> 20) + " MiB decoded, more than the file's size allows; drawn without it"));
      return true;
    }
    l.image_bytes += decoded;
    return tinygltf::LoadImageData(image, index, err, warn, req_width, req_height, bytes, size, nullptr);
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
        static_cast<Loader*>(self)->doc.input_bytes += out->size();
      } catch (const std::exception& e) {
        if (err) *err = "cannot read " + it->second.path + ": " + e.what();
        return false;
      }
      return true;
    };
    cb.WriteWholeFile = nullptr;
    gltf.SetFsCallbacks(cb);
    if (options.images) {
      gltf.SetImageLoader(load_image, this);
    } else {
      gltf.SetImageLoader([](tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                             void*) { return true; }, nullptr);
    }
    const std::string text = tinygltf_document();
    std::string err, warn;
    bool ok = gltf.LoadASCIIFromString(model.get(), &err, &warn, text.data(), unsigned(text.size()), doc.base_dir);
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
  doc.input_bytes = doc.file_bytes.size();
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
  decode_meshopt_views(doc, loader.no_data);
  loader.read_images();
  // Every command checks Draco data, even those that copy it untouched: a broken stream is a
  // broken file, and tinygltf would skip it silently.
  loader.check_draco();
  if (options.meshes) loader.build_model();
  return doc;
}

}  // namespace io
