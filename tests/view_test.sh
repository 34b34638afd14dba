#!/usr/bin/env bash
# onyx view, the window, under Xvfb (started here with xvfb-run): scripted sessions whose
# screenshots of the image area equal `onyx render` with the arguments the session reports
# (navigation, settings, the clipping surface dragged, a scene camera), the exposure kept while the
# camera moves and metered again on M, the window at the camera's aspect, and whose pass browser
# pictures equal --dump-passes'; and the failures that need no display (a bad script line names
# FILE:LINE; no display is a clear error).
#   tests/view_test.sh ONYX
set -euo pipefail
onyx=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "view_test: FAIL: $*" >&2; exit 1; }
command -v xvfb-run >/dev/null || fail "xvfb-run is missing (tools/run installs xvfb and xauth)"

# The window's display: its own Xvfb server, large enough for the window (image + panel). Under
# the sanitizer build the window's process runs without LeakSanitizer: SDL2's D-Bus connection
# and Mesa's GL driver (unloaded at SDL_Quit, so its frames have no module to suppress by) leave
# allocations at exit. AddressSanitizer's other checks stay on, and view_test (the Session, all
# of the viewer but the window) runs with leak checking.
view() {
  ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    xvfb-run -a -s "-screen 0 1600x1200x24" "$onyx" view "$@"
}

# Two images are identical, pixel for pixel.
same() {  # same A B WHAT
  local json
  json=$("$onyx" compare "$1" "$2") || fail "$3: onyx compare failed"
  grep -q '"max_abs": 0.0' <<<"$json" || fail "$3: the images differ: $json"
}

# onyx render with the arguments a session's `command` wrote.
render_as() {  # render_as ARGS_FILE OUT [more args]
  local args=() line
  while IFS= read -r line; do args+=("$line"); done <"$1"
  shift
  "$onyx" render "${args[@]}" "$@" >/dev/null
}

# ---- without a display ----
"$onyx" view --help | grep -q -- "--script FILE" || fail "view --help does not list --script"
printf 'wait\nscreenshot a.png\ndrag left 1 2\n' >"$dir/bad.view"
if DISPLAY= "$onyx" view mirrors --script "$dir/bad.view" 2>"$dir/err"; then fail "a bad script line was accepted"; fi
grep -q "$dir/bad.view:3: expected 'drag" "$dir/err" || fail "the bad line is not named: $(cat "$dir/err")"
printf 'wait\n' >"$dir/ok.view"
status=0
env -u DISPLAY -u WAYLAND_DISPLAY SDL_VIDEODRIVER=x11 "$onyx" view mirrors --script "$dir/ok.view" 2>"$dir/err" || status=$?
[ "$status" -eq 1 ] || fail "no display: exit $status, expected 1"
grep -q "needs a display" "$dir/err" || fail "no display: the message does not say so: $(cat "$dir/err")"
if "$onyx" view no-such-scene --script "$dir/ok.view" 2>"$dir/err"; then fail "an unknown scene was accepted"; fi
grep -q "unknown scene 'no-such-scene'" "$dir/err" || fail "unknown scene: $(cat "$dir/err")"

# ---- navigation and settings: the converged picture is onyx render's ----
cat >"$dir/walk.view" <<EOF
set reflection.depth=3
drag left 80 60 120 70
key w 3
drag right 80 60 90 55 4
scroll 1
wait
screenshot $dir/walk.png
command $dir/walk.args
stats $dir/walk.json
EOF
view mirrors --width 160 --height 120 --samples 4 --script "$dir/walk.view" || fail "the walk session failed"
grep -q "camera.position=" "$dir/walk.args" || fail "the walk did not move the camera: $(cat "$dir/walk.args")"
grep -q "aa.samples=4" "$dir/walk.args" || fail "--samples 4 is not aa.samples=4"
render_as "$dir/walk.args" --out "$dir/walk-render.png"
same "$dir/walk.png" "$dir/walk-render.png" "mirrors after orbit, walk, look and zoom"
grep -q '"frames_timed"' "$dir/walk.json" || fail "stats JSON"

# ---- the clipping surface dragged, in its transparent mode (chapter 8) ----
cat >"$dir/clip.view" <<EOF
key c
drag left 60 40 75 50
set clip.mode=transparent
wait
screenshot $dir/clip.png
command $dir/clip.args
EOF
view clip-probe --width 120 --height 90 --samples 1 --script "$dir/clip.view" || fail "the clip session failed"
grep -q "clip.offset=" "$dir/clip.args" || fail "the drag did not move the clip surface: $(cat "$dir/clip.args")"
render_as "$dir/clip.args" --out "$dir/clip-render.png"
same "$dir/clip.png" "$dir/clip-render.png" "clip-probe with its clip surface dragged"

# ---- a scene camera ----
plain=$(dirname "$0")/../scenes/data/plain/two-cameras.gltf
cat >"$dir/cam.view" <<EOF
camera 1
wait
screenshot $dir/cam.png
command $dir/cam.args
EOF
view "$plain" --width 96 --height 72 --samples 1 --script "$dir/cam.view" || fail "the camera session failed"
render_as "$dir/cam.args" --out "$dir/cam-render.png"
same "$dir/cam.png" "$dir/cam-render.png" "two-cameras through camera 1"
"$onyx" render "$plain" --width 96 --height 72 --camera 1 --out "$dir/cam-cli.png" >/dev/null
same "$dir/cam.png" "$dir/cam-cli.png" "two-cameras: the window's camera 1 and --camera 1"

# ---- the exposure: metered once, kept while the camera moves; M meters again ----
cat >"$dir/exp.view" <<EOF
wait
drag left 80 60 120 70
wait
key w 3
wait
drag left 80 60 40 50
wait
stats $dir/exp.json
screenshot $dir/exp.png
command $dir/exp.args
key m
wait
stats $dir/exp-m.json
screenshot $dir/exp-m.png
command $dir/exp-m.args
EOF
view mirrors --width 160 --height 120 --samples 1 --script "$dir/exp.view" >/dev/null || fail "the exposure session failed"
# Every frame of the moving camera at the first view's exposure; metering again gives the moved
# view's, which onyx render meters (auto) from the same camera.
awk '/^lighting.exposure=/ { held = ""; next } held != "" { print held; held = "" } /^--set$/ { held = $0; next } { print }' \
  "$dir/exp.args" >"$dir/exp-auto.args"
grep -q '^lighting.exposure=' "$dir/exp.args" && ! grep -q 'exposure' "$dir/exp-auto.args" ||
  fail "the command pins no exposure, or the pin was not taken out: $(cat "$dir/exp.args")"
render_as "$dir/exp-auto.args" --out "$dir/exp-auto.png" --stats "$dir/exp-auto.json"
python3 - "$dir/exp.json" "$dir/exp-m.json" "$dir/exp-auto.json" <<'PY' || fail "the exposure moved with the camera"
import json, sys
moving, metered, auto = (json.load(open(p)) for p in sys.argv[1:])
e = moving["frame_exposures"]
assert len(e) >= 4 and len(set(e)) == 1, e
assert moving["exposure_auto"] and moving["exposure"] == e[0], moving
assert metered["exposure"] != moving["exposure"], "the moved view should meter otherwise for this test to mean something"
assert metered["frame_exposures"][-1] == metered["exposure"] == auto["illumination"]["exposure"], (metered, auto["illumination"])
PY
render_as "$dir/exp.args" --out "$dir/exp-render.png"
same "$dir/exp.png" "$dir/exp-render.png" "mirrors moved, at the first view's exposure"
render_as "$dir/exp-m.args" --out "$dir/exp-m-render.png"
same "$dir/exp-m.png" "$dir/exp-m-render.png" "mirrors metered again"
same "$dir/exp-m.png" "$dir/exp-auto.png" "mirrors metered again and onyx render's auto exposure"

# ---- the window's shape: the camera's aspectRatio where no size is given ----
printf 'wait\nscreenshot %s\ncommand %s\n' "$dir/wide.png" "$dir/wide.args" >"$dir/wide.view"
view "$plain" --samples 1 --script "$dir/wide.view" >"$dir/wide.out" || fail "the aspect session failed"
grep -q "the image is 640x360, the aspectRatio 1.778 of camera 'Camera'" "$dir/wide.out" ||
  fail "the terminal line does not say the camera's aspect: $(cat "$dir/wide.out")"
"$onyx" render "$plain" --width 640 --out "$dir/wide-cli.png" >/dev/null
same "$dir/wide.png" "$dir/wide-cli.png" "two-cameras at its camera's aspect and onyx render --width 640"
printf 'wait\n' >"$dir/square.view"
view "$plain" --width 96 --height 96 --samples 1 --script "$dir/square.view" >"$dir/square.out" ||
  fail "the square session failed"
grep -q "note: camera 'Camera' has aspectRatio 1.778; the image's 96x96 is used" "$dir/square.out" ||
  fail "a size given whole: no note: $(cat "$dir/square.out")"

# ---- the pass browser: its pictures are --dump-passes' ----
cat >"$dir/pass.view" <<EOF
pass 2
screenshot $dir/p2-color.png
buffer stencil
screenshot $dir/p2-stencil.png
pass 6
screenshot $dir/p6-stencil.png
buffer color
screenshot $dir/p6-color.png
pixel 40 30
command $dir/pass.args
EOF
view shadows --width 96 --height 72 --samples 1 --script "$dir/pass.view" || fail "the pass session failed"
render_as "$dir/pass.args" --dump-passes "$dir/dump"
for n in 2 6; do
  num=$(printf '%03d' "$n")
  color=$(ls "$dir/dump/$num"-*.color.png 2>/dev/null | head -1)
  stencil=$(ls "$dir/dump/$num"-*.stencil.png 2>/dev/null | head -1)
  [ -n "$color" ] && [ -n "$stencil" ] || fail "--dump-passes wrote no pass $num"
  same "$dir/p$n-color.png" "$color" "pass $n's colour buffer"
  same "$dir/p$n-stencil.png" "$stencil" "pass $n's stencil planes"
done
# A pass past the last is an error naming the count.
printf 'pass 100000\n' >"$dir/far.view"
if view shadows --width 96 --height 72 --samples 1 --script "$dir/far.view" 2>"$dir/err"; then
  fail "pass 100000 was accepted"
fi
grep -q "far.view:1: pass 100000: the frame has" "$dir/err" || fail "pass past the last: $(cat "$dir/err")"
echo "view_test: all passed"
