#!/usr/bin/env bash
# Pass counts per scene in the manner of the dissertation's tables 7.1-7.4: for reflection.depth
# 1..3 (4 with --deep), with visibility culling (specular.cull=on: a face whose mask drew nothing
# spawns no image) and without, the passes by kind, the specular images measured beside those
# predicted for n mutually visible faces (n (n - 1)^(i - 1) summed over the levels), and the time
# (median of --repeat runs). Runs `onyx sweep` per scene (out/pass_tables/SCENE.{csv,md} and the
# figure SCENE_passes.{json,svg,png}, drawn by bench/studies/plot.sh, which installs
# python3-matplotlib if it is missing) and gathers one table: out/pass_tables.md.
#
#   bench/studies/pass_tables.sh [--repeat N] [--size WxH] [--deep] [SCENE...]
#   (default: bathroom mirrors glass-stack shadows frosted, 256x256, 3 runs)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
repeat=3
width=256
height=256
depths=1,2,3
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --size) study_size "$2"; shift 2 ;;
    --deep) depths=1,2,3,4; shift ;;
    -h|--help) study_help 10; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(bathroom mirrors glass-stack shadows frosted)
study_build onyx
mkdir -p out/pass_tables
for scene in "${scenes[@]}"; do
  echo "pass_tables: $scene" >&2
  "$build/bin/onyx" sweep "$scene" --width "$width" --height "$height" --repeat "$repeat" \
    --grid reflection.depth="$depths" --grid specular.cull=on,off --out "out/pass_tables/$scene.csv" >/dev/null
done
figures=()
for scene in "${scenes[@]}"; do figures+=("out/pass_tables/${scene}_passes.json"); done
bench/studies/plot.sh "${figures[@]}" >/dev/null
python3 - "$repeat" "${width}x${height}" "${scenes[@]}" <<'PY'
import csv, os, sys
repeat, size, scenes = sys.argv[1], sys.argv[2], sys.argv[3:]
kinds = ["specular_image", "stencil", "composite", "shadow_volume", "lighting", "opaque", "clear", "accumulation"]
md = ["# Passes per scene (tables 7.1-7.4)", "",
      "Measured by `bench/studies/pass_tables.sh` at %s (ms: median of %s runs on a shared 2-core machine). "
      "images: specular images drawn / predicted without culling (n (n - 1)^(i - 1) summed over the "
      "levels, n the scene's specular faces); culling: a face whose mask drew nothing spawns no image "
      "(the mask pass and its query are still drawn). Per-scene CSVs, reports and plots: "
      "out/pass_tables/." % (size, repeat), "",
      "| scene | depth | culling | passes | " + " | ".join(kinds) + " | images (drawn / predicted) | ms |",
      "| --- | --- | --- | --- | " + " | ".join("---" for _ in kinds) + " | --- | --- |"]
for scene in scenes:
    with open(os.path.join("out/pass_tables", scene + ".csv")) as f:
        for row in csv.DictReader(f):
            md.append("| %s | %s | %s | %s | %s | %s / %s | %.0f |" % (
                scene, row["reflection.depth"], row["specular.cull"], row["passes"],
                " | ".join(row.get("passes_" + k, "0") for k in kinds),
                row["specular_images"], row["specular_predicted"], float(row["ms_median"])))
with open("out/pass_tables.md.partial", "w") as f: f.write("\n".join(md) + "\n")
os.replace("out/pass_tables.md.partial", "out/pass_tables.md")
print("\n".join(md))
PY
