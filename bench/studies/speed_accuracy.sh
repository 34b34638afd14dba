#!/usr/bin/env bash
# Speed against accuracy (chapter 7, the dissertation's "rates 5-50 times that of a comparable ray
# trace image"): per scene, `onyx sweep` over the settings that trade speed for accuracy, each
# combination against the reference ray tracer's image of the base settings (--reference-spp,
# timed), and one summary table: the reference's time over onyx's for the most accurate
# combination and for the fastest one within twice its error. Writes out/speed_accuracy/SCENE.*
# (CSV, report, the reference image), the figures SCENE_time_error.* and SCENE_passes.* (the
# sweep's descriptions .json, drawn as .svg and .png by bench/studies/plot.sh, which installs
# python3-matplotlib if it is missing) and out/speed_accuracy.md.
#
#   bench/studies/speed_accuracy.sh [--repeat N] [--size WxH] [--spp N] [SCENE...]
#   (default: bathroom mirrors glass-stack shadows, 256x256, 3 runs, spp 4)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
repeat=3
width=256
height=256
spp=4
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --size) study_size "$2"; shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    -h|--help) study_help 10; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(bathroom mirrors glass-stack shadows)
study_build onyx
mkdir -p out/speed_accuracy
for scene in "${scenes[@]}"; do
  case "$scene" in
    # The reference renders the base settings: a deeper recursion than any row (the grid sets
    # each row's own depth).
    bathroom) grid=(--set reflection.depth=6 --grid reflection.depth=0,1,2,3 --grid lighting.per_pixel=off,on) ;;
    mirrors) grid=(--set reflection.depth=6 --grid reflection.depth=0,1,2,3,4 --grid lighting.per_pixel=off,on) ;;
    glass-stack) grid=(--hw depth_buffers=3 --grid transparency.method=btf1,btf2,ftb-dz,ftb-tz,ftb-copy
                       --grid lighting.per_pixel=off,on) ;;
    shadows) grid=(--grid shadows.method=capped,zpass,zfail --grid lighting.per_pixel=off,on) ;;
    *) grid=(--grid reflection.depth=0,1,2 --grid lighting.per_pixel=off,on) ;;
  esac
  echo "speed_accuracy: $scene" >&2
  "$build/bin/onyx" sweep "$scene" --width "$width" --height "$height" --repeat "$repeat" --reference-spp "$spp" \
    "${grid[@]}" --out "out/speed_accuracy/$scene.csv" >/dev/null
done
figures=()
for scene in "${scenes[@]}"; do
  for f in "out/speed_accuracy/${scene}_time_error.json" "out/speed_accuracy/${scene}_passes.json"; do
    if [ -f "$f" ]; then figures+=("$f"); fi
  done
done
if [ ${#figures[@]} -gt 0 ]; then bench/studies/plot.sh "${figures[@]}" >/dev/null; fi
python3 - "$repeat" "${width}x${height}" "$spp" "${scenes[@]}" <<'PY'
import csv, os, re, sys
repeat, size, spp, scenes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
md = ["# Speed against the reference ray tracer (chapter 7)", "",
      "Measured by `bench/studies/speed_accuracy.sh` at %s: per scene an `onyx sweep` (median of %s runs per "
      "combination) against `onyx reference` at spp %s on the base settings (its time from one run). "
      "ratio = the reference's time over onyx's. Per-scene reports: out/speed_accuracy/SCENE.md." % (size, repeat, spp), "",
      "| scene | reference ms | most accurate (RMSE, ms, ratio) | fastest within 2x that RMSE (RMSE, ms, ratio) |",
      "| --- | --- | --- | --- |"]
for scene in scenes:
    rows = list(csv.DictReader(open(os.path.join("out/speed_accuracy", scene + ".csv"))))
    report = open(os.path.join("out/speed_accuracy", scene + ".md")).read()
    m = re.search(r"Speed against the reference \(([0-9.e+]+) ms\)", report)
    ref = float(m.group(1))
    keys = [k for k in rows[0].keys() if k not in ("ms_median",) and not k.startswith(("ms_", "passes", "frames", "specular_", "rmse", "psnr", "max_abs", "mean_abs", "over_share", "pareto", "color_hash"))]
    label = lambda r: " ".join("%s=%s" % (k, r[k]) for k in keys)
    best = min(rows, key=lambda r: float(r["rmse"]))
    near = [r for r in rows if float(r["rmse"]) <= 2 * float(best["rmse"])]
    fast = min(near, key=lambda r: float(r["ms_median"]))
    cell = lambda r: "%s (%.4f, %.0f ms, %.1f)" % (label(r), float(r["rmse"]), float(r["ms_median"]), ref / float(r["ms_median"]))
    md.append("| %s | %.0f | %s | %s |" % (scene, ref, cell(best), cell(fast)))
with open("out/speed_accuracy.md.partial", "w") as f: f.write("\n".join(md) + "\n")
os.replace("out/speed_accuracy.md.partial", "out/speed_accuracy.md")
print("\n".join(md))
PY
