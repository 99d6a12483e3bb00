#pragma once
// --max-error for KHR_animation_pointer properties (materials, cameras, lights): the bound of
// bake/reduce.h is a world-space distance on nodes, which a colour or a field of view has none
// of, so these get the absolute bound of morph weights (--max-error-weights) per component.
#include <span>
#include <vector>

#include "interp/curve.h"
#include "io/gltf.h"

namespace bake {

// Keeps the fewest of the candidates (LINEAR output only) whose lerp stays within tol of every
// candidate value and of the curve halfway between neighbouring candidates; the first and last
// candidates always stay. samples: the candidates on the source timeline; times and values: as
// written, replaced by the kept ones. Returns the largest difference measured (0 when nothing
// could go), or -1 when the output is not LINEAR (nothing changes).
double reduce_property(const interp::Curve& curve, std::span<const double> samples, io::Interpolation output,
                       double tol, std::vector<float>* times, std::vector<float>* values);

}  // namespace bake
