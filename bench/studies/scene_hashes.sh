#!/usr/bin/env bash
# The colour hash (FNV-1a 64 of colour buffer 0, as --stats writes it) of every bundled scene at
# its default settings: the figure a change that must not change behaviour quotes before and
# after. Builds onyx if needed (BUILD_DIR, ONYX_JOBS as tools/run).
#
#   bench/studies/scene_hashes.sh [--size WxH] [-- extra onyx render options]
#   (default: 512x512, the renderer's default size)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
size=
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --size) size=$2; shift 2 ;;
    --) shift; extra=("$@"); break ;;
    -h|--help) study_help 7; exit 0 ;;
    *) study_fail "unknown option '$1'" ;;
  esac
done
dims=()
if [ -n "$size" ]; then
  study_size "$size"
  dims=(--width "$width" --height "$height")
fi
study_build onyx
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for scene in $("$build/bin/onyx" scenes); do
  "$build/bin/onyx" render "$scene" "${dims[@]}" "${extra[@]}" --stats "$tmp/$scene.json" >/dev/null
  printf '%-12s %s\n' "$scene" "$(sed -n 's/.*"color_hash": "\([0-9a-f]*\)".*/\1/p' "$tmp/$scene.json")"
done
