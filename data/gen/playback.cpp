// Assets for playback checks (issue 10): rotation keys that flip hemisphere, spins of more than
// 180 degrees between keys, closed loops that turn a whole turn, CUBICSPLINE spins past the
// quaternion's other hemisphere, and a .gltf whose image sits beside it.
#include <cmath>
#include <cstring>

#include "gen.h"

namespace gen {

namespace {

constexpr double kDeg = kPi / 180;

Quat negated(Quat q) { return {-q.x, -q.y, -q.z, -q.w}; }

// A box on a node with a material of its own.
int box_node(Asset& a, const char* name, Json extra, float r, float g, float b) {
  Json n = {{"name", name}, {"mesh", add_mesh(a, name, make_box(0.3f, 0.2f, 0.4f), add_material(a, name, r, g, b))}};
  if (extra.is_object()) n.update(extra);
  return add_node(a, n);
}

// A mesh with two morph targets: x grows, y grows.
int morph_node(Asset& a, const char* name, Json extra) {
  MeshData box = make_box(0.3f, 0.3f, 0.3f);
  std::vector<float> grow_x(box.positions.size(), 0.0f), grow_y(box.positions.size(), 0.0f);
  for (size_t i = 0; i < box.positions.size(); i += 3) grow_x[i] = box.positions[i], grow_y[i + 1] = box.positions[i + 1];
  Json n = {{"name", name},
            {"mesh", add_mesh(a, name, box, add_material(a, name, 0.9f, 0.8f, 0.15f), {grow_x, grow_y})}};
  if (extra.is_object()) n.update(extra);
  return add_node(a, n);
}

// Open LINEAR tracks over 0 .. 2.4 s at uneven times; the rotations are the point.
Asset flips_scene(Json& anims) {
  Asset a = new_asset();
  int flipper = box_node(a, "flipper", {{"translation", {0.0, 0.5, 0.0}}}, 0.85f, 0.15f, 0.12f);
  int spinner = box_node(a, "spinner", {{"translation", {1.5, 0.0, 0.0}}}, 0.15f, 0.3f, 0.85f);
  int stepper = box_node(a, "stepper", {{"translation", {-1.5, 0.0, 0.0}}}, 0.2f, 0.7f, 0.25f);
  int carrier = box_node(a, "carrier", {{"children", {flipper}}}, 0.55f, 0.55f, 0.58f);
  int morpher = morph_node(a, "morpher", {{"translation", {0.0, 0.0, -1.5}}});
  int late = box_node(a, "late_turner", {{"translation", {0.0, 0.0, 1.5}}}, 0.9f, 0.5f, 0.1f);
  set_scene(a, {carrier, spinner, stepper, morpher, late});

  AnimBuilder anim{"flips"};
  const std::vector<float> times = {0.0f, 0.3f, 0.55f, 0.9f, 1.2f, 1.5f, 1.75f, 2.1f, 2.4f};

  ChannelSpec c = channel(carrier, "translation", "LINEAR", 3);
  c.keys.times = times;
  for (float t : times) push3(c.keys.values, float(1.5 * std::sin(1.3 * t)), float(0.5 * t), float(0.3 * std::cos(2.1 * t)));
  c.formula = "translation = (1.5 sin 1.3t, 0.5 t, 0.3 cos 2.1t) at t = 0, .3, .55, .9, 1.2, 1.5, 1.75, 2.1, 2.4";
  add_channel(a, anim, c);

  c = channel(carrier, "scale", "LINEAR", 3);
  c.keys.times = times;
  for (float t : times) push3(c.keys.values, float(1 + 0.25 * std::sin(2 * t)), float(1 + 0.2 * std::cos(3 * t)), 1.0f);
  c.formula = "scale = (1 + 0.25 sin 2t, 1 + 0.2 cos 3t, 1) at the flipper times";
  add_channel(a, anim, c);

  // Every odd key negated: consecutive keys q, then a key near -q. Key 4 is key 3 exactly negated
  // (a hold across a sign flip: slerp stays put, a component-wise player swings a whole turn).
  c = channel(flipper, "rotation", "LINEAR", 4);
  c.keys.times = times;
  for (int k = 0; k < int(times.size()); ++k) {
    int j = k == 4 ? 3 : k;
    Quat q = axis_angle(std::cos(0.4 * j), 1, std::sin(0.4 * j), 0.45 * j);
    push_quat(c.keys.values, k % 2 ? negated(q) : q);
  }
  c.formula = "rotation = (-1)^k * (axis (cos 0.4j, 1, sin 0.4j), angle 0.45 j rad), j = k except key 4 = key 3 "
              "(so key 4 = -key 3 exactly)";
  add_channel(a, anim, c);

  // A spin about a tilted axis with steps of 150 to 200 degrees: steps over 180 put the next key on
  // the far hemisphere, so shortest-path playback turns back the other way (by 360 - step).
  c = channel(spinner, "rotation", "LINEAR", 4);
  const double steps[] = {170, 200, 150, 190, 170, 200};
  double angle = 0;
  c.keys.times = uniform_times(7, 0.4);
  push_quat(c.keys.values, axis_angle(0, 1, 0.3, 0));
  for (double s : steps) push_quat(c.keys.values, axis_angle(0, 1, 0.3, (angle += s) * kDeg));
  c.formula = "rotation = axis (0, 1, 0.3), angle 0, 170, 370, 520, 710, 880, 1080 deg at t = 0.4 k";
  add_channel(a, anim, c);

  c = channel(stepper, "rotation", "STEP", 4);
  c.keys.times = {0.0f, 0.5f, 1.1f, 1.7f, 2.3f};
  for (int k = 0; k < 5; ++k) {
    Quat q = axis_angle(0, 0, 1, 40 * k * kDeg);
    push_quat(c.keys.values, k % 2 ? negated(q) : q);
  }
  c.formula = "STEP rotation = (-1)^k * (axis z, angle 40 k deg) at t = 0, .5, 1.1, 1.7, 2.3";
  add_channel(a, anim, c);

  // Two keys that start late (as BoxAnimated's rotation does), the first with w = -1: a 170-degree
  // turn about x whose keys sit on opposite hemispheres (dot -0.087).
  c = channel(late, "rotation", "LINEAR", 4);
  c.keys.times = {0.75f, 1.6f};
  push_quat(c.keys.values, {0, 0, 0, -1});
  push_quat(c.keys.values, axis_angle(1, 0, 0, 170 * kDeg));
  c.formula = "rotation (0, 0, 0, -1) at t = 0.75 (off the 10 fps grid), then axis x, angle 170 deg at t = 1.6";
  add_channel(a, anim, c);

  c = channel(morpher, "weights", "LINEAR", 2);
  c.keys.times = times;
  for (float t : times) {
    c.keys.values.push_back(float(0.5 - 0.5 * std::cos(2.2 * t)));
    c.keys.values.push_back(float(0.7 * std::sin(1.7 * t)));
  }
  c.formula = "weights = (0.5 - 0.5 cos 2.2t, 0.7 sin 1.7t): the second goes negative";
  add_channel(a, anim, c);
  add_animation(a, anim, anims);
  return a;
}

// Every track closes at t = 2 with a bit copy of its first key.
Asset closed_scene(Json& anims) {
  Asset a = new_asset();
  int flipper = box_node(a, "closed_flipper", {}, 0.85f, 0.15f, 0.12f);
  int spin = box_node(a, "closed_spin", {{"translation", {1.5, 0.0, 0.0}}}, 0.15f, 0.3f, 0.85f);
  int mover = box_node(a, "closed_mover", {{"translation", {-1.5, 0.0, 0.0}}}, 0.2f, 0.7f, 0.25f);
  int morpher = morph_node(a, "closed_morpher", {{"translation", {0.0, 0.0, -1.5}}});
  set_scene(a, {flipper, spin, mover, morpher});

  AnimBuilder anim{"flips_closed"};
  const std::vector<float> times = uniform_times(9, 0.25);
  auto close_with_first = [](ChannelSpec& c) {
    c.keys.values.insert(c.keys.values.end(), c.keys.values.begin(), c.keys.values.begin() + c.width);
  };

  ChannelSpec c = channel(flipper, "rotation", "LINEAR", 4);
  c.keys.times = times;
  for (int k = 0; k < 8; ++k) {
    Quat q = axis_angle(0.3, 1, 0.2, 0.9 * std::sin(kPi * 0.25 * k));
    push_quat(c.keys.values, k % 2 ? negated(q) : q);
  }
  close_with_first(c);
  c.formula = "rotation = (-1)^k * (axis (0.3, 1, 0.2), angle 0.9 sin(pi t)), t = 0.25 k; key 8 = key 0";
  add_channel(a, anim, c);

  // A whole turn in three steps of 120 degrees: the closing key (a copy of q0) is the negation of
  // where the turn arrives (360 degrees is -q0).
  c = channel(spin, "rotation", "LINEAR", 4);
  c.keys.times = {0.0f, float(2.0 / 3), float(4.0 / 3), 2.0f};
  for (int k = 0; k < 3; ++k) push_quat(c.keys.values, axis_angle(0.2, 1, 0, 120 * k * kDeg));
  close_with_first(c);
  c.formula = "rotation = axis (0.2, 1, 0), angle 0, 120, 240 deg at t = 0, 2/3, 4/3; key 3 (t = 2) = key 0";
  add_channel(a, anim, c);

  c = channel(mover, "translation", "LINEAR", 3);
  c.keys.times = times;
  for (int k = 0; k < 8; ++k) {
    double p = kPi * 0.25 * k;
    push3(c.keys.values, float(std::cos(p)), float(0.3 * std::sin(2 * p)), float(std::sin(p)));
  }
  close_with_first(c);
  c.formula = "translation = (cos pi t, 0.3 sin 2 pi t, sin pi t), t = 0.25 k; key 8 = key 0";
  add_channel(a, anim, c);

  c = channel(morpher, "weights", "LINEAR", 2);
  c.keys.times = times;
  for (int k = 0; k < 8; ++k) {
    double p = kPi * 0.25 * k;
    c.keys.values.push_back(float(0.5 - 0.5 * std::cos(p)));
    c.keys.values.push_back(float(0.6 * std::sin(p)));
  }
  close_with_first(c);
  c.formula = "weights = (0.5 - 0.5 cos pi t, 0.6 sin pi t), t = 0.25 k; key 8 = key 0";
  add_channel(a, anim, c);
  add_animation(a, anim, anims);
  return a;
}

// CUBICSPLINE keys with analytic tangents (first in-tangent and last out-tangent zero).
Asset cubic_scene(Json& anims) {
  Asset a = new_asset();
  int mover = box_node(a, "cubic_mover", {}, 0.85f, 0.15f, 0.12f);
  int spin = box_node(a, "cubic_spin", {{"translation", {1.5, 0.0, 0.0}}}, 0.15f, 0.3f, 0.85f);
  int sway = box_node(a, "cubic_sway", {{"translation", {-1.5, 0.0, 0.0}}}, 0.2f, 0.7f, 0.25f);
  int morpher = morph_node(a, "cubic_morpher", {{"translation", {0.0, 0.0, -1.5}}});
  set_scene(a, {mover, spin, sway, morpher});
  AnimBuilder anim{"cubic"};

  // f(t) gives value and derivative per component, written as key value and both tangents.
  auto cubic = [&](int node, const char* path, int width, std::vector<float> times, const char* formula, auto f) {
    ChannelSpec c = channel(node, path, "CUBICSPLINE", width);
    c.keys.times = times;
    for (size_t k = 0; k < times.size(); ++k) {
      std::vector<double> v(width), d(width);
      f(double(times[k]), v, d);
      for (int i = 0; i < width; ++i) {
        c.keys.values.push_back(float(v[i]));
        c.keys.in_tangents.push_back(k == 0 ? 0.0f : float(d[i]));
        c.keys.out_tangents.push_back(k + 1 == times.size() ? 0.0f : float(d[i]));
      }
    }
    c.formula = formula;
    add_channel(a, anim, c);
  };
  cubic(mover, "translation", 3, uniform_times(5, 0.5), "translation = (sin 2t, 0.5 t^2, cos t), tangents its derivative",
        [](double t, std::vector<double>& v, std::vector<double>& d) {
          v = {std::sin(2 * t), 0.5 * t * t, std::cos(t)};
          d = {2 * std::cos(2 * t), t, -std::sin(t)};
        });
  // 540 degrees over 2 s in steps of 90: the keys follow the quaternion continuously, so from
  // t = 4/3 on they sit on the hemisphere opposite the first key's.
  cubic(spin, "rotation", 4, uniform_times(7, 1.0 / 3),
        "rotation = axis (0, 1, 0), angle 270 t deg, t = k/3: q = (0, sin h, 0, cos h), h = 135 t deg; tangents dq/dt",
        [](double t, std::vector<double>& v, std::vector<double>& d) {
          double h = 135 * kDeg * t, dh = 135 * kDeg;
          v = {0, std::sin(h), 0, std::cos(h)};
          d = {0, dh * std::cos(h), 0, -dh * std::sin(h)};
        });
  cubic(sway, "rotation", 4, uniform_times(6, 0.4),
        "rotation = axis x, angle 1.6 sin 3t rad: q = (sin h, 0, 0, cos h), h = 0.8 sin 3t; tangents dq/dt",
        [](double t, std::vector<double>& v, std::vector<double>& d) {
          double h = 0.8 * std::sin(3 * t), dh = 2.4 * std::cos(3 * t);
          v = {std::sin(h), 0, 0, std::cos(h)};
          d = {dh * std::cos(h), 0, 0, -dh * std::sin(h)};
        });
  cubic(morpher, "weights", 2, uniform_times(5, 0.5), "weights = (0.5 - 0.5 cos 2t, 0.6 sin 2.5t), tangents its derivative",
        [](double t, std::vector<double>& v, std::vector<double>& d) {
          v = {0.5 - 0.5 * std::cos(2 * t), 0.6 * std::sin(2.5 * t)};
          d = {std::sin(2 * t), 1.5 * std::cos(2.5 * t)};
        });
  add_animation(a, anim, anims);
  return a;
}

// ---------------------------------------------------------------------------------------------
// A 4x4 RGB checker as a PNG.

std::vector<uint8_t> checker_png() {
  const int size = 4;
  std::vector<uint8_t> rgb;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      bool dark = (x + y) % 2;
      rgb.insert(rgb.end(), {uint8_t(dark ? 40 : 230), uint8_t(dark ? 60 : 200), uint8_t(dark ? 160 : 40)});
    }
  return rgb_png(size, size, rgb);
}

// A textured box moving along x; the image is a file beside the .gltf.
Asset textured_scene(Json& anims, const std::string& image_uri) {
  Asset a = new_asset();
  int material = add_material(a, "checker", 1, 1, 1);
  a.json["materials"][material]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  a.json["samplers"] = Json::array({{{"magFilter", 9728}, {"minFilter", 9728}}});
  a.json["images"] = Json::array({{{"uri", image_uri}}});
  a.json["textures"] = Json::array({{{"sampler", 0}, {"source", 0}}});
  MeshData box = make_box(0.5f, 0.5f, 0.5f);
  int mesh = add_mesh(a, "textured_box", box, material);
  std::vector<float> uv;  // each face's four corners get the whole image
  for (size_t v = 0; v < box.positions.size() / 3; ++v) {
    static const float corner[4][2] = {{0, 1}, {1, 1}, {1, 0}, {0, 0}};
    uv.insert(uv.end(), {corner[v % 4][0], corner[v % 4][1]});
  }
  a.json["meshes"][mesh]["primitives"][0]["attributes"]["TEXCOORD_0"] = add_floats(a, uv, "VEC2", false, kArrayBuffer);
  int node = add_node(a, {{"name", "textured_box"}, {"mesh", mesh}});
  set_scene(a, {node});
  AnimBuilder anim{"slide"};
  ChannelSpec c = channel(node, "translation", "LINEAR", 3);
  c.keys.times = {0, 1};
  c.keys.values = {-1, 0, 0, 1, 0, 0};
  c.formula = "translation listed (-1,0,0) (1,0,0) at t = 0, 1";
  add_channel(a, anim, c);
  add_animation(a, anim, anims);
  return a;
}

}  // namespace

void write_playback_assets(Out& out) {
  fs::create_directories(out.dir / "playback" / "textured");
  {
    Json anims = Json::array();
    write_gltf(out.dir / "playback" / "flips.gltf", flips_scene(anims), "flips.bin");
    out.manifest.push_back(asset_entry("playback/flips.gltf", true,
                                       "open LINEAR tracks: rotation keys alternating hemisphere (one exact q, -q "
                                       "pair), a spin with 150-200 degree steps, a STEP rotation with flips, a "
                                       "two-key 170-degree turn starting late at w = -1, translation, scale and "
                                       "signed weights",
                                       "flips.bin", anims));
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "playback" / "flips_closed.gltf", closed_scene(anims), "flips_closed.bin");
    Json e = asset_entry("playback/flips_closed.gltf", true,
                         "every track closes at t = 2 with a bit copy of its first key: flipping rotation keys, a "
                         "whole turn in 120-degree steps, a circle, weights",
                         "flips_closed.bin", anims);
    e["closed"] = true;
    e["period"] = 2.0;
    out.manifest.push_back(e);
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "playback" / "flips_cubic.gltf", cubic_scene(anims), "flips_cubic.bin");
    out.manifest.push_back(asset_entry("playback/flips_cubic.gltf", true,
                                       "CUBICSPLINE tracks with analytic tangents: a 540-degree spin (keys past "
                                       "the far hemisphere), a sway, translation, weights",
                                       "flips_cubic.bin", anims));
  }
  {
    std::vector<uint8_t> png = checker_png();
    write_bytes(out.dir / "playback" / "textured" / "checker.png", png.data(), png.size());
    Json anims = Json::array();
    write_gltf(out.dir / "playback" / "textured" / "textured.gltf", textured_scene(anims, "checker.png"), "textured.bin");
    Json e = asset_entry("playback/textured/textured.gltf", true,
                         "a textured box whose PNG (4x4 checker) sits beside the .gltf", "textured.bin", anims);
    e["dependencies"].push_back("checker.png");
    e["images"] = {{{"uri", "checker.png"}, {"byteLength", png.size()}}};
    out.manifest.push_back(e);
  }
}

}  // namespace gen
