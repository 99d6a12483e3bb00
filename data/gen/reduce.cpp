// Assets for error-bounded key reduction (bake --max-error, issue 11): a deep chain where a small
// root rotation error moves the tip far, one file of single-purpose animations (constant
// channels, STEP with repeated values, a fast spin with sign flips, morph weights, a 24 fps source
// with a corner at every key) and a closed loop with a child arm.
#include <cmath>

#include "gen.h"

namespace gen {

namespace {

constexpr int kChainLinks = 12;

int box_node(Asset& a, const char* name, Json node, const MeshData& box, int material) {
  node["name"] = name;
  node["mesh"] = add_mesh(a, name, box, material);
  return add_node(a, std::move(node));
}

ChannelSpec keyed(int node, const char* path, const char* interpolation, int width, std::vector<float> times) {
  ChannelSpec c = channel(node, path, interpolation, width);
  c.keys.times = std::move(times);
  return c;
}

// Twelve links along +x, each one unit from its parent. Link 3 has the rest scale (1, 2, 0.5)
// (its descendants' local axes are stretched, so their virtual points sit at L / 2 and L / 0.5
// along y and z) and link 6 the rest rotation 90 degrees about x.
Asset chain_scene(Json& anims) {
  Asset a = new_asset();
  const MeshData link = make_box(0.45f, 0.08f, 0.08f, 0.5f, 0.0f, 0.0f);
  const int material = add_material(a, "link", 0.8f, 0.5f, 0.2f);
  const int mesh = add_mesh(a, "link", link, material);
  std::vector<int> nodes;
  for (int k = 0; k < kChainLinks; ++k) {
    Json n = {{"name", format("link_%d", k)}, {"mesh", mesh}};
    if (k > 0) n["translation"] = {1.0, 0.0, 0.0};
    if (k == 3) n["scale"] = {1.0, 2.0, 0.5};
    if (k == 6) {
      const Quat q = axis_angle(1, 0, 0, kPi / 2);
      n["rotation"] = {q.x, q.y, q.z, q.w};
    }
    nodes.push_back(add_node(a, n));
  }
  for (int k = 0; k + 1 < kChainLinks; ++k) a.json["nodes"][size_t(nodes[size_t(k)])]["children"] = {nodes[size_t(k) + 1]};
  set_scene(a, {nodes[0]});

  AnimBuilder anim{"chain_sway"};
  // The root sways slowly (CUBICSPLINE, analytic tangents): angle 0.05 sin(pi t / 2) about z.
  ChannelSpec root = keyed(nodes[0], "rotation", "CUBICSPLINE", 4, uniform_times(9, 0.25));
  for (size_t k = 0; k < root.keys.times.size(); ++k) {
    const double t = root.keys.times[k], h = 0.025 * std::sin(kPi * t / 2), dh = 0.025 * kPi / 2 * std::cos(kPi * t / 2);
    const float d[4] = {0, 0, float(dh * std::cos(h)), float(-dh * std::sin(h))};
    push_quat(root.keys.values, {0, 0, float(std::sin(h)), float(std::cos(h))});
    for (int i = 0; i < 4; ++i) {
      root.keys.in_tangents.push_back(k == 0 ? 0.0f : d[i]);
      root.keys.out_tangents.push_back(k + 1 == root.keys.times.size() ? 0.0f : d[i]);
    }
  }
  root.formula = "rotation = axis z, angle 0.05 sin(pi t / 2), t = 0.25 k; tangents dq/dt";
  add_channel(a, anim, root);
  // Links 1..10 sway about their local z, LINEAR keys every 0.125 s (off the 30 fps grid).
  for (int j = 1; j + 1 < kChainLinks; ++j) {
    ChannelSpec c = keyed(nodes[size_t(j)], "rotation", "LINEAR", 4, uniform_times(17, 0.125));
    for (float t : c.keys.times) push_quat(c.keys.values, axis_angle(0, 0, 1, 0.03 * std::sin(kPi * t + 0.6 * j)));
    c.formula = format("rotation = axis z, angle 0.03 sin(pi t + %.1f), t = 0.125 k", 0.6 * j);
    add_channel(a, anim, c);
  }
  ChannelSpec scale = keyed(nodes[5], "scale", "LINEAR", 3, uniform_times(9, 0.25));
  for (float t : scale.keys.times) {
    const float s = float(1 + 0.04 * std::sin(kPi * t));
    push3(scale.keys.values, s, s, s);
  }
  scale.formula = "scale = 1 + 0.04 sin(pi t) on every axis, t = 0.25 k";
  add_channel(a, anim, scale);
  ChannelSpec tip = keyed(nodes[kChainLinks - 1], "translation", "LINEAR", 3, uniform_times(11, 0.2));
  for (float t : tip.keys.times)
    push3(tip.keys.values, float(1 + 0.05 * std::sin(kPi * t)), float(0.05 * std::cos(kPi * t)), 0.0f);
  tip.formula = "translation = (1 + 0.05 sin(pi t), 0.05 cos(pi t), 0), t = 0.2 k";
  add_channel(a, anim, tip);
  add_animation(a, anim, anims);
  return a;
}

// One animation per case, each on its own nodes, all in one scene (x = 0 .. 19).
Asset features_scene(Json& anims) {
  Asset a = new_asset();
  const MeshData box = make_box(0.3f, 0.3f, 0.3f);
  const int red = add_material(a, "red", 0.85f, 0.15f, 0.12f), blue = add_material(a, "blue", 0.15f, 0.3f, 0.85f);
  const Quat rest_turn = axis_angle(0, 1, 0, 0.5);
  const int rest_holder = box_node(a, "rest_holder", {{"translation", {0.0, 1.0, 0.0}},
                                                      {"rotation", {rest_turn.x, rest_turn.y, rest_turn.z, rest_turn.w}}},
                                   box, red);
  const int other_holder = box_node(a, "other_holder", {{"translation", {3.0, 0.0, 0.0}}}, box, blue);
  const int stepper = box_node(a, "stepper", {{"translation", {6.0, 0.0, 0.0}}}, box, red);
  const int step_turner = box_node(a, "step_turner", {{"translation", {7.5, 0.0, 0.0}}}, box, blue);
  const int spin_arm = box_node(a, "spin_arm", {{"translation", {1.5, 0.0, 0.0}}}, box, blue);
  const int spinner = box_node(a, "spinner", {{"translation", {10.0, 0.0, 0.0}}, {"children", {spin_arm}}}, box, red);
  std::vector<float> grow_x(box.positions.size(), 0.0f), grow_y(box.positions.size(), 0.0f);
  for (size_t i = 0; i < box.positions.size(); i += 3) grow_x[i] = box.positions[i], grow_y[i + 1] = box.positions[i + 1];
  const int morpher = add_node(a, {{"name", "morpher"}, {"translation", {13.0, 0.0, 0.0}},
                                   {"mesh", add_mesh(a, "morpher", box, blue, {grow_x, grow_y})}});
  const int corner_arm = box_node(a, "corner_arm", {{"translation", {1.0, 0.0, 0.0}}}, box, blue);
  const int corner_mover = box_node(a, "corner_mover", {{"translation", {16.0, 0.0, 0.0}}, {"children", {corner_arm}}}, box, red);
  set_scene(a, {rest_holder, other_holder, stepper, step_turner, spinner, morpher, corner_mover});

  {
    // Channels that never move: two hold their node's rest value (one the implied scale 1), one
    // holds another value.
    AnimBuilder anim{"constant"};
    ChannelSpec c = keyed(rest_holder, "translation", "LINEAR", 3, uniform_times(5, 0.25));
    for (int k = 0; k < 5; ++k) push3(c.keys.values, 0, 1, 0);
    c.formula = "translation = (0, 1, 0), the node's rest translation, t = 0.25 k";
    add_channel(a, anim, c);
    c = keyed(rest_holder, "rotation", "LINEAR", 4, uniform_times(5, 0.25));
    for (int k = 0; k < 5; ++k) push_quat(c.keys.values, rest_turn);
    c.formula = "rotation = axis y, angle 0.5, the node's rest rotation, t = 0.25 k";
    add_channel(a, anim, c);
    c = keyed(rest_holder, "scale", "LINEAR", 3, uniform_times(5, 0.25));
    for (int k = 0; k < 5; ++k) push3(c.keys.values, 1, 1, 1);
    c.formula = "scale = (1, 1, 1), the node's implied rest scale, t = 0.25 k";
    add_channel(a, anim, c);
    c = keyed(other_holder, "translation", "LINEAR", 3, uniform_times(5, 0.25));
    for (int k = 0; k < 5; ++k) push3(c.keys.values, 3, 0.25f, 0);
    c.formula = "translation = (3, 0.25, 0), not the rest translation (3, 0, 0), t = 0.25 k";
    add_channel(a, anim, c);
    add_animation(a, anim, anims);
  }
  {
    // STEP with repeated values at times off the 30 fps grid: the value changes at keys 2, 5, 6
    // (translation) and 1, 4 (rotation).
    AnimBuilder anim{"step"};
    ChannelSpec c = keyed(stepper, "translation", "STEP", 3, {0.0f, 0.13f, 0.29f, 0.4444f, 0.61f, 0.77f, 0.9f, 1.0f});
    c.keys.values = {6, 0, 0, 6, 0, 0, 6, 0.5f, 0, 6, 0.5f, 0, 6, 0.5f, 0, 6.5f, 0.5f, 0, 6, 0, 0, 6, 0, 0};
    c.formula = "translation listed A A B B B C A A, A = (6,0,0) B = (6,0.5,0) C = (6.5,0.5,0), t = 0 .13 .29 .4444 .61 .77 .9 1";
    add_channel(a, anim, c);
    c = keyed(step_turner, "rotation", "STEP", 4, {0.0f, 0.21f, 0.37f, 0.5f, 0.83f, 1.0f});
    for (int k : {0, 1, 1, 1, 2, 2}) push_quat(c.keys.values, axis_angle(0, 0, 1, 0.4 * k));
    c.formula = "rotation = axis z, angle 0.4 m, m listed 0 1 1 1 2 2, t = 0 .21 .37 .5 .83 1";
    add_channel(a, anim, c);
    add_animation(a, anim, anims);
  }
  {
    // A fast spin about a tilted axis, 150 and 100 degrees per 0.1 s in turn, every odd key
    // stored negated (the same rotation on the other hemisphere).
    AnimBuilder anim{"spin"};
    ChannelSpec c = keyed(spinner, "rotation", "LINEAR", 4, uniform_times(13, 0.1));
    double angle = 0;
    for (int k = 0; k < 13; ++k) {
      Quat q = axis_angle(1, 2, 0.5, angle);
      if (k % 2) q = {-q.x, -q.y, -q.z, -q.w};
      push_quat(c.keys.values, q);
      angle += (k % 2 ? 100 : 150) * kPi / 180;
    }
    c.formula = "rotation = axis (1, 2, 0.5), angle += 150 deg then 100 deg per key, t = 0.1 k; odd keys negated";
    add_channel(a, anim, c);
    add_animation(a, anim, anims);
  }
  {
    // Morph weights, keys every 0.04 s (off the 30 fps grid): a smooth one, and a triangle wave
    // with a corner at every third key.
    AnimBuilder anim{"morph"};
    ChannelSpec c = keyed(morpher, "weights", "LINEAR", 2, uniform_times(31, 0.04));
    for (int k = 0; k < 31; ++k) {
      c.keys.values.push_back(float(0.5 - 0.5 * std::cos(kPi * c.keys.times[size_t(k)])));
      c.keys.values.push_back(float(0.3 + 0.4 * std::fabs(((k + 3) % 6) - 3) / 3.0));
    }
    c.formula = "weights = (0.5 - 0.5 cos(pi t), 0.3 + 0.4 |((k + 3) mod 6) - 3| / 3), t = 0.04 k";
    add_channel(a, anim, c);
    add_animation(a, anim, anims);
  }
  {
    // A 24 fps source: a corner at every key, most of them between 30 fps frames.
    AnimBuilder anim{"corners24"};
    std::vector<float> times;
    for (int k = 0; k <= 24; ++k) times.push_back(float(k / 24.0));
    ChannelSpec c = keyed(corner_mover, "translation", "LINEAR", 3, times);
    for (int k = 0; k <= 24; ++k) push3(c.keys.values, float(16 + 0.5 * k / 24.0), k % 2 ? 0.2f : -0.2f, 0.0f);
    c.formula = "translation = (16 + 0.5 t, -0.2 or 0.2 at even or odd k, 0), t = k / 24";
    add_channel(a, anim, c);
    c = keyed(corner_mover, "rotation", "LINEAR", 4, times);
    for (int k = 0; k <= 24; ++k) push_quat(c.keys.values, axis_angle(0, 0, 1, k % 2 ? 0.15 : -0.15));
    c.formula = "rotation = axis z, angle -0.15 or 0.15 at even or odd k, t = k / 24";
    add_channel(a, anim, c);
    add_animation(a, anim, anims);
  }
  return a;
}

// One period (2 s, keys every 0.25 s, off the 30 fps grid) whose last key is a bit copy of the
// first: a whole turn about a tilted axis on a node with a child arm, a circle, a pulse.
Asset loop_scene(Json& anims) {
  Asset a = new_asset();
  const MeshData box = make_box(0.3f, 0.3f, 0.3f);
  const int red = add_material(a, "red", 0.85f, 0.15f, 0.12f), blue = add_material(a, "blue", 0.15f, 0.3f, 0.85f);
  const int arm = box_node(a, "loop_arm", {{"translation", {1.2, 0.0, 0.0}}}, box, blue);
  const int spinner = box_node(a, "loop_spinner", {{"children", {arm}}}, box, red);
  const int orbit = box_node(a, "loop_orbit", {{"translation", {0.0, 0.0, -3.0}}}, box, blue);
  set_scene(a, {spinner, orbit});
  AnimBuilder anim{"loop"};
  const std::vector<float> times = uniform_times(9, 0.25);
  auto closed = [](ChannelSpec& c) {
    c.keys.values.resize(c.keys.values.size() - size_t(c.width));
    c.keys.values.insert(c.keys.values.end(), c.keys.values.begin(), c.keys.values.begin() + c.width);
  };
  ChannelSpec c = keyed(spinner, "rotation", "LINEAR", 4, times);
  for (float t : times) push_quat(c.keys.values, axis_angle(0, 1, 0.3, kPi * t));
  closed(c);
  c.formula = "rotation = axis (0, 1, 0.3), angle pi t, t = 0.25 k; key 8 = key 0";
  add_channel(a, anim, c);
  c = keyed(orbit, "translation", "LINEAR", 3, times);
  for (float t : times) push3(c.keys.values, float(std::cos(kPi * t)), float(0.25 * std::sin(2 * kPi * t)), float(-3 + std::sin(kPi * t)));
  closed(c);
  c.formula = "translation = (cos pi t, 0.25 sin 2 pi t, -3 + sin pi t), t = 0.25 k; key 8 = key 0";
  add_channel(a, anim, c);
  c = keyed(arm, "scale", "LINEAR", 3, times);
  for (float t : times) {
    const float s = float(1 + 0.3 * std::sin(kPi * t));
    push3(c.keys.values, s, s, s);
  }
  closed(c);
  c.formula = "scale = 1 + 0.3 sin pi t on every axis, t = 0.25 k; key 8 = key 0";
  add_channel(a, anim, c);
  add_animation(a, anim, anims);
  return a;
}

}  // namespace

void write_reduce_assets(Out& out) {
  fs::create_directories(out.dir / "reduce");
  {
    Json anims = Json::array();
    write_gltf(out.dir / "reduce" / "chain.gltf", chain_scene(anims), "chain.bin");
    out.manifest.push_back(asset_entry("reduce/chain.gltf", true,
                                       "a 12-link chain along +x (rest scale (1, 2, 0.5) on link 3, rest rotation 90 deg "
                                       "about x on link 6): a slow CUBICSPLINE root sway, LINEAR sways on links 1-10, a "
                                       "scale on link 5 and a translation on the tip", "chain.bin", anims));
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "reduce" / "features.gltf", features_scene(anims), "features.bin");
    out.manifest.push_back(asset_entry("reduce/features.gltf", true,
                                       "one animation per case: constant channels (rest value and another value), STEP with "
                                       "repeated values, a fast spin with sign flips over a child, morph weights, a 24 fps "
                                       "source with a corner at every key", "features.bin", anims));
  }
  {
    Json anims = Json::array();
    write_gltf(out.dir / "reduce" / "loop.gltf", loop_scene(anims), "loop.bin");
    Json e = asset_entry("reduce/loop.gltf", true,
                         "a closed 2 s loop, keys every 0.25 s: a whole turn about a tilted axis over a child arm whose "
                         "scale pulses, a circle; the last key of each track is a bit copy of the first", "loop.bin", anims);
    e["closed"] = true;
    e["period"] = 2.0;
    out.manifest.push_back(e);
  }
}

}  // namespace gen
