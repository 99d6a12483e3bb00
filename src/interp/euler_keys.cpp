// Euler curves' key angles. The unwrap is sequential (each key's angles continue the previous
// key's), but only its decisions need every key: which of the rotation's two angle triples the
// key takes, the whole turns added to each angle, and (for samples that land on keys) the sign of
// the resulting rotation against the key. For a key that continues the previous one (both
// rotations close, every angle moving little, nothing near a threshold) those follow from
// matrix entries alone, with no angle computed, a block of keys at a time in vector registers;
// the exact sequential step runs for the other keys. A key's exact angles are rebuilt the first
// time they are asked for, from its exact decomposition and its decision, by the very operations
// of the sequential step, so they are the same bits whichever keys were asked for before.
#include "interp/euler_keys.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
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
// The whole turns into *whole when given.
[[gnu::always_inline]] inline glm::dvec3 nearest_turns(glm::dvec3 a, const glm::dvec3& prev, int64_t* whole = nullptr) {
  for (int i = 0; i < 3; ++i) {
    const double turns = (prev[i] - a[i]) * kTurnsPerRadian;  // far below 2^62 for any float angle
    const int64_t t = int64_t(turns + (turns < 0 ? -0.5 : 0.5));
    a[i] += kTwoPi * double(t);
    if (whole) whole[i] = t;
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

// What the exact step chose: the other triple or not, and the whole turns added to it; plain
// when no lock slide moved the angles (they are then that triple plus 2 pi turns).
struct Step {
  bool other = false, plain = true;
  int64_t whole[3] = {0, 0, 0};
};

// Key k (not the first) from its decomposition e and the previous key's angles.
glm::dvec3 exact_step(glm::dvec3 e, const glm::dvec3& prev, const math::EulerOrder& order, Step* step) {
  const bool proper = math::euler_order_proper(order);
  // Locked: of all the triples of this rotation, take the one nearest the previous key.
  if (near_lock(e, proper))
    if (const glm::dvec3 d = lock_direction(e, order); d != glm::dvec3(0.0)) {
      e += d * (glm::dot(nearest_turns(prev, e) - e, d) / glm::dot(d, d));
      step->plain = false;
    }
  Step other;
  const glm::dvec3 e1 = nearest_turns(e, prev, step->whole), e2 = nearest_turns(other_solution(e, proper), prev, other.whole);
  if (distance2(e1, prev) <= distance2(e2, prev)) return e1;
  step->other = true;
  std::copy(other.whole, other.whole + 3, step->whole);
  return e2;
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
// The other angle triple; angles exact; the rotation of the angles is the authored key negated.
constexpr uint8_t kOther = 1, kExact = 2, kNegated = 4;
double* key_slot(const Curve& c, int k) { return const_cast<double*>(c.angles.data()) + size_t(k + 1) * 3; }
uint8_t* key_states(const Curve& c) {
  return reinterpret_cast<uint8_t*>(const_cast<double*>(c.angles.data()) + (size_t(key_count(c)) + 2) * 3);
}

void put(double* at, const glm::dvec3& e) {
  for (int i = 0; i < 3; ++i) at[i] = e[i];
}

glm::dvec3 get(const double* at) { return {at[0], at[1], at[2]}; }

// ---- Each angle as the decomposition reads it: atan2(y, x) of two matrix entries ----
// From the entries of |q|^2 times q's matrix (Shoemake): r(i, i) = 2 (w^2 + v_i^2) - |q|^2,
// r(i, j) = 2 (v_i v_j -+ w v_k), minus for cyclic (i, j, k). math/euler.cpp's decompose reads
// R = R_u(a) R_v(b) R_w(c) as a = atan2(-e r(v,k), r(k,k)), b = atan2(e r(u,k), s), c = atan2(-e
// r(u,v), r(u,u)) for Tait-Bryan orders, a = atan2(r(v,u), -e r(k,u)), b = atan2(s, r(u,u)),
// c = atan2(r(u,v), e r(u,k)) for proper ones (s >= 0 the length of the first row's other two
// entries; near lock c from what a and b leave over, the same angle to ~1e-16 / s). These
// entries are within ~1e-16 |q|^2 of its, so away from gimbal lock (s >= 1e-3 |q|^2) the angles
// of these vectors are within ~1e-13 of its angles.
constexpr double kSlack = 1e-6;  // radians to spare between a decision here and its threshold
// tan^2 of near_lock's distance plus the slack: the middle angle is clear of lock when the entry
// beside s, squared, times this, is below s^2.
const double kLockTan2 = std::tan(kNear + kSlack) * std::tan(kNear + kSlack);

// ---- Keys that continue the previous one ----
// When key k turns less than 0.8 rad from key k - 1, its middle angle moves less than that (it
// is pi/2 less the angle between two turned axes, or that angle); when its first and third angles
// also move less than 0.8 rad (modulo 2 pi), the exact step keeps key k - 1's triple (at most
// 0.8 sqrt 3 from key k - 1's angles, while the other triple's first angle, this one's plus pi,
// is more than pi - 0.8 from them) and adds key k - 1's whole turns, plus one where the first or
// third angle crosses pi (the middle one's range is shorter than a turn). This tells those keys from their vectors
// alone, with kSlack to spare at every threshold; the others take the exact step.
const double kStepTan = std::tan(0.8), kStepCos2 = std::cos(0.4) * std::cos(0.4);

// A block of keys, structure of arrays: index 0 is the key before the block.
constexpr int kBlock = 64, kPad = 4;  // kPad: room for a last partial vector
struct Block {
  double q[4][kBlock + kPad], n[kBlock + kPad];  // the keys' components, |q|^2
  double ax[kBlock + kPad], ay[kBlock + kPad], cx[kBlock + kPad], cy[kBlock + kPad];  // first, third angle
  int64_t clear[kBlock + kPad];  // -1 where the middle angle is clear of lock
  // -1 where key j continues key j - 1; its turns (-1 a turn up); -1 where the keys' dot is < 0
  int64_t near[kBlock + kPad], ta[kBlock + kPad], tc[kBlock + kPad], flip[kBlock + kPad];
};

template <class V>
inline void store(double* p, const V& v) {
  std::memcpy(p, &v, sizeof v);
}
template <class V>
inline void store(int64_t* p, const V& v) {
  std::memcpy(p, &v, sizeof v);
}

// Entry (R, S) of |q|^2 times q's rotation matrix, for L keys: v holds their x, y, z, w, n |q|^2.
template <int R, int S, class D>
[[gnu::always_inline]] inline void entry(const D v[4], const D& n, D* out) {
  if constexpr (R == S) *out = 2 * (v[3] * v[3] + v[R] * v[R]) - n;
  else *out = 2 * (v[R] * v[S] + (S == (R + 1) % 3 ? -1.0 : 1.0) * v[3] * v[3 - R - S]);
}

// The vectors of the first and third angle of R_u(a) R_v(b) R_w(c) for keys 0 .. count from q
// (the one before the block first), and whether the middle one is clear of lock, L keys at a
// time (GCC vector types D of doubles, M of 64-bit masks).
template <int U, int V, int W, class D, class M>
[[gnu::always_inline]] inline void block_vectors(const float* q, int count, Block* b) {
  constexpr int L = sizeof(D) / sizeof(double);
  constexpr int K = 3 - U - V;  // the axis that is neither u nor v
  constexpr double e = V == (U + 1) % 3 ? 1.0 : -1.0;
  for (int j = 0; j <= count; j += L) {
    D v[4];  // x, y, z, w of L keys (past count, the last key again)
    for (int l = 0; l < L; ++l) {
      const float* k = q + 4 * std::min(j + l, count);
      v[0][l] = k[0], v[1][l] = k[1], v[2][l] = k[2], v[3][l] = k[3];
    }
    const D n = v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3];
    D ruu, ruv, ruk, x, y;
    entry<U, U>(v, n, &ruu), entry<U, V>(v, n, &ruv), entry<U, K>(v, n, &ruk);
    M clear;
    if constexpr (U == W) {
      entry<K, U>(v, n, &x), entry<V, U>(v, n, &y);
      store(b->ax + j, -e * x), store(b->ay + j, y);
      store(b->cx + j, e * ruk), store(b->cy + j, ruv);
      clear = ruu * ruu * kLockTan2 < ruv * ruv + ruk * ruk;
    } else {
      entry<K, K>(v, n, &x), entry<V, K>(v, n, &y);
      store(b->ax + j, x), store(b->ay + j, -e * y);
      store(b->cx + j, ruu), store(b->cy + j, -e * ruv);
      clear = ruk * ruk * kLockTan2 < ruu * ruu + ruv * ruv;
    }
    store(b->clear + j, clear);
    store(b->n + j, n);
    store(b->q[0] + j, v[0]), store(b->q[1] + j, v[1]), store(b->q[2] + j, v[2]), store(b->q[3] + j, v[3]);
  }
}

// Which keys of the block continue the one before, and their turns, L keys at a time. An angle
// continues when its vector q is within 0.8 rad of p's (dot > 0, |cross| < tan(0.8) dot) and
// neither is on the cut at +-pi (x < 0 and |y| <= kSlack |x|, where it could come out as
// either); crossing pi from above (y > 0) to below, the angle drops by 2 pi and the turns rise
// by one.
template <class D, class M>
[[gnu::always_inline]] inline void block_near(int count, Block* b) {
  constexpr int L = sizeof(D) / sizeof(double);
  const D zero = {};
  for (int j = 1; j <= count; j += L) {
    D d = zero, n0, n1;
    for (int i = 0; i < 4; ++i) {
      D p, q;
      load(&p, b->q[i] + j - 1), load(&q, b->q[i] + j);
      d += p * q;
    }
    M clear;
    load(&n0, b->n + j - 1), load(&n1, b->n + j), load(&clear, b->clear + j);
    M good = (d * d > kStepCos2 * n0 * n1) & clear;
    const double* xs[2] = {b->ax, b->cx};
    const double* ys[2] = {b->ay, b->cy};
    int64_t* ts[2] = {b->ta, b->tc};
    for (int i = 0; i < 2; ++i) {
      D px, py, qx, qy;
      load(&px, xs[i] + j - 1), load(&py, ys[i] + j - 1), load(&qx, xs[i] + j), load(&qy, ys[i] + j);
      const D dot = px * qx + py * qy, cross = px * qy - py * qx;
      const D across = cross < zero ? -cross : cross, apy = py < zero ? -py : py, aqy = qy < zero ? -qy : qy;
      good &= (dot > zero) & (across < kStepTan * dot) & (apy > -px * kSlack) & (aqy > -qx * kSlack);
      store(ts[i] + j, M((px < zero) & (qx < zero) & ((py > zero) - (qy > zero))));  // -1 - 0: p above, q below
    }
    store(b->near + j, good);
    store(b->flip + j, M(d < zero));
  }
}

using Double2 = double __attribute__((vector_size(16)));
using Mask2 = int64_t __attribute__((vector_size(16)));
using Mask4 = int64_t __attribute__((vector_size(32)));

template <int U, int V, int W>
void decide_block(const float* q, int count, Block* b) {
  block_vectors<U, V, W, Double2, Mask2>(q, count, b);
  block_near<Double2, Mask2>(count, b);
}
// The same in AVX2: four keys at a time.
template <int U, int V, int W>
[[gnu::target("avx2")]] void decide_block_avx2(const float* q, int count, Block* b) {
  block_vectors<U, V, W, Double4, Mask4>(q, count, b);
  block_near<Double4, Mask4>(count, b);
}

bool has_avx2() {
  static const bool yes = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return yes;
}

// The keys after the first up to end (not a loop's closing key): the decisions of keys that
// continue the previous one, the exact step for the others.
template <int U, int V, int W>
void unwrap_keys(Curve* c, int end) {
  if constexpr (U != V && V != W) {
    const math::EulerOrder& order = c->options.euler_order;
    uint8_t* state = key_states(*c);
    const float* keys = c->keys.data();
    const auto decide = has_avx2() ? &decide_block_avx2<U, V, W> : &decide_block<U, V, W>;
    // Whole turns of the first and third angle of the decomposition (a, b, c); the order's
    // angles are (a, b, c) intrinsic, (c, b, a) extrinsic.
    const int ia = order.intrinsic ? 0 : 2, ic = 2 - ia;
    Block b{};
    // Key k - 1's decision: its triple, whether plain, the whole turns of the first and third
    // angle of the decomposition and 2 pi times them, the middle angle's offset.
    uint8_t other = 0;
    bool plain = true;
    int64_t wa = 0, wc = 0;
    double oa = 0, oc = 0, ob = 0;
    // Whether the rotation of key k - 1's angles is the key negated. From key k - 1 to a key that
    // continues it each half angle turns less than 0.4 rad, so that rotation moves less than 1.2
    // rad on the sphere of quaternions and keeps its sign against the key where the keys' dot
    // product is positive (it is away from 0 there: they are within 0.8 rad).
    bool negated = euler_angles_negate(*c, key_slot(*c, 0), 0);
    for (int first = 1; first < end; first += kBlock) {
      const int count = std::min(kBlock, end - first);
      decide(keys + size_t(first - 1) * 4, count, &b);
      double* slot = key_slot(*c, first);
      for (int j = 1; j <= count; ++j, slot += 3) {
        const int k = first + j - 1;
        if (b.near[j] && plain) {
          if (b.ta[j] | b.tc[j]) {
            wa -= b.ta[j], wc -= b.tc[j];  // a mask's -1 is a turn up
            oa = kTwoPi * double(wa), oc = kTwoPi * double(wc);  // as nearest_turns adds them
          }
          slot[ia] = oa, slot[1] = ob, slot[ic] = oc;
          negated ^= b.flip[j] != 0;
          state[k] = uint8_t(other | (negated ? kNegated : 0));
          continue;
        }
        Step step;
        put(slot, exact_step(exact_euler(*c, k), get(euler_key_angles(*c, k - 1)), order, &step));
        state[k] = kExact;
        other = step.other ? kOther : 0, plain = step.plain;
        wa = step.whole[ia], wc = step.whole[ic];
        oa = kTwoPi * double(wa), oc = kTwoPi * double(wc), ob = kTwoPi * double(step.whole[1]);
        negated = euler_angles_negate(*c, slot, k);
      }
    }
  }
}

// Per axis triple of the decomposition (u, v, w), each in 0..2.
using UnwrapFn = void (*)(Curve*, int);
template <size_t... I>
constexpr std::array<UnwrapFn, sizeof...(I)> unwrap_table(std::index_sequence<I...>) {
  return {&unwrap_keys<int(I / 9), int(I / 3 % 3), int(I % 3)>...};
}
// The triple the decomposition reads for the order (intrinsic R = R_x0 R_x1 R_x2, extrinsic
// R = R_x2 R_x1 R_x0), as an index of that table.
size_t triple(const math::EulerOrder& order) {
  const int* x = order.axes;
  return order.intrinsic ? size_t(x[0] * 9 + x[1] * 3 + x[2]) : size_t(x[2] * 9 + x[1] * 3 + x[0]);
}

}  // namespace

void euler_unwrap(Curve* c) {
  const int n = key_count(*c);
  // Slots are written before they are read (as exact or decided keys); only the states start at 0.
  c->angles.resize(size_t(n + 2) * 3 + (size_t(n) + 7) / 8);
  uint8_t* state = key_states(*c);
  std::fill(state, state + n, uint8_t(0));
  // The first key as decomposed; a loop's closing key repeats it up to whole turns (below).
  put(key_slot(*c, 0), exact_euler(*c, 0));
  state[0] = kExact;
  static constexpr auto kUnwrap = unwrap_table(std::make_index_sequence<27>());
  kUnwrap[triple(c->options.euler_order)](c, c->loop ? n - 1 : n);
  if (c->loop) {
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

bool euler_key_negated(const Curve& c, int k, bool* negated) {
  const uint8_t state = key_states(c)[k];
  if (state & kExact) return false;
  *negated = (state & kNegated) != 0;
  return true;
}

}  // namespace interp
