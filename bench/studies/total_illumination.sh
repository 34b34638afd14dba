#!/usr/bin/env bash
# Total scene illumination (section 6.4, figure 6.12): each scene under the hardware's Phong and
# Blinn lobes, the Phong lobe fitted to Ward's Gaussian (fit-phong, per vertex like the hardware)
# and Ward's BRDF itself per pixel (the reference), each image compared with Ward's: RMSE, max,
# the share off by more than 2/255, the signed difference pictures of figure 6.12 (grey = equal,
# 0.5 + 4 (model - ward)), the error maps at one scale, and the time (median of --repeat runs).
# Three settings per scene:
#   lobe:      every model per pixel, one frame, hard shadows, the constant ambient: the lobes alone;
#   uncapped:  lobe with the exponent cap lifted (--hw max_shininess=100000): the fit as fitted;
#   hardware:  phong, blinn and fit-phong per vertex (Gouraud, as the hardware draws them), ward per
#              pixel: the local model as the pipeline has it;
#   total:     hardware, with soft shadows (16 samples, radius 0.1), antialiasing (4) and the
#              radiosity indirect term (the diffuse meshes subdivided: Gouraud has more vertices).
# Writes out/total_illumination.{md,json}, the pictures in out/total_illumination/, and a figure
# per scene and setting (ward | phong | fit-phong, then phong - ward | fit-phong - ward | the map).
#
#   bench/studies/total_illumination.sh [--repeat N] [--size WxH] [SCENE...]   (default: bathroom brdf, 256x256)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
repeat=3
width=256
height=256
scenes=()
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --size) study_size "$2"; shift 2 ;;
    -h|--help) study_help 14; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scenes+=("$1"); shift ;;
  esac
done
[ ${#scenes[@]} -gt 0 ] || scenes=(bathroom brdf)
study_positive --repeat "$repeat"
study_build onyx onyx_montage
dir=out/total_illumination
mkdir -p "$dir"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# The closed, white bathroom interreflects several times its direct light: a lower exposure keeps
# it inside the clamp (lighting.exposure scales every light and emission). Fixed exposures, not
# auto, so that the lobes are compared at one light level: pi and 0.15 pi, the study's light
# before glTF's photometric 1 / pi was modelled (issue 23).
exposure_of() { case "$1" in bathroom) echo 0.471 ;; *) echo 3.1416 ;; esac; }
models=(ward phong blinn fit-phong)
for scene in "${scenes[@]}"; do
  e=$(exposure_of "$scene")
  for setting in lobe uncapped hardware total; do
    args=(--set lighting.exposure="$e")
    [ "$setting" = lobe ] && args+=(--set lighting.per_pixel=on)
    [ "$setting" = uncapped ] && args+=(--set lighting.per_pixel=on --hw max_shininess=100000)
    [ "$setting" = total ] && args+=(--set soft_shadows.samples=16 --set soft_shadows.radius=0.1 --set aa.samples=4
                                     --set indirect=radiosity --set radiosity.patch=0.7)
    for m in "${models[@]}"; do
      for r in $(seq 1 "$repeat"); do
        echo "total_illumination: $scene $setting $m run $r/$repeat" >&2
        "$build/bin/onyx" render "$scene" --width "$width" --height "$height" "${args[@]}" --set lighting.model="$m" \
          --stats "$tmp/$scene-$setting-$m-$r.json" --out "$dir/$scene-$setting-$m.png" >/dev/null
      done
    done
    for m in phong blinn fit-phong; do
      "$build/bin/onyx" compare "$dir/$scene-$setting-$m.png" "$dir/$scene-$setting-ward.png" --threshold 0.008 \
        --json "$tmp/$scene-$setting-$m-cmp.json" --signed "$dir/$scene-$setting-$m-minus-ward.png" --gain 4 >/dev/null
    done
    scale=$(python3 -c "import json,sys; print(max(json.load(open(f))['max_abs'] for f in sys.argv[1:]) or 1)" \
      "$tmp/$scene-$setting-phong-cmp.json" "$tmp/$scene-$setting-fit-phong-cmp.json")
    for m in phong fit-phong; do
      "$build/bin/onyx" compare "$dir/$scene-$setting-$m.png" "$dir/$scene-$setting-ward.png" \
        --map "$dir/$scene-$setting-$m-map.png" --scale "$scale" >/dev/null 2>&1
    done
    "$build/bin/onyx_montage" --out "$dir/$scene-$setting.png" --cols 3 \
      "$dir/$scene-$setting-ward.png" "$dir/$scene-$setting-phong.png" "$dir/$scene-$setting-fit-phong.png" \
      "$dir/$scene-$setting-phong-minus-ward.png" "$dir/$scene-$setting-fit-phong-minus-ward.png" \
      "$dir/$scene-$setting-fit-phong-map.png"
  done
done
python3 - "$tmp" "$repeat" "${width}x${height}" "${scenes[@]}" <<'PY'
import json, os, statistics, sys
tmp, repeat, size, scenes = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
md = ["# Total scene illumination against per-pixel Ward (section 6.4, figure 6.12)", "",
      "Measured by `bench/studies/total_illumination.sh` at %s; each model's image against lighting.model=ward "
      "(per pixel); off = pixels whose largest channel differs by more than 2/255; time is the median of %d "
      "runs. lobe: every model per pixel, one frame, hard shadows, constant ambient; uncapped: lobe "
      "with --hw max_shininess=100000 (the hardware's cap of 128 lifted); hardware: the "
      "same with phong, blinn and fit-phong per vertex (Gouraud); total: hardware with 16 soft-shadow "
      "samples, 4 antialiasing samples and the radiosity indirect term. Figures: out/total_illumination/SCENE-SETTING.png "
      "(ward | phong | fit-phong; phong - ward | fit-phong - ward (grey = equal, gain 4) | the fit-phong error map)."
      % (size, repeat), "",
      "| scene | setting | model | RMSE vs ward | max | off | passes | ms |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
out = []
for scene in scenes:
    for setting in ["lobe", "uncapped", "hardware", "total"]:
        for m in ["ward", "phong", "blinn", "fit-phong"]:
            runs = [json.load(open(os.path.join(tmp, "%s-%s-%s-%d.json" % (scene, setting, m, r)))) for r in range(1, repeat + 1)]
            ms = statistics.median(x["time_ms"] for x in runs)
            row = {"scene": scene, "setting": setting, "model": m, "time_ms": ms, "passes": runs[0]["passes"]["total"]}
            if m == "ward":
                md.append("| %s | %s | ward (reference) | | | | %d | %.0f |" % (scene, setting, row["passes"], ms))
            else:
                c = json.load(open(os.path.join(tmp, "%s-%s-%s-cmp.json" % (scene, setting, m))))
                row.update({"rmse": c["rmse"], "max_abs": c["max_abs"], "over_share": c["over_share"]})
                md.append("| %s | %s | %s | %.4f | %.3f | %.1f%% | %d | %.0f |" % (scene, setting, m, c["rmse"], c["max_abs"],
                          100 * c["over_share"], row["passes"], ms))
            out.append(row)
base = "out/total_illumination"
with open(base + ".json.partial", "w") as f: json.dump(out, f, indent=1)
os.replace(base + ".json.partial", base + ".json")
with open(base + ".md.partial", "w") as f: f.write("\n".join(md) + "\n")
os.replace(base + ".md.partial", base + ".md")
print("\n".join(md))
PY
