#!/usr/bin/env bash
# bench/startup.sh [--runs N] [--scene NAME] [--baseline ONYX]... : what an onyx process pays
# before its first line (issue 16, part 5).
#
# Builds onyx (and with it the OpenImageIO module it loads on first image use) and the start-up
# probe, then prints
#   - the median wall time of `onyx scenes`, `onyx --help`,
#     `onyx render NAME --width 64 --height 64` and the same with `--out x.png` (NAME: --scene,
#     default brdf), over --runs runs (default 20) after 3 warm-up runs, timed by hyperfine
#     (installed with apt-get when missing and this is root; otherwise a timing loop);
#   - the dynamic loader's start-up cycles and relocations (LD_DEBUG=statistics, the median of 5
#     runs of `onyx scenes`; for render the count at exit, which includes what dlopen loaded) and
#     the objects `ldd` lists;
#   - for each shared library the executable needs, and for the image module: the objects in its
#     dependency tree and what loading it adds to an empty program (the probe,
#     bench/startup_probe.cpp, with and without the library; median ms).
# --baseline ONYX (repeatable) measures another onyx executable the same way in the same run,
# e.g. a copy built from main, for a before/after comparison on one machine.
# BUILD_DIR (default build) and ONYX_JOBS (default: the cores) as for the studies.
source "$(dirname "${BASH_SOURCE[0]}")/studies/common.sh"

runs=20
scene=brdf
baselines=()
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) study_positive --runs "${2:-}"; runs=$2; shift 2 ;;
    --scene) [ -n "${2:-}" ] || study_fail "--scene needs a name"; scene=$2; shift 2 ;;
    --baseline) [ -x "${2:-}" ] || study_fail "--baseline needs an executable, got '${2:-}'"
      baselines+=("$2"); shift 2 ;;
    -h|--help) study_help 19; exit 0 ;;
    *) study_fail "unknown option '$1' (see --help)" ;;
  esac
done

study_build onyx
onyx="$build/bin/onyx"
probe="$build/startup/startup_probe"
if [ ! -x "$probe" ] || [ bench/startup_probe.cpp -nt "$probe" ]; then
  mkdir -p "$build/startup"
  "${CXX:-c++}" -O2 -o "$probe" bench/startup_probe.cpp -ldl
fi
if ! command -v hyperfine >/dev/null && [ "$(id -u)" = 0 ]; then
  apt-get install -y -qq hyperfine >/dev/null 2>&1 || true
fi
command -v hyperfine >/dev/null || echo "startup.sh: no hyperfine: timing with a shell loop" >&2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# median_ms CMD...: the median wall time of CMD in milliseconds (output discarded).
median_ms() {
  if command -v hyperfine >/dev/null; then
    hyperfine -N --warmup 3 --runs "$runs" --export-json "$tmp/h.json" "$*" >/dev/null 2>&1 ||
      { echo "startup.sh: failed: $*" >&2; exit 1; }
    python3 -c 'import json,sys; print("%.1f" % (1000 * json.load(open(sys.argv[1]))["results"][0]["median"]))' "$tmp/h.json"
    return
  fi
  local i t0 t1 times=()
  for i in 1 2 3; do "$@" >/dev/null 2>&1; done
  for ((i = 0; i < runs; ++i)); do
    t0=$(date +%s%N)
    "$@" >/dev/null 2>&1 || { echo "startup.sh: failed: $*" >&2; exit 1; }
    t1=$(date +%s%N)
    times+=($((t1 - t0)))
  done
  printf '%s\n' "${times[@]}" | sort -n |
    awk '{ v[NR] = $1 } END { m = NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2; printf "%.1f\n", m / 1e6 }'
}

# loader_stat PATTERN CMD...: the median over 5 runs of the number on the first line of CMD's
# LD_DEBUG=statistics report that matches PATTERN.
loader_stat() {
  local pattern=$1 i
  shift
  for i in 1 2 3 4 5; do
    LD_DEBUG=statistics "$@" 2>&1 >/dev/null |
      awk -v p="$pattern" '!done && index($0, p) { for (i = 2; i <= NF && $i !~ /^[0-9]+$/; ++i) {}; print $i; done = 1 }'
  done | sort -n | sed -n 3p
}

measure() {
  local bin=$1
  echo "== $bin"
  echo "objects in ldd:            $(ldd "$bin" | wc -l)"
  echo "OpenImageIO in ldd:        $(ldd "$bin" | grep -c OpenImageIO || true)"
  echo "loader start-up cycles:    $(loader_stat 'total startup time' "$bin" scenes) (onyx scenes)"
  echo "relocations at start:      $(loader_stat 'number of relocations:' "$bin" scenes)"
  echo "relocations at exit:       $(loader_stat 'final number of relocations:' "$bin" render "$scene" --width 64 --height 64 --out "$tmp/x.png") (onyx render: with what dlopen added)"
  echo "median ms, onyx scenes:    $(median_ms "$bin" scenes)"
  echo "median ms, onyx --help:    $(median_ms "$bin" --help)"
  echo "median ms, onyx render:    $(median_ms "$bin" render "$scene" --width 64 --height 64) ($scene, 64x64, no file)"
  echo "median ms, render --out:   $(median_ms "$bin" render "$scene" --width 64 --height 64 --out "$tmp/x.png") ($scene, 64x64, --out x.png)"
}

for bin in "$onyx" "${baselines[@]}"; do measure "$bin"; done

# The libraries: each NEEDED entry of the executables measured, and the image module.
echo "== libraries (load and initialise, median ms over an empty program; objects in the tree)"
empty=$(median_ms "$probe")
echo "empty program:             $empty ms"
# (Those the probe links itself, the C runtime, cost it nothing and are left out.)
libs=$(for bin in "$onyx" "${baselines[@]}"; do readelf -d "$bin" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'; done |
  sort -u | grep -vxF -f <(ldd "$probe" | awk '{ print $1 }'))
module=$(find "$build" -name 'onyx_oiio.so' -print -quit)
for lib in $libs $module; do
  path=$lib
  [ -e "$path" ] || path=$(ldd "$onyx" "${baselines[@]}" | awk -v l="$lib" '$1 == l && !n++ { print $3 }')
  [ -n "$path" ] || continue
  ms=$(median_ms "$probe" "$path")
  printf '%-26s %6s ms  %4d objects\n' "$(basename "$lib"):" \
    "$(awk -v a="$ms" -v b="$empty" 'BEGIN { printf "%.1f", a - b }')" "$(ldd "$path" | wc -l)"
done
