// What a segment prepares the first time a SampleJob (or knot_tangents) reaches it, kept in the
// curve's cache. Preparing reads the segment's own keys and neighbours only, so the data, and every
// value sampled from it, do not depend on which segments were prepared before.
#include "interp/build.h"

namespace interp {

const double* prepare_segment(const Curve& c, size_t j) {
  const int64_t at = int64_t(c.cache.size());
  c.cache.push_back(1.0 / (c.knots[j + 1] - c.knots[j]));
  const size_t base = c.cache.size();
  switch (c.form) {
    case Form::Slerp:
      c.cache.resize(base + kSlerpStride);
      slerp_segment(c, j, c.cache.data() + base);
      break;
    case Form::Hermite:
    case Form::HermiteNormalized:
      c.cache.resize(base + 4 * size_t(c.form == Form::Hermite ? c.width : 4));
      hermite_segment(c, c.mode, j, c.cache.data() + base);
      break;
    case Form::Bezier:
      bezier_segment(c, j, &c.cache);
      break;
    case Form::Euler:
      euler_segment(c, j, &c.cache);
      break;
    case Form::Step:
    case Form::Lerp:
      break;  // never asked: nothing to prepare
  }
  c.cache_at[j] = at;
  return c.cache.data() + at;
}

}  // namespace interp
