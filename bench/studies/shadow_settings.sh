#!/usr/bin/env bash
# The dissertation's table 7.3 ("Varying Shadow Settings") for a scene (default bathroom): for
# each shadow setting, the passes by kind, the shadow generations (one per light and image, plus
# one per light volume) measured beside the number predicted without visibility culling, and the
# frame's time (median of --repeat runs). Writes out/shadow_settings.{md,json}.
#
# Predicted shadow generations (the dissertation's formula lost its exponents in the text; this
# is the count the frame would make with no culling): L x (1 + I), with L lights and I the
# specular images predicted for n mutually visible faces to depth d (the sum over levels
# i = 1..d of n (n - 1)^(i - 1)); the light volumes (virtual lights of mirrors and glass, in the
# primary image) are counted beside them.
#
#   bench/studies/shadow_settings.sh [--repeat N] [--size WxH] [SCENE]
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
repeat=3
width=512
height=512
scene=bathroom
while [ $# -gt 0 ]; do
  case "$1" in
    --repeat) repeat=$2; shift 2 ;;
    --size) study_size "$2"; shift 2 ;;
    -h|--help) study_help 14; exit 0 ;;
    -*) study_fail "unknown option '$1'" ;;
    *) scene=$1; shift ;;
  esac
done
study_positive --repeat "$repeat"
study_build onyx
mkdir -p out
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
settings=(
  "default (capped, light volumes, depth 2)|"
  "two bounces (clip levels 2)|--set shadows.specular_bounces=2"
  "two bounces, one clip level|--set shadows.specular_bounces=2 --set light_volumes.clip_levels=1"
  "no light from mirrors or through glass|--set light_volumes.enabled=off"
  "no shadows|--set shadows.enabled=off"
  "specular depth 1|--set reflection.depth=1"
  "z-fail|--set shadows.method=zfail"
  "z-pass (no cap)|--set shadows.method=zpass"
  "two-sided stencil|--set shadows.two_sided=on"
  "no specular images|--set specular.enabled=off"
)
i=0
for row in "${settings[@]}"; do
  args=${row#*|}
  for r in $(seq 1 "$repeat"); do
    echo "shadow_settings: ${row%%|*} run $r/$repeat" >&2
    # shellcheck disable=SC2086
    "$build/bin/onyx" render "$scene" --width "$width" --height "$height" $args --stats "$tmp/$i-$r.json" \
      --out "out/shadow_settings_$i.png" >/dev/null
  done
  i=$((i + 1))
done
python3 - "$tmp" "$repeat" "$scene" "${settings[@]}" <<'PY'
import json, os, statistics, sys
tmp, repeat, scene, rows = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4:]
md = ["# Varying shadow settings: %s (table 7.3)" % scene, "",
      "Measured by `bench/studies/shadow_settings.sh`; time is the median of %d runs; the pictures are "
      "out/shadow_settings_K.png (K = the row, from 0). Shadow generations: lights lit with shadow "
      "volumes per image; predicted = L (1 + I) without culling (see the script); light volumes: the "
      "virtual lights of mirrors and glass drawn." % repeat, "",
      "| setting | passes | shadow_volume | specular_image | lighting | shadow generations (measured / predicted) | light volumes | volumes built / reused / reclassified | ms |",
      "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
out = []
for k, row in enumerate(rows):
    name = row.split("|")[0]
    runs = [json.load(open(os.path.join(tmp, "%d-%d.json" % (k, r)))) for r in range(1, repeat + 1)]
    j = runs[0]
    ms = statistics.median(x["time_ms"] for x in runs)
    p = j["passes"]
    lvs = sum(1 for q in j["pass_list"] if q["label"].startswith("shadow zero virtual"))
    gens = sum(1 for q in j["pass_list"] if q["label"].startswith("shadow zero")) - lvs
    sh = j.get("shadows", {})
    sp = j.get("specular", {})
    lights = j["scene"]["lights_used"]
    images = sum(l["predicted"] for l in sp.get("levels", []))
    predicted = lights * (1 + images) if sh else 0
    rec = "%d / %d / %d" % (sh.get("volumes_built", 0), sh.get("volumes_reused", 0), sh.get("volumes_reclassified", 0))
    md.append("| %s | %d | %d | %d | %d | %d / %d | %d | %s | %.1f |" % (name, p["total"], p.get("shadow_volume", 0),
              p.get("specular_image", 0), p.get("lighting", 0), gens, predicted, lvs, rec, ms))
    out.append({"setting": name, "passes": p, "shadow_generations": gens, "predicted_generations": predicted,
                "shadows": sh, "time_ms": ms})
base = "out/shadow_settings"
with open(base + ".json.partial", "w") as f: json.dump(out, f, indent=1)
os.replace(base + ".json.partial", base + ".json")
with open(base + ".md.partial", "w") as f: f.write("\n".join(md) + "\n")
os.replace(base + ".md.partial", base + ".md")
print("\n".join(md))
PY
