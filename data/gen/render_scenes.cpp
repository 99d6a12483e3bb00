// Scenes for the renderer's property tests: small, lit, one distinct colour per part, no camera
// (the renderer frames them itself), motion simple enough to predict in image space.
#include <algorithm>
#include <cmath>

#include "gen.h"

namespace gen {

namespace {

void add_entry(Out& out, const char* file, const char* purpose, const Json& anims, Json extra = Json::object()) {
  Json e = file_entry(file, true, true);
  e["purpose"] = purpose;
  e["dependencies"] = Json::array();
  e.update(extra);
  e["animations"] = anims;
  out.manifest.push_back(std::move(e));
}

void red_box_moves_right(Out& out) {
  Asset a = new_asset();
  int mesh = add_mesh(a, "red_box", make_box(0.5f, 0.5f, 0.5f), add_material(a, "red", 0.9f, 0.1f, 0.1f));
  int node = add_node(a, {{"name", "red_box"}, {"mesh", mesh}, {"translation", {-1.0, 0.0, 0.0}}});
  set_scene(a, {node});
  AnimBuilder anim{"move_right"};
  ChannelSpec c = channel(node, "translation", "LINEAR", 3);
  c.keys.times = {0, 1};
  c.keys.values = {-1, 0, 0, 1, 0, 0};
  c.formula = "translation = (-1 + 2 t, 0, 0), t = 0..1 (two LINEAR keys)";
  add_channel(a, anim, c);
  Json anims = Json::array();
  add_animation(a, anim, anims);
  write_glb(out.dir / "red_box_moves_right.glb", a);
  add_entry(out, "red_box_moves_right.glb", "a unit red box moving from x = -1 to x = +1 over 1 s: its image "
                                            "centroid must move right monotonically", anims,
            {{"colors", {{"red_box", {0.9, 0.1, 0.1}}}}});
}

void morph_grows(Out& out) {
  Asset a = new_asset();
  MeshData box = make_box(0.5f, 0.5f, 0.5f);
  std::vector<float> grow = box.positions;  // displacement = position: weight 1 doubles the box
  int mesh = add_mesh(a, "growing_box", box, add_material(a, "green", 0.15f, 0.75f, 0.2f), {grow});
  int node = add_node(a, {{"name", "growing_box"}, {"mesh", mesh}});
  set_scene(a, {node});
  AnimBuilder anim{"grow"};
  ChannelSpec c = channel(node, "weights", "LINEAR", 1);
  c.keys.times = {0, 1};
  c.keys.values = {0, 1};
  c.formula = "weights[0] = t, t = 0..1; the target displaces every vertex by its own position, so the box "
              "edge is 1 + w";
  add_channel(a, anim, c);
  Json anims = Json::array();
  add_animation(a, anim, anims);
  write_glb(out.dir / "morph_grows.glb", a);
  add_entry(out, "morph_grows.glb", "a green unit box whose one morph target doubles it: weights 0 -> 1 over "
                                    "1 s, its image area must grow", anims,
            {{"colors", {{"growing_box", {0.15, 0.75, 0.2}}}}, {"morph_targets", 1}});
}

// Arm along +x from 0 to 2, square section 0.3 wide, 9 rings; joint 0 at the shoulder (origin),
// joint 1 at the elbow (x = 1). Elbow weight ramps from 0 at x <= 0.5 to 1 at x >= 1.5.
void skinned_arm(Out& out) {
  Asset a = new_asset();
  const float h = 0.15f;
  MeshData arm;
  // Four flat sides: outward normal, then the side's two edges as (y, z).
  const float sides[4][7] = {{0, 1, 0, h, -h, h, h},
                             {0, 0, 1, h, h, -h, h},
                             {0, -1, 0, -h, h, -h, -h},
                             {0, 0, -1, -h, -h, h, -h}};
  const int rings = 9;
  auto weight1 = [](float x) { return std::clamp((x - 0.5f) / 1.0f, 0.0f, 1.0f); };
  // A joint slot with zero weight must name joint 0 (validator: ACCESSOR_JOINTS_USED_ZERO_WEIGHT).
  auto skin = [&](float x) {
    float w1 = weight1(x);
    if (w1 == 0 || w1 == 1) {
      arm.joints.insert(arm.joints.end(), {uint8_t(w1 == 1), 0, 0, 0});
      arm.weights.insert(arm.weights.end(), {1, 0, 0, 0});
    } else {
      arm.joints.insert(arm.joints.end(), {0, 1, 0, 0});
      arm.weights.insert(arm.weights.end(), {1 - w1, w1, 0, 0});
    }
  };
  for (const auto& s : sides) {
    uint16_t base = uint16_t(arm.positions.size() / 3);
    for (int r = 0; r < rings; ++r) {
      float x = 0.25f * r;
      push3(arm.positions, x, s[3], s[4]);
      push3(arm.positions, x, s[5], s[6]);
      push3(arm.normals, s[0], s[1], s[2]);
      push3(arm.normals, s[0], s[1], s[2]);
      skin(x);
      skin(x);
    }
    for (int r = 0; r + 1 < rings; ++r) {
      uint16_t a0 = uint16_t(base + 2 * r), a1 = uint16_t(a0 + 1), b0 = uint16_t(a0 + 2), b1 = uint16_t(a0 + 3);
      // Wind counter-clockwise seen from outside: (b - a) x (c - a) along the side's normal.
      const float* p = arm.positions.data();
      float e1[3], e2[3];
      for (int k = 0; k < 3; ++k) e1[k] = p[3 * b0 + k] - p[3 * a0 + k], e2[k] = p[3 * a1 + k] - p[3 * a0 + k];
      float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      bool ccw = n[0] * s[0] + n[1] * s[1] + n[2] * s[2] > 0;
      if (ccw) arm.indices.insert(arm.indices.end(), {a0, b0, a1, a1, b0, b1});
      else arm.indices.insert(arm.indices.end(), {a0, a1, b0, a1, b1, b0});
    }
  }
  // End caps: shoulder faces -x, hand faces +x.
  for (int end = 0; end < 2; ++end) {
    float x = end ? 2.0f : 0.0f, nx = end ? 1.0f : -1.0f;
    uint16_t base = uint16_t(arm.positions.size() / 3);
    const float corner[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};  // (y, z) counter-clockwise about +x
    for (const auto& c : corner) {
      push3(arm.positions, x, c[0], c[1]);
      push3(arm.normals, nx, 0, 0);
      skin(x);
    }
    if (end) arm.indices.insert(arm.indices.end(), {base, uint16_t(base + 1), uint16_t(base + 2), base,
                                                    uint16_t(base + 2), uint16_t(base + 3)});
    else arm.indices.insert(arm.indices.end(), {base, uint16_t(base + 2), uint16_t(base + 1), base,
                                                uint16_t(base + 3), uint16_t(base + 2)});
  }

  int mesh = add_mesh(a, "arm", arm, add_material(a, "orange", 0.95f, 0.45f, 0.1f));
  int shoulder = add_node(a, {{"name", "shoulder"}, {"children", {1}}});
  int elbow = add_node(a, {{"name", "elbow"}, {"translation", {1.0, 0.0, 0.0}}});
  int arm_node = add_node(a, {{"name", "arm"}, {"mesh", mesh}, {"skin", 0}});
  (void)elbow;
  // Inverse bind matrices (column-major): shoulder identity, elbow translate(-1, 0, 0).
  std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,
                            1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1};
  int ibm_acc = add_floats(a, ibm, "MAT4", false);
  push(a, "skins", {{"name", "arm_skin"}, {"inverseBindMatrices", ibm_acc}, {"joints", {shoulder, 1}},
                    {"skeleton", shoulder}});
  set_scene(a, {shoulder, arm_node});

  AnimBuilder anim{"bend"};
  ChannelSpec c = channel(1, "rotation", "LINEAR", 4);
  c.keys.times = {0, 0.5f, 1};
  for (float t : c.keys.times) push_quat(c.keys.values, axis_angle(0, 0, 1, kPi / 2 * t));
  c.formula = "elbow rotation = axis z, angle (pi/2) t, t = 0, 0.5, 1: the forearm turns from +x to +y";
  add_channel(a, anim, c);
  Json anims = Json::array();
  add_animation(a, anim, anims);
  write_glb(out.dir / "skinned_arm.glb", a);
  add_entry(out, "skinned_arm.glb", "two-joint skinned arm (shoulder at the origin, elbow at x = 1, hand at "
                                    "x = 2) bending 90 degrees at the elbow over 1 s", anims,
            {{"vertices", arm.positions.size() / 3},
             {"joints", {{{"node", shoulder}, {"name", "shoulder"}}, {{"node", 1}, {"name", "elbow"}}}},
             {"elbow_weight", "w1 = clamp((x - 0.5) / 1, 0, 1), w0 = 1 - w1, x = vertex rest position along the arm"},
             {"hand_centre", {{"t0", {2.0, 0.0, 0.0}}, {"t1", {1.0, 1.0, 0.0}}}}});
}

// Three levels, each with its own T, R and S tracks (LINEAR, 9 keys over 2 s): for world-space
// checks, world(t) = T0 R0 S0 * T1 R1 S1 * T2 R2 S2 from the listed keys.
void hierarchy(Out& out) {
  Asset a = new_asset();
  int m0 = add_mesh(a, "root_box", make_box(0.6f, 0.2f, 0.6f), add_material(a, "blue", 0.15f, 0.3f, 0.85f));
  int m1 = add_mesh(a, "mid_box", make_box(0.3f, 0.3f, 0.3f), add_material(a, "yellow", 0.9f, 0.8f, 0.15f));
  int m2 = add_mesh(a, "leaf_box", make_box(0.15f, 0.15f, 0.15f), add_material(a, "red", 0.85f, 0.15f, 0.12f));
  int leaf = 2;
  int mid = 1;
  int root = add_node(a, {{"name", "root"}, {"mesh", m0}, {"children", {mid}}});
  add_node(a, {{"name", "mid"}, {"mesh", m1}, {"translation", {0.0, 1.0, 0.0}}, {"children", {leaf}}});
  add_node(a, {{"name", "leaf"}, {"mesh", m2}, {"translation", {0.0, 0.8, 0.0}}});
  set_scene(a, {root});

  std::vector<float> times = uniform_times(9, 0.25);
  AnimBuilder anim{"hierarchy"};
  auto track = [&](int node, const char* path, int width, const char* formula, auto f) {
    ChannelSpec c = channel(node, path, "LINEAR", width);
    c.keys.times = times;
    for (float t : times) f(double(t), c.keys.values);
    c.formula = formula;
    add_channel(a, anim, c);
  };
  track(root, "translation", 3, "root translation = (sin(pi t), 0, 0)",
        [](double t, std::vector<float>& v) { push3(v, float(std::sin(kPi * t)), 0, 0); });
  track(root, "rotation", 4, "root rotation = axis y, angle (pi/4) t",
        [](double t, std::vector<float>& v) { push_quat(v, axis_angle(0, 1, 0, kPi / 4 * t)); });
  track(root, "scale", 3, "root scale = 1 + 0.25 sin(pi t) on every axis", [](double t, std::vector<float>& v) {
    float s = float(1 + 0.25 * std::sin(kPi * t));
    push3(v, s, s, s);
  });
  track(mid, "translation", 3, "mid translation = (0, 1 + 0.25 t, 0)",
        [](double t, std::vector<float>& v) { push3(v, 0, float(1 + 0.25 * t), 0); });
  track(mid, "rotation", 4, "mid rotation = axis z, angle (pi/6) sin(pi t)",
        [](double t, std::vector<float>& v) { push_quat(v, axis_angle(0, 0, 1, kPi / 6 * std::sin(kPi * t))); });
  track(mid, "scale", 3, "mid scale = (1, 1 + 0.2 t, 1)",
        [](double t, std::vector<float>& v) { push3(v, 1, float(1 + 0.2 * t), 1); });
  track(leaf, "translation", 3, "leaf translation = (0.3 cos(pi t), 0.8, 0)",
        [](double t, std::vector<float>& v) { push3(v, float(0.3 * std::cos(kPi * t)), 0.8f, 0); });
  track(leaf, "rotation", 4, "leaf rotation = axis x, angle (pi/4) t",
        [](double t, std::vector<float>& v) { push_quat(v, axis_angle(1, 0, 0, kPi / 4 * t)); });
  track(leaf, "scale", 3, "leaf scale = 0.5 + 0.1 t on every axis", [](double t, std::vector<float>& v) {
    float s = float(0.5 + 0.1 * t);
    push3(v, s, s, s);
  });
  Json anims = Json::array();
  add_animation(a, anim, anims);
  write_glb(out.dir / "hierarchy.glb", a);
  add_entry(out, "hierarchy.glb", "three-level hierarchy root > mid > leaf, each level with its own T, R and S "
                                  "tracks, for world-space tests", anims,
            {{"hierarchy", {{{"node", 0}, {"name", "root"}, {"parent", nullptr}},
                            {{"node", 1}, {"name", "mid"}, {"parent", 0}},
                            {{"node", 2}, {"name", "leaf"}, {"parent", 1}}}}});
}

}  // namespace

void write_render_scenes(Out& out) {
  red_box_moves_right(out);
  morph_grows(out);
  skinned_arm(out);
  hierarchy(out);
}

}  // namespace gen
