#!/usr/bin/env bash
# Builds Heightface and runs the main job on the built-in demo: a synthetic
# 60-frame capture of the LeePerrySmith head (generated once, cached), from
# which it tracks landmarks, builds the appearance model, evaluates it and
# exports an animated glTF. With a display it then opens the model in the app.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/build.sh
BUILD_DIR=${HEIGHTFACE_BUILD_DIR:-build}
CLI="$BUILD_DIR/app/heightface-cli"
GUI="$BUILD_DIR/app/heightface"
DEMO=${HEIGHTFACE_DEMO_DIR:-"$HOME/.cache/heightface/demo"}
mkdir -p "$DEMO"
if [ ! -f "$DEMO/scan/sequence.json" ]; then
  "$CLI" synth "$DEMO/scan" --frames 60 --texture-size 512 --seed 1
fi
"$CLI" info "$DEMO/scan"
if [ ! -f "$DEMO/model/model.json" ] || [ "$DEMO/scan/sequence.json" -nt "$DEMO/model/model.json" ]; then
  "$CLI" build "$DEMO/scan" -o "$DEMO/model" --save-tracks "$DEMO/tracks.json"
elif ! grep -q '"masked_fill"' "$DEMO/model/model.json" && [ -f "$DEMO/tracks.json" ]; then
  # A model from before masked_fill.bin (docs/model-format.md): rebuilt with
  # its tracks, so the app opens it without preparing the substitutes.
  "$CLI" build "$DEMO/scan" -o "$DEMO/model" --tracks "$DEMO/tracks.json"
fi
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
