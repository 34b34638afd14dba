#!/usr/bin/env bash
# onyx view's frame rates: for each scene, a scripted session under Xvfb at WxH with the default
# settings orbits the camera a step at a time, waiting for each picture (one sample: --samples 1,
# the frame a moving camera shows), then changes reflection.depth once; prints per scene the
# median milliseconds per frame, the frames per second, and the latency from the settings change
# to its picture (the viewer's own clock: the change to the picture on screen), and writes them
# as JSON to OUT (default out/view_rates.json). Builds onyx and onyx-view if needed (BUILD_DIR,
# ONYX_JOBS as tools/run); needs xvfb-run (tools/run installs xvfb and xauth).
#
#   bench/studies/view_rates.sh [--size WxH] [--frames N] [--out OUT] [SCENE...]
#   (default: 640x480, 20 frames, bathroom mirrors glass-stack clip-probe)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
width=640
height=480
frames=20
out=out/view_rates.json
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --size) study_size "$2"; shift 2 ;;
    --frames) study_positive --frames "$2"; frames=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) study_help 11; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(bathroom mirrors glass-stack clip-probe)
command -v xvfb-run >/dev/null || study_fail "xvfb-run is missing (apt-get install xvfb xauth)"
study_build onyx onyx-view
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$(dirname "$out")"
x0=$((width / 2))
y0=$((height / 2))
printf '%-12s %10s %8s %12s %8s\n' scene "ms/frame" fps "latency ms" passes
json="["
for scene in "${scenes[@]}"; do
  script="$tmp/$scene.view"
  : >"$script"
  echo "wait" >>"$script"
  for ((i = 0; i < frames; i++)); do
    echo "drag left $x0 $y0 $((x0 + 4)) $y0 1" >>"$script"
    echo "wait" >>"$script"
  done
  echo "set reflection.depth=1" >>"$script"
  echo "wait" >>"$script"
  echo "stats $tmp/$scene.json" >>"$script"
  xvfb-run -a -s "-screen 0 1920x1200x24" "$build/bin/onyx" view "$scene" --width "$width" --height "$height" \
    --samples 1 --script "$script" >/dev/null
  row=$(python3 - "$tmp/$scene.json" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
ms = sorted(j["frame_ms"][1:-1])  # the orbit's frames: not the first (a cold start) nor the change's
med = ms[len(ms) // 2] if len(ms) % 2 else 0.5 * (ms[len(ms) // 2 - 1] + ms[len(ms) // 2])
print(f'{med:.1f} {1000.0 / med:.1f} {j["change_latency_ms"]:.0f} {j["passes"]} {len(ms)}')
PY
)
  read -r med fps lat passes n <<<"$row"
  printf '%-12s %10s %8s %12s %8s\n' "$scene" "$med" "$fps" "$lat" "$passes"
  [ "$json" = "[" ] || json+=","
  json+="{\"scene\":\"$scene\",\"width\":$width,\"height\":$height,\"frames\":$n,\"median_ms\":$med,\"fps\":$fps,\"change_latency_ms\":$lat,\"passes\":$passes}"
done
echo "$json]" | python3 -m json.tool >"$out"
echo "wrote $out"
