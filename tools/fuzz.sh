#!/usr/bin/env bash
# Fuzz the trace replay and the glTF loader with libFuzzer (clang, ASan, UBSan), each for a
# bounded time.
#   tools/fuzz.sh [SECONDS]   (default 60, per target)
# Seeds: traces recorded from the demo by build/bin/onyx (built by `tools/run test`) and small
# hand-written ones; the bundled scenes (scenes/data, the smaller ones), the malformed glTF corpus
# (tests/data/gltf-malformed) and glTF mutants (tests/gltf-mutants). Crashes are written to
# out/fuzz/crashes/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"
seconds=${1:-60}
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
fi
# (a trace's hw line names every key: the one onyx writes, at 8x8)
hw8='hw width=8 height=8 color_format=rgba8 color_buffers=2 depth_buffers=2 depth_format=fixed24 stencil_bits=8 accum_format=int16 subpixel_bits=8 tile_size=64 threads=1 max_shininess=128'
printf 'onyx-trace 1\n%s\nclear 15\nend\n' "$hw8" > "$corpus/tiny.trace"
printf 'onyx-trace 1\n%s\nbegin_pass scene "a \\"b\\""\ndraw_triangles 3 0 1 0 0 0 0 1 0 0 0 1 0 1 0 0 1 0 1 0 1 0 0 1 1 0\nend_pass\nend\n' "$hw8" > "$corpus/draw.trace"
echo "fuzzing the trace replay for ${seconds}s"
"$build/bin/trace_fuzz" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=20000 \
  -artifact_prefix=out/fuzz/crashes/trace- -print_final_stats=1 "$corpus" 2>&1 | tail -n 6
echo "fuzzing the glTF loader for ${seconds}s"
"$build/bin/gltf_fuzz" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=300000 \
  -artifact_prefix=out/fuzz/crashes/gltf- -print_final_stats=1 out/fuzz/gltf-corpus 2>&1 | tail -n 6
