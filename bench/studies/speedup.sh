#!/usr/bin/env bash
# A scene's frame time now against a build of an earlier commit, in one run: both onyx binaries
# render the scene in turn (alternating, so load on the machine falls on both alike), and the
# medians of --stats time_ms (the frame: scene load, render and readback, no start-up, no file
# written) and of the wall time per process are printed with their ratios. The colour hashes
# must agree, or the script says so and exits 1; with --image-changed the hashes are printed
# and the figures stand (a base from before a change of the picture itself, such as issue 23's
# exposure: the same scene and settings, not the same command stream).
#
#   bench/studies/speedup.sh [--base COMMIT] [--scene NAME] [--size WxH] [--runs N] [--threads N]
#                            [--image-changed]
#   (defaults: the commit issue 16 started from, 974d081; bathroom; 512x512; 7 runs; the
#   renderer's default threads)
#
# The base is built once, with only the onyx target, in build-base-COMMIT (a git worktree under
# it); BUILD_DIR and ONYX_JOBS as the other study scripts.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
base=974d081
scene=bathroom
size=512x512
runs=7
threads=
image_changed=0
while [ $# -gt 0 ]; do
  case "$1" in
    --base) base=$2; shift 2 ;;
    --scene) scene=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --runs) runs=$2; study_positive --runs "$runs"; shift 2 ;;
    --threads) threads=$2; study_positive --threads "$threads"; shift 2 ;;
    --image-changed) image_changed=1; shift ;;
    -h|--help) study_help 16; exit 0 ;;
    *) study_fail "unknown option '$1'" ;;
  esac
done
study_size "$size"
commit=$(git rev-parse --verify --quiet "$base^{commit}") || study_fail "--base: '$base' is not a commit"
short=$(git rev-parse --short "$commit")

study_build onyx
base_dir=build-base-$short
if [ ! -x "$base_dir/build/bin/onyx" ]; then
  echo "$study_script: building onyx at $short in $base_dir (once)" >&2
  rm -rf "$base_dir"
  mkdir -p "$base_dir"
  git worktree add --detach "$base_dir/src" "$commit" >/dev/null 2>&1 ||
    git archive "$commit" | tar -x -C "$base_dir/src"
  cmake -S "$base_dir/src" -B "$base_dir/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DONYX_BUILD_TESTS=OFF -DONYX_BUILD_BENCH=OFF >/dev/null
  cmake --build "$base_dir/build" -j "$jobs" --target onyx >/dev/null
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(render "$scene" --width "$width" --height "$height")
[ -n "$threads" ] && args+=(--hw "threads=$threads")
for ((i = 0; i < runs; i++)); do
  for side in base now; do
    exe=$build/bin/onyx
    [ "$side" = base ] && exe=$base_dir/build/bin/onyx
    t0=$(date +%s.%N)
    "$exe" "${args[@]}" --stats "$tmp/$side.json" >/dev/null
    t1=$(date +%s.%N)
    echo "$t0 $t1" | awk '{printf "%.1f\n", ($2 - $1) * 1000}' >>"$tmp/$side.wall"
    sed -n 's/.*"time_ms": \([0-9.e+-]*\).*/\1/p' "$tmp/$side.json" | head -1 >>"$tmp/$side.frame"
    sed -n 's/.*"color_hash": "\([0-9a-f]*\)".*/\1/p' "$tmp/$side.json" >"$tmp/$side.hash"
  done
done
median() { sort -g "$1" | awk '{v[NR] = $1} END {print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
fb=$(median "$tmp/base.frame"); fn=$(median "$tmp/now.frame")
wb=$(median "$tmp/base.wall"); wn=$(median "$tmp/now.wall")
echo "| $scene ${width}x${height}, median of $runs | base $short | now $(git rev-parse --short HEAD) | speed-up |"
echo "| --- | ---: | ---: | ---: |"
awk -v b="$fb" -v n="$fn" 'BEGIN {printf "| frame (time_ms) | %.1f ms | %.1f ms | %.2fx |\n", b, n, b / n}'
awk -v b="$wb" -v n="$wn" 'BEGIN {printf "| process (wall) | %.1f ms | %.1f ms | %.2fx |\n", b, n, b / n}'
if ! cmp -s "$tmp/base.hash" "$tmp/now.hash"; then
  if [ "$image_changed" = 1 ]; then
    echo "colour hash: base $(cat "$tmp/base.hash"), now $(cat "$tmp/now.hash") (--image-changed)"
    exit 0
  fi
  echo "$study_script: the colour hashes differ: base $(cat "$tmp/base.hash"), now $(cat "$tmp/now.hash")" >&2
  exit 1
fi
echo "colour hash $(cat "$tmp/now.hash") on both"
