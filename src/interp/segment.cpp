// What a segment prepares the first time a SampleJob (or knot_tangents) reaches it, kept in the
// curve's cache. Preparing reads the segment's own keys and neighbours only, so the data, and every
// value sampled from it, do not depend on which segments were prepared before.
#include "interp/build.h"

namespace interp {

const double* prepare_segment(const Curve& c, size_t j) {
  // Fixed-size forms: room for every segment at the first, so a curve sampled all along (a
  // --report's probes) does not copy its cache as it grows.
  if (c.cache.empty() && (c.form == Form::Slerp || c.form == Form::Hermite || c.form == Form::HermiteNormalized))
    c.cache.reserve(c.cache_at.size() * (1 + (c.form == Form::Slerp ? kSlerpStride : 4 * size_t(c.form == Form::Hermite ? c.width : 4))));
  const size_t at = c.cache.size();
  const double inv = 1.0 / (c.knots[j + 1] - c.knots[j]);
  switch (c.form) {
    case Form::Slerp:
      c.cache.resize(at + 1 + kSlerpStride);
      slerp_segment(c, j, c.cache.data() + at + 1);
      break;
    case Form::Hermite:
    case Form::HermiteNormalized:
      c.cache.resize(at + 1 + 4 * size_t(c.form == Form::Hermite ? c.width : 4));
      hermite_segment(c, c.mode, j, c.cache.data() + at + 1);
      break;
    case Form::Bezier:
      c.cache.push_back(0);
      bezier_segment(c, j, &c.cache);
      break;
    case Form::Euler:
      c.cache.push_back(0);
      euler_segment(c, j, &c.cache);
      break;
    case Form::Step:
    case Form::Lerp:
      c.cache.push_back(0);
      break;  // never asked: nothing to prepare
  }
  c.cache[at] = inv;
  c.cache_at[j] = int64_t(at);
  return c.cache.data() + at;
}

void prepare_all_segments(const Curve& c) {
  const bool hermite = (c.form == Form::Hermite || c.form == Form::HermiteNormalized) && c.mode != Mode::CubicSpline;
  if (!hermite || !c.cache.empty()) return;
  const size_t segments = c.cache_at.size(), stride = 1 + 4 * size_t(c.form == Form::Hermite ? c.width : 4);
  c.cache.resize(segments * stride);
  hermite_all(c, c.cache.data(), stride);
  for (size_t j = 0; j < segments; ++j) {
    c.cache[j * stride] = 1.0 / (c.knots[j + 1] - c.knots[j]);
    c.cache_at[j] = int64_t(j * stride);
  }
}

}  // namespace interp
