#!/usr/bin/env bash
# End-to-end checks of the onyx command line: help, bad input (clear message, non-zero exit, no
# file written), and that renders with different tile sizes and thread counts agree.
set -u
onyx=$1
source "$(dirname "$0")/support/check.sh"  # $dir, check, $passes, $fails
expect_fail() {  # expect_fail NAME PATTERN ARGS...: non-zero exit, stderr matches PATTERN
  local name=$1 pattern=$2; shift 2
  local err rc
  err=$("$onyx" "$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -ne 0 ] && grep -qiE -e "$pattern" <<<"$err"; then passes=$((passes + 1))
  else echo "FAIL: $name (exit $rc): $err"; fails=$((fails + 1)); fi
}
hash_of() { sed -n 's/.*"color_hash": "\([0-9a-f]*\)".*/\1/p' "$1"; }

check "help exits 0 and lists render" bash -c "'$onyx' --help | grep -q 'render'"
check "render --help documents --set keys" bash -c "'$onyx' render --help | grep -q 'transparency.variant'"
check "settings lists keys with their values" bash -c "'$onyx' settings | grep -q '^  indirect=none|constant|radiosity (default constant)$'"
check "settings --markdown is the docs table" bash -c "'$onyx' settings --markdown | grep -q '^| \`reflection.depth\` | integer | \`0..8\` | \`2\` |'"
expect_fail "settings: unknown option" "unknown option '--html' for settings" settings --html
expect_fail "no command" "usage" 
expect_fail "unknown command" "unknown command 'rendr'" rendr
expect_fail "unknown option" "unknown option '--bogus'" render --bogus
expect_fail "missing value" "--out expects a value" render --out
expect_fail "zero width" "width = 0" render --width 0
expect_fail "huge height" "height = 20000" render --height 20000
expect_fail "bad tile" "tile_size" render --tile 3
expect_fail "bad hw key" "unknown key 'zbuffers'" render --hw zbuffers=2
expect_fail "bad hw value" "depth_format" render --hw depth_format=fixed7
expect_fail "bad setting" "unknown setting 'transparency.mode'" render --set transparency.mode=x
expect_fail "bad setting value" "transparency.variant" render --set transparency.variant=three-pass
expect_fail "bad extension" "extension must be .png or .exr" render --out "$dir/x.jpg"
expect_fail "too few Z buffers" "2 Z buffers" render --hw depth_buffers=1 --out "$dir/none.png"
check "no file after a refused render" test ! -e "$dir/none.png"
expect_fail "unwritable path" "cannot write" render --out "$dir/no/such/dir/x.png"
check "no partial file left" bash -c "! ls '$dir'/no 2>/dev/null"

"$onyx" render --width 200 --height 150 --out "$dir/a.png" --stats "$dir/a.json" --threads 1 --tile 16 >/dev/null
check "png written" test -s "$dir/a.png"
check "stats written" test -s "$dir/a.json"
for key in time_ms color_hash passes units total; do
  check "stats has $key" grep -q "\"$key\"" "$dir/a.json"
done
check "color_hash is 16 hex digits" bash -c "[[ \$(sed -n 's/.*\"color_hash\": \"\\([0-9a-f]*\\)\".*/\\1/p' '$dir/a.json') =~ ^[0-9a-f]{16}$ ]]"
"$onyx" render --width 200 --height 150 --stats "$dir/b.json" --threads 2 --tile 64 >/dev/null
"$onyx" render --width 200 --height 150 --stats "$dir/c.json" --threads 3 --tile 8 --set transparency.variant=one-pass >/dev/null
check "same hash: threads 1 tile 16 vs threads 2 tile 64" test "$(hash_of "$dir/a.json")" = "$(hash_of "$dir/b.json")"
check "same hash: one-pass variant, threads 3 tile 8" test "$(hash_of "$dir/a.json")" = "$(hash_of "$dir/c.json")"
"$onyx" render --width 64 --height 48 --out "$dir/a.exr" --dump-buffers "$dir/buffers" >/dev/null
check "exr written" test -s "$dir/a.exr"
check "buffer pictures written" test -s "$dir/buffers/color0.png" -a -s "$dir/buffers/depth0.png" -a -s "$dir/buffers/stencil.png"

# The fixed-function stages through the demo.
"$onyx" render --width 96 --height 64 --set demo.lighting=per-pixel --set demo.texture=checker --set demo.fog=linear \
  --out "$dir/lit.png" --stats "$dir/lit.json" >/dev/null
check "lit, textured, fogged render" test -s "$dir/lit.png"
check "lit render counts lighting, texture, fog" bash -c "grep -q '\"samples\": [1-9]' '$dir/lit.json' && grep -q '\"vertices_lit\": [1-9]' '$dir/lit.json'"
expect_fail "missing texture file" "cannot|no such|not" render --set demo.texture="$dir/none.png"
expect_fail "bad lighting setting" "demo.lighting" render --set demo.lighting=phong

# Front-to-back transparency: the TZ buffer needs a third Z buffer; TZ and DZ agree.
expect_fail "TZ with a pinned second Z buffer" "needs 3 Z buffers" render --set transparency.order=front-to-back --hw depth_buffers=2
"$onyx" render --width 96 --height 64 --set transparency.method=ftb-tz --stats "$dir/tz-fit.json" >/dev/null
check "the method's Z buffers without --hw" grep -q '"depth_buffers": 3' "$dir/tz-fit.json"
"$onyx" render --width 96 --height 64 --set transparency.order=front-to-back --hw depth_buffers=3 --stats "$dir/tz.json" >/dev/null
"$onyx" render --width 96 --height 64 --set transparency.order=front-to-back --set transparency.zbuffer=dz --stats "$dir/dz.json" >/dev/null
check "front-to-back TZ and DZ give the same image" test "$(hash_of "$dir/tz.json")" = "$(hash_of "$dir/dz.json")"

# Scenes.
check "scenes lists the bundled scenes" bash -c "'$onyx' scenes | grep -qx bathroom && [ \$('$onyx' scenes | wc -l) -ge 7 ]"
"$onyx" render bathroom --width 80 --height 60 --out "$dir/bath.png" --stats "$dir/bath.json" >/dev/null
check "bathroom renders" test -s "$dir/bath.png"
check "bathroom stats name 4 lights" grep -q '"lights_used": 4' "$dir/bath.json"
expect_fail "unknown scene" "unknown scene 'kitchen'.*bathroom" render kitchen
printf '{"asset":{"version":"2.0"},' > "$dir/broken.gltf"
expect_fail "broken glTF" "broken.gltf" render "$dir/broken.gltf" --out "$dir/broken.png"
check "no image for a broken scene" test ! -e "$dir/broken.png"

# Specular images (chapter 3).
"$onyx" render mirrors --width 96 --height 96 --set reflection.depth=3 --stats "$dir/m.json" --trace "$dir/m.trace" >/dev/null
check "mirrors at depth 3 reports its specular images" grep -q '"specular_image": [1-9]' "$dir/m.json"
check "mirrors stats give three levels" bash -c "grep -o '\"level\": [0-9]' '$dir/m.json' | sort -u | wc -l | grep -qx 3"
"$onyx" replay "$dir/m.trace" --stats "$dir/mr.json" >/dev/null
check "the specular frame replays to the recorded hash" test "$(hash_of "$dir/m.json")" = "$(hash_of "$dir/mr.json")"
expect_fail "depth beyond the stencil bits" "reflection.depth=4.*needs 3 stencil bits" render mirrors --width 32 --height 32 --hw stencil_bits=2 --set reflection.depth=4 --out "$dir/nope.png"
check "no image for a refused depth" test ! -e "$dir/nope.png"
expect_fail "depth out of range" "reflection.depth: expected an integer in 0..8, got '9'" render mirrors --set reflection.depth=9
expect_fail "unknown correction" "refraction.correction: expected none, 4x4 or image" render frosted --set refraction.correction=5x5
expect_fail "translucency without an accumulation buffer" "accumulation" render frosted --width 32 --height 32 --hw accum_format=none
for c in none 4x4 image; do
  "$onyx" render frosted --width 48 --height 48 --set refraction.correction=$c --set translucency.samples=2 --out "$dir/fr-$c.png" >/dev/null
  check "frosted renders with correction $c" test -s "$dir/fr-$c.png"
done

# Shadow volumes (chapter 4).
for m in capped zfail zpass; do
  "$onyx" render shadows --width 96 --height 72 --set shadows.method=$m --stats "$dir/sh-$m.json" >/dev/null
done
check "shadows report their volumes" grep -q '"volumes_built": [1-9]' "$dir/sh-capped.json"
check "shadows report generations measured and predicted" bash -c "grep -q '\"generations\": [1-9]' '$dir/sh-capped.json' && grep -q '\"generations_predicted\": [1-9]' '$dir/sh-capped.json'"
check "capped draws a cap for the camera inside the shade's shadow" grep -q '"caps": [1-9]' "$dir/sh-capped.json"
check "capped and zfail give the same image" test "$(hash_of "$dir/sh-capped.json")" = "$(hash_of "$dir/sh-zfail.json")"
check "zpass without a cap does not" test "$(hash_of "$dir/sh-capped.json")" != "$(hash_of "$dir/sh-zpass.json")"
"$onyx" render shadows --width 96 --height 72 --set shadows.two_sided=on --stats "$dir/sh-two.json" >/dev/null
check "two-sided stencil: the same image" test "$(hash_of "$dir/sh-capped.json")" = "$(hash_of "$dir/sh-two.json")"
check "two-sided stencil saves passes" grep -q '"two_sided_passes_saved": [1-9]' "$dir/sh-two.json"
"$onyx" render mirrors --width 64 --height 64 --set shadows.specular_bounces=2 --stats "$dir/b2.json" >/dev/null
check "two bounces draw light volumes" grep -q '"light_volumes": [1-9]' "$dir/b2.json"
expect_fail "three bounces refused" "shadows.specular_bounces: expected 0, 1 or 2" render mirrors --set shadows.specular_bounces=3
expect_fail "unknown shadow method" "shadows.method: expected capped, zpass or zfail" render shadows --set shadows.method=soft
expect_fail "shadows need more than 2 stencil bits" "2 stencil bits" render shadows --width 32 --height 32 --hw stencil_bits=2

# Chapter 6: lighting models, soft shadows, antialiasing, the indirect term; onyx compare.
for m in blinn phong fit-phong ward; do
  "$onyx" render brdf --width 64 --height 48 --set lighting.model=$m --stats "$dir/lm-$m.json" >/dev/null
done
check "four lighting models, four images" test "$(for m in blinn phong fit-phong ward; do hash_of "$dir/lm-$m.json"; done | sort -u | wc -l)" = 4
check "ward is per pixel by default" grep -q '"per_pixel": true' "$dir/lm-ward.json"
expect_fail "unknown lighting model" "lighting.model: expected blinn, phong, fit-phong or ward" render brdf --set lighting.model=cook
"$onyx" render shadows --width 64 --height 48 --set soft_shadows.samples=4 --set soft_shadows.radius=0.1 --stats "$dir/ss1.json" >/dev/null
"$onyx" render shadows --width 64 --height 48 --set soft_shadows.samples=4 --set soft_shadows.radius=0.1 --stats "$dir/ss2.json" --threads 1 --tile 16 >/dev/null
"$onyx" render shadows --width 64 --height 48 --set soft_shadows.samples=4 --set soft_shadows.radius=0.1 --set seed=9 --stats "$dir/ss3.json" >/dev/null
"$onyx" render shadows --width 64 --height 48 --set soft_shadows.samples=4 --set soft_shadows.radius=0.1 --set soft_shadows.jitter=approx-ratio --stats "$dir/ss4.json" >/dev/null
check "soft shadows accumulate their frames" grep -q '"frames": 4' "$dir/ss1.json"
check "soft shadows: the same seed, the same image (any tiles and threads)" test "$(hash_of "$dir/ss1.json")" = "$(hash_of "$dir/ss2.json")"
check "soft shadows: another seed, another image" test "$(hash_of "$dir/ss1.json")" != "$(hash_of "$dir/ss3.json")"
check "approx-ratio moves stored volumes" grep -q '"volumes_jittered": [1-9]' "$dir/ss4.json"
"$onyx" render shadows --width 64 --height 48 --set aa.samples=4 --set soft_shadows.samples=2 --stats "$dir/aa.json" >/dev/null
check "aa and soft shadows: lcm frames" grep -q '"frames": 4' "$dir/aa.json"
expect_fail "table sizes are named" "2, 3, 4, 5, 6, 8, 9, 12, 16, 24, 32" render shadows --set soft_shadows.samples=7 --set soft_shadows.pattern=table --out "$dir/none2.png"
check "no file after a refused soft render" test ! -e "$dir/none2.png"
expect_fail "soft shadows need the accumulation buffer" "accumulation" render shadows --set soft_shadows.samples=2 --hw accum_format=none
expect_fail "unknown jitter" "soft_shadows.jitter: expected exact, approx or approx-ratio" render shadows --set soft_shadows.jitter=rough
"$onyx" render shadows --width 64 --height 48 --set indirect=radiosity --set radiosity.shots=20 --set radiosity.patch=1.5 \
  --stats "$dir/rad.json" --out "$dir/rad.png" >/dev/null
"$onyx" render shadows --width 64 --height 48 --set indirect=none --stats "$dir/none.json" --out "$dir/none.png" >/dev/null
check "radiosity reports its patches and shots" bash -c "grep -q '\"patches\": [1-9]' '$dir/rad.json' && grep -q '\"shots\": 20' '$dir/rad.json'"
check "indirect none and radiosity differ" test "$(hash_of "$dir/rad.json")" != "$(hash_of "$dir/none.json")"
expect_fail "unknown indirect" "indirect: expected none, constant or radiosity" render shadows --set indirect=photons
expect_fail "unknown radiosity.apply" "radiosity.apply: expected vertex or image" render shadows --set radiosity.apply=both
"$onyx" compare "$dir/rad.png" "$dir/rad.png" > "$dir/same.json"
check "compare: identical images, rmse 0 and psnr null" bash -c "grep -q '\"rmse\": 0' '$dir/same.json' && grep -q '\"psnr\": null' '$dir/same.json'"
"$onyx" compare "$dir/rad.png" "$dir/none.png" --map "$dir/diff.png" --json "$dir/diff.json" >/dev/null 2>&1
check "compare writes the map and the JSON" test -s "$dir/diff.png" -a -s "$dir/diff.json"
check "compare: different images, rmse above 0" bash -c "! grep -q '\"rmse\": 0,' '$dir/diff.json'"
expect_fail "compare needs two images" "compare needs two images" compare "$dir/rad.png"
expect_fail "compare of different sizes" "64x48" compare "$dir/rad.png" "$dir/a.png"

# onyx sweep (chapter 7): a grid against a reference image; bad input refused before rendering.
"$onyx" render mirrors --width 48 --height 40 --set reflection.depth=4 --out "$dir/sref.png" >/dev/null
"$onyx" sweep mirrors --width 48 --height 40 --grid reflection.depth=1,2 --grid shadows.two_sided=off,on --repeat 1 \
  --reference "$dir/sref.png" --reference-ms 1000 --out "$dir/sweep.csv" >/dev/null
check "sweep writes the CSV, figure descriptions and report" test -s "$dir/sweep.csv" -a -s "$dir/sweep.md" -a -s "$dir/sweep_time_error.json" -a -s "$dir/sweep_passes.json"
check "sweep draws no pictures itself (bench/studies/plot.py does)" test ! -e "$dir/sweep_time_error.png" -a ! -e "$dir/sweep_passes.png"
check "sweep figures are figure descriptions" grep -q '"format": "onyx-figure"' "$dir/sweep_time_error.json" "$dir/sweep_passes.json"
check "sweep passes figure: two panels" test "$(grep -c '"kind": "curves"' "$dir/sweep_passes.json")" = 2
check "sweep CSV: a header and four rows" test "$(wc -l < "$dir/sweep.csv")" = 5
check "sweep CSV has the error columns" bash -c "head -1 '$dir/sweep.csv' | grep -q 'rmse,psnr,max_abs,mean_abs,over_share,pareto'"
expect_fail "sweep: a bad grid value" "reflection.depth: expected an integer" sweep mirrors --grid reflection.depth=1,99 --out "$dir/bad.csv"
expect_fail "sweep: a grid without values" "expected KEY=V1,V2" sweep mirrors --grid reflection.depth --out "$dir/bad.csv"
expect_fail "sweep needs --out" "needs --out FILE.csv" sweep mirrors --grid reflection.depth=1,2
expect_fail "sweep: a reference of another size" "48x40" sweep mirrors --width 64 --height 40 --grid reflection.depth=1 --reference "$dir/sref.png" --out "$dir/bad.csv"
check "no CSV after a refused sweep" test ! -e "$dir/bad.csv"
# Sharded (issue 20): three parts merged into the unsharded CSV but for the timing columns.
sweep_args=(mirrors --width 48 --height 40 --grid reflection.depth=1,2 --grid shadows.two_sided=off,on --repeat 1
  --reference "$dir/sref.png" --reference-ms 1000)
for k in 1 2 3; do "$onyx" sweep "${sweep_args[@]}" --shard $k/3 --out "$dir/part-$k.json" >/dev/null; done
"$onyx" sweep merge "$dir/part-3.json" "$dir/part-1.json" "$dir/part-2.json" --out "$dir/merged.csv" >/dev/null
source "$(dirname "$0")/support/untimed_csv.sh"
check "sweep merge: the unsharded CSV but for the timings" diff <(untimed_csv "$dir/sweep.csv") <(untimed_csv "$dir/merged.csv")
check "sweep merge: the report and figures" test -s "$dir/merged.md" -a -s "$dir/merged_passes.json"
expect_fail "sweep --shard: K beyond N" "--shard '4/3': K must be 1..3" sweep "${sweep_args[@]}" --shard 4/3 --out "$dir/bad.json"
expect_fail "sweep --shard: not K/N" "expected K/N" sweep "${sweep_args[@]}" --shard 2 --out "$dir/bad.json"
expect_fail "sweep --shard: more shards than combinations" "would leave a shard empty" sweep "${sweep_args[@]}" --shard 1/5 --out "$dir/bad.json"
expect_fail "sweep --shard writes a part" "--out PART.json" sweep "${sweep_args[@]}" --shard 1/3 --out "$dir/bad.csv"
expect_fail "sweep --shard needs a reference image" "needs --reference" sweep mirrors --grid reflection.depth=1,2 --shard 1/2 --out "$dir/bad.json"
expect_fail "sweep merge: a missing shard" "shard 2/3 is missing" sweep merge "$dir/part-1.json" "$dir/part-3.json" --out "$dir/bad.csv"
expect_fail "sweep merge: a duplicated shard" "shard 1/3 is given twice" sweep merge "$dir/part-1.json" "$dir/part-1.json" "$dir/part-2.json" "$dir/part-3.json" --out "$dir/bad.csv"
"$onyx" sweep "${sweep_args[@]}" --set lighting.per_pixel=on --shard 2/3 --out "$dir/other-2.json" >/dev/null
expect_fail "sweep merge: parts of different sweeps" "different sweeps: their settings differ" sweep merge "$dir/part-1.json" "$dir/other-2.json" "$dir/part-3.json" --out "$dir/bad.csv"
expect_fail "sweep merge needs parts" "needs the parts" sweep merge --out "$dir/bad.csv"
check "no CSV or part after a refused shard or merge" test ! -e "$dir/bad.csv" -a ! -e "$dir/bad.json" -a ! -e "$dir/bad.md"

# onyx reference, compare and sweep on the four scenes of issue 9.
for sc in bathroom mirrors glass-stack shadows; do
  "$onyx" reference $sc --width 40 --height 32 --out "$dir/ref-$sc.exr" --stats "$dir/ref-$sc.json" >/dev/null
  check "reference $sc written" test -s "$dir/ref-$sc.exr"
  "$onyx" render $sc --width 40 --height 32 --out "$dir/onyx-$sc.png" >/dev/null
  "$onyx" compare "$dir/onyx-$sc.png" "$dir/ref-$sc.exr" --json "$dir/cmp-$sc.json" >/dev/null
  check "compare $sc against its reference" grep -q '"rmse"' "$dir/cmp-$sc.json"
  "$onyx" sweep $sc --width 40 --height 32 --repeat 1 --grid lighting.per_pixel=off,on --reference-spp 1 \
    --out "$dir/sw-$sc.csv" >/dev/null
  check "sweep $sc with its own reference" test -s "$dir/sw-$sc.csv" -a -s "$dir/sw-${sc}_reference.exr" -a -s "$dir/sw-$sc.md"
done
check "the reference reports its rays" grep -q '"rays"' "$dir/ref-mirrors.json"
expect_fail "reference: spp out of range" "spp" reference mirrors --spp 0 --out "$dir/none3.exr"
check "no file after a refused reference" test ! -e "$dir/none3.exr"
expect_fail "sweep: both references" "not both" sweep mirrors --grid reflection.depth=1 --reference "$dir/sref.png" --reference-spp 1 --out "$dir/bad.csv"

# Traces: record, replay to the same hash, step through passes, refuse a too-small budget.
"$onyx" render --width 96 --height 64 --trace "$dir/demo.trace" --stats "$dir/t.json" >/dev/null
check "trace written" test -s "$dir/demo.trace"
check "no partial trace left" test ! -e "$dir/demo.trace.partial"
"$onyx" replay "$dir/demo.trace" --stats "$dir/r.json" --dump-passes "$dir/passes" --threads 2 --tile 16 >/dev/null
check "replay gives the recorded hash" test "$(hash_of "$dir/t.json")" = "$(hash_of "$dir/r.json")"
check "pass pictures written" bash -c "ls '$dir/passes' | grep -q '^000-clear-clear.color.png$' && ls '$dir/passes' | grep -q 'transparency-layer_1_colour.stencil.png'"
expect_fail "replay under 1 stencil bit names the call" "demo.trace:[0-9]+: require: .*4 stencil bits" replay "$dir/demo.trace" --hw stencil_bits=1
expect_fail "replay of a missing file" "cannot read trace" replay "$dir/none.trace"
head -c 300 "$dir/demo.trace" > "$dir/cut.trace"
expect_fail "truncated trace" "cut.trace:[0-9]+" replay "$dir/cut.trace"
expect_fail "replay without a file" "needs a trace file" replay
expect_fail "render-only option refused by replay" "unknown option '--set' for replay" replay "$dir/demo.trace" --set a=b

# Legal files that draw nothing are said to (issue 17): an empty scene, a camera that sees nothing.
printf '{"asset":{"version":"2.0"}}' > "$dir/empty.gltf"
check "an empty scene warns" bash -c "'$onyx' render '$dir/empty.gltf' --width 16 --height 16 2>&1 >/dev/null | grep -q 'nothing to draw'"
check "a camera that sees nothing warns" bash -c "'$onyx' render plain/two-cameras --set camera.position=0,10,0 --set camera.target=0,20,0 --width 32 --height 24 --stats '$dir/blind.json' 2>&1 >/dev/null | grep -q 'the camera sees nothing' && grep -q 'the camera sees nothing' '$dir/blind.json'"
check "a plain scene's warnings in --stats" bash -c "'$onyx' render plain/animated --width 32 --height 24 --stats '$dir/anim.json' >/dev/null 2>&1 && grep -q 'morph targets are not applied' '$dir/anim.json'"

echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
