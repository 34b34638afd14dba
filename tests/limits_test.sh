#!/usr/bin/env bash
# The command line's limits (issue 17): the memory budget (--max-memory) refuses before anything
# is allocated, trace lines, words and non-regular inputs are read within their limits, a --set
# key that what is rendered does not read is a warning (an error under --strict), and a repeated
# option is an error. Each case here failed (or ran to std::bad_alloc) before. No timing.
set -u
onyx=$1
source "$(dirname "$0")/support/check.sh"  # $dir, check, $passes, $fails
# expect_fail NAME STATUS PATTERN ARGS...: exit STATUS, stderr matches PATTERN (extended regex)
expect_fail() {
  local name=$1 status=$2 pattern=$3; shift 3
  local err rc
  err=$("$onyx" "$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -eq "$status" ] && grep -qE -e "$pattern" <<<"$err" && ! grep -q "internal error" <<<"$err"; then
    passes=$((passes + 1))
  else echo "FAIL: $name (exit $rc): ${err:0:600}"; fails=$((fails + 1)); fi
}
# expect_warning NAME PATTERN ARGS...: exit 0, stderr matches PATTERN
expect_warning() {
  local name=$1 pattern=$2; shift 2
  local err rc
  err=$("$onyx" "$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -eq 0 ] && grep -qE -e "$pattern" <<<"$err"; then passes=$((passes + 1))
  else echo "FAIL: $name (exit $rc): ${err:0:600}"; fails=$((fails + 1)); fi
}
# expect_quiet NAME ARGS...: exit 0, no warning
expect_quiet() {
  local name=$1; shift
  local err rc
  err=$("$onyx" "$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -eq 0 ] && ! grep -q "warning" <<<"$err"; then passes=$((passes + 1))
  else echo "FAIL: $name (exit $rc): ${err:0:600}"; fails=$((fails + 1)); fi
}
hw_line() {  # hw_line W H: a trace's hw line, every key
  echo "hw width=$1 height=$2 color_format=rgba8 color_buffers=2 depth_buffers=2 depth_format=fixed24 stencil_bits=8 accum_format=int16 subpixel_bits=8 tile_size=64 threads=1 max_shininess=128"
}

# ---- the memory budget ----
# 16384x16384 with four RGBA32F colour buffers is 24.5 GiB of buffers (25.2 GiB with the image
# read back and converted for --out): refused at once, naming the estimate, the budget and what
# to change; nothing written (it used to allocate 9.5 GB in 36 s and end in std::bad_alloc).
expect_fail "budget: a huge float framebuffer is refused" 1 \
  "the framebuffer needs 25.2 GiB \(16384x16384: 4 colour buffers \(rgba32f, 4 GiB each\).*but --max-memory is 1 GiB; lower --width/--height.*raise --max-memory" \
  render --width 16384 --height 16384 --hw color_format=rgba32f --hw color_buffers=4 --max-memory 1G --out "$dir/huge.png"
check "budget: no image after the refusal" test ! -e "$dir/huge.png"
expect_fail "budget: --dump-passes counts its second framebuffer" 1 "a second framebuffer for --dump-passes" \
  render --width 2048 --height 2048 --max-memory 160M --dump-passes "$dir/passes"
expect_fail "budget: a bad size" 2 "--max-memory expects a size.*got '12x'" render --max-memory 12x
expect_fail "budget: a glTF scene beyond what the framebuffer leaves" 1 \
  "the scene needs about .* more than the memory budget" render plain/glass-slab --width 16 --height 16 --tile 64 --max-memory 120K
expect_fail "budget: zero" 2 "--max-memory expects a size" render --max-memory 0
check "help states the default budget" bash -c "'$onyx' --help | grep -A2 -- '--max-memory SIZE' | grep -q 'default 50% of the'"
"$onyx" render --width 64 --height 48 --max-memory 64M --stats "$dir/small.json" >/dev/null
check "budget: a frame within it renders" test -s "$dir/small.json"
expect_fail "budget: reference's image" 1 "the reference image needs.*but --max-memory is 1 MiB" \
  reference mirrors --width 1024 --height 1024 --max-memory 1M --out "$dir/ref.exr"
expect_fail "budget: sweep's framebuffer" 1 "the sweep's framebuffer needs.*but --max-memory is 1 MiB" \
  sweep mirrors --width 1024 --height 1024 --grid reflection.depth=1,2 --max-memory 1M --out "$dir/sw.csv"

# A 400-byte trace whose hw line asks for 16384x16384 (7.5 GiB of buffers): refused before the
# Context exists; replayed under --hw overrides that fit.
{ echo "onyx-trace 1"; hw_line 16384 16384; echo "clear 15"; echo "end"; } > "$dir/big.trace"
expect_fail "budget: a trace's framebuffer" 1 "the trace's framebuffer needs 7.5 GiB \(16384x16384.*but --max-memory is 2 GiB; replay it at a smaller size" \
  replay "$dir/big.trace" --max-memory 2G
check "budget: the same trace at 64x64 replays" "$onyx" replay "$dir/big.trace" --max-memory 2G --hw width=64 --hw height=64 --stats "$dir/big.json"

# ---- trace lines, words, non-regular inputs ----
# A draw of 300,000 vertices in one 1.8 MB line: beyond the budget the line is refused while it
# is read, or the call once its count is known (the arrays, before they are allocated); within
# the budget it replays.
{ echo "onyx-trace 1"; hw_line 8 8; printf 'draw_triangles 300000 0 0 0'
  head -c 900000 /dev/zero | tr '\0' '0' | sed 's/0/ 0/g'; echo " 0"; echo "end"; } > "$dir/long.trace"
expect_fail "trace: a line beyond the budget" 1 "long.trace:3: the line is longer than what --max-memory \(1 MiB\) leaves beside the framebuffer" \
  replay "$dir/long.trace" --max-memory 1M
expect_fail "trace: a count whose arrays exceed the budget" 1 "long.trace:3: draw_triangles: the call needs .* 300000 vertices of 3 floats\) but --max-memory \(8 MiB\) leaves" \
  replay "$dir/long.trace" --max-memory 8M
check "trace: the long line within the budget replays" "$onyx" replay "$dir/long.trace" --max-memory 100M --stats "$dir/long.json"
{ echo "onyx-trace 1"; hw_line 8 8; printf 'begin_pass scene x'; head -c 70000 /dev/zero | tr '\0' 'a'; echo; echo "end"; } > "$dir/word.trace"
expect_fail "trace: a word beyond 64 KiB" 1 "word.trace:3: the word 'xaaaa.*\(70001 characters\)' is longer than 65536 bytes, the most a trace word may have" \
  replay "$dir/word.trace"
# /dev/zero is one endless line: refused at the header line's limit (it used to grow without bound).
expect_fail "trace: /dev/zero" 1 "/dev/zero:1: the line is longer than 64 KiB, the most the header line may have" replay /dev/zero
# A pipe that never ends is read up to the budget in all.
err=$({ echo "onyx-trace 1"; hw_line 8 8; yes 'clear 1'; } | "$onyx" replay /dev/stdin --max-memory 1M 2>&1 >/dev/null); rc=$?
if [ $rc -eq 1 ] && grep -q 'the trace is longer than --max-memory (1 MiB) (it is not a regular file' <<<"$err"; then
  passes=$((passes + 1))
else echo "FAIL: trace: an endless pipe is read up to the budget (exit $rc): ${err:0:600}"; fails=$((fails + 1)); fi

# ---- settings that do not apply ----
expect_warning "settings: demo.* on a scene warns" \
  "onyx render: warning: --set demo.wireframe is read by the demo \(onyx render without a scene\), not by the scenes.*--strict makes this an error" \
  render brdf --width 16 --height 16 --set demo.wireframe=on
expect_fail "settings: demo.* on a scene fails with --strict" 2 "--set demo.wireframe is read by the demo" \
  render brdf --width 16 --height 16 --set demo.wireframe=on --strict --out "$dir/strict.png"
check "settings: no image after --strict refused" test ! -e "$dir/strict.png"
expect_warning "settings: a scene's key on the demo warns" "warning: --set shadows.method is read by the scenes.*not by the demo" \
  render --width 16 --height 16 --set shadows.method=zfail
expect_warning "settings: reference.* on render warns" "warning: --set reference.glossy is read by onyx reference, not by the scenes" \
  render mirrors --width 16 --height 16 --set reference.glossy=on
expect_warning "settings: demo.* on reference warns" "onyx reference: warning: --set demo.fog is read by the demo" \
  reference mirrors --width 8 --height 8 --set demo.fog=linear --out "$dir/r.exr"
expect_fail "settings: a scene's key the reference does not read, --strict" 2 "--set shadows.method is read by the scenes .*not by onyx reference" \
  reference mirrors --width 8 --height 8 --set shadows.method=zfail --strict --out "$dir/r2.exr"
expect_warning "settings: a sweep's grid key the scenes do not read" "onyx sweep: warning: --set demo.wireframe" \
  sweep mirrors --width 16 --height 16 --repeat 1 --grid demo.wireframe=off,on --out "$dir/sw2.csv"
expect_quiet "settings: a key what is rendered reads: no warning" render --width 16 --height 16 --set transparency.method=btf1
expect_quiet "settings: a scene key the reference reads: no warning" reference mirrors --width 8 --height 8 --set lighting.model=phong --out "$dir/r3.exr"
expect_warning "settings: the frame's recursion depth is not the reference's" \
  "onyx reference: warning: --set reflection.depth is read by the scenes .*not by onyx reference" \
  reference mirrors --width 8 --height 8 --set reflection.depth=1 --out "$dir/r4.exr"
expect_fail "settings: reference.depth out of range" 1 "reference.depth: expected auto or an integer in 0..128, got '129'" \
  reference mirrors --width 8 --height 8 --set reference.depth=129 --out "$dir/r5.exr"
expect_warning "sweep: a swept key the reference reads is named" \
  "onyx sweep: warning: --grid lighting.model changes the reference too.*\(lighting.model=blinn\)" \
  sweep shadows --width 16 --height 16 --repeat 1 --grid lighting.model=blinn,phong --reference-spp 1 --out "$dir/sw3.csv"
expect_quiet "sweep: a reference key in the base settings of a sweep with --reference-spp: no warning" \
  sweep mirrors --width 16 --height 16 --repeat 1 --set reference.depth=2 --grid reflection.depth=1,3 --reference-spp 1 --out "$dir/sw5.csv"
expect_warning "sweep: a reference key in the base without --reference-spp" "onyx sweep: warning: --set reference.depth is read by onyx reference, not by the scenes" \
  sweep mirrors --width 16 --height 16 --repeat 1 --set reference.depth=2 --grid reflection.depth=1,3 --out "$dir/sw6.csv"
expect_warning "sweep: a reference key swept (it never reaches the reference)" "onyx sweep: warning: --set reference.depth is read by onyx reference, not by the scenes" \
  sweep mirrors --width 16 --height 16 --repeat 1 --grid reference.depth=2,auto --reference-spp 1 --out "$dir/sw7.csv"
expect_quiet "sweep: a swept key of the frame's alone: no warning" \
  sweep mirrors --width 16 --height 16 --repeat 1 --grid reflection.depth=1,3 --reference-spp 1 --out "$dir/sw4.csv"

# ---- repeated options ----
expect_fail "repeated --width" 2 "--width is given twice; give it once" render --width 8 --width 9
expect_fail "repeated --out" 2 "--out is given twice" render --width 8 --height 8 --out "$dir/a.png" --out "$dir/b.png"
check "no image after a repeated --out" test ! -e "$dir/a.png" -a ! -e "$dir/b.png"
expect_fail "repeated --alpha" 2 "--alpha is given twice" render --alpha --alpha
expect_fail "the same --set key twice" 2 "--set transparency.variant is given twice \('one-pass', then 'two-pass'\); give each key once" \
  render --set transparency.variant=one-pass --set transparency.variant=two-pass
expect_fail "--hw width and --width" 2 "--hw width=8 and --width 9 both set the hardware's width" render --hw width=8 --width 9
expect_fail "the same --hw key twice" 2 "--hw tile_size=16 and --tile 32 both set the hardware's tile_size" render --hw tile_size=16 --tile 32
expect_fail "replay: repeated --stats" 2 "--stats is given twice" replay "$dir/big.trace" --stats "$dir/x.json" --stats "$dir/y.json"
expect_fail "replay: the same --hw key twice" 2 "--hw width=8 and --hw width=9 both set" replay "$dir/big.trace" --hw width=8 --hw width=9
expect_fail "sweep: the same --grid key twice" 2 "--grid reflection.depth is given twice" \
  sweep mirrors --grid reflection.depth=1 --grid reflection.depth=2 --out "$dir/sw3.csv"
expect_fail "sweep: repeated --repeat" 2 "--repeat is given twice" sweep mirrors --grid reflection.depth=1 --repeat 1 --repeat 2 --out "$dir/sw4.csv"
expect_fail "reference: repeated --spp" 2 "--spp is given twice" reference mirrors --spp 1 --spp 2 --out "$dir/r4.exr"
expect_fail "compare: repeated --map" 2 "--map is given twice" compare "$dir/a.png" "$dir/b.png" --map "$dir/m1.png" --map "$dir/m2.png"
check "repeatable options still repeat" "$onyx" render --width 16 --height 16 --hw stencil_bits=8 --hw depth_buffers=2 \
  --set transparency.max_iterations=4 --set transparency.shrink=off --stats "$dir/rep.json"

echo "$passes passed, $fails failed"
[ $fails -eq 0 ]
