#!/usr/bin/env bash
# The colour hash (FNV-1a 64 of colour buffer 0, as --stats writes it) of every bundled scene at
# its default settings: the figure a change that must not change behaviour quotes before and
# after. Builds onyx if needed (BUILD_DIR, ONYX_JOBS as tools/run).
#
#   bench/studies/scene_hashes.sh [--size WxH] [-- extra onyx render options]
#   (default: 512x512, the renderer's default size)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${BUILD_DIR:-build}
size=
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --size) size=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "scene_hashes.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
dims=()
if [ -n "$size" ]; then
  case "$size" in *x*) ;; *) echo "scene_hashes.sh: --size expects WxH, got '$size'" >&2; exit 2 ;; esac
  dims=(--width "${size%x*}" --height "${size#*x}")
fi
[ -x "$build/bin/onyx" ] || { cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null && cmake --build "$build" --target onyx -j "${ONYX_JOBS:-$(nproc)}"; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for scene in $("$build/bin/onyx" scenes); do
  "$build/bin/onyx" render "$scene" "${dims[@]}" "${extra[@]}" --stats "$tmp/$scene.json" >/dev/null
  printf '%-12s %s\n' "$scene" "$(sed -n 's/.*"color_hash": "\([0-9a-f]*\)".*/\1/p' "$tmp/$scene.json")"
done
