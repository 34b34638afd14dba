#!/usr/bin/env bash
# Fuzz the trace replay and the glTF loader with libFuzzer (clang, ASan, UBSan).
#   tools/fuzz.sh [SECONDS]             each target for SECONDS (default 60), one process: the
#                                       bounded run of .ci/run (120 s each); stops at the first
#                                       crash (exit 1) and prints libFuzzer's final statistics
#   tools/fuzz.sh --long [HOURS [JOBS]] the long run, for hours outside CI: each target in turn
#                                       for HOURS (default 4; decimals allowed, 0.5 = 30 minutes)
#                                       with JOBS worker processes (libFuzzer -fork; default half
#                                       the cores, at least 1). Crashes, timeouts and out-of-memory
#                                       inputs are collected and the run goes on
#                                       (-ignore_crashes etc.); the corpora in out/fuzz grow and
#                                       are kept for the next run; each target's log is
#                                       out/fuzz/long-TARGET.log. Exit 1 when anything was found.
# Both: per input a 10 s timeout and a 2 GB RSS limit (the trace target replays at 24x16 with a
# 256 MB memory budget, docs/trace.md "Limits"); FUZZ_BUILD_DIR (default build-fuzz).
# Seeds: traces recorded from the demo and from every bundled scene by build/bin/onyx (built by
# `tools/run test`) and small hand-written ones; the bundled scenes (scenes/data, the smaller
# ones), the malformed glTF corpus (tests/data/gltf-malformed) and glTF mutants
# (tests/gltf-mutants). Crashes are written to out/fuzz/crashes/
# (replay one with build-fuzz/bin/trace_fuzz FILE).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
long=0
if [ "${1:-}" = "--long" ]; then
  long=1
  hours=${2:-4}
  jobs=${3:-$(( $(nproc) / 2 > 0 ? $(nproc) / 2 : 1 ))}
  if ! [[ $hours =~ ^[0-9]+(\.[0-9]+)?$ ]] || ! [[ $jobs =~ ^[1-9][0-9]*$ ]]; then
    echo "tools/fuzz.sh: --long [HOURS [JOBS]]: got '$hours' '$jobs'" >&2
    exit 2
  fi
  seconds=$(awk -v h="$hours" 'BEGIN { printf "%d", h * 3600 }')
else
  seconds=${1:-60}
  if ! [[ $seconds =~ ^[1-9][0-9]*$ ]]; then
    echo "tools/fuzz.sh: SECONDS must be a positive integer (or --long [HOURS [JOBS]]), got '$seconds'" >&2
    exit 2
  fi
fi
build=${FUZZ_BUILD_DIR:-build-fuzz}
if ! dpkg-query -W -f='${Status}' libclang-rt-14-dev 2>/dev/null | grep -q 'install ok installed'; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends libclang-rt-14-dev
fi
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DONYX_FUZZ=ON -DONYX_BUILD_TESTS=OFF -DONYX_BUILD_BENCH=OFF -DONYX_WERROR=ON >/dev/null
cmake --build "$build" --target trace_fuzz gltf_fuzz
corpus=out/fuzz/corpus
mkdir -p "$corpus" out/fuzz/crashes out/fuzz/gltf-corpus
for f in scenes/data/*.gltf; do
  [ -f "$f" ] && [ "$(stat -c %s "$f")" -lt 300000 ] && cp "$f" out/fuzz/gltf-corpus/
done
cp tests/data/gltf-malformed/*.gltf out/fuzz/gltf-corpus/
# The mutant generator's seeds (a .glb among them), the cases of issue 17 and 40 of its mutants.
rm -rf out/fuzz/gltf-mutants
python3 tests/gltf-mutants/generate.py out/fuzz/gltf-mutants 40 17 scenes/data/{frosted,glass-stack}.gltf
cp out/fuzz/gltf-mutants/seed-lit.gltf out/fuzz/gltf-mutants/seed-glb.glb out/fuzz/gltf-mutants/issue-*.gltf \
  out/fuzz/gltf-mutants/m0[0-3]?-*.gl* \
  out/fuzz/gltf-corpus/
printf '{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}],"bufferViews":[{"buffer":0,"byteLength":36}],"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}' > out/fuzz/gltf-corpus/triangle.gltf
if [ -x build/bin/onyx ]; then
  build/bin/onyx render --width 24 --height 16 --trace "$corpus/demo-two-pass.trace" >/dev/null
  build/bin/onyx render --width 24 --height 16 --set transparency.variant=one-pass --set demo.wireframe=on \
    --trace "$corpus/demo-one-pass.trace" >/dev/null
  # Each bundled scene's frame (the calls of every technique; libFuzzer reads the first -max_len
  # bytes of a longer seed).
  for f in scenes/data/*.gltf; do
    name=$(basename "$f" .gltf)
    build/bin/onyx render "$name" --width 24 --height 16 --trace "$corpus/scene-$name.trace" >/dev/null
  done
fi
# (a trace's hw line names every key: the one onyx writes, at 8x8)
hw8='hw width=8 height=8 color_format=rgba8 color_buffers=2 depth_buffers=2 depth_format=fixed24 stencil_bits=8 accum_format=int16 subpixel_bits=8 tile_size=64 threads=1 max_shininess=128'
printf 'onyx-trace 1\n%s\nclear 15\nend\n' "$hw8" > "$corpus/tiny.trace"
printf 'onyx-trace 1\n%s\nbegin_pass scene "a \\"b\\""\ndraw_triangles 3 0 1 0 0 0 0 1 0 0 0 1 0 1 0 0 1 0 1 0 1 0 0 1 1 0\nend_pass\nend\n' "$hw8" > "$corpus/draw.trace"
# fuzz TARGET CORPUS MAX_LEN: one target, bounded or long.
fuzz() {
  local target=$1 corpus_dir=$2 max_len=$3
  local common=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len="$max_len"
                -artifact_prefix="out/fuzz/crashes/$target-" -print_final_stats=1)
  if [ $long -eq 0 ]; then
    echo "fuzzing $target for ${seconds}s"
    "$build/bin/${target}_fuzz" "${common[@]}" "$corpus_dir" 2>&1 | tail -n 6
  else
    echo "fuzzing $target for ${seconds}s with $jobs workers (log: out/fuzz/long-$target.log)"
    "$build/bin/${target}_fuzz" "${common[@]}" -fork="$jobs" -ignore_crashes=1 -ignore_timeouts=1 \
      -ignore_ooms=1 "$corpus_dir" >"out/fuzz/long-$target.log" 2>&1 || true
    tail -n 4 "out/fuzz/long-$target.log"
  fi
}
stamp=$(mktemp)
trap 'rm -f "$stamp"' EXIT
fuzz trace "$corpus" 20000
fuzz gltf out/fuzz/gltf-corpus 300000
if [ $long -eq 1 ]; then
  found=$(find out/fuzz/crashes -type f -newer "$stamp" | wc -l)
  echo "tools/fuzz.sh --long: $found inputs in out/fuzz/crashes/ from this run"
  [ "$found" -eq 0 ]
fi
