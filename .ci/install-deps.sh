#!/usr/bin/env bash
# Installs Heightface's build and test dependencies from Debian 12's packages.
# Safe to run twice: it installs only what is missing.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libglfw3-dev libglm-dev libimgui-dev libopencv-dev
  libeigen3-dev libtinygltf-dev catch2 libembree-dev libtbb-dev
  nlohmann-json3-dev libbenchmark-dev
  xvfb xauth libegl-dev libegl1-mesa-dev libgl1-mesa-dri libgles-dev mesa-utils
  clang libclang-rt-14-dev clang-format libmeshoptimizer-dev
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "heightface: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# Test tools from the npm registry (Khronos glTF-Validator, three.js) for the
# glTF export checks.
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq nodejs npm >/dev/null
fi
HERE="$(cd "$(dirname "$0")/.." && pwd)"
if [ -f "$HERE/tests/js/package-lock.json" ] &&
   { [ ! -d "$HERE/tests/js/node_modules/gltf-validator" ] || [ ! -d "$HERE/tests/js/node_modules/three" ]; }; then
  npm ci --prefix "$HERE/tests/js" --no-audit --no-fund --loglevel=error >/dev/null
fi
