#!/usr/bin/env bash
# Build the benchmarks in Release and run them: 5 repetitions, aggregates only (mean, median,
# stddev, cv), the JSON report, then a table of the medians.
#   bench/run_benchmarks.sh [--scenes] [--out FILE.json] [extra onyx_bench arguments]
#   (no --scenes: the micro benchmarks, to out/bench.json;
#    --scenes: the scene benchmarks BM_Scene/..., each repetition at least 0.2 s of CPU, to
#    out/bench_scenes.json; extra arguments such as --benchmark_filter=bathroom, --scene-size=512,
#    --hw depth_buffers=3, --set KEY=VALUE or --scene FILE.gltf go to onyx_bench)
# Compare two reports with bench/compare.py A.json B.json (bench/README.md).
# Environment: BUILD_DIR (default build-bench), ONYX_JOBS (build jobs, default nproc).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$root"

scenes=0
out=
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --scenes) scenes=1; shift ;;
    --out) [ $# -ge 2 ] || { echo "run_benchmarks.sh: --out needs a file" >&2; exit 2; }; out=$2; shift 2 ;;
    --out=*) out=${1#--out=}; shift ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$1"); shift ;;
  esac
done
if [ "$scenes" = 1 ]; then
  out=${out:-out/bench_scenes.json}
  run=(--benchmark_filter='^BM_Scene/' --benchmark_min_time=0.2)
else
  out=${out:-out/bench.json}
  run=(--benchmark_filter='-^BM_Scene/')
fi

build=${BUILD_DIR:-build-bench}
jobs=${ONYX_JOBS:-$(nproc)}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DONYX_BUILD_BENCH=ON >/dev/null
cmake --build "$build" -j "$jobs" --target onyx_bench

mkdir -p "$(dirname "$out")"
"$build/bin/onyx_bench" \
  "${run[@]}" \
  --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true \
  --benchmark_out="$out" \
  --benchmark_out_format=json \
  "${args[@]}"

echo
echo "Medians of 5 repetitions ($out):"
if [ "$scenes" = 1 ]; then
  python3 - "$out" <<'PY'
import json, sys
rows = {}
for b in json.load(open(sys.argv[1]))["benchmarks"]:
    r = rows.setdefault(b["run_name"], {})
    if b.get("error_occurred"):
        r["error"] = b.get("error_message", "failed")
    else:
        r[b.get("aggregate_name", "")] = b
cols = ["passes.total", "passes.specular_image", "passes.shadow_volume", "passes.transparency",
        "specular.images", "shadows.generations", "transparency.iterations", "hardware.bytes_per_pixel"]
table = [["benchmark", "median time"] + cols + ["cv (time)"]]
for name, r in rows.items():
    if "error" in r:
        table.append([name, "error: " + r["error"]] + [""] * (len(cols) + 1))
        continue
    m = r["median"]
    table.append([name, "%.3g %s" % (m["real_time"], m["time_unit"])] + ["%g" % m.get(c, 0) for c in cols]
                 + ["%.1f%%" % (100 * r["cv"]["real_time"]) if "cv" in r else ""])
w = [max(len(row[i]) for row in table) for i in range(len(table[0]))]
for row in table:
    print("  ".join(c.ljust(w[i]) if i < 2 else c.rjust(w[i]) for i, c in enumerate(row)))
PY
elif command -v jq >/dev/null 2>&1; then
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
    | @tsv' "$out" | column -t -s $'\t'
else
  echo "(jq is not installed: see the median rows above)"
fi
