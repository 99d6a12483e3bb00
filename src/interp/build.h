#pragma once
// Internal to src/interp/: the steps build_curve() is made of, shared by its files.
#include <functional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "interp/curve.h"

namespace interp {

// The keys a curve passes through, in double, with one virtual key on each side: padded index 0
// is the key before the first, 1..count the keys, count + 1 the key after the last. Quaternions
// are glm::dvec4 in glTF order (x, y, z, w).
struct Sequence {
  int width = 0;
  int count = 0;           // keys, a loop's closing key included
  std::vector<double> t;   // count + 2
  std::vector<double> v;   // (count + 2) * width
  bool zero_first = false;  // open end with zero slope at the first key
  bool zero_last = false;   // ... at the last key
  const double* at(int i) const { return v.data() + size_t(i) * width; }
  double* at(int i) { return v.data() + size_t(i) * width; }
  glm::dvec4 quat(int i) const { const double* q = at(i); return {q[0], q[1], q[2], q[3]}; }
  void set_quat(int i, const glm::dvec4& q) { double* p = at(i); p[0] = q.x; p[1] = q.y; p[2] = q.z; p[3] = q.w; }
};

// Virtual keys (count >= 2). Open: the time one segment beyond each end; linear extrapolation of
// the values, or for unit quaternions DoubleArc (the second key reflected through the first).
void pad_linear(Sequence* s);
void pad_double_arc(Sequence* s);
// Closed: the last key equals sign * first + offset (offset may be null = 0), and the curve obeys
// f(t + period) = sign * f(t) + offset, so the pads are the keys next to the seam, shifted.
void pad_cyclic(Sequence* s, double sign, const double* offset);

// Per-second tangents of the keys 0..count-1 for a Hermite mode (FiniteDifference, Cardinal,
// CatmullRom, KochanekBartels), in and out, count * width each. Zero-slope ends are applied.
void hermite_tangents(const Sequence& s, Mode mode, const Options& o, std::vector<double>* in,
                      std::vector<double>* out);

// Per segment j (keys j, j + 1), power-basis coefficients in s = (t - t_j) / (t_{j+1} - t_j),
// laid out [power][component]. Hermite uses out[j] and in[j + 1].
void hermite_coefs(const Sequence& s, std::span<const double> in, std::span<const double> out,
                   std::vector<double>* coefs);
void linear_coefs(const Sequence& s, std::vector<double>* coefs);

// knots = key times, one piece per segment, key_at = key index.
void key_pieces(const Sequence& s, Curve* c);

// Evaluates power-basis coefficients of one segment (stride (degree + 1) * width) at s.
void eval_power(const double* coefs, int degree, int width, double s, double* out);

// Sphere (sphere.cpp). Unit quaternions; slerp along the arc between a and b as given.
glm::dvec4 slerp_arc(const glm::dvec4& a, const glm::dvec4& b, double u);
glm::dvec4 double_arc(const glm::dvec4& p, const glm::dvec4& q);  // p reflected through q
void slerp_coefs(const Sequence& s, std::vector<double>* coefs);  // stride kSlerpStride
constexpr int kSlerpStride = 9;  // q0 (4), q_perp (4), omega
// Control points A_j, B_j of every key (count each) of the seed's Bezier on the sphere.
void bezier_sphere_controls(const Sequence& s, double handle, std::vector<glm::dvec4>* a,
                            std::vector<glm::dvec4>* b);
glm::dvec4 spherical_bezier(const glm::dvec4& q0, const glm::dvec4& a, const glm::dvec4& b,
                            const glm::dvec4& q1, double u);

// Fitting (fit.cpp): each segment's exact unit-quaternion curve interpolated at kFitDegree + 1
// Chebyshev-Lobatto nodes, stored as a power basis in x = s - 1/2 (coefs [power][component]),
// halved until the normalized fit is within kFitTolerance of the exact curve at the points
// between the nodes. Fills knots, inv_span, key_at, coefs.
constexpr int kFitDegree = 7;
constexpr double kFitTolerance = 1e-7;
constexpr double kFitCenter = 0.5;

// Degree-7 power basis by Estrin's scheme (short dependency chains), coefficient k of component
// c at a[k * w + c]; x2 = x^2, x4 = x^4.
inline double estrin7(const double* a, int w, int c, double x, double x2, double x4) {
  return (a[c] + a[w + c] * x) + x2 * (a[2 * w + c] + a[3 * w + c] * x) +
         x4 * ((a[4 * w + c] + a[5 * w + c] * x) + x2 * (a[6 * w + c] + a[7 * w + c] * x));
}
inline double estrin7_derivative(const double* a, int w, int c, double x, double x2, double x4) {
  return (a[w + c] + 2 * a[2 * w + c] * x) + x2 * (3 * a[3 * w + c] + 4 * a[4 * w + c] * x) +
         x4 * ((5 * a[5 * w + c] + 6 * a[6 * w + c] * x) + x2 * (7 * a[7 * w + c]));
}
using ExactRotation = std::function<glm::dvec4(int segment, double s)>;
void fit_rotation(std::span<const double> key_times, const ExactRotation& exact, Curve* c);

// Euler curves (euler.cpp). quats: normalized authored keys (count of them, closing key
// included); closed: the loop's seam is between the last key and the first.
std::string build_euler(const Sequence& quats, std::span<const float> authored, bool closed,
                        Ends ends, const Options& o, Curve* c);

}  // namespace interp
