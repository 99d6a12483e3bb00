#!/usr/bin/env bash
# Installs everything gltf-bake needs to build and test on Debian 12, as root. Idempotent: it only
# calls apt-get for packages that are missing, so a machine that has them is done in a second.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config python3
  libtinygltf-dev libglm-dev libdraco-dev libosmesa6-dev
  nlohmann-json3-dev libstb-dev libgtest-dev libcli11-dev libbenchmark-dev
  libmeshoptimizer-dev
  gltfpack time strace
  # fuzz targets (clang's libFuzzer + sanitizers), man page, packaging checks, the lizard venv
  clang libclang-rt-14-dev help2man dpkg-dev python3-venv
)
# Node.js runs the Khronos glTF-Validator in the tests; keep a Node that is already there.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# Node tools (the Khronos validator, three.js playback), each an npm package pinned by its own
# package-lock.json; installed again only when the lock file is newer than what is installed.
for dir in tools/*/; do
  [ -f "$dir/package.json" ] || continue
  if [ ! -f "$dir/node_modules/.package-lock.json" ] || [ "$dir/package-lock.json" -nt "$dir/node_modules/.package-lock.json" ]; then
    echo "setup: installing npm packages in $dir"
    (cd "$dir" && if [ -f package-lock.json ]; then npm ci --silent --no-audit --no-fund; else npm install --silent --no-audit --no-fund; fi)
  fi
done
echo "setup: done"
