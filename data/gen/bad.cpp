// DIR/bad/: malformed assets, one problem each, every one derived from the same small valid scene
// (a box and one LINEAR translation channel) so the listed problem is the only thing wrong.
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "gen.h"

namespace gen {

namespace {

struct Base {
  Asset a = new_asset();
  int input = -1, output = -1;  // accessors of animations[0].channels[0]
};

ChannelSpec default_channel() {
  ChannelSpec c = channel(0, "translation", "LINEAR", 3);
  c.keys.times = {0, 0.5f, 1, 1.5f};
  c.keys.values = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  return c;
}

// The valid scene every bad file starts from: node 0 with a box (morph_targets > 0 gives the box
// that many targets) and animation 0 with the channel c.
Base base_scene(ChannelSpec c = default_channel(), int morph_targets = 0) {
  Base b;
  MeshData box = make_box(0.5f, 0.5f, 0.5f);
  std::vector<std::vector<float>> targets(morph_targets, box.positions);
  int mesh = add_mesh(b.a, "box", box, add_material(b.a, "grey", 0.5f, 0.5f, 0.5f), targets);
  add_node(b.a, {{"name", "box"}, {"mesh", mesh}});
  set_scene(b.a, {0});
  AnimBuilder anim{"move"};
  Json unused = Json::array();
  add_channel(b.a, anim, c);
  add_animation(b.a, anim, unused);
  b.input = anim.samplers[0]["input"];
  b.output = anim.samplers[0]["output"];
  return b;
}

struct Bad {
  Out& out;

  void record(const std::string& file, const char* code, const std::string& message, const char* stage,
              Json extra = Json::object()) {
    Json e = file_entry("bad/" + file, false, false);
    e["problem"] = {{"code", code}, {"message", message}, {"stage", stage}};
    e.update(extra);
    out.manifest.push_back(std::move(e));
  }

  // stem.gltf with j as its JSON and bin as stem.bin.
  void gltf(const std::string& stem, const Json& j, const std::vector<uint8_t>& bin) {
    write_text(out.dir / "bad" / (stem + ".gltf"), pretty(j));
    write_bytes(out.dir / "bad" / (stem + ".bin"), bin.data(), bin.size());
  }

  // The common case: base scene b, JSON edited by edit, written as stem.gltf + stem.bin.
  template <class Edit>
  void edited(const std::string& stem, const Base& b, Edit edit, const char* code, const std::string& message,
              const char* stage, Json extra = Json::object()) {
    Json j = finished_json(b.a, stem + ".bin", false);
    edit(j);
    gltf(stem, j, b.a.bin);
    extra["dependencies"] = {stem + ".bin"};
    record(stem + ".gltf", code, message, stage, std::move(extra));
  }
};

std::vector<uint8_t> sparse_base_bin(Base& b, const std::vector<uint32_t>& indices) {
  // Replace the channel's output by a sparse accessor over the same dense values.
  std::vector<float> dense = default_channel().keys.values, replaced;
  for (size_t i = 0; i < indices.size(); ++i) push3(replaced, 0, 2, 0);
  b.output = sparse_output(b.a, dense, true, indices, replaced, kUByte);
  b.a.json["animations"][0]["samplers"][0]["output"] = b.output;
  return b.a.bin;
}

void glb_cases(Bad& bad) {
  Base b = base_scene();
  std::vector<uint8_t> glb = glb_bytes(finished_json(b.a, "", true), b.a.bin);
  uint32_t json_len;
  std::memcpy(&json_len, &glb[12], 4);
  size_t bin_chunk = 20 + json_len;  // offset of the BIN chunk header
  uint32_t bin_len;
  std::memcpy(&bin_len, &glb[bin_chunk], 4);
  auto write = [&](const std::string& name, const std::vector<uint8_t>& bytes) {
    write_bytes(bad.out.dir / "bad" / name, bytes.data(), bytes.size());
  };
  struct Cut {
    const char* name;
    const char* code;
    size_t at;
    const char* where;
  } cuts[] = {
      {"glb_truncated_header.glb", "glb_truncated_header", 7, "inside the 12-byte header"},
      {"glb_truncated_chunk_header.glb", "glb_truncated_json_chunk_header", 17, "inside the JSON chunk header"},
      {"glb_truncated_json.glb", "glb_truncated_json", 20 + json_len / 2, "inside the JSON chunk data"},
      {"glb_truncated_bin.glb", "glb_truncated_bin", bin_chunk + 8 + bin_len / 2, "inside the BIN chunk data"},
  };
  for (const Cut& c : cuts) {
    write(c.name, std::vector<uint8_t>(glb.begin(), glb.begin() + long(c.at)));
    bad.record(c.name, c.code,
               format("GLB cut at byte %zu of %zu, %s; the header still claims %zu bytes", c.at, glb.size(), c.where,
                      glb.size()),
               "load", {{"truncated_at", c.at}, {"original_size", glb.size()}});
  }
  {
    std::vector<uint8_t> g = glb;
    uint32_t lie = uint32_t((glb.size() + 100 + 3) / 4 * 4);
    std::memcpy(&g[12], &lie, 4);
    write("glb_json_length.glb", g);
    bad.record("glb_json_length.glb", "glb_json_chunk_length",
               format("the JSON chunk claims %u bytes in a %zu-byte file", lie, glb.size()), "load",
               {{"claimed", lie}, {"file_size", glb.size()}});
  }
  {
    std::vector<uint8_t> g = glb;
    uint32_t lie = bin_len + 64;
    std::memcpy(&g[bin_chunk], &lie, 4);
    write("glb_bin_length.glb", g);
    bad.record("glb_bin_length.glb", "glb_bin_chunk_length",
               format("the BIN chunk claims %u bytes but only %u follow its header (the GLB header's total "
                      "length is right)", lie, bin_len),
               "load", {{"claimed", lie}, {"actual", bin_len}});
  }
}

void json_case(Bad& bad) {
  Base b = base_scene();
  std::string text = pretty(finished_json(b.a, "bad_json.bin", false));
  // Double the comma after "scene": 0 so the parser meets an unexpected ',' on that line.
  size_t at = text.find("\"scene\": 0,");
  if (at == std::string::npos) throw std::logic_error("bad_json: no scene key");
  size_t comma = at + std::strlen("\"scene\": 0,");
  text.insert(text.begin() + std::ptrdiff_t(comma), ',');
  int line = 1;
  for (size_t i = 0; i < at; ++i) line += text[i] == '\n';
  size_t line_start = text.rfind('\n', at) + 1;
  write_text(bad.out.dir / "bad" / "bad_json.gltf", text);
  write_bytes(bad.out.dir / "bad" / "bad_json.bin", b.a.bin.data(), b.a.bin.size());
  bad.record("bad_json.gltf", "json_syntax",
             format("JSON syntax error: a second ',' after \"scene\": 0 at line %d, column %zu", line,
                    comma - line_start + 1),
             "load", {{"line", line}, {"column", comma - line_start + 1}, {"dependencies", {"bad_json.bin"}}});
}

void accessor_cases(Bad& bad) {
  {
    Base b = base_scene();
    bad.edited("accessor_past_bufferview", b, [&](Json& j) { j["accessors"][b.output]["byteOffset"] = 12; },
               "accessor_past_bufferview",
               format("accessors[%d] (the sampler output) starts 12 bytes into its bufferView and runs 12 bytes past "
                      "its end", b.output),
               "accessor", {{"accessor", b.output}});
  }
  {
    Base b = base_scene();
    int view = b.a.json["accessors"][b.output]["bufferView"];
    bad.edited("bufferview_past_buffer", b,
               [&](Json& j) { j["bufferViews"][view]["byteLength"] = j["bufferViews"][view]["byteLength"].get<int>() + 4096; },
               "bufferview_past_buffer",
               format("bufferViews[%d] is 4096 bytes longer than fits in buffers[0]", view), "accessor",
               {{"bufferView", view}, {"accessor", b.output}});
  }
  for (int variant = 0; variant < 2; ++variant) {
    Base b = base_scene();
    std::vector<uint32_t> idx = variant == 0 ? std::vector<uint32_t>{1, 9} : std::vector<uint32_t>{2, 1};
    sparse_base_bin(b, idx);
    const char* stem = variant == 0 ? "sparse_index_out_of_range" : "sparse_indices_not_increasing";
    bad.edited(stem, b, [](Json&) {}, stem,
               variant == 0 ? format("accessors[%d] sparse index 9 is past its count 4", b.output)
                            : format("accessors[%d] sparse indices 2, 1 are not strictly increasing", b.output),
               "accessor", {{"accessor", b.output}});
  }
  {
    // Count 2^31 - 1 on input and output, backed by a few bytes: a reader must check the size
    // before it allocates. No mesh, compact JSON, so the whole file stays under 1 KiB.
    Asset a = new_asset();
    add_node(a, {{"name", "empty"}});
    set_scene(a, {0});
    std::vector<float> few = {0, 1, 2, 3};
    int in_view = add_view_of(a, few), out_view = add_view_of(a, few);
    const int64_t huge = 2147483647;
    push(a, "accessors", {{"bufferView", in_view}, {"componentType", kFloat}, {"count", huge}, {"type", "SCALAR"},
                          {"min", {0.0}}, {"max", {3.0}}});
    push(a, "accessors", {{"bufferView", out_view}, {"componentType", kFloat}, {"count", huge}, {"type", "VEC3"}});
    push(a, "animations", {{"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}},
                           {"samplers", {{{"input", 0}, {"interpolation", "LINEAR"}, {"output", 1}}}}});
    std::vector<uint8_t> glb = glb_bytes(finished_json(a, "", true), a.bin);
    if (glb.size() > 1024) throw std::logic_error("huge_count.glb must stay under 1 KiB");
    write_bytes(bad.out.dir / "bad" / "huge_count.glb", glb.data(), glb.size());
    bad.record("huge_count.glb", "accessor_count_too_large",
               format("accessors[0] and [1] claim 2147483647 elements in a %zu-byte file: fail before allocating",
                      glb.size()),
               "accessor", {{"accessor", 0}, {"file_size", glb.size()}});
  }
  {
    Base b = base_scene();
    bad.edited("unknown_component_type", b, [&](Json& j) { j["accessors"][b.output]["componentType"] = 5130; },
               "accessor_component_type", format("accessors[%d] has componentType 5130, not a glTF type", b.output),
               "accessor", {{"accessor", b.output}});
  }
}

void animation_cases(Bad& bad) {
  auto with_times = [](std::vector<float> times) {
    ChannelSpec c = default_channel();
    c.keys.times = std::move(times);
    return c;
  };
  Json where = {{"animation", 0}, {"channel", 0}};
  bad.edited("times_not_increasing", base_scene(with_times({0, 1, 0.5f, 1.5f})), [](Json&) {}, "times_not_increasing",
             "animations[0].samplers[0] input times 0, 1, 0.5, 1.5 are not strictly increasing", "animation", where);
  bad.edited("time_negative", base_scene(with_times({-0.5f, 0.25f, 0.75f, 1.25f})), [](Json&) {}, "time_negative",
             "animations[0].samplers[0] input starts at t = -0.5", "animation", where);
  {
    Base b = base_scene();
    // Key 1's y component becomes a quiet NaN.
    size_t offset = b.a.json["bufferViews"][b.a.json["accessors"][b.output]["bufferView"].get<int>()]["byteOffset"];
    const uint32_t nan_bits = 0x7FC00000;
    std::memcpy(&b.a.bin[offset + 4 * 4], &nan_bits, 4);
    bad.edited("value_nan", b, [](Json&) {}, "value_nan", "animations[0].samplers[0] output key 1 (y) is NaN",
               "animation", where);
  }
  bad.edited("cubicspline_count", base_scene(),
             [](Json& j) { j["animations"][0]["samplers"][0]["interpolation"] = "CUBICSPLINE"; }, "cubicspline_count",
             "animations[0].samplers[0] is CUBICSPLINE with 4 keys but 4 output elements (needs 12)", "animation",
             where);
  {
    ChannelSpec c = channel(0, "weights", "LINEAR", 3);
    c.keys.times = {0, 0.5f, 1, 1.5f};
    c.keys.values = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
    bad.edited("weights_count", base_scene(c, 2), [](Json&) {}, "weights_count",
               "animations[0] weights output has 12 elements: 4 keys x 3, but the mesh has 2 morph targets (needs 8)",
               "animation", where);
  }
  bad.edited("channel_on_matrix_node", base_scene(),
             [](Json& j) { j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 1, 0, 1}; },
             "channel_target_matrix", "animations[0].channels[0] targets nodes[0], which has a matrix", "animation",
             where);
  bad.edited("duplicate_channel", base_scene(),
             [](Json& j) {
               Json& ch = j["animations"][0]["channels"];
               ch.push_back(ch[0]);
             },
             "duplicate_channel_target", "animations[0] channels 0 and 1 both target nodes[0] translation",
             "animation", {{"animation", 0}, {"channel", 1}});
  bad.edited("sampler_index_out_of_range", base_scene(),
             [](Json& j) { j["animations"][0]["channels"][0]["sampler"] = 7; }, "sampler_index_out_of_range",
             "animations[0].channels[0] names sampler 7 of 1", "animation", where);
  bad.edited("node_index_out_of_range", base_scene(),
             [](Json& j) { j["animations"][0]["channels"][0]["target"]["node"] = 42; }, "node_index_out_of_range",
             "animations[0].channels[0] targets node 42 of 1", "animation", where);
}

void uri_cases(Bad& bad) {
  Base b = base_scene();
  // The files the URIs reach do exist and hold the right bytes, so only the containment check can
  // refuse them: DIR/outside.bin, one level above the asset folder.
  fs::path outside = bad.out.dir / "outside.bin";
  write_bytes(outside, b.a.bin.data(), b.a.bin.size());
  auto uri_case = [&](const char* stem, const std::string& uri, const char* code, const std::string& message) {
    Json j = finished_json(b.a, uri, false);
    write_text(bad.out.dir / "bad" / (std::string(stem) + ".gltf"), pretty(j));
    // The validator has no folder to stay inside, so it reads these files without an error.
    bad.record(std::string(stem) + ".gltf", code, message, "load", {{"valid", true}, {"uri", uri}});
  };
  uri_case("uri_parent", "../outside.bin", "uri_outside_folder",
           "buffers[0].uri ../outside.bin leaves the asset's folder");
  std::string absolute = fs::absolute(outside).lexically_normal().generic_string();
  uri_case("uri_absolute", percent_encode(absolute), "uri_absolute",
           "buffers[0].uri is the absolute path of DIR/outside.bin (this file alone depends on DIR)");
  fs::path link = bad.out.dir / "bad" / "link.bin";
  fs::remove(link);
  fs::create_symlink("../outside.bin", link);
  uri_case("uri_symlink", "link.bin", "uri_symlink_outside",
           "buffers[0].uri link.bin is a symlink to ../outside.bin, outside the asset's folder");

  std::string data = base64(b.a.bin);
  for (size_t i = 8; i < data.size() && i < 40; i += 8) data[i] = '!';
  Json j = finished_json(b.a, "data:application/octet-stream;base64," + data, false);
  write_text(bad.out.dir / "bad" / "invalid_base64.gltf", pretty(j));
  bad.record("invalid_base64.gltf", "data_uri_base64", "buffers[0] data URI holds '!', not base64", "load");
}

}  // namespace

void write_bad_assets(Out& out) {
  size_t first = out.manifest.size();
  Bad bad{out};
  glb_cases(bad);
  json_case(bad);
  accessor_cases(bad);
  animation_cases(bad);
  uri_cases(bad);
  // What gltf-validator 2.0.0-dev.3.10 reports for each (its error codes), for cross-checking.
  static const std::pair<const char*, std::vector<std::string>> seen[] = {
      {"bad/glb_truncated_header.glb", {"GLB_UNEXPECTED_END_OF_HEADER"}},
      {"bad/glb_truncated_chunk_header.glb", {"GLB_UNEXPECTED_END_OF_CHUNK_HEADER"}},
      {"bad/glb_truncated_json.glb", {"GLB_UNEXPECTED_END_OF_CHUNK_DATA"}},
      {"bad/glb_truncated_bin.glb", {"GLB_UNEXPECTED_END_OF_CHUNK_DATA"}},
      {"bad/glb_json_length.glb", {"GLB_CHUNK_TOO_BIG", "INVALID_JSON"}},
      {"bad/glb_bin_length.glb", {"GLB_CHUNK_TOO_BIG", "GLB_UNEXPECTED_END_OF_CHUNK_DATA"}},
      {"bad/bad_json.gltf", {"INVALID_JSON"}},
      {"bad/accessor_past_bufferview.gltf", {"ACCESSOR_TOO_LONG"}},
      {"bad/bufferview_past_buffer.gltf", {"BUFFER_VIEW_TOO_LONG"}},
      {"bad/sparse_index_out_of_range.gltf", {"ACCESSOR_SPARSE_INDEX_OOB"}},
      {"bad/sparse_indices_not_increasing.gltf", {"ACCESSOR_SPARSE_INDICES_NON_INCREASING"}},
      {"bad/huge_count.glb", {"ACCESSOR_TOO_LONG"}},
      {"bad/unknown_component_type.gltf", {"ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_FORMAT"}},
      {"bad/times_not_increasing.gltf", {"ACCESSOR_ANIMATION_INPUT_NON_INCREASING"}},
      {"bad/time_negative.gltf", {"ACCESSOR_ANIMATION_INPUT_NEGATIVE"}},
      {"bad/value_nan.gltf", {"ACCESSOR_INVALID_FLOAT"}},
      {"bad/cubicspline_count.gltf", {"ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT"}},
      {"bad/weights_count.gltf", {"ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT"}},
      {"bad/channel_on_matrix_node.gltf", {"ANIMATION_CHANNEL_TARGET_NODE_MATRIX"}},
      {"bad/duplicate_channel.gltf", {"ANIMATION_DUPLICATE_TARGETS"}},
      {"bad/sampler_index_out_of_range.gltf", {"UNRESOLVED_REFERENCE"}},
      {"bad/node_index_out_of_range.gltf", {"UNRESOLVED_REFERENCE"}},
      {"bad/invalid_base64.gltf", {"INVALID_URI"}},
  };
  for (size_t i = first; i < out.manifest.size(); ++i) {
    Json& e = out.manifest[i];
    e["validator_errors"] = Json::array();
    for (const auto& [file, codes] : seen)
      if (e["file"] == file) e["validator_errors"] = codes;
  }
}

}  // namespace gen
