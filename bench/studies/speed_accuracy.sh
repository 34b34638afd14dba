#!/usr/bin/env bash
# Speed against accuracy (chapter 7, the dissertation's "rates 5-50 times that of a comparable ray
# trace image"): per scene, `onyx sweep` over the settings that trade speed for accuracy, each
# combination against the reference ray tracer's converged image (--reference-spp, timed: its own
# limits, reference.depth=auto, whatever the grid sets; its noise against 4 times the samples in
# the report), then `onyx reference --spp 1` timed and compared with it (the cheapest ray-traced
# image), and one summary table: the reference's time over onyx's for the most accurate
# combination, for the fastest one within twice its error, and at matched error (the cheapest
# ray-traced image against the fastest combination at least as accurate). Writes
# out/speed_accuracy/SCENE.* (CSV, report, the reference images), the figures SCENE_time_error.*
# and SCENE_passes.* (the sweep's descriptions .json, drawn as .svg and .png by
# bench/studies/plot.sh, which installs python3-matplotlib if it is missing) and
# out/speed_accuracy.md.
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
    -h|--help) study_help 14; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(bathroom mirrors glass-stack shadows)
study_build onyx
mkdir -p out/speed_accuracy
for scene in "${scenes[@]}"; do
  case "$scene" in
    # The reference follows every path to its own limits (reference.depth=auto): no base depth
    # to raise above the grid's.
    bathroom) grid=(--grid reflection.depth=0,1,2,3 --grid lighting.per_pixel=off,on) ;;
    mirrors) grid=(--grid reflection.depth=0,1,2,3,4,5 --grid lighting.per_pixel=off,on) ;;
    glass-stack) grid=(--hw depth_buffers=3 --grid transparency.method=btf1,btf2,ftb-dz,ftb-tz,ftb-copy
                       --grid lighting.per_pixel=off,on) ;;
    shadows) grid=(--grid shadows.method=capped,zpass,zfail --grid lighting.per_pixel=off,on) ;;
    *) grid=(--grid reflection.depth=0,1,2 --grid lighting.per_pixel=off,on) ;;
  esac
  echo "speed_accuracy: $scene" >&2
  "$build/bin/onyx" sweep "$scene" --width "$width" --height "$height" --repeat "$repeat" --reference-spp "$spp" \
    "${grid[@]}" --out "out/speed_accuracy/$scene.csv" >/dev/null
  # The cheapest ray-traced image (one sample per pixel), timed, and its error against the sweep's.
  "$build/bin/onyx" reference "$scene" --width "$width" --height "$height" --spp 1 \
    --out "out/speed_accuracy/${scene}_spp1.exr" --stats "out/speed_accuracy/${scene}_spp1.json" >/dev/null
  "$build/bin/onyx" compare "out/speed_accuracy/${scene}_spp1.exr" "out/speed_accuracy/${scene}_reference.exr" \
    --json "out/speed_accuracy/${scene}_spp1_error.json" >/dev/null
done
figures=()
for scene in "${scenes[@]}"; do
  for f in "out/speed_accuracy/${scene}_time_error.json" "out/speed_accuracy/${scene}_passes.json"; do
    if [ -f "$f" ]; then figures+=("$f"); fi
  done
done
if [ ${#figures[@]} -gt 0 ]; then bench/studies/plot.sh "${figures[@]}" >/dev/null; fi
python3 - "$repeat" "${width}x${height}" "$spp" "${scenes[@]}" <<'PY'
import csv, json, os, re, sys
repeat, size, spp, scenes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
md = ["# Speed against the reference ray tracer (chapter 7)", "",
      "Measured by `bench/studies/speed_accuracy.sh` at %s: per scene an `onyx sweep` (median of %s runs per "
      "combination) against `onyx reference` at spp %s (converged: reference.depth=auto; its time from one run; "
      "noise = its RMSE against spp %d), and `onyx reference --spp 1` (one run; its RMSE against the spp %s image). "
      "ratio = the reference's time over onyx's; at matched error: the spp 1 image's time over the fastest "
      "combination whose RMSE is at most the spp 1 image's, or, when none is, over the most accurate combination "
      "(marked *: the ray tracer's cheapest image is then the more accurate). Per-scene reports: "
      "out/speed_accuracy/SCENE.md." % (size, repeat, spp, 4 * int(spp), spp), "",
      "| scene | reference ms (noise) | spp 1: ms (RMSE) | most accurate (RMSE, ms, ratio) | fastest within 2x that RMSE (RMSE, ms, ratio) | ratio at matched error |",
      "| --- | --- | --- | --- | --- | --- |"]
for scene in scenes:
    rows = list(csv.DictReader(open(os.path.join("out/speed_accuracy", scene + ".csv"))))
    report = open(os.path.join("out/speed_accuracy", scene + ".md")).read()
    m = re.search(r"Speed against the reference \(([0-9.e+]+) ms\)", report)
    ref = float(m.group(1))
    n = re.search(r"its own noise: RMSE ([0-9.e+-]+)", report)
    noise = float(n.group(1)) if n else float("nan")
    one_ms = json.load(open(os.path.join("out/speed_accuracy", scene + "_spp1.json")))["time_ms"]
    one_err = json.load(open(os.path.join("out/speed_accuracy", scene + "_spp1_error.json")))["rmse"]
    keys = [k for k in rows[0].keys() if k not in ("ms_median",) and not k.startswith(("ms_", "passes", "frames", "specular_", "rmse", "psnr", "max_abs", "mean_abs", "over_share", "pareto", "color_hash"))]
    label = lambda r: " ".join("%s=%s" % (k, r[k]) for k in keys)
    best = min(rows, key=lambda r: float(r["rmse"]))
    near = [r for r in rows if float(r["rmse"]) <= 2 * float(best["rmse"])]
    fast = min(near, key=lambda r: float(r["ms_median"]))
    cell = lambda r: "%s (%.4f, %.0f ms, %.1f)" % (label(r), float(r["rmse"]), float(r["ms_median"]), ref / float(r["ms_median"]))
    matched = [r for r in rows if float(r["rmse"]) <= one_err]
    if matched:
        m_row = min(matched, key=lambda r: float(r["ms_median"]))
        m_cell = "%.1f (%s)" % (one_ms / float(m_row["ms_median"]), label(m_row))
    else:
        m_cell = "%.1f*" % (one_ms / float(best["ms_median"]))
    md.append("| %s | %.0f (%.4f) | %.0f (%.4f) | %s | %s | %s |" % (scene, ref, noise, one_ms, one_err, cell(best), cell(fast), m_cell))
with open("out/speed_accuracy.md.partial", "w") as f: f.write("\n".join(md) + "\n")
os.replace("out/speed_accuracy.md.partial", "out/speed_accuracy.md")
print("\n".join(md))
PY
