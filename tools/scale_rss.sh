#!/usr/bin/env bash
# Peak memory of `heightface-cli build` against the number of frames (issue 9,
# docs/reliability.md "Scale"): generates scan folders of each frame count at
# one texture size, builds each, prints frames, model texels, modes, store
# (the training data matrix), the up-front estimate and the peak RSS.
#   tools/scale_rss.sh [BUILD_DIR] [TEXTURE_SIZE] [RESOLUTION] [FRAMES...]
#   tools/scale_rss.sh build 256 256 30 120
set -euo pipefail
BUILD=${1:-build}
SIZE=${2:-256}
RES=${3:-256}
shift $(( $# > 3 ? 3 : $# )) || true
FRAMES=("$@")
[ ${#FRAMES[@]} -gt 0 ] || FRAMES=(30 120)
CLI="$BUILD/app/heightface-cli"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/heightface-scale.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
printf "%7s %8s %6s %10s %12s %12s %12s %9s\n" frames texels modes store_MiB estimate_MiB est_peak_MiB peak_RSS_MiB seconds
for n in "${FRAMES[@]}"; do
  "$CLI" --quiet synth "$WORK/scan_$n" --frames "$n" --texture-size "$SIZE" --vertices 8000 >/dev/null
  "$CLI" --quiet --json build "$WORK/scan_$n" -o "$WORK/model_$n" --resolution "$RES" > "$WORK/build_$n.json"
  python3 - "$WORK/build_$n.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
store = j["frames"] * 4 * j["texels"] * 4 / 2**20
print("%7d %8d %6d %10.1f %12.1f %12.1f %12.1f %9.1f" % (j["frames"], j["texels"], j["modes"], store,
      j.get("estimated_mib", 0.0), j.get("estimated_peak_rss_mib", 0.0), j["peak_rss_mib"], j["seconds"]))
PY
  rm -rf "$WORK/scan_$n" "$WORK/model_$n"
done
