#!/usr/bin/env bash
# The test suite built with clang, AddressSanitizer and UndefinedBehaviorSanitizer
# (model and CLI; the GL tests need the driver, which is not instrumented), then
# .ci/fuzz.sh on the libFuzzer targets of the same build. Arguments go to ctest
# (and skip the fuzzing), e.g. .ci/sanitize.sh -R tracks.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/install-deps.sh
BUILD_DIR=${HEIGHTFACE_SANITIZE_DIR:-build-sanitize}
LAUNCHER=()
command -v ccache >/dev/null && LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
export CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime  # see build.sh
# Line tables only (readable stacks). The tests and the CLI at -O0: instrumented
# code compiles about twice as fast as at -O1; the numeric library at -O1
# (HEIGHTFACE_SANITIZE_MODEL_OPT), so the suite still runs in minutes.
CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Sanitize \
  -DCMAKE_CXX_FLAGS_SANITIZE="-O0 -gline-tables-only" -DCMAKE_C_FLAGS_SANITIZE="-O0 -gline-tables-only" \
  -DHEIGHTFACE_BUILD_FUZZERS=ON -DHEIGHTFACE_BUILD_GUI=OFF -DHEIGHTFACE_BUILD_BENCHMARKS=OFF \
  "${LAUNCHER[@]}" >/dev/null
t0=$SECONDS
cmake --build "$BUILD_DIR" -j"$(nproc)"
echo "== sanitizer build: $((SECONDS - t0)) s"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left out under the sanitizers unless HEIGHTFACE_SANITIZE_ALL=1: the few
# end-to-end runs of whole generated sequences, each slower under ASan than
# dozens of the other tests together. What they reach is also reached by
# smaller tests that do run here (tracking, encoding, ingest, degenerate input).
SLOW='heightface-cli track: writes a tracks file|tracking a generated sequence|atlas and camera variants build the same model|cli encode \+ regen: with the landmarks tracked|every track lost halfway'
args=("$@")
if [ "${HEIGHTFACE_SANITIZE_ALL:-0}" != 1 ] && [ $# -eq 0 ]; then args=(-E "$SLOW"); fi
t0=$SECONDS
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "${args[@]}"
echo "== sanitized tests: $((SECONDS - t0)) s"
# Then the fuzzers, from the same build (not when only some tests were asked for).
if [ $# -eq 0 ]; then .ci/fuzz.sh; fi
