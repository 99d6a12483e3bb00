// pointers/: KHR_animation_pointer channels of every kind the glTF Object Model types: node TRS
// and weights through pointers, a material's base colour and emissive factors, a
// KHR_texture_transform offset, a camera's yfov, a KHR_lights_punctual light's colour and
// intensity, morph weights of a mesh, and a KHR_node_visibility bool; plus a file of pointers
// that do not resolve (bake keeps them as they were, with a warning).
#include <cmath>

#include "gen.h"

namespace gen {

namespace {

Json pointer_entry(const std::string& file, bool valid, const char* purpose, const std::string& bin, Json anims) {
  Json e = asset_entry(file, valid, purpose, bin, std::move(anims));
  e["extensionsUsed"] = {"KHR_animation_pointer"};
  return e;
}

ChannelSpec pointer_channel(const char* pointer, const char* interpolation, int width) {
  ChannelSpec c = channel(-1, "pointer", interpolation, width);
  c.pointer = pointer;
  return c;
}

// The scene every pointer file animates: a textured box (material 0 with a texture transform), a
// morphing box (mesh 1, two targets), a camera node, a light node and a node with visibility.
struct Scene {
  int box = -1, morph = -1, camera = -1, light = -1, hidden = -1;
};

Scene add_scene(Asset& a) {
  Scene s;
  use_extension(a, "KHR_texture_transform", false);
  use_extension(a, "KHR_lights_punctual", false);
  int tinted = add_material(a, "tinted", 0.8f, 0.2f, 0.1f);
  Json& pbr = a.json["materials"][tinted]["pbrMetallicRoughness"];
  pbr["baseColorTexture"] = {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.0, 0.0}}}}}}};
  a.json["materials"][tinted]["emissiveFactor"] = {0.0, 0.0, 0.0};
  // A texture with no source: the pointer needs the textureInfo, the picture does not matter here.
  a.json["samplers"] = Json::array({{{"magFilter", 9728}, {"minFilter", 9728}}});
  a.json["textures"] = Json::array({{{"sampler", 0}}});
  MeshData box = make_box(0.5f, 0.5f, 0.5f);
  int mesh = add_mesh(a, "tinted_box", box, tinted);
  std::vector<float> uv;
  for (size_t v = 0; v < box.positions.size() / 3; ++v) uv.insert(uv.end(), {float(v % 2), float((v / 2) % 2)});
  a.json["meshes"][mesh]["primitives"][0]["attributes"]["TEXCOORD_0"] = add_floats(a, uv, "VEC2", false, kArrayBuffer);
  s.box = add_node(a, {{"name", "box"}, {"mesh", mesh}});

  MeshData mb = make_box(0.25f, 0.25f, 0.25f);
  std::vector<float> up(mb.positions.size(), 0.0f), out(mb.positions.size(), 0.0f);
  for (size_t v = 0; v < mb.positions.size() / 3; ++v) {
    up[3 * v + 1] = 0.5f;
    out[3 * v] = mb.positions[3 * v];
  }
  int morph_mesh = add_mesh(a, "morph_box", mb, add_material(a, "grey", 0.5f, 0.5f, 0.5f), {up, out});
  a.json["meshes"][morph_mesh]["weights"] = {0.0, 0.0};
  s.morph = add_node(a, {{"name", "morph"}, {"mesh", morph_mesh}, {"translation", {2.0, 0.0, 0.0}}, {"weights", {0.0, 0.0}}});

  a.json["cameras"] = Json::array({{{"type", "perspective"},
                                    {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100.0}, {"aspectRatio", 1.5}}}}});
  s.camera = add_node(a, {{"name", "camera"}, {"camera", 0}, {"translation", {0.0, 1.0, 6.0}}});
  a.json["extensions"]["KHR_lights_punctual"]["lights"] =
      Json::array({{{"name", "lamp"}, {"type", "point"}, {"color", {1.0, 1.0, 1.0}}, {"intensity", 5.0}}});
  s.light = add_node(a, {{"name", "light"}, {"translation", {0.0, 3.0, 2.0}},
                         {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  s.hidden = add_node(a, {{"name", "blinker"}, {"mesh", mesh}, {"translation", {-2.0, 0.0, 0.0}}});
  set_scene(a, {s.box, s.morph, s.camera, s.light, s.hidden});
  return s;
}

// One channel of each float kind in one animation, key times off the common frame grids.
Asset kinds_scene(Json& anims) {
  Asset a = new_asset();
  const Scene s = add_scene(a);
  AnimBuilder anim{"every_kind"};
  const std::vector<float> times = {0, 0.37f, 1.1f, 2};
  auto node_ptr = [&](const char* prop) { return "/nodes/" + std::to_string(s.box) + "/" + prop; };
  ChannelSpec t = pointer_channel("", "LINEAR", 3);
  t.pointer = node_ptr("translation");
  t.keys.times = times;
  t.keys.values = {0, 0, 0, 1, 0.5f, 0, 0, 1, 0, -1, 0, 0};
  t.formula = "translation listed (0,0,0) (1,0.5,0) (0,1,0) (-1,0,0)";
  add_channel(a, anim, t);
  ChannelSpec r = pointer_channel("", "LINEAR", 4);
  r.pointer = node_ptr("rotation");
  r.keys.times = times;
  for (float k : {0.0f, 1.0f, 2.0f, 3.0f}) push_quat(r.keys.values, axis_angle(0, 1, 0, kPi / 3 * k));
  r.formula = "rotation about y by (pi/3) k at key k";
  add_channel(a, anim, r);
  ChannelSpec sc = pointer_channel("", "STEP", 3);
  sc.pointer = node_ptr("scale");
  sc.keys.times = times;
  sc.keys.values = {1, 1, 1, 1.5f, 1.5f, 1.5f, 0.5f, 0.5f, 0.5f, 1, 1, 1};
  sc.formula = "scale listed 1, 1.5, 0.5, 1 (uniform), STEP";
  add_channel(a, anim, sc);
  ChannelSpec w = pointer_channel("", "LINEAR", 2);
  w.pointer = "/nodes/" + std::to_string(s.morph) + "/weights";
  w.keys.times = times;
  w.keys.values = {0, 0, 1, 0, 0, 1, 0.5f, 0.5f};
  w.formula = "node weights listed (0,0) (1,0) (0,1) (0.5,0.5)";
  add_channel(a, anim, w);
  // A colour that reaches 1 and comes back: any smooth curve through it overshoots [0, 1].
  ChannelSpec base = pointer_channel("/materials/0/pbrMetallicRoughness/baseColorFactor", "LINEAR", 4);
  base.keys.times = times;
  base.keys.values = {0, 0, 0, 1, 1, 0.5f, 0, 1, 0.2f, 1, 0, 1, 1, 1, 1, 1};
  base.formula = "baseColorFactor listed (0,0,0,1) (1,0.5,0,1) (0.2,1,0,1) (1,1,1,1)";
  add_channel(a, anim, base);
  ChannelSpec em = pointer_channel("/materials/0/emissiveFactor", "CUBICSPLINE", 3);
  em.keys.times = {0, 1, 2};
  em.keys.values = {0, 0, 0, 0.5f, 0.25f, 1, 0, 0, 0};
  em.keys.in_tangents = {0, 0, 0, 0, 0, 0, -0.5f, -0.25f, 0};
  em.keys.out_tangents = {0.5f, 0.25f, 0, 0, 0, 0, 0, 0, 0};
  em.formula = "emissiveFactor CUBICSPLINE: (0,0,0) (0.5,0.25,1) (0,0,0), tangents listed";
  add_channel(a, anim, em);
  ChannelSpec off = pointer_channel("/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/offset",
                                    "LINEAR", 2);
  off.keys.times = times;
  off.keys.values = {0, 0, 0.25f, 0, 0.25f, 0.5f, 1, 1};
  off.formula = "KHR_texture_transform offset listed (0,0) (0.25,0) (0.25,0.5) (1,1)";
  add_channel(a, anim, off);
  ChannelSpec fov = pointer_channel("/cameras/0/perspective/yfov", "LINEAR", 1);
  fov.keys.times = times;
  fov.keys.values = {0.8f, 0.05f, 1.2f, 0.8f};
  fov.formula = "yfov listed 0.8, 0.05, 1.2, 0.8 (a smooth curve through 0.05 dips below 0)";
  add_channel(a, anim, fov);
  ChannelSpec col = pointer_channel("/extensions/KHR_lights_punctual/lights/0/color", "LINEAR", 3);
  col.keys.times = times;
  col.keys.values = {1, 1, 1, 1, 0.2f, 0.2f, 0.2f, 1, 0.2f, 1, 1, 1};
  col.formula = "light colour listed white, red, green, white";
  add_channel(a, anim, col);
  ChannelSpec in = pointer_channel("/extensions/KHR_lights_punctual/lights/0/intensity", "LINEAR", 1);
  in.keys.times = times;
  in.keys.values = {5, 0, 20, 5};
  in.formula = "light intensity listed 5, 0, 20, 5";
  add_channel(a, anim, in);
  add_animation(a, anim, anims);

  AnimBuilder mw{"mesh_weights"};
  ChannelSpec m = pointer_channel("/meshes/1/weights", "LINEAR", 2);
  m.keys.times = {0, 0.5f, 1};
  m.keys.values = {0, 0, 1, 0.25f, 0, 1};
  m.formula = "mesh weights listed (0,0) (1,0.25) (0,1), SCALAR output (float[]: one weight per element)";
  add_channel_accessors(a, mw, m, add_floats(a, m.keys.times, "SCALAR", true), add_floats(a, m.keys.values, "SCALAR", false),
                        {{"componentType", kFloat}, {"normalized", false}});
  add_animation(a, mw, anims);
  return a;
}

// KHR_node_visibility: a bool, unsigned bytes, STEP (the manifest's checker decodes only float and
// normalized outputs, so this file has no manifest entry; test_pointers.py reads it itself).
Asset visibility_scene() {
  Asset a = new_asset();
  const Scene s = add_scene(a);
  use_extension(a, "KHR_node_visibility", false);
  use_extension(a, "KHR_animation_pointer", false);
  a.json["nodes"][s.hidden]["extensions"]["KHR_node_visibility"] = {{"visible", true}};
  const std::vector<float> times = {0, 0.37f, 1.1f, 2};
  const std::vector<uint8_t> visible = {1, 0, 1, 0};
  const int input = add_floats(a, times, "SCALAR", true);
  const int view = add_view_of(a, visible);
  const int output = push(a, "accessors", {{"bufferView", view}, {"componentType", kUByte}, {"count", 4}, {"type", "SCALAR"}});
  const std::string ptr = "/nodes/" + std::to_string(s.hidden) + "/extensions/KHR_node_visibility/visible";
  Json channel = {{"sampler", 0}, {"target", {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", ptr}}}}}}}};
  // A LINEAR colour beside it, so a smooth mode has something to act on.
  std::vector<float> colour = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1, 1, 1, 1, 1};
  const int colours = add_floats(a, colour, "VEC4", false);
  Json colour_channel = {{"sampler", 1},
                         {"target", {{"path", "pointer"},
                                     {"extensions", {{"KHR_animation_pointer", {{"pointer", "/materials/0/pbrMetallicRoughness/baseColorFactor"}}}}}}}};
  push(a, "animations", {{"name", "blink"},
                         {"channels", {channel, colour_channel}},
                         {"samplers", {{{"input", input}, {"interpolation", "STEP"}, {"output", output}},
                                       {{"input", input}, {"interpolation", "LINEAR"}, {"output", colours}}}}});
  return a;
}

// What render draws of pointers: an unlit slab facing +Z under a holder node, static colour
// (0.2, 0.6, 0.2). Animation 0 turns its baseColorFactor from red to blue (LINEAR, keys at 0 and
// 2); animation 1 hides the holder, and so the slab, between 1 and 2 (STEP bool keys true, false,
// true at 0, 1, 2); animation 2 raises the MASK material's alphaCutoff from 0.5 to 1.5 (LINEAR,
// keys at 0 and 2), past the slab's alpha 1 after t = 1. No manifest entry: the checker decodes
// no bool outputs.
Asset tint_scene() {
  Asset a = new_asset();
  use_extension(a, "KHR_materials_unlit", false);
  use_extension(a, "KHR_node_visibility", false);
  use_extension(a, "KHR_animation_pointer", false);
  const int mat = add_material(a, "tint", 0.2f, 0.6f, 0.2f, true);
  a.json["materials"][mat]["extensions"]["KHR_materials_unlit"] = Json::object();
  a.json["materials"][mat]["alphaMode"] = "MASK";
  a.json["materials"][mat]["alphaCutoff"] = 0.5;
  const int mesh = add_mesh(a, "slab", make_box(0.5f, 0.5f, 0.02f), mat);
  const int slab = add_node(a, {{"name", "slab"}, {"mesh", mesh}});
  const int holder = add_node(a, {{"name", "holder"}, {"children", {slab}},
                                  {"extensions", {{"KHR_node_visibility", {{"visible", true}}}}}});
  set_scene(a, {holder});
  const int times = add_floats(a, {0, 2}, "SCALAR", true);
  const int colours = add_floats(a, {1, 0, 0, 1, 0, 0, 1, 1}, "VEC4", false);
  auto target = [](const std::string& ptr) {
    return Json{{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", ptr}}}}}};
  };
  push(a, "animations", {{"name", "red_to_blue"},
                         {"channels", {{{"sampler", 0}, {"target", target("/materials/0/pbrMetallicRoughness/baseColorFactor")}}}},
                         {"samplers", {{{"input", times}, {"interpolation", "LINEAR"}, {"output", colours}}}}});
  const int blink_times = add_floats(a, {0, 1, 2}, "SCALAR", true);
  const std::vector<uint8_t> visible = {1, 0, 1};
  const int view = add_view_of(a, visible);
  const int output = push(a, "accessors", {{"bufferView", view}, {"componentType", kUByte}, {"count", 3}, {"type", "SCALAR"}});
  const std::string ptr = "/nodes/" + std::to_string(holder) + "/extensions/KHR_node_visibility/visible";
  push(a, "animations", {{"name", "blink"},
                         {"channels", {{{"sampler", 0}, {"target", target(ptr)}}}},
                         {"samplers", {{{"input", blink_times}, {"interpolation", "STEP"}, {"output", output}}}}});
  const int cutoffs = add_floats(a, {0.5f, 1.5f}, "SCALAR", false);
  push(a, "animations", {{"name", "cut"},
                         {"channels", {{{"sampler", 0}, {"target", target("/materials/0/alphaCutoff")}}}},
                         {"samplers", {{{"input", times}, {"interpolation", "LINEAR"}, {"output", cutoffs}}}}});
  return a;
}

// LINEAR KHR_animation_pointer channels with two or more keys each, as one animation (no manifest
// entry: these files test pictures, and the bake tests have kinds.gltf).
struct PointerKeys {
  std::string pointer;
  std::vector<float> times, values;
  const char* type;  // SCALAR, VEC2, VEC3
};

void add_pointer_animation(Asset& a, const char* name, const std::vector<PointerKeys>& keys) {
  Json channels = Json::array(), samplers = Json::array();
  for (const PointerKeys& k : keys) {
    const int input = add_floats(a, k.times, "SCALAR", true);
    const int output = add_floats(a, k.values, k.type, false);
    channels.push_back({{"sampler", samplers.size()},
                        {"target", {{"path", "pointer"}, {"extensions", {{"KHR_animation_pointer", {{"pointer", k.pointer}}}}}}}});
    samplers.push_back({{"input", input}, {"interpolation", "LINEAR"}, {"output", output}});
  }
  push(a, "animations", {{"name", name}, {"channels", channels}, {"samplers", samplers}});
}

// A 1 x 1 slab facing +Z (0.04 thick), its UVs planar: u = x + 0.5, v = 0.5 - y (glTF's v runs
// down the image), so a front view shows the texture once, upright, u growing to the right.
// uv_set 1: TEXCOORD_0 all zero (a reader of the wrong set sees texel (0, 0) everywhere) and the
// planar UVs in TEXCOORD_1.
int add_slab(Asset& a, const char* name, int material, int uv_set) {
  const MeshData slab = make_box(0.5f, 0.5f, 0.02f);
  const int mesh = add_mesh(a, name, slab, material);
  std::vector<float> planar, zero;
  for (size_t v = 0; v < slab.positions.size() / 3; ++v) {
    planar.insert(planar.end(), {slab.positions[3 * v] + 0.5f, 0.5f - slab.positions[3 * v + 1]});
    zero.insert(zero.end(), {0.0f, 0.0f});
  }
  Json& attributes = a.json["meshes"][mesh]["primitives"][0]["attributes"];
  attributes["TEXCOORD_0"] = add_floats(a, uv_set == 0 ? planar : zero, "VEC2", false, kArrayBuffer);
  if (uv_set == 1) attributes["TEXCOORD_1"] = add_floats(a, planar, "VEC2", false, kArrayBuffer);
  return mesh;
}

// A material lit by nothing but what it emits: black base, metallic 1 (so F0 is black too),
// roughness 1.
int add_black_metal(Asset& a, const char* name) {
  const int m = add_material(a, name, 0, 0, 0);
  a.json["materials"][m]["pbrMetallicRoughness"]["metallicFactor"] = 1.0;
  a.json["materials"][m]["pbrMetallicRoughness"]["roughnessFactor"] = 1.0;
  return m;
}

// Emissive: a black metal slab that shows only its emission, emissiveFactor (0.1, 0.2, 0.3) at
// KHR_materials_emissive_strength 1. Animation 0 "glow": emissiveFactor (0,0,0) at 0 s to
// (1, 0.5, 0.25) at 2 s; animation 1 "strength": emissiveStrength 1 at 0 s to 3 at 2 s.
Asset glow_scene() {
  Asset a = new_asset();
  use_extension(a, "KHR_materials_emissive_strength", false);
  use_extension(a, "KHR_animation_pointer", false);
  const int mat = add_black_metal(a, "glow");
  a.json["materials"][mat]["emissiveFactor"] = {0.1, 0.2, 0.3};
  a.json["materials"][mat]["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", 1.0}};
  set_scene(a, {add_node(a, {{"name", "slab"}, {"mesh", add_slab(a, "slab", mat, 0)}})});
  add_pointer_animation(a, "glow", {{"/materials/0/emissiveFactor", {0, 2}, {0, 0, 0, 1, 0.5f, 0.25f}, "VEC3"}});
  add_pointer_animation(a, "strength",
                        {{"/materials/0/extensions/KHR_materials_emissive_strength/emissiveStrength", {0, 2}, {1, 3}, "SCALAR"}});
  return a;
}

// Metallic and roughness: a slab turned so that its normal is the half vector between render's
// key light for a camera on +Z (normalize(-0.45, 0.75, 0.5), render/job.cpp key_light) and the
// view direction +Z, so the highlight's peak sits on the whole slab seen from --camera 0,0.
// Base colour (0.5, 0.2, 0.1), metallic 0, roughness 1. Animation 0 "polish": roughnessFactor
// 1 at 0 s to 0.4 at 2 s; animation 1 "metal": metallicFactor 0 to 1 over 0..2 s at roughness 0.5.
Asset shine_scene() {
  Asset a = new_asset();
  use_extension(a, "KHR_animation_pointer", false);
  const int mat = add_material(a, "shine", 0.5f, 0.2f, 0.1f);
  a.json["materials"][mat]["pbrMetallicRoughness"]["roughnessFactor"] = 1.0;
  const double l[3] = {-0.45, 0.75, 0.5}, ll = std::sqrt(l[0] * l[0] + l[1] * l[1] + l[2] * l[2]);
  double h[3] = {l[0] / ll, l[1] / ll, l[2] / ll + 1};
  const double hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
  for (double& c : h) c /= hl;
  // The rotation taking +Z to h: about z x h, by acos(h.z).
  const double sx = -h[1], sy = h[0], sl = std::sqrt(sx * sx + sy * sy), angle = std::acos(h[2]);
  const Quat q = axis_angle(sx / sl, sy / sl, 0, angle);
  const int slab = add_node(a, {{"name", "slab"}, {"mesh", add_slab(a, "slab", mat, 0)}, {"rotation", {q.x, q.y, q.z, q.w}}});
  set_scene(a, {slab});
  add_pointer_animation(a, "polish", {{"/materials/0/pbrMetallicRoughness/roughnessFactor", {0, 2}, {1, 0.4f}, "SCALAR"}});
  add_pointer_animation(a, "metal", {{"/materials/0/pbrMetallicRoughness/metallicFactor", {0, 2}, {0, 1}, "SCALAR"},
                                     {"/materials/0/pbrMetallicRoughness/roughnessFactor", {0, 2}, {0.5f, 0.5f}, "SCALAR"}});
  return a;
}

// Texture transforms and lenses: a 2 x 1 texture, red texel then blue (NEAREST, REPEAT), on
// slab A (unlit base colour, at the origin) and as slab B's emissive texture (black metal,
// emissive 1, TEXCOORD_1, at x = 10). Cameras: 0 orthographic xmag = ymag = 0.5 at (0, 0, 5)
// (slab A fills the tile), 1 the same at (10, 0, 5) (slab B), 2 perspective yfov 0.5 at (0, 0, 5).
// Animations, LINEAR over 0..2 s: 0 "slide" base offset (0,0) to (1,0); 1 "stretch" base scale
// (1,1) to (3,1); 2 "turn" base rotation 0 to pi/2; 3 "glow_slide" emissive offset (0,0) to
// (1,0); 4 "zoom" camera 2 yfov 0.3 to 0.9; 5 "ortho_zoom" camera 0 xmag and ymag 0.5 to 1.
Asset uv_scene() {
  Asset a = new_asset();
  use_extension(a, "KHR_materials_unlit", false);
  use_extension(a, "KHR_texture_transform", false);
  use_extension(a, "KHR_animation_pointer", false);
  const std::vector<uint8_t> png = rgb_png(2, 1, {255, 0, 0, 0, 0, 255});
  a.json["images"] = Json::array({{{"bufferView", add_view_of(a, png)}, {"mimeType", "image/png"}}});
  a.json["samplers"] = Json::array({{{"magFilter", 9728}, {"minFilter", 9728}}});
  a.json["textures"] = Json::array({{{"sampler", 0}, {"source", 0}}});
  const Json transform = {{"offset", {0.0, 0.0}}, {"scale", {1.0, 1.0}}, {"rotation", 0.0}};
  const int checker = add_material(a, "checker", 1, 1, 1);
  a.json["materials"][checker]["extensions"]["KHR_materials_unlit"] = Json::object();
  a.json["materials"][checker]["pbrMetallicRoughness"]["baseColorTexture"] = {
      {"index", 0}, {"extensions", {{"KHR_texture_transform", transform}}}};
  const int glow = add_black_metal(a, "glow_checker");
  a.json["materials"][glow]["emissiveFactor"] = {1.0, 1.0, 1.0};
  a.json["materials"][glow]["emissiveTexture"] = {
      {"index", 0}, {"texCoord", 1}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.0, 0.0}}}}}}};
  const int slab_a = add_node(a, {{"name", "slab_a"}, {"mesh", add_slab(a, "slab_a", checker, 0)}});
  const int slab_b = add_node(a, {{"name", "slab_b"}, {"mesh", add_slab(a, "slab_b", glow, 1)}, {"translation", {10.0, 0.0, 0.0}}});
  const Json ortho = {{"type", "orthographic"}, {"orthographic", {{"xmag", 0.5}, {"ymag", 0.5}, {"znear", 0.1}, {"zfar", 20.0}}}};
  a.json["cameras"] = Json::array({ortho, ortho,
                                   {{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}, {"zfar", 50.0}}}}});
  const int front = add_node(a, {{"name", "front"}, {"camera", 0}, {"translation", {0.0, 0.0, 5.0}}});
  const int front_b = add_node(a, {{"name", "front_b"}, {"camera", 1}, {"translation", {10.0, 0.0, 5.0}}});
  const int lens = add_node(a, {{"name", "lens"}, {"camera", 2}, {"translation", {0.0, 0.0, 5.0}}});
  set_scene(a, {slab_a, slab_b, front, front_b, lens});
  const std::string base = "/materials/0/pbrMetallicRoughness/baseColorTexture/extensions/KHR_texture_transform/";
  add_pointer_animation(a, "slide", {{base + "offset", {0, 2}, {0, 0, 1, 0}, "VEC2"}});
  add_pointer_animation(a, "stretch", {{base + "scale", {0, 2}, {1, 1, 3, 1}, "VEC2"}});
  add_pointer_animation(a, "turn", {{base + "rotation", {0, 2}, {0, float(kPi / 2)}, "SCALAR"}});
  add_pointer_animation(a, "glow_slide", {{"/materials/1/emissiveTexture/extensions/KHR_texture_transform/offset", {0, 2},
                                           {0, 0, 1, 0}, "VEC2"}});
  add_pointer_animation(a, "zoom", {{"/cameras/2/perspective/yfov", {0, 2}, {0.3f, 0.9f}, "SCALAR"}});
  add_pointer_animation(a, "ortho_zoom", {{"/cameras/0/orthographic/xmag", {0, 2}, {0.5f, 1}, "SCALAR"},
                                          {"/cameras/0/orthographic/ymag", {0, 2}, {0.5f, 1}, "SCALAR"}});
  return a;
}

// Pointers a reader cannot resolve, each beside one that it can: a missing material, a property
// the Object Model does not list, a VEC2 output on a float3 property, a bool on LINEAR floats,
// and a second channel on one property. Valid JSON, loadable: bake keeps those channels as they were.
Asset lenient_scene(Json& anims) {
  Asset a = new_asset();
  const Scene s = add_scene(a);
  use_extension(a, "KHR_node_visibility", false);
  a.json["nodes"][s.hidden]["extensions"]["KHR_node_visibility"] = {{"visible", true}};
  AnimBuilder anim{"unresolved"};
  auto add = [&](const char* pointer, int width, std::vector<float> values) {
    ChannelSpec c = pointer_channel(pointer, "LINEAR", width);
    c.keys.times = {0, 1};
    c.keys.values = std::move(values);
    c.formula = "two keys listed";
    add_channel(a, anim, c);
  };
  add("/materials/0/pbrMetallicRoughness/roughnessFactor", 1, {0.2f, 0.9f});
  add("/materials/9/emissiveFactor", 3, {0, 0, 0, 1, 1, 1});
  add("/materials/0/pbrMetallicRoughness/glow", 1, {0, 1});
  add("/materials/0/emissiveFactor", 2, {0, 0, 1, 1});
  add("/nodes/4/extensions/KHR_node_visibility/visible", 1, {0, 1});
  add("/materials/0/pbrMetallicRoughness/roughnessFactor", 1, {0.9f, 0.2f});
  add_animation(a, anim, anims);
  return a;
}

}  // namespace

void write_pointer_assets(Out& out) {
  fs::create_directories(out.dir / "pointers");
  {
    Json anims = Json::array();
    write_gltf(out.dir / "pointers" / "kinds.gltf", kinds_scene(anims), "kinds.bin");
    out.manifest.push_back(pointer_entry("pointers/kinds.gltf", true,
                                         "KHR_animation_pointer of every float kind: node TRS and weights, base colour "
                                         "(reaching 0 and 1), CUBICSPLINE emissive, texture transform offset, camera yfov, "
                                         "light colour and intensity, mesh weights",
                                         "kinds.bin", anims));
  }
  write_gltf(out.dir / "pointers" / "visibility.gltf", visibility_scene(), "visibility.bin");
  write_gltf(out.dir / "pointers" / "tint.gltf", tint_scene(), "tint.bin");
  write_gltf(out.dir / "pointers" / "glow.gltf", glow_scene(), "glow.bin");
  write_gltf(out.dir / "pointers" / "shine.gltf", shine_scene(), "shine.bin");
  write_gltf(out.dir / "pointers" / "uv.gltf", uv_scene(), "uv.bin");
  {
    Json anims = Json::array();
    write_gltf(out.dir / "pointers" / "lenient.gltf", lenient_scene(anims), "lenient.bin");
    out.manifest.push_back(pointer_entry("pointers/lenient.gltf", false,
                                         "pointers that do not resolve (missing object, unknown property, type mismatch, "
                                         "bool on LINEAR, a duplicate) beside one that does",
                                         "lenient.bin", anims));
  }
}

}  // namespace gen
