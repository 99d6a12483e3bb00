// accessors.{gltf,glb}, accessors_embedded.gltf, accessors_percent.gltf: one animation per
// accessor form, each on its own node; and strided.gltf, the byteStride case the validator rejects.
#include <cmath>
#include <stdexcept>

#include "gen.h"

namespace gen {

namespace {

struct Palette {
  int red, orange, yellow, green, teal, blue, purple, grey;
};

Palette add_palette(Asset& a) {
  return {add_material(a, "red", 0.85f, 0.15f, 0.12f),  add_material(a, "orange", 0.95f, 0.5f, 0.1f),
          add_material(a, "yellow", 0.9f, 0.8f, 0.15f), add_material(a, "green", 0.2f, 0.7f, 0.25f),
          add_material(a, "teal", 0.1f, 0.6f, 0.6f),    add_material(a, "blue", 0.15f, 0.3f, 0.85f),
          add_material(a, "purple", 0.55f, 0.2f, 0.75f), add_material(a, "grey", 0.5f, 0.5f, 0.5f)};
}

// Displacements that stretch a vertex along one axis by its own coordinate (doubling that extent).
std::vector<float> stretch(const MeshData& m, int axis) {
  std::vector<float> d(m.positions.size(), 0.0f);
  for (size_t i = axis; i < d.size(); i += 3) d[i] = m.positions[i];
  return d;
}

// Grid cell of node i, so every form is visible on its own.
void cell(int i, float* x, float* z) {
  *x = float((i % 5) * 2.5 - 5.0);
  *z = float((i / 5) * 2.5 - 2.5);
}

struct Scene {
  Asset a = new_asset();
  Json anims = Json::array();
  std::vector<int> roots;
};

int add_cell_node(Scene& s, const char* name, int mesh, int index, bool translate = true) {
  float x, z;
  cell(index, &x, &z);
  Json node = {{"name", name}, {"mesh", mesh}};
  if (translate) node["translation"] = {double(x), 0.0, double(z)};
  int n = add_node(s.a, node);
  s.roots.push_back(n);
  return n;
}

void one_channel_animation(Scene& s, const char* name, ChannelSpec spec) {
  AnimBuilder anim{name};
  add_channel(s.a, anim, std::move(spec));
  add_animation(s.a, anim, s.anims);
}

// The values a sparse accessor decodes to: dense (or zeros) with the listed keys replaced.
std::vector<float> apply_sparse(std::vector<float> dense, const std::vector<uint32_t>& indices,
                                const std::vector<float>& replaced) {
  for (size_t i = 0; i < indices.size(); ++i)
    for (int c = 0; c < 3; ++c) dense[3 * indices[i] + c] = replaced[3 * i + c];
  return dense;
}

void raw_channel_animation(Scene& s, const char* name, const ChannelSpec& c, int input, int output, Json form,
                           Json input_form = Json::object()) {
  AnimBuilder anim{name};
  add_channel_accessors(s.a, anim, c, input, output, std::move(form), std::move(input_form));
  add_animation(s.a, anim, s.anims);
}

Json sparse_form(const std::vector<uint32_t>& indices, int index_type, bool view) {
  return {{"componentType", kFloat},
          {"normalized", false},
          {"sparse", {{"count", indices.size()}, {"indices_component_type", index_type}, {"has_buffer_view", view},
                      {"indices", indices}}}};
}

Scene accessor_scene() {
  Scene s;
  Asset& a = s.a;
  use_extension(a, "KHR_mesh_quantization", true);
  Palette p = add_palette(a);
  MeshData box = make_box(0.5f, 0.5f, 0.5f);
  int boxes[8] = {add_mesh(a, "box_red", box, p.red),       add_mesh(a, "box_orange", box, p.orange),
                  add_mesh(a, "box_yellow", box, p.yellow), add_mesh(a, "box_green", box, p.green),
                  add_mesh(a, "box_teal", box, p.teal),     add_mesh(a, "box_blue", box, p.blue),
                  add_mesh(a, "box_purple", box, p.purple), add_mesh(a, "box_grey", box, p.grey)};
  int morph2 = add_mesh(a, "morph_box_2_targets", box, p.teal, {stretch(box, 1), stretch(box, 0)});
  int morph3 = add_mesh(a, "morph_box_3_targets", box, p.purple, {stretch(box, 0), stretch(box, 1), stretch(box, 2)});
  float x, z;

  {  // 0: float translation, LINEAR
    int n = add_cell_node(s, "translation_float_linear", boxes[0], 0);
    cell(0, &x, &z);
    ChannelSpec c = channel(n, "translation", "LINEAR", 3);
    c.keys.times = uniform_times(9, 0.25);
    for (float t : c.keys.times) push3(c.keys.values, float(x + 0.5 * std::sin(kPi * t)), float(0.25 * t), z);
    c.formula = format("translation = (%g + 0.5 sin(pi t), 0.25 t, %g), t = 0, 0.25 .. 2", x, z);
    one_channel_animation(s, "translation_float_linear", c);
  }
  {  // 1: rotation as normalized BYTE, LINEAR
    int n = add_cell_node(s, "rotation_byte_linear", boxes[1], 1);
    ChannelSpec c = channel(n, "rotation", "LINEAR", 4);
    c.keys.times = uniform_times(5, 0.5);
    for (float t : c.keys.times) push_quat(c.keys.values, axis_angle(0, 1, 0, kPi / 2 * t));
    c.component = kByte;
    c.formula = "rotation = axis y, angle (pi/2) t, t = 0, 0.5 .. 2; stored as round(q * 127), "
                "decoded max(c / 127, -1)";
    one_channel_animation(s, "rotation_byte_linear", c);
  }
  {  // 2: rotation as normalized SHORT, STEP
    int n = add_cell_node(s, "rotation_short_step", boxes[2], 2);
    ChannelSpec c = channel(n, "rotation", "STEP", 4);
    c.keys.times = uniform_times(6, 0.4);
    for (int k = 0; k < 6; ++k) push_quat(c.keys.values, axis_angle(1, 1, 0, kPi / 3 * k));
    c.component = kShort;
    c.formula = "rotation = axis (1,1,0)/sqrt 2, angle (pi/3) k at t = 0.4 k, k = 0..5; stored as "
                "round(q * 32767), decoded max(c / 32767, -1)";
    one_channel_animation(s, "rotation_short_step", c);
  }
  {  // 3: float rotation, LINEAR
    int n = add_cell_node(s, "rotation_float_linear", boxes[3], 3);
    ChannelSpec c = channel(n, "rotation", "LINEAR", 4);
    c.keys.times = uniform_times(5, 0.5);
    for (float t : c.keys.times) push_quat(c.keys.values, axis_angle(0.3, 0.9, 0.3, 2 * kPi / 3 * t));
    c.formula = "rotation = axis (0.3,0.9,0.3) normalized, angle (2 pi/3) t, t = 0, 0.5 .. 2";
    one_channel_animation(s, "rotation_float_linear", c);
  }
  {  // 4: weights as normalized UNSIGNED_BYTE, LINEAR, 2 targets
    int n = add_cell_node(s, "weights_ubyte_linear", morph2, 4);
    ChannelSpec c = channel(n, "weights", "LINEAR", 2);
    c.keys.times = uniform_times(5, 0.5);
    for (float t : c.keys.times) c.keys.values.insert(c.keys.values.end(), {t / 2, 1 - t / 2});
    c.component = kUByte;
    c.formula = "weights = (t/2, 1 - t/2), t = 0, 0.5 .. 2; stored as round(w * 255), decoded c / 255";
    one_channel_animation(s, "weights_ubyte_linear", c);
  }
  {  // 5: weights as normalized UNSIGNED_SHORT, STEP, 2 targets
    int n = add_cell_node(s, "weights_ushort_step", morph2, 5);
    ChannelSpec c = channel(n, "weights", "STEP", 2);
    c.keys.times = uniform_times(5, 0.5);
    c.keys.values = {0, 1, 0.25f, 0.5f, 0.8f, 0.1f, 0.4f, 0.6f, 1, 0};
    c.component = kUShort;
    c.formula = "weights listed: (0,1) (0.25,0.5) (0.8,0.1) (0.4,0.6) (1,0) at t = 0, 0.5 .. 2; stored as "
                "round(w * 65535), decoded c / 65535";
    one_channel_animation(s, "weights_ushort_step", c);
  }
  {  // 6: float weights, CUBICSPLINE, 3 targets
    int n = add_cell_node(s, "weights_float_cubicspline", morph3, 6);
    ChannelSpec c = channel(n, "weights", "CUBICSPLINE", 3);
    c.keys.times = {0, 0.5f, 1.25f, 2};
    c.keys.values = {0, 0, 0, 1, 0.5f, 0, 0.25f, 1, 0.5f, 0, 0, 1};
    c.keys.in_tangents = {0, 0, 0, 1, 0.5f, -0.5f, -1, 0.5f, 1, -0.25f, -1, 0.5f};
    c.keys.out_tangents = {2, 1, 0, 1, 0.5f, -0.5f, -1, 0.5f, 1, 0, 0, 0};
    c.formula = "weights listed (values, in- and out-tangents per key); first in-tangent and last "
                "out-tangent zero";
    one_channel_animation(s, "weights_float_cubicspline", c);
  }
  {  // 7: float translation, CUBICSPLINE with the analytic derivative as tangents
    int n = add_cell_node(s, "translation_cubicspline", boxes[4], 7);
    cell(7, &x, &z);
    ChannelSpec c = channel(n, "translation", "CUBICSPLINE", 3);
    c.keys.times = uniform_times(5, 0.5);
    for (size_t k = 0; k < 5; ++k) {
      double t = c.keys.times[k];
      float m = float(0.5 * kPi * std::cos(kPi * t));
      push3(c.keys.values, x, float(0.5 * std::sin(kPi * t)), z);
      push3(c.keys.in_tangents, 0, k == 0 ? 0 : m, 0);
      push3(c.keys.out_tangents, 0, k == 4 ? 0 : m, 0);
    }
    c.formula = format("translation = (%g, 0.5 sin(pi t), %g), tangents d/dt = (0, 0.5 pi cos(pi t), 0) "
                       "except first in and last out = 0, t = 0, 0.5 .. 2", x, z);
    one_channel_animation(s, "translation_cubicspline", c);
  }
  {  // 8: float rotation, CUBICSPLINE with dq/dt as tangents
    int n = add_cell_node(s, "rotation_cubicspline", boxes[5], 8);
    ChannelSpec c = channel(n, "rotation", "CUBICSPLINE", 4);
    c.keys.times = uniform_times(5, 0.5);
    for (size_t k = 0; k < 5; ++k) {
      double half = kPi / 4 * c.keys.times[k];  // theta / 2 with theta = (pi/2) t
      double rate = kPi / 4;                     // d(theta/2)/dt
      float dx = float(std::cos(half) * rate), dw = float(-std::sin(half) * rate);
      push_quat(c.keys.values, {float(std::sin(half)), 0, 0, float(std::cos(half))});
      push_quat(c.keys.in_tangents, k == 0 ? Quat{0, 0, 0, 0} : Quat{dx, 0, 0, dw});
      push_quat(c.keys.out_tangents, k == 4 ? Quat{0, 0, 0, 0} : Quat{dx, 0, 0, dw});
    }
    c.formula = "rotation = axis x, angle theta = (pi/2) t, q = (sin(theta/2), 0, 0, cos(theta/2)); "
                "tangents dq/dt = (pi/4)(cos(theta/2), 0, 0, -sin(theta/2)) except first in and last out = 0";
    one_channel_animation(s, "rotation_cubicspline", c);
  }
  {  // 9: sparse translation over a base bufferView, UNSIGNED_BYTE indices
    int n = add_cell_node(s, "translation_sparse_view_ubyte", boxes[6], 9);
    cell(9, &x, &z);
    ChannelSpec c = channel(n, "translation", "LINEAR", 3);
    c.keys.times = uniform_times(6, 0.4);
    std::vector<float> dense, replaced;
    for (int k = 0; k < 6; ++k) push3(dense, x, 0, float(z + 0.2 * k));
    std::vector<uint32_t> idx = {1, 4};
    for (uint32_t k : idx) push3(replaced, x, 0.6f, float(z + 0.2 * k));
    c.keys.values = apply_sparse(dense, idx, replaced);
    c.formula = format("dense translation = (%g, 0, %g + 0.2 k) at t = 0.4 k, k = 0..5; sparse keys 1 and 4 "
                       "replaced by y = 0.6", x, z);
    raw_channel_animation(s, "translation_sparse_view_ubyte", c, add_floats(a, c.keys.times, "SCALAR", true),
                          sparse_output(a, dense, true, idx, replaced, kUByte), sparse_form(idx, kUByte, true));
  }
  {  // 10: sparse translation without a bufferView (zeros beneath), UNSIGNED_SHORT indices; the
     // node hangs under a parent at its grid cell so the zero keys stay in place.
    cell(10, &x, &z);
    int n = add_node(a, {{"name", "translation_sparse_noview_ushort"}, {"mesh", boxes[7]}});
    s.roots.push_back(add_node(a, {{"name", "sparse_noview_parent"}, {"translation", {double(x), 0.0, double(z)}},
                                   {"children", {n}}}));
    ChannelSpec c = channel(n, "translation", "LINEAR", 3);
    c.keys.times = uniform_times(5, 0.5);
    std::vector<float> zeros(15, 0.0f), replaced = {0, 0.4f, 0, 0.4f, 0, 0, 0, 0, 0.4f};
    std::vector<uint32_t> idx = {0, 2, 4};
    c.keys.values = apply_sparse(zeros, idx, replaced);
    c.formula = "translation (in the parent's frame) = zeros with keys 0, 2, 4 replaced by (0,0.4,0) (0.4,0,0) "
                "(0,0,0.4), t = 0, 0.5 .. 2";
    raw_channel_animation(s, "translation_sparse_noview_ushort", c, add_floats(a, c.keys.times, "SCALAR", true),
                          sparse_output(a, zeros, false, idx, replaced, kUShort), sparse_form(idx, kUShort, false));
  }
  {  // 11: sparse translation over a base bufferView, UNSIGNED_INT indices
    int n = add_cell_node(s, "translation_sparse_view_uint", boxes[0], 11);
    cell(11, &x, &z);
    ChannelSpec c = channel(n, "translation", "LINEAR", 3);
    c.keys.times = uniform_times(4, 0.5);
    std::vector<float> dense, replaced = {float(x + 0.75), -0.5f, z};
    for (int k = 0; k < 4; ++k) push3(dense, float(x + 0.25 * k), 0, z);
    std::vector<uint32_t> idx = {3};
    c.keys.values = apply_sparse(dense, idx, replaced);
    c.formula = format("dense translation = (%g + 0.25 k, 0, %g) at t = 0.5 k, k = 0..3; sparse key 3 replaced "
                       "by y = -0.5", x, z);
    raw_channel_animation(s, "translation_sparse_view_uint", c, add_floats(a, c.keys.times, "SCALAR", true),
                          sparse_output(a, dense, true, idx, replaced, kUInt), sparse_form(idx, kUInt, true));
  }
  {  // 12: scale whose input accessor has byteOffset 8 inside a bufferView with its own byteOffset;
     // the 8 bytes skipped are two -1 times, so a reader that ignores byteOffset sees negative keys.
    int n = add_cell_node(s, "scale_offset_input", boxes[1], 12);
    ChannelSpec c = channel(n, "scale", "LINEAR", 3);
    c.keys.times = uniform_times(5, 0.5);
    for (float t : c.keys.times) {
      double w = std::sin(kPi * t);
      push3(c.keys.values, float(1 + 0.5 * w), 1, float(1 - 0.25 * w));
    }
    std::vector<float> padded = {-1, -1};
    padded.insert(padded.end(), c.keys.times.begin(), c.keys.times.end());
    int view = add_view_of(a, padded);
    size_t view_offset = a.json["bufferViews"][view]["byteOffset"].get<size_t>();
    if (view_offset == 0) throw std::logic_error("offset input view must not start the buffer");
    int input = push(a, "accessors", {{"bufferView", view}, {"byteOffset", 8}, {"componentType", kFloat},
                                      {"count", 5}, {"type", "SCALAR"}, {"min", {0.0}}, {"max", {2.0}}});
    c.formula = "scale = (1 + 0.5 sin(pi t), 1, 1 - 0.25 sin(pi t)), t = 0, 0.5 .. 2";
    raw_channel_animation(s, "scale_offset_input", c, input, add_floats(a, c.keys.values, "VEC3", false),
                          {{"componentType", kFloat}, {"normalized", false}},
                          {{"byteOffset", 8}, {"bufferViewByteOffset", view_offset}});
  }
  {  // 13: STEP translation whose keys start at 0.75 s, not 0
    int n = add_cell_node(s, "translation_step_late_start", boxes[2], 13);
    cell(13, &x, &z);
    ChannelSpec c = channel(n, "translation", "STEP", 3);
    c.keys.times = {0.75f, 1.25f, 2, 2.5f};
    const float dy[4] = {0, 0.5f, 1, 0.25f};
    for (float d : dy) push3(c.keys.values, x, d, z);
    c.formula = format("translation = (%g, y, %g), y listed 0, 0.5, 1, 0.25 at t = 0.75, 1.25, 2, 2.5", x, z);
    one_channel_animation(s, "translation_step_late_start", c);
  }
  set_scene(a, s.roots);
  return s;
}

}  // namespace

// The byteStride case: translation and scale interleaved in one bufferView (stride 24). The
// validator reports ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE, yet readers must honour the stride.
Scene strided_scene() {
  Scene s;
  Asset& a = s.a;
  int mesh = add_mesh(a, "box", make_box(0.5f, 0.5f, 0.5f), add_material(a, "orange", 0.95f, 0.5f, 0.1f));
  int n = add_node(a, {{"name", "strided"}, {"mesh", mesh}});
  s.roots.push_back(n);
  set_scene(a, s.roots);
  ChannelSpec t = channel(n, "translation", "LINEAR", 3), sc = channel(n, "scale", "LINEAR", 3);
  t.keys.times = sc.keys.times = uniform_times(5, 0.5);
  std::vector<float> interleaved;
  for (float time : t.keys.times) {
    double w = std::sin(kPi * time);
    push3(t.keys.values, float(w), float(0.5 * time), 0);
    push3(sc.keys.values, float(1 + 0.25 * time), 1, float(1 + 0.25 * time));
    push3(interleaved, float(w), float(0.5 * time), 0);
    push3(interleaved, float(1 + 0.25 * time), 1, float(1 + 0.25 * time));
  }
  t.formula = "translation = (sin(pi t), 0.5 t, 0), t = 0, 0.5 .. 2; bytes 0-11 of each 24-byte element";
  sc.formula = "scale = (1 + 0.25 t, 1, 1 + 0.25 t); bytes 12-23 of each 24-byte element";
  int input = add_floats(a, t.keys.times, "SCALAR", true);
  int view = add_view(a, append(a, interleaved), interleaved.size() * 4, 24);
  int out_t = push(a, "accessors", {{"bufferView", view}, {"componentType", kFloat}, {"count", 5}, {"type", "VEC3"}});
  int out_s = push(a, "accessors", {{"bufferView", view}, {"byteOffset", 12}, {"componentType", kFloat},
                                    {"count", 5}, {"type", "VEC3"}});
  AnimBuilder anim{"strided_outputs"};
  add_channel_accessors(a, anim, t, input, out_t, {{"byteStride", 24}, {"byteOffset", 0}});
  add_channel_accessors(a, anim, sc, input, out_s, {{"byteStride", 24}, {"byteOffset", 12}});
  add_animation(a, anim, s.anims);
  return s;
}

void write_accessor_assets(Out& out) {
  Scene s = accessor_scene();
  const std::string odd_bin = "accessors \xC3\xA9.bin";  // a space and U+00E9, percent-encoded in the URI
  write_gltf(out.dir / "accessors.gltf", s.a, "accessors.bin");
  write_glb(out.dir / "accessors.glb", s.a);
  write_embedded(out.dir / "accessors_embedded.gltf", s.a);
  write_gltf(out.dir / "accessors_percent.gltf", s.a, odd_bin);
  struct Form {
    const char* file;
    std::vector<std::string> deps;
    const char* note;
  } forms[] = {
      {"accessors.gltf", {"accessors.bin"}, "every accessor form, external .bin"},
      {"accessors.glb", {}, "the same scene as GLB (buffer 0 is the BIN chunk)"},
      {"accessors_embedded.gltf", {}, "the same scene with a base64 data URI"},
      {"accessors_percent.gltf", {odd_bin}, "the same scene; its .bin name has a space and a non-ASCII "
                                            "character, percent-encoded in the URI"},
  };
  for (const Form& f : forms) {
    Json e = file_entry(f.file, true, true);
    e["purpose"] = f.note;
    e["uri"] = f.deps.empty() ? Json(nullptr) : Json(percent_encode(f.deps[0]));
    e["dependencies"] = f.deps;
    e["extensionsRequired"] = {"KHR_mesh_quantization"};
    e["animations"] = s.anims;
    out.manifest.push_back(std::move(e));
  }

  Scene st = strided_scene();
  write_gltf(out.dir / "strided.gltf", st.a, "strided.bin");
  Json e = file_entry("strided.gltf", false, true);
  e["purpose"] = "animation outputs read through a bufferView with byteStride 24; readable, though the "
                 "validator rejects it";
  e["validator_errors"] = {"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE"};
  e["dependencies"] = {"strided.bin"};
  e["animations"] = st.anims;
  out.manifest.push_back(std::move(e));
}

}  // namespace gen
