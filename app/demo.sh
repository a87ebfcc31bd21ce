#!/usr/bin/env bash
# Builds Heightface and runs the main job on the built-in demo: generates a
# synthetic scan sequence (once, cached) and runs the pipeline on it.
set -euo pipefail
cd "$(dirname "$0")/.."
.ci/build.sh
BUILD_DIR=${HEIGHTFACE_BUILD_DIR:-build}
CLI="$BUILD_DIR/app/heightface-cli"
DEMO=${HEIGHTFACE_DEMO_DIR:-"$HOME/.cache/heightface/demo"}
if [ ! -f "$DEMO/scan/sequence.json" ]; then
  "$CLI" synth "$DEMO/scan" --frames 60 --texture-size 512 --seed 1
fi
"$CLI" info "$DEMO/scan"
echo "demo scan folder: $DEMO/scan"
