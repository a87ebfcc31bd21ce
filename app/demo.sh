#!/usr/bin/env bash
# Builds Heightface and runs the main job on the built-in demo: a synthetic
# 60-frame capture of the LeePerrySmith head (generated once and cached by
# `heightface-cli demo`), from which it tracks landmarks, builds the appearance
# model, evaluates it and exports an animated glTF. With a display it then
# opens the model in the app.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/build.sh
BUILD_DIR=${HEIGHTFACE_BUILD_DIR:-build}
CLI="$BUILD_DIR/app/heightface-cli"
GUI="$BUILD_DIR/app/heightface"
# The demo is defined once (model/pipeline/project_paths.h): `demo` makes
# what is missing and the app opens the same folders.
"$CLI" demo
DEMO=$("$CLI" demo --dir)
"$CLI" info "$DEMO/scan"
"$CLI" info "$DEMO/model"
"$CLI" eval "$DEMO/model" "$DEMO/scan" -o "$DEMO/eval"
if "$CLI" export --help >/dev/null 2>&1; then
  "$CLI" export "$DEMO/model" -o "$DEMO/face.glb"
fi
echo
echo "demo: scan folder $DEMO/scan, model $DEMO/model"
if [ -x "$GUI" ]; then
  if [ -n "${DISPLAY:-}" ]; then
    exec "$GUI" "$DEMO/model"
  else
    echo "no display: the app was not opened (run $GUI $DEMO/model on a desktop)"
  fi
fi
