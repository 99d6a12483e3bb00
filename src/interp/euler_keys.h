#pragma once
// Euler curves' key angles (euler_keys.cpp): every key's unwrapping is decided at build, the exact
// angles of a key are computed the first time something needs them.
#include "interp/curve.h"

namespace interp {

// Decides, for every key of c, which of the two angle triples of its rotation the curve takes and
// the whole turns that bring each angle nearest the previous key's: the decisions of unwrapping
// every key exactly in sequence, taken from cheap angles (within ~3e-9 rad of the exact ones)
// wherever they are more than 1e-6 from a decision's threshold, else from the exact ones. Exact
// angles now only for keys 0, 1, count - 2 and count - 1 (pads, end signs), a loop's closing key
// and keys decided exactly. Lays out c->angles: padded angles (3 per key, then a state byte per
// key after them).
void euler_unwrap(Curve* c);

// Key k's unwrapped angles (3 doubles), computed and kept on first use: the same bits as unwrapping
// every key exactly in sequence. Writes to the curve's angle storage, like the segment cache.
const double* euler_key_angles(const Curve& c, int k);

// For key k while its angles are not yet exact: the cosines and sines of its unwrapped half
// angles, each pair scaled by a positive factor of its own (directions to ~1e-10), enough for the
// sign of the key's rotation on the curve; true. False when they are exact (euler_key_angles).
bool euler_half_angles(const Curve& c, int k, double cs[3], double sn[3]);

}  // namespace interp
