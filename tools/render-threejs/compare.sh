#!/bin/bash
# The export against the app, from the same camera (issue 17): a generated
# realistic performance is built into a model and exported as a .glb; at
# several training frames the app draws the face (LOD 16, the 3D view alone)
# and three.js draws the glb at that frame's time, unlit (the base colour
# texture) and as view-space normals (every fold and flap shows). Prints one
# line per frame and picture: luminance SSIM over the face, the silhouettes'
# overlap and, for the normals, the angle between the two pictures' normals.
# Leaves the pictures side by side (app | three.js | difference x4) in OUT_DIR.
#
# usage: tools/render-threejs/compare.sh OUT_DIR [SEED] [FRAMES]
#   (seed 7501 and 120 frames at 512^2 by default: about 3 minutes on 2 cores)
# Needs a build (HEIGHTFACE_BUILD_DIR, default ./build), Debian's chromium,
# xvfb-run and `npm ci --prefix tools/render-threejs`.
set -euo pipefail
# One X server for every GUI run (xvfb-run -a per run races for display numbers).
if [ -z "${DISPLAY:-}" ]; then exec xvfb-run -a -s "-screen 0 1280x720x24" "$0" "$@"; fi
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="${1:?usage: compare.sh OUT_DIR [SEED] [FRAMES]}"
seed="${2:-7501}"
frames="${3:-120}"
build="${HEIGHTFACE_BUILD_DIR:-$root/build}"
cli="$build/app/heightface-cli"
gui="$build/app/heightface"
for f in "$cli" "$gui"; do
  [ -x "$f" ] || { echo "compare.sh: $f is missing: build first (or set HEIGHTFACE_BUILD_DIR)" >&2; exit 2; }
done
[ -d "$here/node_modules/three" ] || { echo "compare.sh: run npm ci --prefix tools/render-threejs" >&2; exit 2; }
mkdir -p "$out"
out="$(cd "$out" && pwd)"
if [ ! -f "$out/scan/ground_truth/points.json" ]; then
  "$cli" synth "$out/scan" --performance real --frames "$frames" --seed "$seed" > "$out/synth.log"
fi
if [ ! -f "$out/model/model.json" ]; then
  "$cli" build "$out/scan" -o "$out/model" > "$out/build.log" 2>&1
fi
"$cli" export "$out/model" -o "$out/face.glb" --lod 16 > "$out/export.log" 2>&1
grep -h "morph targets vs exact" "$out/export.log" || true
fps=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['fps'])" "$out/model/model.json")
n=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))['frames']))" "$out/model/model.json")
printf "%-6s %-9s %7s %7s %9s %9s %8s\n" frame picture ssim iou "angle50" "angle99" ">30deg"
for f in 0 $((n / 4)) $((n / 2)) $((3 * n / 4)) $((n - 1)); do
  t=$(python3 -c "print($f / $fps)")
  for kind in unlit normals; do
    view="shading=textured,light=off,panels=off"
    [ "$kind" = normals ] && view="shading=normals,panels=off"
    MESA_SHADER_CACHE_DIR="${MESA_SHADER_CACHE_DIR:-/tmp/heightface-mesa}" \
      "$gui" "$out/model" --frame "$f" --lod 16 \
      --size 800x720 --view "$view" --screenshot "$out/app-$kind-$f.png" \
      --stats "$out/app-$kind-$f.json" > "$out/app-$kind-$f.log" 2>&1
    node "$here/render.mjs" "$out/face.glb" "$out/compare-$kind-$f.png" --time "$t" \
      --camera "$out/app-$kind-$f.json" "--$kind" --compare "$out/app-$kind-$f.png" \
      2> "$out/three-$kind-$f.log" | tail -1 > "$out/compare-$kind-$f.json"
    python3 - "$out/compare-$kind-$f.json" "$f" "$kind" <<'EOF'
import json, sys
c = json.load(open(sys.argv[1]))["compare"]
a = lambda k: "%9.2f" % c[k] if k in c else "%9s" % "-"
s = "%8.2f%%" % (100 * c["share_above_30_deg"]) if "share_above_30_deg" in c else "%9s" % "-"
print("%-6s %-9s %7.4f %7.4f %s %s %s" % (sys.argv[2], sys.argv[3], c["ssim"], c["silhouette_iou"],
      a("normal_angle_deg_median"), a("normal_angle_deg_p99"), s))
EOF
  done
done
