#!/usr/bin/env bash
# One job of a sharded onyx sweep on Slurm (bench/cluster/submit_sweep.sh submits all three):
#   sbatch sweep.sbatch reference DIR SCENE [reference options]
#       the reference, once: DIR/reference.exr, its time in DIR/reference.json
#   sbatch --array=1-N --dependency=afterok:REF sweep.sbatch shard DIR N SCENE [sweep options]
#       task $SLURM_ARRAY_TASK_ID = K renders shard K/N against it: DIR/part-K.json
#   sbatch --dependency=afterok:ARRAY sweep.sbatch merge DIR N
#       the parts checked and merged: DIR/results.csv, results.md and the figure descriptions
# ONYX: the onyx executable (default: onyx on PATH); sbatch passes the submitter's environment.
# Outside Slurm (bench/cluster/sweep_parallel.sh) ONYX_SHARD=K names the shard instead.
#SBATCH --job-name=onyx-sweep
#SBATCH --ntasks=1
set -euo pipefail
role=${1:?"role: reference, shard or merge"}
dir=${2:?"the sweep's directory"}
shift 2
onyx=${ONYX:-onyx}
case $role in
  reference)
    exec "$onyx" reference "$@" --out "$dir/reference.exr" --stats "$dir/reference.json" ;;
  shard)
    n=$1
    shift
    k=${SLURM_ARRAY_TASK_ID:-${ONYX_SHARD:?"a shard is a task of a job array (sbatch --array=1-N) or names ONYX_SHARD"}}
    # The reference's own time, for the report's speed-up (as sweep --reference-ms takes it).
    ms=$(sed -n 's/^ *"time_ms": *\([0-9.eE+-]*\),*$/\1/p' "$dir/reference.json")
    exec "$onyx" sweep "$@" --shard "$k/$n" --reference "$dir/reference.exr" ${ms:+--reference-ms "$ms"} \
      --out "$dir/part-$k.json" ;;
  merge)
    n=$1
    parts=()
    for ((k = 1; k <= n; ++k)); do parts+=("$dir/part-$k.json"); done
    exec "$onyx" sweep merge "${parts[@]}" --out "$dir/results.csv" ;;
  *)
    echo "sweep.sbatch: unknown role '$role' (expected reference, shard or merge)" >&2
    exit 2 ;;
esac
