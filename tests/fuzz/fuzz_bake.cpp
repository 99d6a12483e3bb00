// Load + `bake` with an option set drawn from the input: the first 4 bytes choose the options (each
// bit field below picks one entry of a table), the rest is the file. Tables hold the values that
// reach different code (every mode, loop setting, output kind, quantization, range shape), not
// every value a user could type.
#include <iterator>

#include "driver.h"

namespace {

template <class T, size_t N>
const T& pick(const T (&table)[N], unsigned bits) {
  return table[bits % N];
}

using Args = std::vector<std::string>;

const Args kInterp[] = {{}, {"--interp", "step"}, {"--interp", "linear"}, {"--interp", "finite-difference"},
                        {"--interp", "cardinal"}, {"--interp", "catmull-rom"}, {"--interp", "kochanek-bartels"},
                        {"--interp", "cubicspline"}};
const Args kRotation[] = {{}, {"--rotation", "slerp"}, {"--rotation", "bezier-sphere"}, {"--rotation", "euler"},
                          {"--rotation", "euler", "--euler-order", "ZYX", "--euler-curve", "catmull-rom"},
                          {"--rotation", "euler", "--euler-order", "zxz", "--euler-curve", "step"},
                          {"--rotation", "linear"}, {"--rotation", "cubicspline"}};
const Args kFps[] = {{}, {"--fps", "1"}, {"--fps", "24"}, {"--fps", "60"}, {"--fps", "0.5"}, {"--fps", "1000"},
                     {"--fps", "7.25"}, {"--fps", "120"}};
const Args kLoop[] = {{}, {"--loop", "on"}, {"--loop", "off"}, {"--loop-period", "1.5"}};
const Args kShape[] = {{}, {"--tension", "0.5"}, {"--tension", "-1", "--bias", "1"}, {"--continuity", "-1"},
                       {"--handle", "0.25"}, {"--ends", "zero-slope"}, {"--tension", "1", "--continuity", "1", "--bias", "-1"},
                       {"--handle", "0", "--weights", "cardinal"}};
const Args kOutput[] = {{}, {"--output", "step"}, {"--output", "cubicspline"}, {"--output", "linear"}};
const Args kQuantize[] = {{}, {"--quantize", "8"}, {"--quantize", "16"}, {}};
const Args kOut[] = {{"-o", "{dir}/out.glb"}, {"-o", "{dir}/out.gltf"}, {"-o", "{dir}/out.gltf", "--embed"},
                     {"-o", "{dir}/out.glb", "-q"}};
const Args kRange[] = {{}, {"--range", "0:1"}, {"--range", "0.25:0.75"}, {"--range", "-1:2"}, {"--range", "0.5:0.5"},
                       {"--range", "0:10"}, {"--range", "1e-3:2e-3"}, {"--range", "2:1"}};
const Args kAnimation[] = {{}, {"--animation", "0"}, {"--animation", "1"}, {"--animation", "move"}};

void add(Args* to, const Args& more) { to->insert(to->end(), more.begin(), more.end()); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 4) return 0;
  const unsigned b0 = data[0], b1 = data[1], b2 = data[2], b3 = data[3];
  Args cmd{"bake", "{in}"};
  add(&cmd, pick(kInterp, b0 & 7));
  add(&cmd, pick(kRotation, (b0 >> 3) & 7));
  add(&cmd, pick(kFps, b1 & 7));
  add(&cmd, pick(kLoop, (b1 >> 3) & 3));
  add(&cmd, pick(kShape, (b1 >> 5) & 7));
  add(&cmd, pick(kOutput, b2 & 3));
  add(&cmd, pick(kQuantize, (b2 >> 2) & 3));
  if (b2 & 16) cmd.push_back("--keep-keys");
  add(&cmd, pick(kOut, (b2 >> 5) & 3));
  if (b2 & 128) add(&cmd, {"--report", "{dir}/report.json", "-v"});
  add(&cmd, pick(kRange, b3 & 7));
  if (b3 & 8) cmd.push_back("--keep-times");
  add(&cmd, pick(kAnimation, (b3 >> 4) & 3));
  if (b3 & 64) add(&cmd, {"--depfile", "{dir}/out.d"});
  std::string_view file(reinterpret_cast<const char*>(data) + 4, size - 4);
  fuzz::run_commands({reinterpret_cast<const char*>(data), size}, file, {cmd});
  return 0;
}
