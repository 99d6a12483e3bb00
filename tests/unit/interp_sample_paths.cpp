// Bezier-sphere and euler sampling is compiled twice, for SSE2 and for AVX2 (picked at run time,
// no fused multiply-add): both must give the same bits, or a bake's bytes would depend on the CPU.
#include <algorithm>
#include <cstring>

#include "interp/build.h"  // sample_avx2: the SSE2 runs on a CPU that has AVX2
#include "interp_util.h"

using namespace itest;

TEST(InterpSamplePaths, SseAndAvxRunsGiveTheSameBits) {
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 here: both runs are the SSE2 one";
  // A fast and a gentle track (several pieces per segment, and one), densely, on keys, beyond
  // the ends; all fitted, and at 40 samples per second the short segments exact.
  for (const Track& t : {rotation_track(30, 5, 1.6), rotation_track(30, 6, 0.15)})
    for (Mode m : {Mode::BezierSphere, Mode::Euler})
      for (double rate : {0.0, 40.0}) {
        Options o;
        o.sample_rate = rate;
        o.euler_curve = Mode::CatmullRom;
        const interp::Curve c = build(t, m, o);
        std::vector<double> times;
        for (double x = t.times.front() - 0.3; x < t.times.back() + 0.3; x += 1.0 / 11) times.push_back(x);
        for (float k : t.times) times.push_back(k);
        std::sort(times.begin(), times.end());
        std::vector<float> dw, dn;
        const std::vector<float> vw = sample(c, times, &dw);
        const std::vector<float> vw_only = sample(c, times);
        interp::sample_avx2 = false;
        const std::vector<float> vn = sample(c, times, &dn);
        const std::vector<float> vn_only = sample(c, times);
        interp::sample_avx2 = true;
        const auto same = [](const std::vector<float>& a, const std::vector<float>& b) {
          return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(float) * a.size()) == 0;
        };
        EXPECT_TRUE(same(vw, vn) && same(dw, dn) && same(vw_only, vn_only)) << interp::mode_name(m) << " rate " << rate;
      }
}
