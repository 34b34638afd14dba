#!/usr/bin/env bash
# Fuzz the trace parser and replay with libFuzzer (clang, ASan, UBSan) for a bounded time.
#   tools/fuzz.sh [SECONDS]   (default 60)
# Seeds: traces recorded from the demo by build/bin/onyx (built by `tools/run test`), plus the
# malformed lines of tests/trace_test.cpp's spirit. Crashes are written to out/fuzz/.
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
cmake --build "$build" --target trace_fuzz
corpus=out/fuzz/corpus
mkdir -p "$corpus" out/fuzz/crashes
if [ -x build/bin/onyx ]; then
  build/bin/onyx render --width 24 --height 16 --trace "$corpus/demo-two-pass.trace" >/dev/null
  build/bin/onyx render --width 24 --height 16 --set transparency.variant=one-pass --set demo.wireframe=on \
    --trace "$corpus/demo-one-pass.trace" >/dev/null
fi
printf 'onyx-trace 1\nhw width=8 height=8\nclear 15\nend\n' > "$corpus/tiny.trace"
printf 'onyx-trace 1\nhw width=8 height=8\nbegin_pass scene "a \\"b\\""\ndraw_triangles 3 0 1 0 0 0 0 1 0 0 0 1 0 1 0 0 1 0 1 0 1 0 0 1 1 0\nend_pass\nend\n' > "$corpus/draw.trace"
echo "fuzzing the trace replay for ${seconds}s"
"$build/bin/trace_fuzz" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=20000 \
  -artifact_prefix=out/fuzz/crashes/ -print_final_stats=1 "$corpus" 2>&1 | tail -n 15
