#!/usr/bin/env bash
# Where a scene's frame spends its time: `perf record` of one `onyx render` (no image written, so
# the image library is not loaded), then the functions with the largest share of the samples,
# inclusive (the call tree: the technique and the units under it) and by self time. Needs
# Debian's linux-perf (installed by this script when missing) and a kernel that lets perf sample
# (the cpu-clock event works in a VM that has no hardware counters).
#
#   bench/studies/profile.sh [--scene NAME] [--size WxH] [--threads N] [--top K]
#   (defaults: bathroom; 512x512; 1 thread, so the samples are the frame's work and not the
#   workers' waiting; 25 lines)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
scene=bathroom
size=512x512
threads=1
top=25
while [ $# -gt 0 ]; do
  case "$1" in
    --scene) scene=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --threads) threads=$2; study_positive --threads "$threads"; shift 2 ;;
    --top) top=$2; study_positive --top "$top"; shift 2 ;;
    -h|--help) study_help 10; exit 0 ;;
    *) study_fail "unknown option '$1'" ;;
  esac
done
study_size "$size"
if ! command -v perf >/dev/null; then
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends linux-perf >/dev/null
fi
study_build onyx
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
perf record -q -F 4000 --call-graph dwarf,16384 -o "$tmp/perf.data" \
  "$build/bin/onyx" render "$scene" --width "$width" --height "$height" --hw "threads=$threads" \
  --stats "$tmp/stats.json" >/dev/null 2>"$tmp/perf.log" || { cat "$tmp/perf.log" >&2; exit 1; }
ms=$(sed -n 's/.*"time_ms": \([0-9.e+-]*\).*/\1/p' "$tmp/stats.json" | head -1)
echo "$scene ${width}x${height}, threads=$threads: frame $ms ms (--stats time_ms)"
echo
echo "inclusive (children), onyx's own code:"
perf report -i "$tmp/perf.data" --children --stdio --dsos onyx 2>/dev/null |
  grep -E '^ +[0-9]' | sed -n "1,${top}p" | cut -c1-150
echo
echo "self:"
perf report -i "$tmp/perf.data" --no-children --stdio -g none --sort dso,sym 2>/dev/null |
  grep -E '^ +[0-9]' | sed -n "1,${top}p" | cut -c1-150
