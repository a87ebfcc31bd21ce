#!/usr/bin/env bash
# Configures and builds Heightface in build/ (Release). Used by the README's
# two commands.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/install-deps.sh
BUILD_DIR=${HEIGHTFACE_BUILD_DIR:-build}
LAUNCHER=()
command -v ccache >/dev/null && LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# ccache caches sources compiled with a precompiled header only when told that
# the header's macros and timestamps may differ (ccache's manual, "Precompiled headers").
export CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release "${LAUNCHER[@]}" "$@" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
