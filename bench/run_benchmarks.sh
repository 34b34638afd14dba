#!/usr/bin/env bash
# Build the benchmarks in Release and run them: 5 repetitions, aggregates only (mean, median,
# stddev, cv), JSON to out/bench.json, then a table of the medians.
#   bench/run_benchmarks.sh [extra onyx_bench arguments, e.g. --benchmark_filter=Accum]
# Environment: BUILD_DIR (default build-bench), ONYX_JOBS (build jobs, default nproc).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

build=${BUILD_DIR:-build-bench}
jobs=${ONYX_JOBS:-$(nproc)}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DONYX_BUILD_BENCH=ON >/dev/null
cmake --build "$build" -j "$jobs" --target onyx_bench

mkdir -p out
"$build/bin/onyx_bench" \
  --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true \
  --benchmark_out=out/bench.json \
  --benchmark_out_format=json \
  "$@"

echo
echo "Medians of 5 repetitions (out/bench.json):"
if command -v jq >/dev/null 2>&1; then
  jq -r '
    def num: if . == null then "" elif . >= 100 then (. * 10 | round / 10 | tostring)
             else (. * 1000 | round / 1000 | tostring) end;
    (.benchmarks | map(select(.aggregate_name == "cv") | {key: .run_name, value: .real_time})
     | from_entries) as $cv
    | ["benchmark", "median time", "median counters", "cv (time)"],
      (.benchmarks[] | select(.aggregate_name == "median")
       | [.run_name, "\(.real_time | num) \(.time_unit)",
          (to_entries | map(select(.key | IN("Mpixel", "Mtri", "us_per_pass", "frag_per_tri")))
           | map("\(.key)=\(.value | num)") | join(" ")),
          "\($cv[.run_name] * 1000 | round / 10)%"])
    | @tsv' out/bench.json | column -t -s $'\t'
else
  echo "(jq is not installed: see the median rows above)"
fi
