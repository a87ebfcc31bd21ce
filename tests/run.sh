#!/usr/bin/env bash
# Builds Heightface and runs its test suite (the README's test command).
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/build.sh
BUILD_DIR=${HEIGHTFACE_BUILD_DIR:-build}
export MESA_SHADER_CACHE_DIR="$PWD/$BUILD_DIR/mesa-cache"
# GL tests need a display: run them under a virtual X server when there is none.
if [ -z "${DISPLAY:-}" ] && command -v xvfb-run >/dev/null; then
  xvfb-run -a -s "-screen 0 1280x720x24" ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
else
  ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
fi
