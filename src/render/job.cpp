#include "render/job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <future>

#include <glm/gtc/matrix_transform.hpp>

#include "io/json_util.h"
#include "render/animated.h"
#include "render/context.h"
#include "render/draw.h"

namespace render {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kFovY = float(35.0 * kPi / 180.0);

// Poses of one subject at every time: the clip's tracks sampled in one batch each.
std::string subject_poses(const Subject& s, const anim::CurveSettings& curves, std::span<const double> times,
                          std::vector<anim::Pose>* out) {
  out->assign(times.size(), anim::Pose{});
  std::vector<anim::Sampled> sampled;
  if (s.clip) {
    if (std::string e = anim::sample_clip(*s.clip, curves, times, &sampled); !e.empty()) return s.doc->path + ": " + e;
  }
  anim::PoseJob job;
  job.rig = s.rig;
  job.tracks = sampled;
  job.poses = *out;
  if (std::string e = job.validate(); !e.empty()) return s.doc->path + ": " + e;
  job.run();
  return "";
}

// A round grid step near x: 1, 2 or 5 times a power of ten.
float nice_step(float x) {
  if (!(x > 0) || !std::isfinite(x)) return 1.0f;
  const float p = std::pow(10.0f, std::floor(std::log10(x)));
  const float m = x / p;
  return (m < 1.5f ? 1.0f : m < 3.5f ? 2.0f : m < 7.5f ? 5.0f : 10.0f) * p;
}

// A glTF camera node's view and projection (glTF 3.10: the camera looks down its local -Z), its
// lens as animated at time index i (render/animated.h).
Framing node_camera(const Subject& s, int node, const anim::Pose& pose, float aspect, const Looks& looks, size_t i) {
  Framing f;
  glm::mat4 w = pose.world[node];
  // Scale on a camera node would skew the view: keep only its orthonormal frame.
  const glm::vec3 x = glm::normalize(glm::vec3(w[0])), y0 = glm::vec3(w[1]);
  const glm::vec3 z = glm::normalize(glm::cross(x, y0)), y = glm::cross(z, x);
  glm::mat4 frame(glm::vec4(x, 0), glm::vec4(y, 0), glm::vec4(z, 0), w[3]);
  f.view = glm::inverse(frame);
  f.eye = glm::vec3(w[3]);
  const int camera = s.rig->nodes[node].camera;
  Lens lens = read_lens(s.doc->json, camera);
  lens_at(looks, camera, i, &lens);
  if (lens.orthographic)
    f.projection = glm::ortho(-lens.xmag, lens.xmag, -lens.ymag, lens.ymag, lens.znear, lens.zfar);
  else
    f.projection = lens.zfar > 0 ? glm::perspective(lens.yfov, aspect, lens.znear, lens.zfar)
                                 : glm::infinitePerspective(lens.yfov, aspect, lens.znear);
  return f;
}

glm::vec3 key_light(const glm::mat4& view) {
  // Upper left of the viewer and a little towards them, in world space.
  const glm::mat4 inv = glm::inverse(view);
  const glm::vec3 right(inv[0]), up(inv[1]), back(inv[2]);
  return glm::normalize(-0.45f * right + 0.75f * up + 0.5f * back);
}

Rgba text_color(Rgba bg) {
  // Rec. 601 luma of the background picks dark or light text.
  const int luma = (299 * bg.r + 587 * bg.g + 114 * bg.b) / 1000;
  return bg.a < 128 || luma > 128 ? Rgba{25, 25, 25, 255} : Rgba{235, 235, 235, 255};
}


// Tiles drawn per atlas pass: 2 Mpx, 8 MB resolved (the multisampled targets they are drawn in
// before their resolve have their own bound, kTargetBytes in render/draw.cpp).
constexpr size_t kAtlasPixels = size_t(1) << 21;

// What one subject shows at the tile times.
struct Frames {
  std::vector<anim::Pose> poses;  // per tile time
  std::vector<Instance> instances;
  std::vector<Posed> posed;       // per tile time; empty past SheetJob::posed_bytes (posed when drawn)
  std::vector<Polyline> trails;
  Looks looks;                    // animated materials and visibility at the tile times
  Look look;                      // the tile being drawn's
};

size_t posed_bytes(const Meshes& meshes, std::span<const Instance> instances) {
  size_t n = 0;
  for (const Instance& i : instances) n += size_t(meshes.primitives[i.primitive].vertex_count) * 6 * sizeof(float);
  return n;
}

// Poses at every tile time, each posed once, and the bounds over all of them. With keep the posed
// vertices stay for the draws.
std::string pose_subject(const Subject& s, const anim::CurveSettings& curves, std::span<const double> times, bool keep,
                         Frames* f, glm::vec3* lo, glm::vec3* hi) {
  if (std::string e = subject_poses(s, curves, times, &f->poses); !e.empty()) return e;
  if (std::string e = sample_looks(*s.doc, *s.rig, s.clip, curves, times, &f->looks); !e.empty())
    return s.doc->path + ": " + e;
  Posed scratch;
  if (keep) f->posed.resize(times.size());
  for (size_t i = 0; i < times.size(); ++i) {
    Posed& p = keep ? f->posed[i] : scratch;
    pose_instances(*s.rig, *s.meshes, f->instances, f->poses[i], &p);
    grow_bounds(p, lo, hi);
  }
  return "";
}

// Trails: each chosen node's world position over the whole span, densely, plus the tile times; a
// trail's marker per tile is where the tile's time sits in that dense list. Grows the bounds.
std::string add_trails(const SheetJob& job, std::vector<Frames>* frames, std::vector<int>* markers, glm::vec3* lo,
                       glm::vec3* hi) {
  std::vector<double> dense = even_times(job.times.front(), job.times.back(), 129);
  dense.insert(dense.end(), job.times.begin(), job.times.end());
  std::sort(dense.begin(), dense.end());
  dense.erase(std::unique(dense.begin(), dense.end()), dense.end());
  markers->resize(job.times.size());
  for (size_t i = 0; i < job.times.size(); ++i)
    (*markers)[i] = int(std::lower_bound(dense.begin(), dense.end(), job.times[i]) - dense.begin());
  static const Rgba kPalette[] = {{230, 120, 0, 255}, {200, 0, 160, 255}, {0, 150, 170, 255}, {90, 160, 0, 255}};
  for (size_t s = 0; s < job.subjects.size(); ++s) {
    std::vector<anim::Pose> dp;
    if (std::string e = subject_poses(job.subjects[s], job.curves, dense, &dp); !e.empty()) return e;
    for (size_t k = 0; k < job.trails.size(); ++k) {
      const int n = job.trails[k];
      if (size_t(n) >= job.subjects[s].rig->nodes.size()) continue;
      Polyline line;
      const Rgba c = kPalette[k % 4];
      line.color = glm::vec4(c.r, c.g, c.b, 255) / 255.0f;
      for (const anim::Pose& p : dp) {
        line.points.push_back(glm::vec3(p.world[n][3]));
        *lo = glm::min(*lo, line.points.back());
        *hi = glm::max(*hi, line.points.back());
      }
      (*frames)[s].trails.push_back(std::move(line));
    }
  }
  return "";
}

// The bounds pass: every subject posed at every tile time (kept for the draws when they fit in
// job.posed_bytes), trails, and the bounds over all of them that the camera frames.
std::string bounds_pass(const SheetJob& job, std::vector<Frames>* frames, std::vector<int>* markers, glm::vec3* lo,
                        glm::vec3* hi) {
  size_t bytes = 0;
  for (size_t s = 0; s < job.subjects.size(); ++s)
    bytes += posed_bytes(*job.subjects[s].meshes, (*frames)[s].instances) * job.times.size();
  for (size_t s = 0; s < job.subjects.size(); ++s)
    if (std::string e = pose_subject(job.subjects[s], job.curves, job.times, bytes <= job.posed_bytes, &(*frames)[s], lo, hi);
        !e.empty())
      return e;
  if (!job.trails.empty())
    if (std::string e = add_trails(job, frames, markers, lo, hi); !e.empty()) return e;
  if (!(lo->x <= hi->x)) *lo = glm::vec3(-1), *hi = glm::vec3(1);  // nothing drawn: any view will do
  return "";
}

// A ground grid at the lowest point, a little wider than the model, in the label colour.
Grid ground_grid(bool on, glm::vec3 lo, glm::vec3 hi, Rgba ink) {
  Grid g;
  g.on = on;
  g.y = lo.y;
  g.center = glm::vec2(0.5f * (lo.x + hi.x), 0.5f * (lo.z + hi.z));
  g.half_extent = 0.75f * std::max({hi.x - lo.x, hi.z - lo.z, 0.5f * (hi.y - lo.y), 1e-3f});
  g.step = nice_step(g.half_extent / 4);
  g.color = glm::vec4(ink.r, ink.g, ink.b, 70) / 255.0f;
  return g;
}

// Where things go on the sheet: title lines, then per row of tiles one row per subject.
struct Layout {
  int cols = 1, rows = 1, per_row = 1;  // rows of tile times; subjects beneath each
  int tile_width = 0, tile_height = 0;
  std::vector<std::string> title_lines;
  int title_scale = 1, line_height = 0, title_height = 0, label_scale = 1;

  int tile_x(size_t i) const { return int(i % cols) * tile_width; }
  int tile_y(size_t i, size_t s) const { return title_height + (int(i / cols) * per_row + int(s)) * tile_height; }
  int width() const { return cols * tile_width; }
  int height() const { return title_height + rows * per_row * tile_height; }
};

Layout lay_out(const SheetJob& job) {
  Layout l;
  l.cols = int(std::min<size_t>(job.columns, job.times.size()));
  l.rows = int((job.times.size() + l.cols - 1) / l.cols);
  l.per_row = int(job.subjects.size());
  l.tile_width = job.tile_width;
  l.tile_height = job.tile_height;
  l.label_scale = job.tile_width >= 400 ? 2 : 1;
  for (const std::string& line : job.title)
    if (!line.empty()) l.title_lines.push_back(line);
  // Large title when every line fits at twice the size, else small (cut to the width when drawn).
  l.title_scale = l.width() >= 600 ? 2 : 1;
  for (const std::string& line : l.title_lines)
    if (text_width(line, l.title_scale) > l.width() - 12 * l.title_scale) l.title_scale = 1;
  l.line_height = text_height(l.title_scale) + 4 * l.title_scale;
  l.title_height = job.labels && !l.title_lines.empty() ? int(l.title_lines.size()) * l.line_height + 6 * l.title_scale : 0;
  return l;
}

// The GL side of a sheet: context, program and atlas, each subject's model.
struct Gpu {
  Context context;
  Renderer renderer;
  std::vector<GpuModel> models;
  ~Gpu() {
    for (GpuModel& g : models) destroy_model(g);
    if (renderer.program) destroy_renderer(renderer);
    destroy_context(context);
  }
};

// The atlas: the sheet's columns (fewer when one row alone is over kAtlasPixels) and as many rows
// of tiles as fit in kAtlasPixels, at least one tile.
void atlas_shape(const Layout& l, size_t tiles, int* columns, int* rows) {
  const size_t tile = size_t(l.tile_width) * l.tile_height;
  *columns = int(std::clamp<size_t>(kAtlasPixels / tile, 1, size_t(l.cols)));
  *rows = int(std::clamp<size_t>(kAtlasPixels / (tile * *columns), 1, (tiles + *columns - 1) / *columns));
}

std::string open_gpu(const SheetJob& job, const Layout& l, Gpu* g) {
  int columns = 1, rows = 1;
  atlas_shape(l, job.times.size() * job.subjects.size(), &columns, &rows);
  if (std::string e = create_context(&g->context); !e.empty()) return e;
  if (std::string e = create_renderer(l.tile_width, l.tile_height, columns, rows, &g->renderer); !e.empty()) return e;
  g->models.resize(job.subjects.size());
  for (size_t s = 0; s < job.subjects.size(); ++s)
    if (std::string e = upload_model(*job.subjects[s].meshes, &g->models[s]); !e.empty()) return e;
  return "";
}

// A throw-away tile per subject before the camera is known, on the GL thread while the bounds pass
// poses on the other: llvmpipe builds its shader variants (the model's materials, the grid, trails,
// the resolve) on the first draw in each state, and that is tens of milliseconds that would
// otherwise stall the first real tile. Every vertex sits at the origin, so nothing is rasterized
// beyond the grid's few lines; tile 0 clears the target and overwrites slot 0 afterwards.
std::string prime_gpu(const SheetJob& job, Gpu& g, const std::vector<Frames>& frames) {
  const Polyline trail{{glm::vec3(0.0f), glm::vec3(0.0f)}, glm::vec4(1.0f), 0};
  for (size_t s = 0; s < job.subjects.size(); ++s) {
    const Subject& subject = job.subjects[s];
    const anim::Pose rest = anim::rest_pose(*subject.rig);
    Posed zeros(frames[s].instances.size());
    for (size_t k = 0; k < zeros.size(); ++k) {
      const size_t n = size_t(subject.meshes->primitives[frames[s].instances[k].primitive].vertex_count) * 3;
      zeros[k].positions.assign(n, 0.0f);
      zeros[k].normals.assign(n, 0.0f);
    }
    Grid grid;
    grid.on = job.grid;
    const glm::vec4 bg = glm::vec4(job.background.r, job.background.g, job.background.b, job.background.a) / 255.0f;
    DrawJob d{&g.renderer, subject.rig, subject.meshes, &g.models[s], frames[s].instances, &rest, &zeros, View{},
              bg, grid, job.trails.empty() ? std::span<const Polyline>() : std::span<const Polyline>(&trail, 1), 0, {}, {}};
    if (std::string e = d.validate(); !e.empty()) return e;
    if (std::string e = d.run(); !e.empty()) return e;
    resolve_tiles(g.renderer, 0, 1);
  }
  return "";
}

// Draws tile (time i, subject s) into the atlas at slot.
std::string draw_tile(const SheetJob& job, Gpu& g, Frames& f, size_t i, size_t s, const Frames& first_subject,
                      std::span<const int> markers, const Framing& orbit, const Grid& grid, Posed* scratch, int slot) {
  const Subject& subject = job.subjects[s];
  for (Polyline& line : f.trails) line.marker = markers.empty() ? -1 : markers[i];
  if (f.posed.empty()) pose_instances(*subject.rig, *subject.meshes, f.instances, f.poses[i], scratch);
  const Posed* posed = f.posed.empty() ? scratch : &f.posed[i];
  const float aspect = float(job.tile_width) / float(job.tile_height);
  const Framing view = job.camera.kind == CameraSpec::Kind::Node
                           ? node_camera(job.subjects[0], job.camera.node, first_subject.poses[i], aspect,
                                         first_subject.looks, i)
                           : orbit;
  look_at(f.looks, *subject.rig, *subject.meshes, i, &f.look);
  const glm::vec4 bg = glm::vec4(job.background.r, job.background.g, job.background.b, job.background.a) / 255.0f;
  DrawJob d{&g.renderer, subject.rig, subject.meshes, &g.models[s], f.instances, &f.poses[i], posed,
            View{view.view, view.projection, key_light(view.view)}, bg, grid, f.trails, slot,
            f.look.materials, f.look.hidden};
  if (std::string e = d.validate(); !e.empty()) return e;
  return d.run();
}

// Every tile in sheet order (each row of times, a subject beneath the other), a pass of as many
// as the atlas holds drawn without waiting, then read back once and copied to the sheet.
std::string draw_tiles(const SheetJob& job, const Layout& l, Gpu& g, std::vector<Frames>& frames,
                       std::span<const int> markers, const Framing& orbit, const Grid& grid, Image* out) {
  const Renderer& r = g.renderer;
  const size_t per_pass = size_t(r.columns) * r.rows, subjects = job.subjects.size();
  const size_t slots = job.times.size() * subjects;
  Posed scratch;
  Image atlas;
  for (size_t first = 0; first < slots; first += per_pass) {
    const size_t count = std::min(per_pass, slots - first), targets = r.msaa_fbos.size();
    for (size_t k = first; k < first + count; ++k) {
      const int slot = int(k - first);
      if (std::string e = draw_tile(job, g, frames[k % subjects], k / subjects, k % subjects, frames[0], markers, orbit,
                                    grid, &scratch, slot);
          !e.empty())
        return e;
      // Resolved when every target holds a tile, so that the rasterizer has a queue of tiles.
      if (size_t(slot + 1) % targets == 0 || k + 1 == first + count)
        resolve_tiles(r, int(slot - slot % targets), int(slot % targets + 1));
    }
    if (std::string e = read_atlas(r, int((count + r.columns - 1) / r.columns), &atlas); !e.empty()) return e;
    for (size_t k = first; k < first + count; ++k) {
      const int slot = int(k - first);
      blit(*out, l.tile_x(k / subjects), l.tile_y(k / subjects, k % subjects), atlas, slot % r.columns * l.tile_width,
           slot / r.columns * l.tile_height, l.tile_width, l.tile_height);
    }
  }
  return "";
}

// Thin separators between tiles and under the title.
void draw_rules(Image& out, const Layout& l, Rgba ink) {
  const Rgba rule{ink.r, ink.g, ink.b, 60};
  for (int c = 1; c < l.cols; ++c) fill_rect(out, c * l.tile_width, l.title_height, 1, out.height - l.title_height, rule);
  for (int r = 1; r < l.rows * l.per_row; ++r)
    fill_rect(out, 0, l.title_height + r * l.tile_height, out.width, 1,
              Rgba{ink.r, ink.g, ink.b, uint8_t(r % l.per_row ? 30 : 90)});
  if (l.title_height) fill_rect(out, 0, l.title_height - 1, out.width, 1, rule);
}

// The title (a line wider than the sheet loses its end, marked by "..") and each tile's frame and time.
void draw_labels(Image& out, const Layout& l, const SheetJob& job, Rgba ink) {
  for (size_t k = 0; k < l.title_lines.size(); ++k) {
    std::string line = l.title_lines[k];
    const int room = out.width - 12 * l.title_scale;
    if (text_width(line, l.title_scale) > room) {
      while (!line.empty() && text_width(line + "..", l.title_scale) > room) line.pop_back();
      line += "..";
    }
    draw_text(out, 6 * l.title_scale, 4 * l.title_scale + int(k) * l.line_height, line, l.title_scale, ink);
  }
  const Rgba bg = job.background;
  const Rgba backdrop{bg.r, bg.g, bg.b, uint8_t(bg.a < 128 ? 0 : 170)};
  for (size_t i = 0; i < job.times.size(); ++i) {
    for (size_t s = 0; s < job.subjects.size(); ++s) {
      char text[96];
      std::snprintf(text, sizeof text, "%s#%d  %.3f s", job.subjects.size() > 1 ? (s ? "B " : "A ") : "", job.frames[i],
                    job.times[i]);
      const int x = l.tile_x(i) + 4, y = l.tile_y(i, s) + 4;
      fill_rect(out, x - 2, y - 2, text_width(text, l.label_scale) + 4, text_height(l.label_scale) + 2, backdrop);
      draw_text(out, x, y, text, l.label_scale, ink);
    }
  }
}

}  // namespace

std::vector<double> even_times(double start, double end, int frames) {
  std::vector<double> t;
  if (frames <= 0) return t;
  if (frames == 1) return {start};
  for (int i = 0; i < frames; ++i) t.push_back(i == frames - 1 ? end : start + (end - start) * i / (frames - 1));
  return t;
}

std::vector<double> fps_times(double start, double end, double fps) {
  std::vector<double> t;
  if (!(fps > 0)) return t;
  // Frame i sits at start + i / fps; the tolerance keeps an end that is a whole frame count.
  const double count = std::floor((end - start) * fps + 1e-6);
  // A sheet never holds more than kMaxTiles; refuse before allocating (the caller names the flag).
  if (!(count >= 0) || count + 1 > kMaxTiles) return t;
  for (int i = 0; i <= int(count); ++i) t.push_back(start + i / fps);
  return t;
}

Framing orbit_camera(glm::vec3 min, glm::vec3 max, double azimuth_deg, double elevation_deg, float aspect) {
  const glm::vec3 c = 0.5f * (min + max);
  const float az = float(azimuth_deg * kPi / 180.0), el = float(elevation_deg * kPi / 180.0);
  const glm::vec3 back(std::cos(el) * std::sin(az), std::sin(el), std::cos(el) * std::cos(az));
  const glm::vec3 world_up = std::abs(std::cos(el)) < 1e-4f ? glm::vec3(0, 0, -std::copysign(1.0f, el)) : glm::vec3(0, 1, 0);
  const glm::vec3 right = glm::normalize(glm::cross(world_up, back));
  const glm::vec3 up = glm::cross(back, right);
  // A point-like scene still gets a view: the floor scales with the distance from the origin,
  // so eye and centre stay apart in float.
  const float radius = std::max({0.5f * glm::length(max - min), 1e-4f * std::max(1.0f, glm::length(c)), 1e-3f});
  // The nearest distance at which every corner of the box is inside the frustum: for a corner at
  // (x, y, z) in the camera's frame around c, d >= z + max(|x| / tan(fov_x/2), |y| / tan(fov_y/2)).
  const float ty = std::tan(0.5f * kFovY) * 0.9f, tx = ty * aspect;  // 10 % margin
  float d = 0;
  for (int i = 0; i < 8; ++i) {
    const glm::vec3 p((i & 1) ? max.x : min.x, (i & 2) ? max.y : min.y, (i & 4) ? max.z : min.z);
    const glm::vec3 r = p - c;
    d = std::max(d, glm::dot(r, back) + std::max(std::abs(glm::dot(r, right)) / tx, std::abs(glm::dot(r, up)) / ty));
  }
  d = std::max(d, radius * 1.01f);
  Framing f;
  f.eye = c + back * d;
  f.view = glm::lookAt(f.eye, c, up);
  const float near = std::max(d - radius * 1.5f, radius * 0.01f);
  f.projection = glm::perspective(kFovY, aspect, near, d + radius * 4.0f);
  return f;
}

std::string SheetJob::validate() const {
  if (subjects.empty() || subjects.size() > 2) return "one subject, or two with --compare";
  for (const Subject& s : subjects)
    if (!s.doc || !s.rig || !s.meshes) return "subject incomplete";
  if (times.empty()) return "no frames to render";
  if (frames.size() != times.size()) return "one frame index per time";
  for (size_t i = 0; i < times.size(); ++i) {
    if (!std::isfinite(times[i])) return "tile time is not finite";
    if (i && times[i] < times[i - 1]) return "tile times must ascend";
  }
  if (columns < 1) return "--columns must be at least 1";
  if (tile_width < 16 || tile_height < 16 || tile_width > 4096 || tile_height > 4096)
    return "--tile must be between 16x16 and 4096x4096";
  const size_t cols = std::min<size_t>(columns, times.size());
  const size_t rows = (times.size() + cols - 1) / cols * subjects.size();
  if (cols * tile_width > 16384 || rows * tile_height > 16384)
    return "the sheet would be larger than 16384 pixels on a side: use fewer frames, fewer columns or smaller tiles";
  if (camera.kind == CameraSpec::Kind::Node) {
    const anim::Rig& rig = *subjects[0].rig;
    if (camera.node < 0 || size_t(camera.node) >= rig.nodes.size()) return "--camera node does not exist";
    if (rig.nodes[camera.node].camera < 0) return "--camera node has no camera";
  }
  for (int n : trails)
    if (n < 0 || size_t(n) >= subjects[0].rig->nodes.size()) return "--trail node does not exist";
  return "";
}

std::string SheetJob::run(Image* out) const {
  if (std::string e = validate(); !e.empty()) return e;
  std::vector<Frames> frames(subjects.size());
  for (size_t s = 0; s < subjects.size(); ++s) frames[s].instances = scene_instances(*subjects[s].rig, *subjects[s].meshes);
  // One camera for every tile, on the bounds over all frames of all subjects: that pass (the CPU
  // posing every frame) runs on a second thread beside GL's start-up (context, shader compile,
  // upload), which needs no camera. A curve problem is reported before a GL one, as if in turn.
  std::vector<int> markers;
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  std::future<std::string> bounds =
      std::async(std::launch::async, [&] { return bounds_pass(*this, &frames, &markers, &lo, &hi); });
  const Layout layout = lay_out(*this);
  Gpu g;
  std::string gl_problem = open_gpu(*this, layout, &g);
  if (gl_problem.empty()) gl_problem = prime_gpu(*this, g, frames);
  if (std::string e = bounds.get(); !e.empty()) return e;
  if (!gl_problem.empty()) return gl_problem;

  const Framing orbit = orbit_camera(lo, hi, camera.azimuth, camera.elevation, float(tile_width) / float(tile_height));
  const Rgba ink = text_color(background);
  *out = make_image(layout.width(), layout.height(), background);
  if (std::string e = draw_tiles(*this, layout, g, frames, markers, orbit, ground_grid(grid, lo, hi, ink), out); !e.empty())
    return e;
  draw_rules(*out, layout, ink);
  if (labels) draw_labels(*out, layout, *this, ink);
  return "";
}

}  // namespace render
