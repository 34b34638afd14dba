#!/usr/bin/env bash
# The pictures of docs/plain (issue 23): each plain-glTF corpus scene (scenes/data/plain) as onyx
# renders it with its defaults, beside the reference ray tracer's picture of the same scene.
#   docs/plain/render.sh [BUILD_DIR]   (default build; run tools/run test first)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
onyx="$root/${1:-build}/bin/onyx"
for n in mirror-room glass-slab thin-pane no-lights-no-camera lines-points two-cameras; do
  "$onyx" render "plain/$n" --width 384 --height 288 --out "$root/docs/plain/$n.png" 2>/dev/null | sed 's/, color_hash.*//'
  "$onyx" reference "plain/$n" --width 384 --height 288 --spp 4 --out "$root/docs/plain/$n-reference.png" >/dev/null 2>&1
done
