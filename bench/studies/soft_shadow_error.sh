#!/usr/bin/env bash
# The error of section 6.1.2's jitter approximations against the exact jittered light: for each
# scene and light radius, soft shadows drawn with soft_shadows.jitter=exact (every sample's volumes
# rebuilt), approx (the centre's volumes, the far vertices moved by the jitter times one constant
# per caster) and approx-ratio (each far vertex by its own b2 / b1), the same samples; each
# approximation compared with exact by `onyx compare` (RMSE, max, the share of pixels off by more
# than 2/255), the frame's time (median of --repeat runs) and the volumes built. Writes
# out/soft_shadow_error.{md,json}, the images and error maps in out/soft_shadow_error/, and a
# figure (exact | approx | approx-ratio | the two error maps at one scale) per scene.
#
#   bench/studies/soft_shadow_error.sh [--repeat N] [--size WxH] [--samples N] [SCENE...]
#   (default: shadows mirrors bathroom, 256x256, 16 samples, radii 0.05 0.15 0.3)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
repeat=3
width=256
height=256
samples=16
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --size) study_size "$2"; shift 2 ;;
    --samples) samples=$2; shift 2 ;;
    -h|--help) study_help 13; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(shadows mirrors bathroom)
study_positive --repeat "$repeat"
study_positive --samples "$samples"
study_build onyx onyx_montage
dir=out/soft_shadow_error
mkdir -p "$dir"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
radii=(0.05 0.15 0.3)
for scene in "${scenes[@]}"; do
  for radius in "${radii[@]}"; do
    for jitter in exact approx approx-ratio; do
      for r in $(seq 1 "$repeat"); do
        echo "soft_shadow_error: $scene radius $radius $jitter run $r/$repeat" >&2
        "$build/bin/onyx" render "$scene" --width "$width" --height "$height" --set soft_shadows.samples="$samples" \
          --set soft_shadows.radius="$radius" --set soft_shadows.jitter="$jitter" \
          --stats "$tmp/$scene-$radius-$jitter-$r.json" --out "$dir/$scene-$radius-$jitter.png" >/dev/null
      done
    done
    for jitter in approx approx-ratio; do
      "$build/bin/onyx" compare "$dir/$scene-$radius-$jitter.png" "$dir/$scene-$radius-exact.png" --threshold 0.008 \
        --json "$tmp/$scene-$radius-$jitter-cmp.json" >/dev/null
    done
    # The two maps at one scale: the larger of the two maxima.
    scale=$(python3 -c "import json,sys; print(max(json.load(open(f))['max_abs'] for f in sys.argv[1:]) or 1)" \
      "$tmp/$scene-$radius-approx-cmp.json" "$tmp/$scene-$radius-approx-ratio-cmp.json")
    for jitter in approx approx-ratio; do
      "$build/bin/onyx" compare "$dir/$scene-$radius-$jitter.png" "$dir/$scene-$radius-exact.png" --threshold 0.008 \
        --map "$dir/$scene-$radius-$jitter-map.png" --scale "$scale" >/dev/null 2>&1
    done
  done
  "$build/bin/onyx_montage" --out "$dir/$scene.png" --cols 5 \
    $(for radius in "${radii[@]}"; do
        echo "$dir/$scene-$radius-exact.png $dir/$scene-$radius-approx.png $dir/$scene-$radius-approx-ratio.png"
        echo "$dir/$scene-$radius-approx-map.png $dir/$scene-$radius-approx-ratio-map.png"
      done)
done
python3 - "$tmp" "$repeat" "$samples" "${width}x${height}" "${radii[*]}" "${scenes[@]}" <<'PY'
import json, os, statistics, sys
tmp, repeat, samples, size, radii, scenes = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5].split(), sys.argv[6:]
md = ["# Soft-shadow jitter approximations against the exact jitter (section 6.1.2)", "",
      "Measured by `bench/studies/soft_shadow_error.sh` at %s, %s stratified light samples per point light; "
      "time is the median of %d runs of the whole accumulated image; off = pixels whose largest channel "
      "differs from exact by more than 2/255. Pictures: out/soft_shadow_error/SCENE.png (per radius: exact, "
      "approx, approx-ratio, then the two error maps at one scale)." % (size, samples, repeat), "",
      "| scene | radius | jitter | RMSE | max | off | volumes built | ms |",
      "| --- | --- | --- | --- | --- | --- | --- | --- |"]
out = []
for scene in scenes:
    for radius in radii:
        for jitter in ["exact", "approx", "approx-ratio"]:
            runs = [json.load(open(os.path.join(tmp, "%s-%s-%s-%d.json" % (scene, radius, jitter, r)))) for r in range(1, repeat + 1)]
            ms = statistics.median(x["time_ms"] for x in runs)
            built = runs[0].get("shadows", {}).get("volumes_built", 0)
            row = {"scene": scene, "radius": float(radius), "jitter": jitter, "time_ms": ms, "volumes_built": built}
            if jitter == "exact":
                md.append("| %s | %s | exact | | | | %d | %.0f |" % (scene, radius, built, ms))
            else:
                c = json.load(open(os.path.join(tmp, "%s-%s-%s-cmp.json" % (scene, radius, jitter))))
                row.update({"rmse": c["rmse"], "max_abs": c["max_abs"], "over_share": c["over_share"]})
                md.append("| %s | %s | %s | %.4f | %.3f | %.2f%% | %d | %.0f |" % (scene, radius, jitter, c["rmse"], c["max_abs"],
                          100 * c["over_share"], built, ms))
            out.append(row)
base = "out/soft_shadow_error"
with open(base + ".json.partial", "w") as f: json.dump(out, f, indent=1)
os.replace(base + ".json.partial", base + ".json")
with open(base + ".md.partial", "w") as f: f.write("\n".join(md) + "\n")
os.replace(base + ".md.partial", base + ".md")
print("\n".join(md))
PY
