#!/usr/bin/env bash
# Runs the libFuzzer targets (tests/fuzz/*.cpp, built by .ci/sanitize.sh) each for a
# bounded time (HEIGHTFACE_FUZZ_SECONDS in all, default 120), starting from its
# corpus in tests/fuzz/corpus/<name>/. Every input in tests/fuzz/regressions/<name>/
# (inputs that once crashed) is replayed first.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/install-deps.sh
BUILD_DIR=${HEIGHTFACE_SANITIZE_DIR:-build-sanitize}
TOTAL=${HEIGHTFACE_FUZZ_SECONDS:-120}
targets=(tests/fuzz/*.cpp)
[ -e "${targets[0]}" ] || { echo "no fuzz targets"; exit 0; }
[ -f "$BUILD_DIR/build.ninja" ] || .ci/sanitize.sh -R '^$'
names=()
for t in "${targets[@]}"; do
  [ "$(basename "$t")" = targets.cpp ] && continue  # the readers behind every target, not a target
  names+=("fuzz_$(basename "$t" .cpp)")
done
cmake --build "$BUILD_DIR" -j"$(nproc)" --target "${names[@]}"
per=$(( TOTAL / ${#names[@]} )); [ "$per" -lt 5 ] && per=5
export ASAN_OPTIONS=detect_leaks=1
for n in "${names[@]}"; do
  short=${n#fuzz_}
  if [ -d "tests/fuzz/regressions/$short" ] && [ -n "$(ls -A "tests/fuzz/regressions/$short")" ]; then
    "$BUILD_DIR/tests/$n" -runs=0 "tests/fuzz/regressions/$short"/* >/dev/null 2>&1 ||
      { echo "fuzz regression failed: $short"; "$BUILD_DIR/tests/$n" -runs=0 "tests/fuzz/regressions/$short"/*; exit 1; }
  fi
  work="$BUILD_DIR/corpus/$short"
  mkdir -p "$work"
  [ -d "tests/fuzz/corpus/$short" ] && cp -n "tests/fuzz/corpus/$short"/* "$work"/ 2>/dev/null || true
  echo "fuzzing $short for ${per}s"
  log="$BUILD_DIR/fuzz-$short.log"
  if ! "$BUILD_DIR/tests/$n" -max_total_time="$per" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$BUILD_DIR/crash-$short-" "$work" > "$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzzing $short found a crash: the input is $BUILD_DIR/crash-$short-*; copy it into"
    echo "tests/fuzz/regressions/$short/, fix the reader, and commit both"
    exit 1
  fi
  grep -E '^#[0-9]+.*DONE' "$log" | tail -n 1 || tail -n 1 "$log"
done
