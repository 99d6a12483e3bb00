// Euler curves' key angles. The unwrap is sequential (each key's angles continue the previous
// key's), but only its decisions need every key: which of the rotation's two angle triples the
// key takes and the whole turns added to each angle. Those come from rough angles (a short atan
// series, branch-free over a block of keys) wherever every threshold is far from them; the exact
// sequential step runs for the other keys. A key's exact angles are rebuilt when first asked for,
// from its exact decomposition and its decision, by the very operations of the sequential step,
// so they are the same bits whichever keys were asked for before.
#include "interp/euler_keys.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <utility>

#include <glm/gtc/quaternion.hpp>

#include "interp/build.h"
#include "math/euler.h"

namespace interp {

namespace {

constexpr double kTwoPi = 2 * M_PI;
constexpr double kTurnsPerRadian = 1 / kTwoPi;

// ---- The exact sequential step ----

// a plus the whole turns that bring each angle nearest prev's (ties away from zero).
[[gnu::always_inline]] inline glm::dvec3 nearest_turns(glm::dvec3 a, const glm::dvec3& prev) {
  for (int i = 0; i < 3; ++i) {
    const double turns = (prev[i] - a[i]) * kTurnsPerRadian;  // far below 2^62 for any float angle
    a[i] += kTwoPi * double(int64_t(turns + (turns < 0 ? -0.5 : 0.5)));
  }
  return a;
}

double distance2(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = a - b;
  return glm::dot(d, d);
}

// The other angle triple of the same rotation: R_p(a + pi) R_q(pi - b) R_r(c + pi) for three
// distinct axes (Tait-Bryan), R_p(a + pi) R_q(-b) R_p(c + pi) for proper Euler orders (both follow
// from R_p(pi) R_q(x) R_p(pi)^-1 = R_q(-x) for perpendicular p and q).
glm::dvec3 other_solution(const glm::dvec3& a, bool proper) {
  return {a[0] + M_PI, proper ? -a[1] : M_PI - a[1], a[2] + M_PI};
}

// At gimbal lock the rotation fixes only the first angle plus or minus the third, so the angles
// may slide along (1, 0, +-1). Returns that direction, found by trying both (which sign depends
// on the order and flavour), or zero when the angles are not locked.
glm::dvec3 lock_direction(const glm::dvec3& e, const math::EulerOrder& order) {
  const glm::dquat q = math::euler_to_quat(e, order);
  for (double sign : {1.0, -1.0}) {
    const glm::dvec3 d(1.0, 0.0, sign);
    if (std::abs(glm::dot(math::euler_to_quat(e + 0.25 * d, order), q)) > 1 - 1e-12) return d;
  }
  return glm::dvec3(0.0);
}

// Near gimbal lock the middle angle's cosine (Tait-Bryan) or sine (proper) is small. lock_direction
// finds a slide only when that is below about 3e-5 (a slide by 0.25 then moves the rotation by
// less than its 1e-12 test), so keys farther than kNear skip its three quaternion products.
// quat_to_euler gives the middle angle in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper); near
// the ends of that range |cos| or |sin| is about the distance to the end.
constexpr double kNear = 1e-3;
bool near_lock(const glm::dvec3& e, bool proper) {
  return proper ? e[1] < kNear || e[1] > M_PI - kNear : std::abs(e[1]) > M_PI / 2 - kNear;
}

// Key k (not the first) from its decomposition e and the previous key's angles.
glm::dvec3 exact_step(glm::dvec3 e, const glm::dvec3& prev, const math::EulerOrder& order) {
  const bool proper = math::euler_order_proper(order);
  // Locked: of all the triples of this rotation, take the one nearest the previous key.
  if (near_lock(e, proper))
    if (const glm::dvec3 d = lock_direction(e, order); d != glm::dvec3(0.0))
      e += d * (glm::dot(nearest_turns(prev, e) - e, d) / glm::dot(d, d));
  const glm::dvec3 e1 = nearest_turns(e, prev), e2 = nearest_turns(other_solution(e, proper), prev);
  return distance2(e1, prev) <= distance2(e2, prev) ? e1 : e2;
}

// The key as authored: quat_to_euler's matrix is that of q / |q| (no normalizing first).
glm::dvec3 exact_euler(const Curve& c, int k) {
  const float* q = c.keys.data() + size_t(k) * 4;
  return math::quat_to_euler(glm::dquat(q[3], q[0], q[1], q[2]), c.options.euler_order);
}

// ---- Where a key's angles and decision live ----
// c.angles holds the padded angles (key k at (k + 1) * 3), then one state byte per key. A key not
// yet exact holds its turn offsets, 2 pi times whole turns, as the sequential step adds them. The
// storage is the curve's own and is written on first use like its segment cache (curve.h: one
// thread per curve at a time); its elements are heap objects, never const ones.
constexpr uint8_t kOther = 1, kExact = 2;  // the other angle triple; angles exact
double* key_slot(const Curve& c, int k) { return const_cast<double*>(c.angles.data()) + size_t(k + 1) * 3; }
uint8_t* key_states(const Curve& c) {
  return reinterpret_cast<uint8_t*>(const_cast<double*>(c.angles.data()) + (size_t(key_count(c)) + 2) * 3);
}

// ---- Rough angles ----

// atan2 to 2.8e-9: z = min / max of |x|, |y|, and t = z, or (z - 1) / (z + 1) above tan(pi/8)
// (atan z = pi/4 + atan t), so |t| <= tan(pi/8); atan t by its series to t^17 (alternating, so off
// by less than t^19 / 19 < 2.8e-9); then the octant. Selects, no branches: blocks vectorize.
// Gives NaN for 0 / 0.
inline double rough_atan2(double y, double x) {
  constexpr double kTanEighth = 0.41421356237309503, kQuarter = M_PI / 4, kHalf = M_PI / 2;
  const double ax = std::fabs(x), ay = std::fabs(y);
  const double big = std::max(ax, ay), small = std::min(ax, ay);
  const bool wide = small > kTanEighth * big;
  const double t = (wide ? small - big : small) / (wide ? small + big : big);
  const double t2 = t * t;
  const double p = t + t * t2 * (-1.0 / 3 + t2 * (1.0 / 5 + t2 * (-1.0 / 7 + t2 * (1.0 / 9 + t2 * (-1.0 / 11 + t2 *
                   (1.0 / 13 + t2 * (-1.0 / 15 + t2 * (1.0 / 17))))))));
  double r = (wide ? kQuarter : 0.0) + p;
  r = ay > ax ? kHalf - r : r;
  r = x < 0 ? M_PI - r : r;
  return std::copysign(r, y);
}

// Angles (a, b, c) of R = R_u(a) R_v(b) R_w(c) for count keys (x, y, z, w floats), as
// math::quat_to_euler's decomposition reads them, from the entries of |q|^2 times q's matrix
// (Shoemake): r(i, i) = 2 (w^2 + v_i^2) - |q|^2, r(i, j) = 2 (v_i v_j -+ w v_k) with minus for
// cyclic (i, j, k). Away from gimbal lock (the middle angle's cosine or sine above 1e-3) each
// is within 3e-9 of the exact decomposition's (atan2 inputs of length >= 1e-3 |q|^2 computed to
// ~1e-16 |q|^2, the series' 2.8e-9).
template <int U, int V, int W>
void rough_block(const float* q, int count, double* out_a, double* out_b, double* out_c) {
  if constexpr (U != V && V != W) {
    constexpr int K = 3 - U - V;  // the axis that is neither u nor v
    constexpr double e = V == (U + 1) % 3 ? 1.0 : -1.0;
    for (int i = 0; i < count; ++i) {
      const double v[3] = {q[4 * i], q[4 * i + 1], q[4 * i + 2]}, w = q[4 * i + 3];
      const double n = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + w * w;
      auto diag = [&](int m) { return 2 * (w * w + v[m] * v[m]) - n; };
      auto off = [&](int r, int s) { return 2 * (v[r] * v[s] + (s == (r + 1) % 3 ? -1 : 1) * w * v[3 - r - s]); };
      const double ruu = diag(U), ruv = off(U, V), ruk = off(U, K);
      double a, b, c;
      if constexpr (U == W) {  // see math/euler.cpp's decompose for both cases
        const double s = std::sqrt(ruv * ruv + ruk * ruk);
        b = rough_atan2(s, ruu);
        a = rough_atan2(off(V, U), -e * off(K, U));
        c = rough_atan2(ruv, e * ruk);
      } else {
        const double s = std::sqrt(ruu * ruu + ruv * ruv);
        b = rough_atan2(e * ruk, s);
        a = rough_atan2(-e * off(V, K), diag(K));
        c = rough_atan2(-e * ruv, ruu);
      }
      out_a[i] = a, out_b[i] = b, out_c[i] = c;
    }
  }
}

using RoughFn = void (*)(const float*, int, double*, double*, double*);

template <size_t... I>
constexpr std::array<RoughFn, sizeof...(I)> rough_table(std::index_sequence<I...>) {
  return {&rough_block<int(I / 9), int(I / 3 % 3), int(I % 3)>...};
}

// Rough angles of count keys from q, angle i of key j into out[i][j], for the curve's order.
void rough_angles(const math::EulerOrder& order, const float* q, int count, double* const out[3]) {
  static constexpr auto kTable = rough_table(std::make_index_sequence<27>());
  const int* x = order.axes;
  // Intrinsic: R = R_x0 R_x1 R_x2. Extrinsic: R = R_x2(angle 2) R_x1 R_x0(angle 0).
  if (order.intrinsic) kTable[size_t(x[0] * 9 + x[1] * 3 + x[2])](q, count, out[0], out[1], out[2]);
  else kTable[size_t(x[2] * 9 + x[1] * 3 + x[0])](q, count, out[2], out[1], out[0]);
}

// ---- Decisions from rough angles ----
// Rough angles are within 3e-9 of the exact ones, and the previous key's within that plus
// rounding, so a decision taken more than kSlack (in radians, turns or squared radians) from
// its threshold is the exact step's.
constexpr double kSlack = 1e-6;

// The offset nearest_turns adds to a (2 pi times the whole turns); false near a tie.
inline bool sure_turns(double a, double prev, double* offset) {
  const double turns = (prev - a) * kTurnsPerRadian;
  const double whole = double(int64_t(turns + (turns < 0 ? -0.5 : 0.5)));
  *offset = kTwoPi * whole;
  return std::fabs(turns - whole) < 0.5 - kSlack;
}

// The exact step's decision for a key of rough angles e after a key of rough angles prev: the
// state bit, the turn offsets and the key's rough unwrapped angles into next; false when a
// threshold is too close to tell (gimbal lock, an angle at +-pi, a turn or a distance tie).
bool rough_decision(const double e[3], const double prev[3], bool proper, uint8_t* state, double offset[3],
                    double next[3]) {
  const bool clear_of_lock = proper ? e[1] > kNear + kSlack && e[1] < M_PI - kNear - kSlack
                                    : std::fabs(e[1]) < M_PI / 2 - kNear - kSlack;
  // quat_to_euler's first and third angles are in (-pi, pi]: near pi a rough one may be past it.
  if (!(clear_of_lock && std::fabs(e[0]) < M_PI - kSlack && std::fabs(e[2]) < M_PI - kSlack)) return false;
  double d1 = 0;
  bool sure = true;
  for (int i = 0; i < 3; ++i) {
    sure &= sure_turns(e[i], prev[i], &offset[i]);
    next[i] = e[i] + offset[i];
    d1 += (next[i] - prev[i]) * (next[i] - prev[i]);
  }
  if (!sure) return false;
  // The other triple's first angle is this one's plus pi, so it is at least pi - sqrt(d1) from
  // prev's: within (pi/2)^2 this triple is the nearer by far.
  constexpr double kSurelyNearer = (M_PI / 2 - 0.01) * (M_PI / 2 - 0.01);
  *state = 0;
  if (d1 < kSurelyNearer) return true;
  const double f[3] = {e[0] + M_PI, proper ? -e[1] : M_PI - e[1], e[2] + M_PI};
  double o2[3], n2[3], d2 = 0;
  for (int i = 0; i < 3; ++i) {
    sure &= sure_turns(f[i], prev[i], &o2[i]);
    n2[i] = f[i] + o2[i];
    d2 += (n2[i] - prev[i]) * (n2[i] - prev[i]);
  }
  if (!sure || !(std::fabs(d1 - d2) > kSlack)) return false;
  if (d2 < d1) {
    *state = kOther;
    for (int i = 0; i < 3; ++i) offset[i] = o2[i], next[i] = n2[i];
  }
  return true;
}

void put(double* at, const glm::dvec3& e) {
  for (int i = 0; i < 3; ++i) at[i] = e[i];
}

glm::dvec3 get(const double* at) { return {at[0], at[1], at[2]}; }

}  // namespace

void euler_unwrap(Curve* c) {
  const int n = key_count(*c);
  const bool closed = c->loop, proper = math::euler_order_proper(c->options.euler_order);
  c->angles.assign(size_t(n + 2) * 3 + (size_t(n) + 7) / 8, 0.0);
  uint8_t* state = key_states(*c);
  // The first key as decomposed; a loop's closing key repeats it up to whole turns (below).
  put(key_slot(*c, 0), exact_euler(*c, 0));
  state[0] = kExact;
  double prev[3];
  for (int i = 0; i < 3; ++i) prev[i] = key_slot(*c, 0)[i];
  constexpr int kBlock = 64;
  double rough[3][kBlock];
  double* const out[3] = {rough[0], rough[1], rough[2]};
  const int end = closed ? n - 1 : n;
  for (int first = 1; first < end; first += kBlock) {
    const int count = std::min(kBlock, end - first);
    rough_angles(c->options.euler_order, c->keys.data() + size_t(first) * 4, count, out);
    for (int i = 0; i < count; ++i) {
      const int k = first + i;
      const double e[3] = {rough[0][i], rough[1][i], rough[2][i]};
      double next[3];
      if (rough_decision(e, prev, proper, &state[k], key_slot(*c, k), next)) {
        for (int m = 0; m < 3; ++m) prev[m] = next[m];
        continue;
      }
      const glm::dvec3 x = exact_step(exact_euler(*c, k), get(euler_key_angles(*c, k - 1)), c->options.euler_order);
      put(key_slot(*c, k), x);
      state[k] = kExact;
      for (int m = 0; m < 3; ++m) prev[m] = x[m];
    }
  }
  if (closed) {
    // The seam: the closing key repeats the first key's angles up to whole turns, so the angle
    // curves are periodic up to a constant and the tangents can wrap.
    put(key_slot(*c, n - 1), nearest_turns(get(key_slot(*c, 0)), get(euler_key_angles(*c, n - 2))));
    state[n - 1] = kExact;
  }
  for (int k : {1, n - 2, n - 1}) euler_key_angles(*c, k);
}

const double* euler_key_angles(const Curve& c, int k) {
  uint8_t& state = key_states(c)[k];
  double* a = key_slot(c, k);
  if (!(state & kExact)) {
    glm::dvec3 e = exact_euler(c, k);
    if (state & kOther) e = other_solution(e, math::euler_order_proper(c.options.euler_order));
    for (int i = 0; i < 3; ++i) a[i] = e[i] + a[i];  // nearest_turns' a[i] += 2 pi turns
    state = kExact;
  }
  return a;
}

void euler_rough_angles(const Curve& c, int k, double out[3]) {
  const uint8_t state = key_states(c)[k];
  const double* a = key_slot(c, k);
  if (state & kExact) {
    for (int i = 0; i < 3; ++i) out[i] = a[i];
    return;
  }
  double e[3];
  double* const to[3] = {&e[0], &e[1], &e[2]};
  rough_angles(c.options.euler_order, c.keys.data() + size_t(k) * 4, 1, to);
  const bool proper = math::euler_order_proper(c.options.euler_order);
  if (state & kOther) e[0] += M_PI, e[1] = proper ? -e[1] : M_PI - e[1], e[2] += M_PI;
  for (int i = 0; i < 3; ++i) out[i] = e[i] + a[i];
}

}  // namespace interp
