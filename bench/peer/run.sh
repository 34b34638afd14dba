#!/usr/bin/env bash
# The peer harness at its defaults (bench/README.md, "The peer harness"): every workload's command
# stream through onyx and through Mesa's llvmpipe (OSMesa) at 1024x1024 with 2 threads, the
# median of 5 timed runs per side, and the pixel agreement of both. Builds onyx_peer in
# $BUILD_DIR (default build; ONYX_JOBS build jobs), prints the load average and the Markdown
# table, and writes out/peer.json.
#   bench/peer/run.sh                             the defaults
#   bench/peer/run.sh --workloads W1,W3 --runs 9  extra arguments go to onyx_peer (onyx_peer --help)
source "$(dirname "${BASH_SOURCE[0]}")/../studies/common.sh"
case "${1:-}" in -h|--help) study_help 8; exit 0 ;; esac
study_build onyx_peer
echo "load average: $(cut -d' ' -f1-3 /proc/loadavg)"
exec "$build/bin/onyx_peer" "$@"
