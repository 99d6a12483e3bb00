// The loader and the animation model, in-process and cheap (no CLI11, no output): io::load of the
// input, the outline and every track of every animation decoded, the rig, each clip sampled at a
// few times through the default curves and posed. The whole input is the file. A failure must be
// an io::Error (or a usage error) whose message names the file, as every command prints it; any
// other exception is a bug ("internal error" in cli::run).
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "anim/pose.h"
#include "anim/read.h"
#include "driver.h"
#include "io/document.h"
#include "io/error.h"

namespace {

void load_and_pose(const std::string& path) {
  const io::Document doc = io::load(path);
  anim::outline_animations(doc);
  const anim::Animations animations = anim::read_animations(doc);
  anim::check_problems(animations.problems);
  const anim::Rig rig = anim::read_rig(doc);
  for (const anim::Clip& clip : animations.clips) {
    const double a = clip.start, b = clip.end;
    const std::vector<double> times = {a - 1, a, a + (b - a) / 3, b, b + 1};
    std::vector<anim::Sampled> sampled;
    if (!anim::sample_clip(clip, anim::CurveSettings{}, times, &sampled).empty()) continue;
    std::vector<anim::Pose> poses(times.size());
    const anim::PoseJob job{&rig, sampled, poses};
    if (!job.validate().empty()) continue;
    job.run();
  }
}

[[noreturn]] void stop(const char* what, const char* message) {
  fuzz::report(std::string("fuzz_load: ") + what + ": " + message);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string_view file(reinterpret_cast<const char*>(data), size);
  fuzz::begin_input();
  fuzz::export_case(file, file, {{"inspect", "{in}"}, {"sample", "{in}", "--times", "0,0.5,1"}});
  const std::string path = fuzz::write_input(file);
  try {
    load_and_pose(path);
  } catch (const io::Error& e) {
    if (std::string_view(e.what()).rfind(path, 0) != 0) stop("an error that does not name the file", e.what());
  } catch (const io::UsageError& e) {
    if (std::string_view(e.what()).find(path) == std::string_view::npos) stop("a usage error that does not name the file", e.what());
  } catch (const std::exception& e) {
    stop("internal error", e.what());
  }
  fuzz::end_input();
  return 0;
}
