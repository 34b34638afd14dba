#!/usr/bin/env bash
# A sharded sweep on a real Slurm (issue 20): a single-node cluster (munged, slurmctld and slurmd
# on localhost, each with its own key, ports, state and logs in a temporary directory) runs
# bench/cluster/submit_sweep.sh's three jobs for a 3-shard sweep of a small grid; the merged CSV
# must equal the unsharded sweep's in every column but the timings (ms_median, ms_min and the
# Pareto front, which follows them), and so must GNU parallel's (bench/cluster/sweep_parallel.sh).
# Prints the wall-clock times of the Slurm run, of parallel's and of the one process.
#   tests/slurm_sweep_test.sh ONYX SOURCE_DIR
# Runs only when asked (ONYX_SLURM_TEST=1: .ci/run asks), as root (the daemons); otherwise it
# exits 77, ctest's skip. Installs slurm-wlm, munge and parallel when missing. Every wait is
# bounded; the daemons it started and the temporary directory go at the end, failed or not.
set -euo pipefail
onyx=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
src=$(cd "$2" && pwd)
if [ "${ONYX_SLURM_TEST:-0}" != 1 ]; then
  echo "slurm_sweep_test: skipped (ONYX_SLURM_TEST=1 runs it; .ci/run does)"
  exit 77
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "slurm_sweep_test: runs as root (it starts slurmd, slurmctld and munged)" >&2
  exit 1
fi

packages=(slurm-wlm munge parallel)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "slurm_sweep_test: installing missing Debian packages: ${missing[*]}" >&2
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

tmp=$(mktemp -d /tmp/onyx-slurm.XXXXXX)
pids=()  # the daemons this script started, last first at the end
cleanup() {
  local status=$?
  set +e
  if [ -f "$tmp/slurm.conf" ] && [ ${#pids[@]} -gt 1 ]; then
    SLURM_CONF=$tmp/slurm.conf timeout 10 scancel --quiet --user root 2>/dev/null
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; --i)); do kill "${pids[$i]}" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  # A job's slurmstepd can outlive slurmd: this cluster's (its SLURM_CONF, from slurmd) go too.
  for pid in $(pgrep -x slurmstepd 2>/dev/null); do
    if tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -qx "SLURM_CONF=$tmp/slurm.conf"; then kill -9 "$pid"; fi
  done
  if [ $status -ne 0 ]; then
    echo "slurm_sweep_test: FAILED (status $status); the logs:" >&2
    for f in "$tmp"/log/* "$tmp"/slurm/slurm-*.out; do
      [ -f "$f" ] && { echo "---- $f" >&2; tail -n 25 "$f" >&2; }
    done
  fi
  rm -rf "$tmp"
  exit $status
}
trap cleanup EXIT
trap 'exit 1' INT TERM

# ---- munge: a key of its own, its socket in the temporary directory ----
# (munged wants its socket's directory open to all, its key's not.)
mkdir -p "$tmp/munge" "$tmp/key" "$tmp/log" "$tmp/state" "$tmp/spool"
chmod 755 "$tmp" "$tmp/munge"
chmod 700 "$tmp/key"
mungekey -c -k "$tmp/key/munge.key"
munged -F --key-file "$tmp/key/munge.key" --socket "$tmp/munge/munge.socket" --pid-file "$tmp/key/munged.pid" \
  --log-file "$tmp/log/munged.log" --seed-file "$tmp/key/munged.seed" 2>"$tmp/log/munged.stderr" &
pids+=($!)
for _ in $(seq 50); do [ -S "$tmp/munge/munge.socket" ] && break; sleep 0.1; done
[ -S "$tmp/munge/munge.socket" ] || { echo "slurm_sweep_test: munged did not start" >&2; exit 1; }

# ---- slurm: one node, this machine, on ports of its own ----
host=$(hostname -s)
port=$((20000 + $$ % 20000))
# The scheduler looks at pending jobs every second and starts a batch job at once (its defaults,
# 60 s and up to 3 s, are for a busy cluster): a dependency met starts its job within a second.
cat >"$tmp/slurm.conf" <<EOF
ClusterName=onyxtest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_interval=1
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=onyx Nodes=$host Default=YES MaxTime=10 State=UP
EOF
export SLURM_CONF=$tmp/slurm.conf
slurmctld -D -c -f "$SLURM_CONF" >"$tmp/log/slurmctld.stdout" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$tmp/log/slurmd.stdout" 2>&1 &
pids+=($!)
state=''
for _ in $(seq 60); do
  state=$(timeout 5 sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || { echo "slurm_sweep_test: the node is '${state}', not idle, after 30 s" >&2; exit 1; }
echo "slurm_sweep_test: slurmctld and slurmd up on $host (ports $port, $((port + 1)))"

# ---- the sweep: 12 combinations, 3 shards (ONYX_SLURM_TEST_SIZE=WxH: another size, 64x48) ----
size=${ONYX_SLURM_TEST_SIZE:-64x48}
[[ $size =~ ^([0-9]+)x([0-9]+)$ ]] || { echo "slurm_sweep_test: ONYX_SLURM_TEST_SIZE=$size: expected WxH" >&2; exit 1; }
width=${BASH_REMATCH[1]} height=${BASH_REMATCH[2]}
sweep=(mirrors --width "$width" --height "$height" --threads 1 --repeat 1 --grid reflection.depth=0,1,2
  --grid shadows.two_sided=off,on --grid lighting.per_pixel=off,on)
limit=${ONYX_SLURM_TEST_LIMIT:-120}  # seconds for each of the three runs
now() { date +%s.%N; }
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
t0=$(now)
timeout "$limit" "$src/bench/cluster/submit_sweep.sh" --shards 3 --dir "$tmp/slurm" --onyx "$onyx" --wait -- "${sweep[@]}"
t_slurm=$(seconds "$t0" "$(now)")
t0=$(now)
timeout "$limit" "$src/bench/cluster/sweep_parallel.sh" --shards 3 --dir "$tmp/parallel" --onyx "$onyx" -- "${sweep[@]}" \
  >/dev/null
t_parallel=$(seconds "$t0" "$(now)")
# The one process: the same reference, then the whole grid.
mkdir -p "$tmp/one"
t0=$(now)
timeout "$limit" "$onyx" reference mirrors --width "$width" --height "$height" --threads 1 --out "$tmp/one/reference.exr" >/dev/null
ms=$(sed -n 's/^ *"time_ms": *\([0-9.eE+-]*\),*$/\1/p' "$tmp/slurm/reference.json")
timeout "$limit" "$onyx" sweep "${sweep[@]}" --reference "$tmp/slurm/reference.exr" --reference-ms "$ms" \
  --out "$tmp/one/results.csv" >/dev/null
t_one=$(seconds "$t0" "$(now)")

# ---- the same results ----
# The reference is deterministic: the same pixels (the EXR headers may differ).
"$onyx" compare "$tmp/one/reference.exr" "$tmp/slurm/reference.exr" | grep -q '"rmse": 0.0,' ||
  { echo "slurm_sweep_test: the reference rendered by Slurm differs from the one process's" >&2; exit 1; }
source "$src/tests/support/untimed_csv.sh"
[ "$(wc -l <"$tmp/one/results.csv")" -eq 13 ] || { echo "slurm_sweep_test: the sweep has not 12 rows" >&2; exit 1; }
for run in slurm parallel; do
  if ! diff <(untimed_csv "$tmp/one/results.csv") <(untimed_csv "$tmp/$run/results.csv"); then
    echo "slurm_sweep_test: $run's merged CSV differs from the one process's" >&2
    exit 1
  fi
  cmp "$tmp/one/results_passes.json" "$tmp/$run/results_passes.json"
done
# A part missing: refused, naming it, and nothing written.
if "$onyx" sweep merge "$tmp/slurm/part-1.json" "$tmp/slurm/part-3.json" --out "$tmp/missing.csv" 2>"$tmp/err"; then
  echo "slurm_sweep_test: a merge without shard 2 succeeded" >&2
  exit 1
fi
grep -q "shard 2/3 is missing" "$tmp/err"
[ ! -e "$tmp/missing.csv" ]
echo "slurm_sweep_test: 3 shards on Slurm (reference job, array, merge; submit to merged) ${t_slurm} s," \
  "GNU parallel ${t_parallel} s, one process (reference and sweep) ${t_one} s; the CSVs agree but for the timings"
