#!/usr/bin/env bash
# Redraw every figure in docs/: each docs/**/FIG.json (a figure description, committed beside
# its FIG.png and FIG.svg; pictures keep their pixels in FIG_pixels.png) is drawn again by
# bench/studies/plot.py, which takes seconds and needs no build. With --rerun the tools first
# run again at the sizes the docs used and their figure descriptions replace the committed ones:
#   docs/stability/*    onyx_stability all (deterministic: the same JSON on any machine)
#   docs/ward_fit.*     onyx_ward_fit --plot (default sweep; deterministic)
#   docs/performance/mirrors_*  bench/studies/speed_accuracy.sh mirrors (256x256, spp 4, 3 runs; the
#                       times are this machine's)
#
#   bench/studies/redraw_figures.sh [--rerun]
# Environment (--rerun): BUILD_DIR (default build), ONYX_JOBS (build jobs, default nproc).
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
rerun=0
while [ $# -gt 0 ]; do
  case "$1" in
    --rerun) rerun=1; shift ;;
    -h|--help) study_help 13; exit 0 ;;
    *) study_fail "unknown argument '$1' (see --help)" ;;
  esac
done

if [ "$rerun" = 1 ]; then
  study_build onyx onyx_stability onyx_ward_fit
  # The stability figures docs/stability.md shows.
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' EXIT
  "$build/bin/onyx_stability" all --out "$tmp/stability" 2>/dev/null
  for fig in depth_resolution depth_zfight subpixel_fan offset_images grazing_equal refraction_critical \
             accum_levels equal_tessellation; do
    cp "$tmp/stability/$fig.json" docs/stability/
    if [ -f "$tmp/stability/${fig}_pixels.png" ]; then cp "$tmp/stability/${fig}_pixels.png" docs/stability/; fi
  done
  "$build/bin/onyx_ward_fit" --plot docs/ward_fit.json >/dev/null
  BUILD_DIR="$build" bench/studies/speed_accuracy.sh mirrors >/dev/null
  cp out/speed_accuracy/mirrors_time_error.json out/speed_accuracy/mirrors_passes.json docs/performance/
fi

figures=()
while IFS= read -r f; do figures+=("$f"); done < <(grep -rl --include='*.json' '"format": "onyx-figure"' docs | sort)
if [ ${#figures[@]} -eq 0 ]; then
  echo "redraw_figures.sh: no figure descriptions under docs/" >&2
  exit 1
fi
bench/studies/plot.sh "${figures[@]}"
