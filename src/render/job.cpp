#include "render/job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <glm/gtc/matrix_transform.hpp>

#include "io/json_util.h"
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

// A glTF camera node's view and projection (glTF 3.10: the camera looks down its local -Z).
Framing node_camera(const Subject& s, int node, const anim::Pose& pose, float aspect) {
  Framing f;
  glm::mat4 w = pose.world[node];
  // Scale on a camera node would skew the view: keep only its orthonormal frame.
  const glm::vec3 x = glm::normalize(glm::vec3(w[0])), y0 = glm::vec3(w[1]);
  const glm::vec3 z = glm::normalize(glm::cross(x, y0)), y = glm::cross(z, x);
  glm::mat4 frame(glm::vec4(x, 0), glm::vec4(y, 0), glm::vec4(z, 0), w[3]);
  f.view = glm::inverse(frame);
  f.eye = glm::vec3(w[3]);
  const io::Json& cam = (*io::member(s.doc->json, "cameras"))[s.rig->nodes[node].camera];
  auto num = [](const io::Json* o, const char* k, double d) {
    const io::Json* v = o ? io::member(*o, k) : nullptr;
    return v && v->is_number() ? v->get<double>() : d;
  };
  if (const io::Json* o = io::member(cam, "orthographic")) {
    const float xm = float(num(o, "xmag", 1)), ym = float(num(o, "ymag", 1));
    f.projection = glm::ortho(-xm, xm, -ym, ym, float(num(o, "znear", 0.01)), float(num(o, "zfar", 100)));
  } else {
    const io::Json* p = io::member(cam, "perspective");
    const float yfov = float(num(p, "yfov", 0.8)), znear = float(num(p, "znear", 0.01));
    const io::Json* zfar = p ? io::member(*p, "zfar") : nullptr;
    f.projection = zfar && zfar->is_number() ? glm::perspective(yfov, aspect, znear, zfar->get<float>())
                                             : glm::infinitePerspective(yfov, aspect, znear);
  }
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

ImageDiff compare_images(const Image& a, const Image& b, int threshold) {
  ImageDiff d;
  if (a.width != b.width || a.height != b.height) {
    d.max_difference = 255;
    d.differing_pixels = size_t(std::max(a.width, b.width)) * std::max(a.height, b.height);
    return d;
  }
  for (size_t i = 0; i < a.rgba.size(); i += 4) {
    int m = 0;
    for (int k = 0; k < 4; ++k) m = std::max(m, std::abs(int(a.rgba[i + k]) - int(b.rgba[i + k])));
    d.max_difference = std::max(d.max_difference, m);
    d.differing_pixels += m > threshold;
  }
  return d;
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
  const size_t tiles = times.size();
  const int cols = int(std::min<size_t>(columns, tiles));
  const int rows_in = int((tiles + cols - 1) / cols);
  const int per_row = int(subjects.size());
  const float aspect = float(tile_width) / float(tile_height);

  std::vector<std::vector<anim::Pose>> poses(subjects.size());
  for (size_t s = 0; s < subjects.size(); ++s)
    if (std::string e = subject_poses(subjects[s], curves, times, &poses[s]); !e.empty()) return e;

  // One camera for every tile: the bounds over all frames of all subjects.
  std::vector<std::vector<Instance>> instances(subjects.size());
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (size_t s = 0; s < subjects.size(); ++s) {
    instances[s] = scene_instances(*subjects[s].rig, *subjects[s].meshes);
    for (const anim::Pose& p : poses[s]) grow_bounds(*subjects[s].rig, *subjects[s].meshes, instances[s], p, &lo, &hi);
  }
  if (!(lo.x <= hi.x)) lo = glm::vec3(-1), hi = glm::vec3(1);  // nothing drawn: any view will do

  // Trails: each chosen node's world position over the whole span, densely, plus the tile times.
  // A trail's marker is where the tile's time sits in that dense list.
  std::vector<std::vector<Polyline>> lines(subjects.size());
  std::vector<int> markers(tiles, 0);
  if (!trails.empty()) {
    std::vector<double> dense = even_times(times.front(), times.back(), 129);
    dense.insert(dense.end(), times.begin(), times.end());
    std::sort(dense.begin(), dense.end());
    dense.erase(std::unique(dense.begin(), dense.end()), dense.end());
    for (size_t i = 0; i < tiles; ++i) markers[i] = int(std::lower_bound(dense.begin(), dense.end(), times[i]) - dense.begin());
    static const Rgba kPalette[] = {{230, 120, 0, 255}, {200, 0, 160, 255}, {0, 150, 170, 255}, {90, 160, 0, 255}};
    for (size_t s = 0; s < subjects.size(); ++s) {
      std::vector<anim::Pose> dp;
      if (std::string e = subject_poses(subjects[s], curves, dense, &dp); !e.empty()) return e;
      for (size_t k = 0; k < trails.size(); ++k) {
        const int n = trails[k];
        if (size_t(n) >= subjects[s].rig->nodes.size()) continue;
        Polyline line;
        const Rgba c = kPalette[k % 4];
        line.color = glm::vec4(c.r, c.g, c.b, 255) / 255.0f;
        for (const anim::Pose& p : dp) {
          line.points.push_back(glm::vec3(p.world[n][3]));
          lo = glm::min(lo, line.points.back());
          hi = glm::max(hi, line.points.back());
        }
        lines[s].push_back(std::move(line));
      }
    }
  }

  const Framing orbit = orbit_camera(lo, hi, camera.azimuth, camera.elevation, aspect);
  Grid grid_spec;
  grid_spec.on = grid;
  grid_spec.y = lo.y;
  grid_spec.center = glm::vec2(0.5f * (lo.x + hi.x), 0.5f * (lo.z + hi.z));
  grid_spec.half_extent = 0.75f * std::max({hi.x - lo.x, hi.z - lo.z, 0.5f * (hi.y - lo.y), 1e-3f});
  grid_spec.step = nice_step(grid_spec.half_extent / 4);
  const Rgba ink = text_color(background);
  grid_spec.color = glm::vec4(ink.r, ink.g, ink.b, 70) / 255.0f;

  // Layout: title lines, then per row of tiles one row per subject.
  const int label_scale = tile_width >= 400 ? 2 : 1;
  std::vector<std::string> title_lines;
  for (const std::string& l : title)
    if (!l.empty()) title_lines.push_back(l);
  // Large title when every line fits at twice the size, else small (cut to the width below).
  int title_scale = cols * tile_width >= 600 ? 2 : 1;
  for (const std::string& l : title_lines)
    if (text_width(l, title_scale) > cols * tile_width - 12 * title_scale) title_scale = 1;
  const int line_h = text_height(title_scale) + 4 * title_scale;
  const int title_h = labels && !title_lines.empty() ? int(title_lines.size()) * line_h + 6 * title_scale : 0;
  *out = make_image(cols * tile_width, title_h + rows_in * per_row * tile_height, background);

  Context ctx;
  if (std::string e = create_context(&ctx); !e.empty()) return e;
  Renderer renderer;
  std::vector<GpuModel> gpu(subjects.size());
  auto cleanup = [&] {
    for (GpuModel& g : gpu) destroy_model(g);
    destroy_renderer(renderer);
    destroy_context(ctx);
  };
  if (std::string e = create_renderer(tile_width, tile_height, &renderer); !e.empty()) return cleanup(), e;
  for (size_t s = 0; s < subjects.size(); ++s)
    if (std::string e = upload_model(*subjects[s].meshes, &gpu[s]); !e.empty()) return cleanup(), e;

  std::vector<uint8_t> tile(size_t(tile_width) * tile_height * 4);
  const glm::vec4 bg(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f, background.a / 255.0f);
  for (size_t i = 0; i < tiles; ++i) {
    for (size_t s = 0; s < subjects.size(); ++s) {
      for (Polyline& l : lines[s]) l.marker = markers[i];
      DrawJob job;
      job.renderer = &renderer;
      job.rig = subjects[s].rig;
      job.meshes = subjects[s].meshes;
      job.gpu = &gpu[s];
      job.instances = instances[s];
      job.pose = &poses[s][i];
      if (camera.kind == CameraSpec::Kind::Node) {
        const Framing f = node_camera(subjects[0], camera.node, poses[0][i], aspect);
        job.view.view = f.view;
        job.view.projection = f.projection;
      } else {
        job.view.view = orbit.view;
        job.view.projection = orbit.projection;
      }
      job.view.light = key_light(job.view.view);
      job.background = bg;
      job.grid = grid_spec;
      job.polylines = lines[s];
      job.rgba = tile;
      if (std::string e = job.validate(); !e.empty()) return cleanup(), e;
      if (std::string e = job.run(); !e.empty()) return cleanup(), e;
      const int col = int(i % cols), row = int(i / cols) * per_row + int(s);
      blit(*out, col * tile_width, title_h + row * tile_height, tile.data(), tile_width, tile_height);
    }
  }
  cleanup();

  // Thin separators between tiles and under the title.
  const Rgba rule{ink.r, ink.g, ink.b, 60};
  for (int c = 1; c < cols; ++c) fill_rect(*out, c * tile_width, title_h, 1, out->height - title_h, rule);
  for (int r = 1; r < rows_in * per_row; ++r)
    fill_rect(*out, 0, title_h + r * tile_height, out->width, 1, Rgba{ink.r, ink.g, ink.b, uint8_t(r % per_row ? 30 : 90)});
  if (title_h) fill_rect(*out, 0, title_h - 1, out->width, 1, rule);

  if (labels) {
    for (size_t l = 0; l < title_lines.size(); ++l) {
      // A line wider than the sheet loses its end, marked by "..".
      std::string line = title_lines[l];
      const int room = out->width - 12 * title_scale;
      if (text_width(line, title_scale) > room) {
        while (!line.empty() && text_width(line + "..", title_scale) > room) line.pop_back();
        line += "..";
      }
      draw_text(*out, 6 * title_scale, 4 * title_scale + int(l) * line_h, line, title_scale, ink);
    }
    const Rgba backdrop{background.r, background.g, background.b, uint8_t(background.a < 128 ? 0 : 170)};
    for (size_t i = 0; i < tiles; ++i) {
      for (size_t s = 0; s < subjects.size(); ++s) {
        char text[96];
        std::snprintf(text, sizeof text, "%s#%d  %.3f s", subjects.size() > 1 ? (s ? "B " : "A ") : "", frames[i], times[i]);
        const int col = int(i % cols), row = int(i / cols) * per_row + int(s);
        const int x = col * tile_width + 4, y = title_h + row * tile_height + 4;
        fill_rect(*out, x - 2, y - 2, text_width(text, label_scale) + 4, text_height(label_scale) + 2, backdrop);
        draw_text(*out, x, y, text, label_scale, ink);
      }
    }
  }
  return "";
}

}  // namespace render
