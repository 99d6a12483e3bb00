// Euler-angle curves, as DCC tools animate rotations: keys decomposed into angles of one order,
// unwrapped so each key lies nearest the previous one, the angles interpolated as scalars, the
// result turned back into quaternions. Gimbal effects show as they would in those tools.
#include <cmath>

#include <glm/gtc/quaternion.hpp>

#include "interp/build.h"
#include "math/euler.h"

namespace interp {

namespace {

constexpr double kTwoPi = 2 * M_PI;

glm::dvec3 nearest_turns(glm::dvec3 a, const glm::dvec3& prev) {
  for (int i = 0; i < 3; ++i) a[i] += kTwoPi * std::round((prev[i] - a[i]) / kTwoPi);
  return a;
}

double distance2(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 d = a - b;
  return glm::dot(d, d);
}

// The other angle triple of the same rotation: R_p(a + pi) R_q(pi - b) R_r(c + pi) for three
// distinct axes (Tait-Bryan), R_p(a + pi) R_q(-b) R_p(c + pi) for proper Euler orders (both follow
// from R_p(pi) R_q(x) R_p(pi)^-1 = R_q(-x) for perpendicular p and q).
glm::dvec3 other_solution(const glm::dvec3& a, const math::EulerOrder& order) {
  const bool proper = order.axes[0] == order.axes[2];
  return {a[0] + M_PI, proper ? -a[1] : M_PI - a[1], a[2] + M_PI};
}

glm::dvec4 to_xyzw(const glm::dquat& q) { return {q.x, q.y, q.z, q.w}; }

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

}  // namespace

std::string build_euler(const Sequence& quats, std::span<const float> authored, bool closed,
                        Ends ends, const Options& o, Curve* c) {
  const int n = quats.count;
  const math::EulerOrder& order = o.euler_order;
  Sequence a;
  a.width = 3;
  a.count = n;
  a.t = quats.t;
  a.v.assign(size_t(n + 2) * 3, 0.0);
  glm::dvec3 prev(0.0);
  for (int k = 0; k < n; ++k) {
    const glm::dvec4 q = quats.quat(k + 1);
    glm::dvec3 e = math::quat_to_euler(glm::dquat(q.w, q.x, q.y, q.z), order);
    if (k > 0) {
      if (closed && k == n - 1) {
        // The seam: the closing key repeats the first key's angles up to whole turns, so the
        // angle curves are periodic up to a constant and the tangents can wrap.
        const double* first = a.at(1);
        e = nearest_turns(glm::dvec3(first[0], first[1], first[2]), prev);
      } else {
        // Locked: of all the triples of this rotation, take the one nearest the previous key.
        if (const glm::dvec3 d = lock_direction(e, order); d != glm::dvec3(0.0))
          e += d * (glm::dot(nearest_turns(prev, e) - e, d) / glm::dot(d, d));
        const glm::dvec3 e1 = nearest_turns(e, prev), e2 = nearest_turns(other_solution(e, order), prev);
        e = distance2(e1, prev) <= distance2(e2, prev) ? e1 : e2;
      }
    }
    double* dst = a.at(k + 1);
    for (int i = 0; i < 3; ++i) dst[i] = e[i];
    prev = e;
  }

  const Mode m = o.euler_curve;
  std::vector<double> coefs;
  int degree = 1;
  if (m != Mode::Step) {
    if (closed) {
      double offset[3];
      for (int i = 0; i < 3; ++i) offset[i] = a.at(n)[i] - a.at(1)[i];
      pad_cyclic(&a, 1.0, offset);
    } else {
      pad_linear(&a);
      a.zero_first = a.zero_last = ends == Ends::ZeroSlope;
    }
    if (m == Mode::Linear) {
      linear_coefs(a, &coefs);
    } else {
      std::vector<double> in, out;
      hermite_tangents(a, m, o, &in, &out);
      hermite_coefs(a, in, out, &coefs);
      degree = 3;
    }
  }

  // The angles at each key give back the key's rotation; its sign on the curve decides whether
  // the key is output as authored or negated.
  c->keys.assign(authored.begin(), authored.end());
  for (int k = 0; k < n; ++k) {
    const double* e = a.at(k + 1);
    const glm::dvec4 qe = to_xyzw(math::euler_to_quat(glm::dvec3(e[0], e[1], e[2]), order));
    if (glm::dot(qe, quats.quat(k + 1)) < 0)
      for (int i = 0; i < 4; ++i) c->keys[size_t(k) * 4 + i] = -c->keys[size_t(k) * 4 + i];
  }

  if (m == Mode::Step) {
    key_pieces(quats, c);
    c->keys.assign(authored.begin(), authored.end());
    c->form = Form::Step;
    return "";
  }

  const int stride = (degree + 1) * 3;
  const std::span<const double> times(quats.t.data() + 1, size_t(n));
  fit_rotation(
      times,
      [&](int seg, double s) {
        double e[3];
        eval_power(coefs.data() + size_t(seg) * stride, degree, 3, s, e);
        return to_xyzw(math::euler_to_quat(glm::dvec3(e[0], e[1], e[2]), order));
      },
      c);
  c->form = Form::FitNormalized;
  return "";
}

}  // namespace interp
