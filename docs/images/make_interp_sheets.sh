#!/bin/sh
# Regenerates the interpolation-mode contact sheets shown in docs/cli-render.md from
# docs/images/zigzag.gltf (written by zigzag.py next to this script), with the box's trail.
# Usage: docs/images/make_interp_sheets.sh path/to/gltf-bake
set -eu
bin=${1:?gltf-bake binary}
dir=$(dirname "$0")
sheet() {
  name=$1; shift
  "$bin" render "$dir/zigzag.gltf" -o "$dir/interp-$name.png" --frames 8 --columns 4 --tile 200x200 \
    --camera 0,12 --trail box "$@"
}
sheet auto
sheet step --interp step
sheet linear --interp linear
sheet finite-difference --interp finite-difference
sheet cardinal --interp cardinal --tension 0.5
sheet catmull-rom --interp catmull-rom
sheet kochanek-bartels --interp kochanek-bartels --tension -0.5 --bias 0.5
sheet kochanek-bartels-corners --interp kochanek-bartels --continuity -0.7
sheet slerp --interp catmull-rom --rotation slerp
sheet bezier-sphere --interp catmull-rom --rotation bezier-sphere
sheet euler --interp catmull-rom --rotation euler --euler-curve catmull-rom
