#!/usr/bin/env bash
# Build onyx_refraction_error in Release and measure the refraction approximations' error against
# exact Snell refraction (bench/studies/refraction_error.cpp): frosted and bathroom at 512x512, every
# combination of refraction.viewpoint (tangent, snell) and refraction.correction (none, 4x4,
# image), and the angle sweep of one plate of glass at 256x256.
# Writes out/refraction_error.json, out/refraction_error.md, the figures out/refraction_rms.*,
# out/refraction_sweep.* and out/refraction_sweep_other_path.*, the per-pixel error maps
# out/refraction_maps/SCENE_VIEWPOINT_CORRECTION.png and per scene their figure
# out/refraction_maps/SCENE_maps.*; each figure's description (.json) is drawn as .svg and .png by
# bench/studies/plot.sh (which installs python3-matplotlib if it is missing).
#   bench/studies/refraction_error.sh [extra onyx_refraction_error arguments, e.g. --depth 3]
# Environment: BUILD_DIR (default build-refraction), ONYX_JOBS (build jobs, default nproc).
study_default_build=build-refraction
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
study_build onyx_refraction_error

mkdir -p out
"$build/bin/onyx_refraction_error" frosted bathroom \
  --width 512 --height 512 --sweep-size 256 \
  --json out/refraction_error.json \
  --md out/refraction_error.md \
  --map-dir out/refraction_maps \
  --plot-dir out \
  "$@"
figures=(out/refraction_rms.json out/refraction_maps/*_maps.json)
for f in out/refraction_sweep.json out/refraction_sweep_other_path.json; do
  if [ -f "$f" ]; then figures+=("$f"); fi  # not with --no-sweep
done
bench/studies/plot.sh "${figures[@]}" >/dev/null
echo
cat out/refraction_error.md
