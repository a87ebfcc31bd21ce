#!/usr/bin/env bash
# Checks that every C++ file in the repository is formatted by the committed
# .clang-format (Debian 12's clang-format 14). Fix with:
#   git ls-files '*.cpp' '*.h' | xargs clang-format -i
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/install-deps.sh
# One clang-format process for all files; its warnings name each file that differs.
bad=$(git ls-files -z '*.cpp' '*.h' | xargs -0 clang-format --dry-run 2>&1 |
  sed -n 's/^\([^:]*\):[0-9]*:[0-9]*: warning:.*/\1/p' | sort -u)
if [ -n "$bad" ]; then
  echo "not formatted by .clang-format ($(echo "$bad" | wc -l) files):"
  echo "$bad"
  echo "fix with: git ls-files '*.cpp' '*.h' | xargs clang-format -i"
  exit 1
fi
echo "== format: $(git ls-files '*.cpp' '*.h' | wc -l) C++ files formatted by .clang-format"
