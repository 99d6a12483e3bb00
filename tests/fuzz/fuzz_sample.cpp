// Load + `sample`, then `diff` of the file against itself and against a small valid asset: the
// first 2 bytes choose the options (bit fields into the tables below), the rest is the file.
#include "driver.h"

namespace {

template <class T, size_t N>
const T& pick(const T (&table)[N], unsigned bits) {
  return table[bits % N];
}

using Args = std::vector<std::string>;

const Args kTimes[] = {{}, {"--times", "0,0.5,1.25"}, {"--fps", "7"}, {"--fps", "240"}, {"--times", "-1,1e9"},
                       {"--range", "0:1"}, {"--range", "0.5:0.25"}, {"--times", "nan"}};
const Args kSpace[] = {{}, {"--space", "world"}};
const Args kFormat[] = {{}, {"--format", "json"}};
const Args kRotation[] = {{}, {"--rotation-format", "matrix"}, {"--rotation-format", "euler:xyz"},
                          {"--rotation-format", "euler:ZXZ"}};
const Args kInterp[] = {{}, {"--interp", "catmull-rom"}, {"--rotation", "bezier-sphere"}, {"--interp", "step", "--loop", "on"}};
const Args kNodes[] = {{}, {"--nodes", "0"}, {"--nodes", "0,1"}, {"--nodes", "child"}};
const Args kAnimation[] = {{}, {"--animation", "0"}};
const Args kDiff[] = {{}, {"--space", "world"}, {"--json"}, {"--fps", "240", "--animation", "0"}};

void add(Args* to, const Args& more) { to->insert(to->end(), more.begin(), more.end()); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const unsigned b0 = data[0], b1 = data[1];
  Args sample{"sample", "{in}"};
  add(&sample, pick(kTimes, b0 & 7));
  add(&sample, pick(kSpace, (b0 >> 3) & 1));
  add(&sample, pick(kFormat, (b0 >> 4) & 1));
  add(&sample, pick(kRotation, (b0 >> 5) & 3));
  add(&sample, pick(kInterp, b1 & 3));
  add(&sample, pick(kNodes, (b1 >> 2) & 3));
  add(&sample, pick(kAnimation, (b1 >> 4) & 1));
  Args self{"diff", "{in}", "{in}"}, ref{"diff", "{ref}", "{in}"};
  add(&self, pick(kDiff, (b1 >> 5) & 3));
  add(&ref, pick(kDiff, (b1 >> 5) & 3));
  std::string_view file(reinterpret_cast<const char*>(data) + 2, size - 2);
  fuzz::run_commands({reinterpret_cast<const char*>(data), size}, file, {sample, self, ref});
  return 0;
}
