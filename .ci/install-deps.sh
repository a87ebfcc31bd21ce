#!/usr/bin/env bash
# Installs Heightface's build and test dependencies from Debian 12's packages.
# Safe to run twice: it installs only what is missing.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libglfw3-dev libglm-dev libimgui-dev libopencv-dev libopenmesh-dev
  libeigen3-dev libtinygltf-dev catch2 libembree-dev libtbb-dev
  nlohmann-json3-dev libstb-dev libbenchmark-dev
  xvfb xauth libegl-dev libegl1-mesa-dev libgl1-mesa-dri libgles-dev mesa-utils
  clang libclang-rt-14-dev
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
