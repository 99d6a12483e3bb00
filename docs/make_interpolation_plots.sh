#!/bin/sh
# Regenerates docs/interpolation-modes.svg from the library's own curves.
# Usage: docs/make_interpolation_plots.sh [build-dir]   (default: build)
set -e
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
cmake --build "$build" --target interp_plot
"$build/bench/interp_plot" "$root/docs/interpolation-modes.svg"
