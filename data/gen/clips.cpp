// Assets for the clip tools (bake --split, --loop-blend, --root-motion; issue 16).
#include <cmath>

#include "gen.h"

namespace gen {

namespace {

// One take of three moves whose curves the keys hold exactly, so a split can be compared with the
// formulas: rise (0 .. 1 s) y = 3u^2 - 2u^3 as CUBICSPLINE with zero end tangents; turn (1 .. 2.5 s)
// a quarter turn about +Y at a constant rate (LINEAR slerp is exact for that); hop (2.5 .. 4 s)
// y = 1 + 2u(1 - u), CUBICSPLINE with end tangents +-4/3 per second, whose ends are equal keys.
Asset take_scene(Json& anims) {
  Asset a = new_asset();
  const int mover = add_node(a, {{"name", "mover"},
                                 {"mesh", add_mesh(a, "mover_box", make_box(0.3f, 0.5f, 0.2f, 0, 0.5f, 0),
                                                   add_material(a, "orange", 0.9f, 0.45f, 0.1f))}});
  const int ground = add_node(a, {{"name", "ground"}, {"translation", {0.0, -0.05, 0.0}},
                                  {"mesh", add_mesh(a, "ground_box", make_box(2.0f, 0.05f, 2.0f),
                                                    add_material(a, "grey", 0.5f, 0.5f, 0.5f))}});
  set_scene(a, {mover, ground});
  AnimBuilder anim{"take"};
  ChannelSpec t = channel(mover, "translation", "CUBICSPLINE", 3);
  t.keys.times = {0.0f, 1.0f, 2.5f, 4.0f};
  const float k = float(4.0 / 3.0);
  push3(t.keys.values, 0, 0, 0), push3(t.keys.in_tangents, 0, 0, 0), push3(t.keys.out_tangents, 0, 0, 0);
  push3(t.keys.values, 0, 1, 0), push3(t.keys.in_tangents, 0, 0, 0), push3(t.keys.out_tangents, 0, 0, 0);
  push3(t.keys.values, 0, 1, 0), push3(t.keys.in_tangents, 0, 0, 0), push3(t.keys.out_tangents, 0, k, 0);
  push3(t.keys.values, 0, 1, 0), push3(t.keys.in_tangents, 0, -k, 0), push3(t.keys.out_tangents, 0, 0, 0);
  t.formula = "rise 0..1: y = 3u^2 - 2u^3, u = t; turn 1..2.5: y = 1; hop 2.5..4: y = 1 + 2u(1 - u), u = (t - 2.5) / 1.5";
  add_channel(a, anim, t);
  ChannelSpec r = channel(mover, "rotation", "LINEAR", 4);
  r.keys.times = {0.0f, 1.0f, 2.5f, 4.0f};
  push_quat(r.keys.values, {0, 0, 0, 1});
  push_quat(r.keys.values, {0, 0, 0, 1});
  push_quat(r.keys.values, axis_angle(0, 1, 0, kPi / 2));
  push_quat(r.keys.values, axis_angle(0, 1, 0, kPi / 2));
  r.formula = "identity until 1; turn 1..2.5: angle (pi / 2) (t - 1) / 1.5 about +Y; then held";
  add_channel(a, anim, r);
  add_animation(a, anim, anims);
  return a;
}

constexpr double kWalk = 2.0;    // seconds: two strides
constexpr int kWalkKeys = 121;   // LINEAR keys every 1/60 s

// A walk-like take with drift under a Z-up armature (rotation -90 deg about X, scale 0.5, as
// exporters of Z-up tools write it): the hips move forward (local -Y, world +Z) at 1.6 local
// units per second, sway sideways, bob up and down and turn about the world up axis (local Z) by
// 15 deg/s plus a sway; two feet swing under them, one stride per second. Everything but the
// forward drift and the turn is periodic, so the take's end misses its start by exactly those.
Asset walk_scene(Json& anims) {
  Asset a = new_asset();
  const int foot_l = add_node(a, {{"name", "foot_l"},
                                  {"mesh", add_mesh(a, "foot_l_box", make_box(0.12f, 0.25f, 0.08f),
                                                    add_material(a, "blue", 0.15f, 0.3f, 0.85f))}});
  const int foot_r = add_node(a, {{"name", "foot_r"},
                                  {"mesh", add_mesh(a, "foot_r_box", make_box(0.12f, 0.25f, 0.08f),
                                                    add_material(a, "red", 0.85f, 0.15f, 0.12f))}});
  const int hips = add_node(a, {{"name", "hips"}, {"children", {foot_l, foot_r}},
                                {"mesh", add_mesh(a, "hips_box", make_box(0.35f, 0.2f, 0.25f),
                                                  add_material(a, "yellow", 0.9f, 0.8f, 0.15f))}});
  const Quat up = axis_angle(1, 0, 0, -kPi / 2);
  const int armature = add_node(a, {{"name", "Armature"}, {"children", {hips}},
                                    {"rotation", {up.x, up.y, up.z, up.w}}, {"scale", {0.5, 0.5, 0.5}}});
  set_scene(a, {armature});
  const std::vector<float> times = uniform_times(kWalkKeys, kWalk / (kWalkKeys - 1));
  AnimBuilder anim{"walk"};
  auto track = [&](int node, const char* path, int width, const char* formula, auto f) {
    ChannelSpec c = channel(node, path, "LINEAR", width);
    c.keys.times = times;
    for (float t : times) f(2 * kPi * double(t), double(t), c.keys.values);
    c.formula = formula;
    add_channel(a, anim, c);
  };
  track(hips, "translation", 3, "(0.3 sin p, -1.6 t, 2 + 0.1 sin 2p), p = 2 pi t", [](double p, double t, std::vector<float>& v) {
    push3(v, float(0.3 * std::sin(p)), float(-1.6 * t), float(2 + 0.1 * std::sin(2 * p)));
  });
  track(hips, "rotation", 4, "about local +Z (world up): 15 deg t + 10 deg sin p", [](double p, double t, std::vector<float>& v) {
    push_quat(v, axis_angle(0, 0, 1, (15 * t + 10 * std::sin(p)) * kPi / 180));
  });
  track(foot_l, "translation", 3, "(0.3, -0.6 sin p, -1.6 + 0.1 (1 - cos p))", [](double p, double, std::vector<float>& v) {
    push3(v, 0.3f, float(-0.6 * std::sin(p)), float(-1.6 + 0.1 * (1 - std::cos(p))));
  });
  track(foot_r, "translation", 3, "(-0.3, 0.6 sin p, -1.6 + 0.1 (1 + cos p))", [](double p, double, std::vector<float>& v) {
    push3(v, -0.3f, float(0.6 * std::sin(p)), float(-1.6 + 0.1 * (1 + std::cos(p))));
  });
  add_animation(a, anim, anims);
  return a;
}

}  // namespace

void write_clip_assets(Out& out) {
  fs::create_directories(out.dir / "clips");
  {
    Json anims = Json::array();
    write_gltf(out.dir / "clips" / "take.gltf", take_scene(anims), "take.bin");
    out.manifest.push_back(asset_entry("clips/take.gltf", true,
                                       "one take of three analytic moves for --split: rise 0..1 s, a quarter turn 1..2.5 s, "
                                       "a hop 2.5..4 s that ends where it starts", "take.bin", anims));
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "clips" / "walk.gltf", walk_scene(anims), "walk.bin");
    out.manifest.push_back(asset_entry("clips/walk.gltf", true,
                                       "a 2 s walk under a Z-up armature (rotated -90 deg about X, scale 0.5) whose hips "
                                       "drift forward and turn: for --loop-blend and --root-motion", "walk.bin", anims));
  }
}

}  // namespace gen
