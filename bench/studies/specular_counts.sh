#!/usr/bin/env bash
# The specular image counts of section 5.2 / chapter 7: for each scene and recursion depth, the
# images drawn per level (with the occlusion-query culling), the faces culled, and the images
# predicted for n mutually visible faces without culling, n (n - 1)^(i - 1) at level i; with
# the passes and the time of the frame (median of --repeat runs). Writes out/specular_counts.md
# and out/specular_counts.json.
#
#   bench/studies/specular_counts.sh [--repeat N] [--size WxH] [SCENE...]   (default: mirrors bathroom, 1..4)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
repeat=3
width=512
height=512
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --size) study_size "$2"; shift 2 ;;
    -h|--help) study_help 8; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(mirrors bathroom)
study_positive --repeat "$repeat"
study_build onyx
mkdir -p out
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for s in "${scenes[@]}"; do
  for d in 1 2 3 4; do
    for r in $(seq 1 "$repeat"); do
      echo "specular_counts: $s depth $d run $r/$repeat" >&2
      "$build/bin/onyx" render "$s" --width "$width" --height "$height" --set reflection.depth="$d" \
        --stats "$tmp/$s-$d-$r.json" >/dev/null
    done
  done
done
python3 - "$tmp" "$repeat" out/specular_counts "${scenes[@]}" <<'EOF'
import json, statistics, sys, os
tmp, repeat, base, scenes = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
rows, md = [], ["# Specular images per recursion level (section 5.2)", "",
                "Measured by `bench/studies/specular_counts.sh`: `onyx render SCENE --set reflection.depth=D`; "
                "images = specular images drawn at that level, culled = faces whose mask drew nothing, "
                "predicted = n (n - 1)^(i - 1) for the scene's n faces all mutually visible and no culling; "
                "time is the median of %d runs." % repeat, "",
                "| scene | depth | faces | level | images | culled | predicted | passes | specular_image passes | time ms |",
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
for s in scenes:
    for d in range(1, 5):
        runs = [json.load(open(os.path.join(tmp, "%s-%d-%d.json" % (s, d, r)))) for r in range(1, repeat + 1)]
        j = runs[0]
        t = statistics.median(x["time_ms"] for x in runs)
        sp = j["specular"]
        for lv in sp["levels"]:
            rows.append({"scene": s, "depth": d, "faces": sp["faces"], **lv, "passes": j["passes"]["total"],
                         "specular_image_passes": j["passes"].get("specular_image", 0), "time_ms": t})
            md.append("| %s | %d | %d | %d | %d | %d | %d | %d | %d | %.1f |" % (
                s, d, sp["faces"], lv["level"], lv["images"], lv["culled"], lv["predicted"],
                j["passes"]["total"], j["passes"].get("specular_image", 0), t))
with open(base + ".json.partial", "w") as f:
    json.dump(rows, f, indent=1)
os.replace(base + ".json.partial", base + ".json")
with open(base + ".md.partial", "w") as f:
    f.write("\n".join(md) + "\n")
os.replace(base + ".md.partial", base + ".md")
print("\n".join(md))
EOF
