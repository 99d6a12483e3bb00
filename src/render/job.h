#pragma once
// The contact-sheet job behind `gltf-bake render`: a clip evaluated at each tile time with the
// same curves as bake, one camera for all tiles framing the bounds over every frame, tiles drawn
// through OSMesa, labels, and an optional second file in a row beneath each row (--compare).
//
//   SheetJob job; job.subjects = {{&doc, &rig, &meshes, &clip, "in.glb"}}; job.times = ...;
//   if (std::string e = job.validate(); !e.empty()) ...;
//   Image sheet; if (std::string e = job.run(&sheet); !e.empty()) ...;
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "anim/curves.h"
#include "anim/pose.h"
#include "io/document.h"
#include "render/mesh.h"
#include "render/sheet.h"

namespace render {

// One file shown in the sheet; clip may be null (the rest pose at every time).
struct Subject {
  const io::Document* doc = nullptr;
  const anim::Rig* rig = nullptr;
  const Meshes* meshes = nullptr;
  const anim::Clip* clip = nullptr;
  std::string label;  // title line, e.g. `walk.glb  animation 0 "Walk"`
};

struct CameraSpec {
  enum class Kind { Auto, Node, Orbit } kind = Kind::Auto;
  int node = -1;                          // Node: a node with a camera, in subjects[0]
  double azimuth = 30, elevation = 20;    // degrees; Auto uses these defaults. Azimuth turns
                                          // from +Z towards +X about +Y, elevation looks down.
};

struct SheetJob {
  std::vector<Subject> subjects;   // 1, or 2 with --compare (drawn in a row beneath each row)
  anim::CurveSettings curves;
  std::span<const double> times;   // ascending
  std::span<const int> frames;     // frame index per time (labels)
  int columns = 4;
  int tile_width = 256, tile_height = 256;
  CameraSpec camera;
  Rgba background{255, 255, 255, 255};
  bool labels = true;
  bool grid = true;
  std::vector<int> trails;         // nodes (of every subject) whose path over the clip is drawn
  std::vector<std::string> title;  // lines above the tiles; empty lines are skipped
  // Posed vertices of every frame are kept from the bounds pass for the draws, so each frame is
  // deformed once, while they fit in this; past it the draws deform again instead of holding,
  // say, 4096 frames of a million vertices.
  size_t posed_bytes = size_t(256) << 20;

  std::string validate() const;
  // Renders into *out. Returns "" or a one-line reason (curve problems, GL failures).
  std::string run(Image* out) const;
};

// View and projection for a camera spec over world bounds, for a tile of the given aspect.
struct Framing {
  glm::mat4 view{1.0f}, projection{1.0f};
  glm::vec3 eye{0.0f};
};
Framing orbit_camera(glm::vec3 min, glm::vec3 max, double azimuth_deg, double elevation_deg, float aspect);

// Tile times: `frames` evenly spaced over [start, end] (both ends included), or every 1 / fps
// from start up to end (end itself included when it falls on the grid).
std::vector<double> even_times(double start, double end, int frames);
constexpr int kMaxTiles = 4096;
// Frames start + i / fps up to end; empty when they would be more than kMaxTiles.
std::vector<double> fps_times(double start, double end, double fps);

}  // namespace render
