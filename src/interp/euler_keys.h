#pragma once
// Euler curves' key angles (euler_keys.cpp): every key's unwrapping is decided at build, the exact
// angles of a key are computed the first time something needs them.
#include "interp/curve.h"

namespace interp {

// Decides, for every key of c, which of the two angle triples of its rotation the curve takes,
// the whole turns that bring each angle nearest the previous key's, and the sign of the resulting
// rotation against the key: the decisions of unwrapping every key exactly in sequence. A key that
// continues the previous one (rotations within 0.8 rad, each angle moving less than that, clear
// of gimbal lock and of the cut at +-pi by 1e-6) takes them from matrix entries alone; the others
// from the exact step. Exact angles now only for keys 0, 1, count - 2 and count - 1 (pads, end
// signs), a loop's closing key and keys decided exactly. Lays out c->angles: padded angles (3 per
// key), then a state byte per key.
void euler_unwrap(Curve* c);

// Key k's unwrapped angles (3 doubles), computed and kept on first use: the same bits as unwrapping
// every key exactly in sequence. Writes to the curve's angle storage, like the segment cache.
const double* euler_key_angles(const Curve& c, int k);

// For key k while its angles are not yet exact: whether the rotation of its unwrapped angles is
// the key as stored negated (their dot product below 0) into *negated, and true. False when the
// angles are exact (then compose them).
bool euler_key_negated(const Curve& c, int k, bool* negated);

// Whether the rotation of the angles e (3) is key k as stored negated (euler.cpp).
bool euler_angles_negate(const Curve& c, const double* e, int k);

}  // namespace interp
