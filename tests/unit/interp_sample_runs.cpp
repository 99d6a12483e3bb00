// Dense batches of fitted rotation curves (bezier-sphere, euler): a batch walks its segments and
// their pieces with one cursor, carried from segment to segment, leaving it on keys, at exact
// (per-sample) segments and at the ends. Each time must still come out with the bits it has when
// sampled alone, and a batch split anywhere must give the same bits as the whole.
#include <algorithm>
#include <cstring>

#include "interp/build.h"  // segment_data, to see that the curve has the segments these runs cross
#include "interp_util.h"

using namespace itest;

namespace {

bool same_bytes(const float* a, const float* b, size_t n) { return std::memcmp(a, b, sizeof(float) * n) == 0; }

// Several times per piece, every key (twice) and the double just below it, half a second beyond
// each end, and for a loop two periods beyond on either side (runs sampled with a shift).
std::vector<double> dense_times(const Track& t, double period) {
  const double lo = t.times.front() - 0.5 - 2 * period, hi = t.times.back() + 0.5 + 2 * period;
  std::vector<double> times;
  for (double x = lo; x < hi; x += 1.0 / 7) times.push_back(x);
  for (float k : t.times) {
    times.insert(times.end(), {double(k), double(k), std::nextafter(double(k), -1e300)});
    if (period > 0) times.push_back(k + period);
  }
  std::sort(times.begin(), times.end());
  return times;
}

// Whole batch, three parts, and each time alone: the same bytes.
void expect_batch_invariant(const interp::Curve& c, const std::vector<double>& times, bool deriv, const char* what) {
  std::vector<float> d;
  const std::vector<float> v = sample(c, times, deriv ? &d : nullptr);
  const size_t n = times.size();
  for (size_t cut : {n / 3, n / 2 + 1, n - 2}) {
    const std::vector<double> a(times.begin(), times.begin() + cut), b(times.begin() + cut, times.end());
    std::vector<float> da, db;
    const std::vector<float> va = sample(c, a, deriv ? &da : nullptr), vb = sample(c, b, deriv ? &db : nullptr);
    EXPECT_TRUE(same_bytes(va.data(), v.data(), va.size()) && same_bytes(vb.data(), v.data() + va.size(), vb.size()))
        << what << " values, batch cut at " << cut;
    if (deriv) {
      EXPECT_TRUE(same_bytes(da.data(), d.data(), da.size()) && same_bytes(db.data(), d.data() + da.size(), db.size()))
          << what << " derivatives, batch cut at " << cut;
    }
  }
  for (size_t i = 0; i < n; ++i) {
    std::vector<float> d1;
    const std::vector<float> v1 = at(c, times[i], deriv ? &d1 : nullptr);
    ASSERT_TRUE(same_bytes(v1.data(), v.data() + 4 * i, 4)) << what << " value at t " << times[i];
    if (deriv) {
      ASSERT_TRUE(same_bytes(d1.data(), d.data() + 4 * i, 4)) << what << " derivative at t " << times[i];
    }
  }
}

}  // namespace

TEST(InterpSampleRuns, DenseBatchesGiveEachTimeItsOwnBits) {
  // Turns of up to 1.6 rad over 0.2 to 1 s keys: segments of one to several fitted pieces; at 40
  // samples per second the shorter segments are evaluated per sample, the longer ones fitted.
  const Track t = rotation_track(40, 21, 1.6);
  size_t multi_piece = 0, exact_among_fitted = 0;
  for (Mode m : {Mode::BezierSphere, Mode::Euler})
    for (double rate : {0.0, 40.0})
      for (bool loop : {false, true}) {
        Options o;
        o.sample_rate = rate;
        o.euler_curve = Mode::CatmullRom;
        o.loop = loop;
        if (loop) o.period = double(t.times.back()) - t.times.front() + 0.4;
        const interp::Curve c = build(t, m, o);
        const std::string what = std::string(interp::mode_name(m)) + (rate > 0 ? " rate 40" : "") + (loop ? " loop" : "");
        const std::vector<double> times = dense_times(t, loop ? o.period : 0);
        for (bool deriv : {false, true}) expect_batch_invariant(c, times, deriv, what.c_str());
        size_t fitted = 0, exact = 0;
        for (size_t j = 0; j + 1 < c.knots.size(); ++j) {
          const double pieces = interp::segment_data(c, j)[1];
          fitted += pieces > 0;
          exact += pieces == 0;
          multi_piece += pieces >= 2;
        }
        if (rate > 0 && fitted > 0) exact_among_fitted += exact;
      }
  EXPECT_GT(multi_piece, 20u);        // runs that move the piece cursor inside a segment
  EXPECT_GT(exact_among_fitted, 10u);  // and runs that leave the fitted loop for exact segments
}
