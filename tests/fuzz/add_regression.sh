#!/usr/bin/env bash
# Turns a fuzz finding into committed files (tests/fuzz/README.md):
#   tests/fuzz/add_regression.sh TARGET INPUT NAME [--pending]
# runs build-fuzz's fuzz_TARGET once on INPUT with GB_FUZZ_EXPORT set, which writes
# tests/fuzz/regressions/TARGET/NAME.{input,json,gltf|glb} (with --pending: tests/fuzz/pending/,
# kept but not replayed by the suite). The run itself may crash: that is the finding.
set -uo pipefail
cd "$(dirname "$0")/../.."
if [ $# -lt 3 ]; then
  echo "usage: $0 TARGET INPUT NAME [--pending]" >&2
  exit 2
fi
target=$1 input=$2 name=$3
folder=tests/fuzz/regressions/$target
[ "${4:-}" = "--pending" ] && folder=tests/fuzz/pending/$target
mkdir -p "$folder"
GB_FUZZ_EXPORT="$folder/$name" build-fuzz/tests/fuzz/fuzz_"$target" -runs=1 "$input" >/dev/null 2>&1
ls "$folder/$name".*
