// The render path without GL: load with meshes and images (tinygltf's model, Draco, stb_image),
// render's mesh reading, the rig, animation 0 sampled at three times, poses, and the deformed
// (morphed, skinned) bounds the camera is framed on. The whole input is the file. The exported
// command line is `render`, which runs the same path plus GL in the normal binary.
#include <exception>
#include <new>

#include "anim/pose.h"
#include "anim/read.h"
#include "driver.h"
#include "io/document.h"
#include "io/error.h"
#include "render/draw.h"
#include "render/job.h"
#include "render/mesh.h"

namespace {

void render_bounds(const std::string& path) {
  io::LoadOptions options;
  options.meshes = true;
  options.images = true;
  io::Document doc = io::load(path, options);
  anim::Animations animations = anim::read_animations(doc);
  anim::Rig rig = anim::read_rig(doc);
  render::Meshes meshes = render::read_meshes(*doc.model, path);
  std::vector<render::Instance> instances = render::scene_instances(rig, meshes);
  const anim::Clip* clip = animations.clips.empty() ? nullptr : &animations.clips[0];
  std::vector<double> times = clip ? render::even_times(clip->start, clip->end, 3) : std::vector<double>{0.0};
  std::vector<anim::Sampled> sampled;
  if (clip && !anim::sample_clip(*clip, anim::CurveSettings{}, times, &sampled).empty()) return;
  std::vector<anim::Pose> poses(times.size());
  anim::PoseJob job{&rig, sampled, poses};
  if (!job.validate().empty()) return;
  job.run();
  glm::vec3 lo(INFINITY), hi(-INFINITY);
  for (const anim::Pose& p : poses) render::grow_bounds(rig, meshes, instances, p, &lo, &hi);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view file(reinterpret_cast<const char*>(data), size);
  fuzz::begin_input();
  fuzz::export_case(file, file, {{"render", "{in}", "-o", "{dir}/sheet.png", "--frames", "3", "--tile", "32x32", "--labels",
                            "off", "--grid", "off"}});
  std::string path = fuzz::write_input(file);
  try {
    render_bounds(path);
  } catch (const io::Error&) {
    // a one-line message, as `render` prints it
  } catch (const std::exception& e) {
    // cli::run would print "internal error": a bug, not a message about the file.
    fuzz::report(std::string("fuzz: internal error: ") + e.what());
    std::abort();
  }
  fuzz::clean();
  fuzz::end_input();
  return 0;
}
