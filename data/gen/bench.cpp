// --bench FILE: the benchmark GLB. Chains of 10 nodes, each node with translation, rotation and
// scale tracks of `keys` LINEAR keys at `fps`, all sharing one time accessor; smooth motion from
// sums of sines with fixed-seed frequencies, so the file is the same bytes on every run.
#include <cmath>
#include <stdexcept>

#include "gen.h"

namespace gen {

namespace {

struct Wave {
  double amplitude, hertz, phase;
  double at(double t) const { return amplitude * std::sin(2 * kPi * hertz * t + phase); }
};

Wave wave(Rng& rng, double lo, double hi) {
  return {rng.uniform(lo, hi), rng.uniform(0.05, 1.2), rng.uniform(0, 2 * kPi)};
}

// Hamilton product a * b, quaternions as (x, y, z, w).
void mul(const double a[4], const double b[4], double out[4]) {
  out[0] = a[3] * b[0] + a[0] * b[3] + a[1] * b[2] - a[2] * b[1];
  out[1] = a[3] * b[1] - a[0] * b[2] + a[1] * b[3] + a[2] * b[0];
  out[2] = a[3] * b[2] + a[0] * b[1] - a[1] * b[0] + a[2] * b[3];
  out[3] = a[3] * b[3] - a[0] * b[0] - a[1] * b[1] - a[2] * b[2];
}

}  // namespace

void write_bench(const fs::path& file, const BenchOptions& o) {
  const size_t n = size_t(o.keys);
  Asset a = new_asset();
  a.bin.reserve(n * 4 + size_t(o.nodes) * n * 40 + 4096);
  int mesh = add_mesh(a, "box", make_box(0.1f, 0.1f, 0.1f), add_material(a, "grey", 0.6f, 0.6f, 0.6f));

  std::vector<float> times(n);
  for (size_t k = 0; k < n; ++k) times[k] = float(double(k) / o.fps);
  int input = add_floats(a, times, "SCALAR", true);

  std::vector<int> roots;
  Json channels = Json::array(), samplers = Json::array();
  std::vector<float> t(3 * n), r(4 * n), s(3 * n);
  for (int i = 0; i < o.nodes; ++i) {
    bool root = i % 10 == 0;
    Json node = {{"name", format("node_%d", i)}, {"mesh", mesh}};
    if (i + 1 < o.nodes && (i + 1) % 10 != 0) node["children"] = {i + 1};
    add_node(a, node);
    if (root) roots.push_back(i);

    Rng rng{0x5EEDull * 1000003ull + uint64_t(i)};
    Wave tw[3] = {wave(rng, 0.05, 0.3), wave(rng, 0.05, 0.3), wave(rng, 0.05, 0.3)};
    Wave rw[3] = {wave(rng, 0.2, 1.2), wave(rng, 0.2, 1.2), wave(rng, 0.2, 1.2)};
    Wave sw[3] = {wave(rng, 0.02, 0.15), wave(rng, 0.02, 0.15), wave(rng, 0.02, 0.15)};
    double base[3] = {root ? 0.6 * (i / 10) - 3.0 : 0.0, root ? 0.0 : 0.3, 0.0};
    double prev[4] = {0, 0, 0, 1};
    for (size_t k = 0; k < n; ++k) {
      double time = times[k];
      for (int c = 0; c < 3; ++c) t[3 * k + c] = float(base[c] + tw[c].at(time));
      for (int c = 0; c < 3; ++c) s[3 * k + c] = float(1 + sw[c].at(time));
      // q = qz(roll) * qy(yaw) * qx(pitch), each about a fixed axis by half angles.
      double ax = rw[0].at(time) / 2, ay = rw[1].at(time) / 2, az = rw[2].at(time) / 2;
      double qx[4] = {std::sin(ax), 0, 0, std::cos(ax)}, qy[4] = {0, std::sin(ay), 0, std::cos(ay)};
      double qz[4] = {0, 0, std::sin(az), std::cos(az)}, zy[4], q[4];
      mul(qz, qy, zy);
      mul(zy, qx, q);
      double len = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      double dot = q[0] * prev[0] + q[1] * prev[1] + q[2] * prev[2] + q[3] * prev[3];
      double sign = dot < 0 ? -1 : 1;  // stay in prev's hemisphere so consecutive keys are near
      for (int c = 0; c < 4; ++c) prev[c] = q[c] * sign / len, r[4 * k + c] = float(prev[c]);
    }
    int outputs[3] = {add_floats(a, t, "VEC3", false), add_floats(a, r, "VEC4", false), add_floats(a, s, "VEC3", false)};
    const char* paths[3] = {"translation", "rotation", "scale"};
    for (int p = 0; p < 3; ++p) {
      channels.push_back({{"sampler", samplers.size()}, {"target", {{"node", i}, {"path", paths[p]}}}});
      samplers.push_back({{"input", input}, {"interpolation", "LINEAR"}, {"output", outputs[p]}});
    }
  }
  set_scene(a, roots);
  push(a, "animations", {{"name", "bench"}, {"channels", channels}, {"samplers", samplers}});
  if (a.bin.size() > 0xFFFFFFF0ull) throw std::runtime_error("benchmark too large for one GLB");
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  write_glb(file, a);
}

}  // namespace gen
