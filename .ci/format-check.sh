#!/usr/bin/env bash
# Fails when a tracked C++ file differs from the repository's .clang-format
# (Debian 12's clang-format 14). To fix: clang-format -i on the files named.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format check: clang-format is not installed (.ci/install-deps.sh installs it)" >&2; exit 1; }
mapfile -t files < <(git ls-files '*.cpp' '*.h')
if ! clang-format --dry-run --Werror "${files[@]}" 2>/tmp/heightface-format.log; then
  grep -o '^[^:]*:[0-9]*:' /tmp/heightface-format.log | cut -d: -f1 | sort -u | sed 's/^/format check: not formatted: /' >&2
  echo "format check: run  clang-format -i FILE  on the files above (or on all: git ls-files '*.cpp' '*.h' | xargs clang-format -i)" >&2
  exit 1
fi
echo "format check: ${#files[@]} files formatted"
