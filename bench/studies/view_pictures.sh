#!/usr/bin/env bash
# docs/view.md's pictures, made by onyx view's own script mode under Xvfb (the `window` action: the
# whole window, image and panel): docs/view/bathroom.png, the bathroom from a view beside the bath
# with reflection.depth=3, every antialiasing sample drawn (the Frame tab); docs/view/passes.png,
# the pass browser on shadows paused at pass 4 with its stencil planes and the pixel inspector at
# (300, 400). Builds onyx and onyx-view if needed (BUILD_DIR, ONYX_JOBS as tools/run); needs
# xvfb-run (tools/run installs xvfb and xauth).
#
#   bench/studies/view_pictures.sh [--out DIR]   (default: docs/view)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
out=docs/view
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    -h|--help) study_help 9; exit 0 ;;
    *) study_fail "unknown argument '$1'" ;;
  esac
done
command -v xvfb-run >/dev/null || study_fail "xvfb-run is missing (apt-get install xvfb xauth)"
study_build onyx onyx-view
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$out"
view() { xvfb-run -a -s "-screen 0 1600x1200x24" "$build/bin/onyx" view "$@"; }

printf 'wait\nwindow %s\n' "$out/bathroom.png" >"$tmp/bathroom.view"
view bathroom --set camera.position=0.324166489,1.59440104,2.63405813 \
  --set camera.target=0.196831121,1.32242807,-0.0205854045 --set reflection.depth=3 \
  --script "$tmp/bathroom.view"

printf 'pass 4\nbuffer stencil\npixel 300 400\nwindow %s\n' "$out/passes.png" >"$tmp/passes.view"
view shadows --samples 1 --script "$tmp/passes.view"
echo "wrote $out/bathroom.png $out/passes.png"
