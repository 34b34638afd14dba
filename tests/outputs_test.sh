#!/usr/bin/env bash
# The outputs of the onyx commands (io/output_file.hpp) as a user meets them: JSON streamed to
# standard output, a FIFO and a link left what they are, a full device or a failed write of a
# temporary failing the command with the path and the reason and leaving no output of it at all,
# two outputs that are one file refused before rendering.
# The devices are private copies (mknod, as root) so that no test can replace the machine's
# /dev/full; without mknod the machine's own is used.
set -u
onyx=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")  # absolute: the test works in $dir
source "$(dirname "$0")/support/check.sh"  # $dir, check, $passes, $fails
expect_fail() {  # expect_fail NAME PATTERN ARGS...: exit 1, stderr matches PATTERN
  local name=$1 pattern=$2; shift 2
  local err rc
  err=$("$onyx" "$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -eq 1 ] && grep -qE -e "$pattern" <<<"$err"; then passes=$((passes + 1))
  else echo "FAIL: $name (exit $rc): $err"; fails=$((fails + 1)); fi
}
cd "$dir" || exit 1
small=(--width 32 --height 24)
full=$dir/full
mknod "$full" c 1 7 2>/dev/null || full=/dev/full

# Standard output: the JSON alone on stdout (the summary goes to stderr), parseable.
parses() { python3 -c 'import json, sys; json.load(sys.stdin)'; }
check "--stats - streams JSON" bash -c "$(declare -f parses); '$onyx' render ${small[*]} --stats - 2>/dev/null | parses"
check "--stats /dev/stdout streams JSON" \
  bash -c "$(declare -f parses); '$onyx' render ${small[*]} --stats /dev/stdout 2>/dev/null | parses"
check "the summary goes to stderr then" bash -c "'$onyx' render ${small[*]} --stats - 2>&1 >/dev/null | grep -q color_hash"
"$onyx" render "${small[@]}" --trace - --out "$dir/t.png" >"$dir/stdout.trace" 2>/dev/null
check "--trace - streams the trace" bash -c "head -1 '$dir/stdout.trace' | grep -qx 'onyx-trace 1'"
check "and replays" bash -c "'$onyx' replay '$dir/stdout.trace' >/dev/null"
check "compare --json - prints the JSON once" \
  bash -c "$(declare -f parses); '$onyx' compare '$dir/t.png' '$dir/t.png' --json - | parses"

# A FIFO is written, not replaced; a link is followed and stays a link.
mkfifo "$dir/fifo"
timeout 60 cat "$dir/fifo" >"$dir/from_fifo.json" &  # (a writer that never comes ends it)
"$onyx" render "${small[@]}" --stats "$dir/fifo" >/dev/null
wait
check "a FIFO stays a FIFO" test -p "$dir/fifo"
check "and its reader got the JSON" bash -c "$(declare -f parses); parses <'$dir/from_fifo.json'"
echo old >"$dir/real.json"
ln -s real.json "$dir/link.json"
"$onyx" render "${small[@]}" --stats "$dir/link.json" >/dev/null
check "a link stays a link" test -L "$dir/link.json"
check "and its target is replaced" bash -c "$(declare -f parses); parses <'$dir/real.json'"

# A full device: the command fails naming it and the reason; its other outputs are not written.
expect_fail "full device" "cannot write '$full': No space left on device" \
  render "${small[@]}" --out "$dir/full.png" --stats "$full"
check "no image beside a failed --stats" test ! -e "$dir/full.png"
check "the device is still a device" test -c "$full"
expect_fail "full device, --trace" "cannot write '$full': No space left on device" \
  render "${small[@]}" --trace "$full" --stats "$dir/full.json"
check "no stats beside a failed --trace" test ! -e "$dir/full.json"

# A temporary whose write fails (the file size limit: EFBIG, as a full disk gives ENOSPC): the
# command fails, the files already there keep their content, no temporary is left.
echo old >"$dir/big.png"
echo old >"$dir/big.json"
err=$( (trap '' XFSZ; ulimit -f 8; "$onyx" render --width 512 --height 512 --out "$dir/big.png" --stats "$dir/big.json") 2>&1 >/dev/null)
rc=$?
check "a failed write fails the command" test $rc -eq 1
check "naming the file and the reason" grep -qF "cannot write '$dir/big.png': File too large" <<<"$err"
check "the old image is kept" test "$(cat "$dir/big.png")" = old
check "the old stats are kept" test "$(cat "$dir/big.json")" = old
check "no temporary left" bash -c "! ls '$dir' | grep -q partial"

# A failed output after --dump-buffers and --dump-passes: no pictures, no folders.
expect_fail "dumps with a failed --stats" "cannot write '$full'" \
  render "${small[@]}" --dump-buffers "$dir/buffers" --dump-passes "$dir/passes" --stats "$full"
check "no --dump-buffers folder" test ! -e "$dir/buffers"
check "no --dump-passes folder" test ! -e "$dir/passes"
expect_fail "replay: dumps with a failed --stats" "cannot write '$full'" \
  replay "$dir/stdout.trace" --dump-passes "$dir/rpasses" --stats "$full"
check "no replay --dump-passes folder" test ! -e "$dir/rpasses"

# Two outputs that are one file: refused before rendering (no summary line, nothing written).
expect_fail "--stats and --out one file" "--out 'o.png' and --stats 'o.png' name the same file" \
  render "${small[@]}" --stats o.png --out o.png
check "nothing written for it" test ! -e o.png
expect_fail "--stats through a link to --trace" "--stats '$dir/link.json' and --trace '$dir/real.json' are the same file" \
  render "${small[@]}" --trace "$dir/real.json" --stats "$dir/link.json"
expect_fail "- and /dev/fd/1" "--stats '-' and --trace '/dev/fd/1'" render "${small[@]}" --stats - --trace /dev/fd/1
expect_fail "compare: --map and --signed one file" "--map '.*' and --signed '.*' name the same file" \
  compare "$dir/t.png" "$dir/t.png" --map "$dir/m.png" --signed "$dir/m.png"
expect_fail "a directory" "'$dir' is a directory" render "${small[@]}" --stats "$dir"
expect_fail "a missing folder" "the directory '$dir/no/such' does not exist" render "${small[@]}" --stats "$dir/no/such/s.json"
check "refusals print no render summary" bash -c "! '$onyx' render ${small[*]} --stats o.json --out o.json 2>&1 | grep -q color_hash"

echo "outputs_test: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
