#!/usr/bin/env bash
# The light through overlapping transmitting faces (light_volumes.overlaps, docs/shadows.md): a
# scene (default glass-stack) rendered with shadows.filtered=off and with light_volumes.overlaps
# 1 (each face alone), 2, 3, 4 and 8, each against the reference ray tracer with filtered shadows
# (reference.blend_shadows=auto, --spp 1) by `onyx compare`: mean absolute error, RMSE, the passes
# and the light volumes drawn, the frame's time (median of --repeat runs). Prints a Markdown table.
#
#   bench/studies/filter_overlaps.sh [--repeat N] [--size WxH] [-- extra onyx render options] [SCENE]
#   (default: 384x288, 3 runs)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
repeat=3
width=384
height=288
scene=glass-stack
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --size) study_size "$2"; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) study_help 9; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scene=$1; shift ;;
  esac
done
study_positive --repeat "$repeat"
study_build onyx
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/bin/onyx" reference "$scene" --width "$width" --height "$height" "${extra[@]}" --out "$tmp/ref.exr" >/dev/null
rows=("shadows.filtered=off|--set shadows.filtered=off")
for k in 1 2 3 4 8; do rows+=("light_volumes.overlaps=$k|--set light_volumes.overlaps=$k"); done
i=0
for row in "${rows[@]}"; do
  # shellcheck disable=SC2086
  for r in $(seq 1 "$repeat"); do
    "$build/bin/onyx" render "$scene" --width "$width" --height "$height" ${row#*|} "${extra[@]}" \
      --out "$tmp/$i.png" --stats "$tmp/$i-$r.json" >/dev/null
  done
  "$build/bin/onyx" compare "$tmp/$i.png" "$tmp/ref.exr" --json "$tmp/$i-cmp.json" >/dev/null
  i=$((i + 1))
done
python3 - "$tmp" "$repeat" "$scene" "$width" "$height" "${rows[@]}" <<'PY'
import json, statistics, sys
tmp, repeat, scene, w, h, rows = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5], sys.argv[6:]
print("%s at %sx%s against the reference (filtered shadows), median of %d runs" % (scene, w, h, repeat))
print()
print("| setting | mean abs error | RMSE | passes | light volumes | ms |")
print("| --- | --- | --- | --- | --- | --- |")
for i, row in enumerate(rows):
    stats = [json.load(open("%s/%d-%d.json" % (tmp, i, r))) for r in range(1, repeat + 1)]
    cmp = json.load(open("%s/%d-cmp.json" % (tmp, i)))
    print("| %s | %.4f | %.4f | %d | %d | %.0f |" % (
        row.split("|")[0], cmp["mean_abs"], cmp["rmse"], stats[0]["passes"]["total"],
        stats[0]["shadows"]["light_volumes"], statistics.median(s["time_ms"] for s in stats)))
PY
