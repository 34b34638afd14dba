#!/usr/bin/env bash
# An onyx sweep sharded with GNU parallel, on this machine's cores or on --sshlogin hosts: the
# reference rendered once here, the shards run by parallel, then merged here.
#   bench/cluster/sweep_parallel.sh --shards N --dir DIR [--spp S] [--onyx PATH] [--jobs J]
#                                   [--sshlogin HOSTS] -- SCENE [onyx sweep options]
# --jobs J: shards at a time on each host (default 1 per core: parallel's own); --sshlogin HOSTS
# (parallel's: "host1,2/host2,:" for two at once on host1, host2's cores and this machine): DIR and
# onyx must be at the same paths on every host (a shared file system). DIR gets what
# bench/cluster/submit_sweep.sh writes there, without the Slurm logs.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/common.sh"
parse_cluster_options "$@"
par=(--halt now,fail=1)
i=0
while [ $i -lt ${#extra[@]} ]; do
  case ${extra[$i]} in
    --jobs) par+=(-j "${extra[$((i + 1))]:-}"); i=$((i + 2)) ;;
    --sshlogin) par+=(--sshlogin "${extra[$((i + 1))]:-}" --workdir "$dir"); i=$((i + 2)) ;;
    *) cluster_usage_error "unknown option '${extra[$i]}'" ;;
  esac
done
command -v parallel >/dev/null || { echo "sweep_parallel: GNU parallel is not installed (apt-get install parallel)" >&2; exit 2; }
reference_args
# The roles of bench/cluster/sweep.sbatch, run here and by parallel instead of by Slurm.
job=$here/sweep.sbatch
ONYX=$onyx "$job" reference "$dir" "${ref[@]}" --spp "$spp"
parallel "${par[@]}" -q env ONYX="$onyx" ONYX_SHARD={} "$job" shard "$dir" "$shards" "${sweep[@]}" \
  ::: $(seq 1 "$shards")
ONYX=$onyx "$job" merge "$dir" "$shards"
