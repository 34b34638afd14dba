#!/usr/bin/env bash
# An onyx sweep sharded over a Slurm job array: the reference rendered once by its own job, one
# array task per shard after it, the merge after them (--dependency=afterok; a dependency that can
# no longer be met cancels the job).
#   bench/cluster/submit_sweep.sh --shards N --dir DIR [--spp S] [--onyx PATH] [--wait]
#                                 [SBATCH-OPTION]... -- SCENE [onyx sweep options]
# DIR (seen by every node) gets reference.exr (onyx reference at --spp S, default 1, with the
# sweep's --width, --height, --set and --threads), part-K.json, the Slurm logs and results.csv
# with its report and figures. Other options before -- go to every sbatch (--partition=...).
# Prints the three job ids. --wait: then waits for the merge, and fails unless it completed (a
# failed reference or shard cancels it).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
source "$here/common.sh"
wait_merge=0
parse_cluster_options "$@"
sbatch_args=()
for a in "${extra[@]}"; do
  if [ "$a" = --wait ]; then wait_merge=1; else sbatch_args+=("$a"); fi
done
reference_args
export ONYX=$onyx
common=(--parsable --chdir "$dir" "${sbatch_args[@]}")
script=$here/sweep.sbatch
ref_job=$(sbatch "${common[@]}" --output "$dir/slurm-reference-%j.out" \
  "$script" reference "$dir" "${ref[@]}" --spp "$spp")
array_job=$(sbatch "${common[@]}" --array "1-$shards" --dependency "afterok:$ref_job" --kill-on-invalid-dep=yes \
  --output "$dir/slurm-shard-%A_%a.out" "$script" shard "$dir" "$shards" "${sweep[@]}")
merge=(sbatch "${common[@]}" --dependency "afterok:$array_job" --kill-on-invalid-dep=yes
  --output "$dir/slurm-merge-%j.out")
echo "submit_sweep: reference job $ref_job, shard array $array_job (1-$shards)" >&2
merge_job=$("${merge[@]}" "$script" merge "$dir" "$shards")
echo "submit_sweep: merge job $merge_job; results in $dir/results.csv" >&2
echo "$ref_job $array_job $merge_job"
if [ $wait_merge = 1 ]; then
  # Polled (sbatch --wait's own polling backs off to tens of seconds): the merge's state until it
  # has ended; COMPLETED is success. The caller bounds the wait (timeout).
  while true; do
    state=$(scontrol show job -o "$merge_job" | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p')
    case $state in
      PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|RESIZING|'') sleep 0.5 ;;
      COMPLETED) echo "submit_sweep: merged" >&2; exit 0 ;;
      *) echo "submit_sweep: the merge job ended $state (the Slurm logs are in $dir)" >&2; exit 1 ;;
    esac
  done
fi
