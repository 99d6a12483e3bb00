// The bundled sample (data/samples/swing.glb): a cart carrying a three-joint arm, every track with
// 7 coarse keys over a 2 s loop (the 7th a bit copy of the first), so smooth curve modes visibly
// differ from linear ones between the keys.
#include <cmath>

#include "gen.h"

namespace gen {

namespace {

constexpr double kLoop = 2.0;
constexpr int kKeys = 7;  // t = 0, 1/3 .. 2

MeshData offset_box(float hx, float hy, float hz, float cy) { return make_box(hx, hy, hz, 0, cy, 0); }

MeshData with_joint_ball(MeshData m, float radius) {
  append_mesh(m, make_sphere(radius, 8, 12));
  return m;
}

Asset swing_scene(Json& anims) {
  Asset a = new_asset();
  int grey = add_material(a, "floor", 0.55f, 0.55f, 0.58f);
  int navy = add_material(a, "cart", 0.12f, 0.2f, 0.45f);
  int orange = add_material(a, "upper_arm", 0.95f, 0.45f, 0.08f);
  int teal = add_material(a, "forearm", 0.05f, 0.6f, 0.6f);
  int gold = add_material(a, "hand", 0.95f, 0.75f, 0.15f);

  int floor = add_node(a, {{"name", "floor"}, {"translation", {0.0, -0.05, 0.0}},
                           {"mesh", add_mesh(a, "floor", make_box(2.0f, 0.05f, 1.0f), grey)}});
  // Node order: floor 0, cart 1, shoulder 2, elbow 3, wrist 4, gripper 5.
  int cart = add_node(a, {{"name", "cart"}, {"translation", {0.0, 0.15, 0.0}}, {"children", {2}},
                          {"mesh", add_mesh(a, "cart", make_box(0.4f, 0.15f, 0.25f), navy)}});
  int shoulder = add_node(a, {{"name", "shoulder"}, {"translation", {0.0, 0.15, 0.0}}, {"children", {3}},
                              {"mesh", add_mesh(a, "upper_arm", with_joint_ball(offset_box(0.06f, 0.5f, 0.06f, 0.5f), 0.1f),
                                                orange)}});
  int elbow = add_node(a, {{"name", "elbow"}, {"translation", {0.0, 1.0, 0.0}}, {"children", {4}},
                           {"mesh", add_mesh(a, "forearm", with_joint_ball(offset_box(0.05f, 0.4f, 0.05f, 0.4f), 0.08f),
                                             teal)}});
  int wrist = add_node(a, {{"name", "wrist"}, {"translation", {0.0, 0.8, 0.0}}, {"children", {5}},
                           {"mesh", add_mesh(a, "hand", make_sphere(0.1f, 8, 12), gold)}});
  int gripper = add_node(a, {{"name", "gripper"}, {"translation", {0.0, 0.15, 0.0}},
                             {"mesh", add_mesh(a, "gripper", make_box(0.12f, 0.04f, 0.04f), gold)}});
  set_scene(a, {floor, cart});

  std::vector<float> times = uniform_times(kKeys, kLoop / (kKeys - 1));
  AnimBuilder anim{"swing"};
  auto track = [&](int node, const char* path, int width, const char* formula, auto f) {
    ChannelSpec c = channel(node, path, "LINEAR", width);
    c.keys.times = times;
    for (int k = 0; k + 1 < kKeys; ++k) f(double(times[k]), c.keys.values);
    c.keys.values.insert(c.keys.values.end(), c.keys.values.begin(), c.keys.values.begin() + width);
    c.formula = std::string(formula) + "; t = k/3, k = 0..6, the last key a copy of the first";
    add_channel(a, anim, c);
  };
  track(cart, "translation", 3, "cart translation = (0.6 sin(pi t), 0.15, 0)",
        [](double t, std::vector<float>& v) { push3(v, float(0.6 * std::sin(kPi * t)), 0.15f, 0); });
  track(shoulder, "rotation", 4, "shoulder rotation = axis z, angle 40 deg * cos(pi t)",
        [](double t, std::vector<float>& v) { push_quat(v, axis_angle(0, 0, 1, 40 * kPi / 180 * std::cos(kPi * t))); });
  track(elbow, "rotation", 4, "elbow rotation = axis z, angle 70 deg * sin(pi t + pi/3)", [](double t, std::vector<float>& v) {
    push_quat(v, axis_angle(0, 0, 1, 70 * kPi / 180 * std::sin(kPi * t + kPi / 3)));
  });
  track(wrist, "rotation", 4, "wrist rotation = axis (1,0,1), angle 60 deg * sin(2 pi t)",
        [](double t, std::vector<float>& v) { push_quat(v, axis_angle(1, 0, 1, 60 * kPi / 180 * std::sin(2 * kPi * t))); });
  track(gripper, "translation", 3, "gripper translation = (0, 0.15 + 0.08 sin(2 pi t), 0)",
        [](double t, std::vector<float>& v) { push3(v, 0, float(0.15 + 0.08 * std::sin(2 * kPi * t)), 0); });
  add_animation(a, anim, anims);
  return a;
}

}  // namespace

void write_samples(Out& out, const fs::path& folder, const std::string& prefix) {
  Json anims = Json::array();
  write_glb(folder / "swing.glb", swing_scene(anims));
  Json e = file_entry(prefix + "swing.glb", true, true);
  e["purpose"] = "bundled sample: a cart with a three-joint arm, 7 coarse keys per track over a closed 2 s loop";
  e["dependencies"] = Json::array();
  e["closed"] = true;
  e["period"] = kLoop;
  e["animations"] = anims;
  out.manifest.push_back(std::move(e));
}

}  // namespace gen
