// Assets for looping, STEP edges, KHR_animation_pointer and non-unit rotations.
#include <cmath>
#include <stdexcept>

#include "gen.h"

namespace gen {

namespace {

constexpr double kPeriod = 2.0;  // loop period of loop_closed / loop_open
constexpr int kSegments = 8;     // keys per period

Json entry(const char* file, bool valid, const char* purpose, const char* bin) {
  Json e = file_entry(file, valid, true);
  e["purpose"] = purpose;
  e["dependencies"] = {bin};
  return e;
}

// One period of periodic motion on four nodes. closed: a ninth key at t = period that is a bit
// copy of the first (a rotation by 2 pi would be -q; the copy keeps q, so the last segment takes
// the short way round, which is what a closed loop means).
Asset loop_scene(bool closed, Json& anims) {
  Asset a = new_asset();
  MeshData box = make_box(0.3f, 0.3f, 0.3f);
  std::vector<float> grow_y(box.positions.size(), 0.0f), grow_x(box.positions.size(), 0.0f);
  for (size_t i = 0; i < box.positions.size(); i += 3) grow_x[i] = box.positions[i], grow_y[i + 1] = box.positions[i + 1];
  int orbit = add_node(a, {{"name", "orbit"},
                           {"mesh", add_mesh(a, "orbit_box", box, add_material(a, "red", 0.85f, 0.15f, 0.12f))}});
  int spinner = add_node(a, {{"name", "spinner"}, {"translation", {2.5, 0.0, 0.0}},
                             {"mesh", add_mesh(a, "spinner_box", make_box(0.6f, 0.15f, 0.3f),
                                               add_material(a, "blue", 0.15f, 0.3f, 0.85f))}});
  int pulse = add_node(a, {{"name", "pulse"}, {"translation", {-2.5, 0.0, 0.0}},
                           {"mesh", add_mesh(a, "pulse_box", box, add_material(a, "green", 0.2f, 0.7f, 0.25f))}});
  int breather = add_node(a, {{"name", "breather"}, {"translation", {0.0, 0.0, -2.5}},
                              {"mesh", add_mesh(a, "breather_box", box, add_material(a, "yellow", 0.9f, 0.8f, 0.15f),
                                                {grow_x, grow_y})}});
  set_scene(a, {orbit, spinner, pulse, breather});

  int n = closed ? kSegments + 1 : kSegments;
  std::vector<float> times = uniform_times(n, kPeriod / kSegments);
  auto phase = [](double t) { return 2 * kPi * t / kPeriod; };
  const char* tail = closed ? "; last key (t = 2) is a bit copy of the first" : "; no closing key, period 2 s";

  AnimBuilder anim{closed ? "loop_closed" : "loop_open"};
  auto track = [&](int node, const char* path, int width, std::string formula, auto f) {
    ChannelSpec c = channel(node, path, "LINEAR", width);
    c.keys.times = times;
    for (int k = 0; k < kSegments; ++k) f(phase(times[k]), c.keys.values);
    if (closed) c.keys.values.insert(c.keys.values.end(), c.keys.values.begin(), c.keys.values.begin() + width);
    c.formula = formula + tail;
    add_channel(a, anim, c);
  };
  track(orbit, "translation", 3, "translation = (cos p, 0.25 sin 2p, sin p), p = 2 pi t / 2, t = 0.25 k",
        [](double p, std::vector<float>& v) {
          push3(v, float(std::cos(p)), float(0.25 * std::sin(2 * p)), float(std::sin(p)));
        });
  track(spinner, "rotation", 4, "rotation = axis y, angle p = 2 pi t / 2, t = 0.25 k",
        [](double p, std::vector<float>& v) { push_quat(v, axis_angle(0, 1, 0, p)); });
  track(pulse, "scale", 3, "scale = 1 + 0.3 sin p on every axis, p = 2 pi t / 2", [](double p, std::vector<float>& v) {
    float s = float(1 + 0.3 * std::sin(p));
    push3(v, s, s, s);
  });
  track(breather, "weights", 2, "weights = (0.5 - 0.5 cos p, 0.5 + 0.5 sin p), p = 2 pi t / 2",
        [](double p, std::vector<float>& v) {
          v.push_back(float(0.5 - 0.5 * std::cos(p)));
          v.push_back(float(0.5 + 0.5 * std::sin(p)));
        });
  add_animation(a, anim, anims);
  return a;
}

// True when t is within 1e-3 frames of a frame at any common rate.
bool on_a_grid(float t) {
  for (int fps : {10, 12, 15, 24, 25, 30, 48, 50, 60, 100, 120, 240}) {
    double f = double(t) * fps;
    if (std::fabs(f - std::round(f)) < 1e-3) return true;
  }
  return false;
}

Asset step_scene(Json& anims) {
  Asset a = new_asset();
  MeshData box = make_box(0.4f, 0.4f, 0.4f);
  std::vector<float> grow_y(box.positions.size(), 0.0f), grow_z(box.positions.size(), 0.0f);
  for (size_t i = 0; i < box.positions.size(); i += 3) grow_y[i + 1] = box.positions[i + 1], grow_z[i + 2] = box.positions[i + 2];
  int mover = add_node(a, {{"name", "step_translation"},
                           {"mesh", add_mesh(a, "a", box, add_material(a, "red", 0.85f, 0.15f, 0.12f))}});
  int turner = add_node(a, {{"name", "step_rotation"}, {"translation", {2.0, 0.0, 0.0}},
                            {"mesh", add_mesh(a, "b", box, add_material(a, "blue", 0.15f, 0.3f, 0.85f))}});
  int scaler = add_node(a, {{"name", "step_scale"}, {"translation", {-2.0, 0.0, 0.0}},
                            {"mesh", add_mesh(a, "c", box, add_material(a, "green", 0.2f, 0.7f, 0.25f))}});
  int morpher = add_node(a, {{"name", "step_weights"}, {"translation", {0.0, 0.0, -2.0}},
                             {"mesh", add_mesh(a, "d", box, add_material(a, "yellow", 0.9f, 0.8f, 0.15f),
                                               {grow_y, grow_z})}});
  set_scene(a, {mover, turner, scaler, morpher});

  const std::vector<float> t1 = {0.013f, 0.4321f, 0.9876f, 1.2345f, 1.7777f};
  const std::vector<float> t2 = {0.0f, 0.3337f, 0.7071f, 1.4142f};
  for (float t : t1)
    if (on_a_grid(t)) throw std::logic_error("step time on a frame grid");
  for (size_t k = 1; k < t2.size(); ++k)
    if (on_a_grid(t2[k])) throw std::logic_error("step time on a frame grid");

  AnimBuilder anim{"step_edges"};
  ChannelSpec c = channel(mover, "translation", "STEP", 3);
  c.keys.times = t1;
  c.keys.values = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 0, 1};
  c.formula = "translation listed (0,0,0) (1,0,0) (1,1,0) (0,1,0) (0,0,1) at t = 0.013, 0.4321, 0.9876, 1.2345, 1.7777";
  add_channel(a, anim, c);
  c = channel(turner, "rotation", "STEP", 4);
  c.keys.times = t2;
  for (int k = 0; k < 4; ++k) push_quat(c.keys.values, axis_angle(0, 0, 1, kPi / 4 * k));
  c.formula = "rotation = axis z, angle (pi/4) k at t = 0, 0.3337, 0.7071, 1.4142";
  add_channel(a, anim, c);
  c = channel(scaler, "scale", "STEP", 3);
  c.keys.times = t1;
  c.keys.values = {1, 1, 1, 1.5f, 1, 1, 1.5f, 1.5f, 1, 1.5f, 1.5f, 1.5f, 0.5f, 0.5f, 0.5f};
  c.formula = "scale listed (1,1,1) (1.5,1,1) (1.5,1.5,1) (1.5,1.5,1.5) (0.5,0.5,0.5) at the t1 times";
  add_channel(a, anim, c);
  c = channel(morpher, "weights", "STEP", 2);
  c.keys.times = t2;
  c.keys.values = {0, 0, 1, 0, 1, 1, 0, 1};
  c.formula = "weights listed (0,0) (1,0) (1,1) (0,1) at t = 0, 0.3337, 0.7071, 1.4142";
  add_channel(a, anim, c);
  add_animation(a, anim, anims);
  return a;
}

Asset pointer_scene(Json& anims) {
  Asset a = new_asset();
  use_extension(a, "KHR_animation_pointer", false);
  int material = add_material(a, "animated_colour", 1, 0, 0);
  int node = add_node(a, {{"name", "coloured_box"}, {"mesh", add_mesh(a, "box", make_box(0.5f, 0.5f, 0.5f), material)}});
  set_scene(a, {node});
  AnimBuilder anim{"colour_and_move"};
  ChannelSpec t = channel(node, "translation", "LINEAR", 3);
  t.keys.times = {0, 1, 2};
  t.keys.values = {0, 0, 0, 1, 0, 0, 0, 0, 0};
  t.formula = "translation listed (0,0,0) (1,0,0) (0,0,0) at t = 0, 1, 2";
  add_channel(a, anim, t);
  ChannelSpec c = channel(-1, "pointer", "LINEAR", 4);
  c.pointer = "/materials/0/pbrMetallicRoughness/baseColorFactor";
  c.keys.times = {0, 1, 2};
  c.keys.values = {1, 0, 0, 1, 0, 1, 0, 1, 0, 0, 1, 1};
  c.formula = "baseColorFactor listed red (1,0,0,1), green (0,1,0,1), blue (0,0,1,1) at t = 0, 1, 2";
  add_channel(a, anim, c);
  add_animation(a, anim, anims);
  return a;
}

Asset nonunit_scene(Json& anims) {
  Asset a = new_asset();
  int node = add_node(a, {{"name", "long_quaternions"},
                          {"mesh", add_mesh(a, "box", make_box(0.5f, 0.25f, 0.5f),
                                            add_material(a, "purple", 0.55f, 0.2f, 0.75f))}});
  set_scene(a, {node});
  AnimBuilder anim{"nonunit_rotation"};
  ChannelSpec c = channel(node, "rotation", "LINEAR", 4);
  c.keys.times = uniform_times(5, 0.5);
  for (float t : c.keys.times) {
    Quat q = axis_angle(0, 1, 0, kPi / 2 * t);
    for (float v : {q.x, q.y, q.z, q.w}) c.keys.values.push_back(float(1.05 * v));
  }
  c.formula = "rotation = 1.05 * (axis y, angle (pi/2) t), t = 0, 0.5 .. 2: every key has length 1.05";
  add_channel(a, anim, c);
  add_animation(a, anim, anims);
  return a;
}

}  // namespace

void write_loop_assets(Out& out) {
  {
    Json anims = Json::array();
    write_gltf(out.dir / "loop_closed.gltf", loop_scene(true, anims), "loop_closed.bin");
    Json e = entry("loop_closed.gltf", true, "one period of motion on T, R, S and weights whose last key (t = 2) "
                                            "equals the first bit for bit", "loop_closed.bin");
    e["closed"] = true;
    e["period"] = kPeriod;
    e["animations"] = anims;
    out.manifest.push_back(e);
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "loop_open.gltf", loop_scene(false, anims), "loop_open.bin");
    Json e = entry("loop_open.gltf", true, "the same motion without the closing key: keys t = 0 .. 1.75, the loop "
                                          "period (2 s) is known only from here", "loop_open.bin");
    e["closed"] = false;
    e["period"] = kPeriod;
    e["animations"] = anims;
    out.manifest.push_back(e);
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "step_edges.gltf", step_scene(anims), "step_edges.bin");
    Json e = entry("step_edges.gltf", true, "STEP tracks on T, R, S and weights with key times off every common "
                                           "frame grid (10 to 240 fps)", "step_edges.bin");
    e["animations"] = anims;
    out.manifest.push_back(e);
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "pointer.gltf", pointer_scene(anims), "pointer.bin");
    Json e = entry("pointer.gltf", true, "a KHR_animation_pointer channel on materials[0] baseColorFactor next to "
                                        "a node translation channel in the same animation", "pointer.bin");
    e["extensionsUsed"] = {"KHR_animation_pointer"};
    e["animations"] = anims;
    out.manifest.push_back(e);
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "nonunit_rotation.gltf", nonunit_scene(anims), "nonunit_rotation.bin");
    Json e = entry("nonunit_rotation.gltf", false, "rotation keys of length 1.05: loadable with a warning, the "
                                                  "keys normalized (channel unit_values)", "nonunit_rotation.bin");
    e["validator_errors"] = {"ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION"};
    e["warnings"] = {{{"code", "rotation_not_unit"},
                      {"message", "animations[0] channels[0]: rotation keys are not unit length (1.05); normalized"}}};
    e["animations"] = anims;
    out.manifest.push_back(e);
  }
}

}  // namespace gen
