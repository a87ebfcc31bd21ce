#!/usr/bin/env bash
# The test suite built with clang, AddressSanitizer and UndefinedBehaviorSanitizer
# (model and CLI; the GL tests need the driver, which is not instrumented). The
# same build holds the libFuzzer targets that .ci/fuzz.sh runs.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/install-deps.sh
BUILD_DIR=${HEIGHTFACE_SANITIZE_DIR:-build-sanitize}
LAUNCHER=()
command -v ccache >/dev/null && LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
# Line tables only (readable stacks). The tests and the CLI at -O0: instrumented
# code compiles about twice as fast as at -O1; the numeric library at -O1
# (HEIGHTFACE_SANITIZE_MODEL_OPT), so the suite still runs in minutes.
CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_FLAGS_SANITIZE="-O0 -gline-tables-only" -DCMAKE_C_FLAGS_SANITIZE="-O0 -gline-tables-only" \
  -DHEIGHTFACE_BUILD_FUZZERS=ON -DHEIGHTFACE_BUILD_GUI=OFF -DHEIGHTFACE_BUILD_BENCHMARKS=OFF \
  "${LAUNCHER[@]}" >/dev/null
cmake --build "$BUILD_DIR" -j"$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export HEIGHTFACE_SANITIZED=1
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
