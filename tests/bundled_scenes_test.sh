#!/usr/bin/env bash
# Every bundled scene (scenes/data/*.gltf) through the command line at 64x48: `onyx render NAME`
# with its trace recorded, then `onyx replay` of the trace to the same colour hash. .ci/run runs
# it in the sanitizer build too, so each scene's whole path (glTF loading, every technique it
# turns on, the trace writer and parser) runs under ASan and UBSan.
set -u
onyx=$1
data=$2
source "$(dirname "$0")/support/check.sh"  # $dir, check, $passes, $fails
hash_of() { sed -n 's/.*"color_hash": "\([0-9a-f]*\)".*/\1/p' "$1"; }
n=0
for f in "$data"/*.gltf; do
  name=$(basename "$f" .gltf)
  n=$((n + 1))
  check "$name renders" "$onyx" render "$name" --width 64 --height 48 --out "$dir/$name.png" \
    --stats "$dir/$name.json" --trace "$dir/$name.trace"
  check "$name: its trace replays" "$onyx" replay "$dir/$name.trace" --stats "$dir/$name-replay.json"
  check "$name: the replay's hash is the render's" test -n "$(hash_of "$dir/$name.json")" -a \
    "$(hash_of "$dir/$name.json")" = "$(hash_of "$dir/$name-replay.json")"
done
check "the bundled scenes are there" test "$n" -ge 7
echo "$passes passed, $fails failed ($n scenes)"
[ $fails -eq 0 ]
