# Shared by bench/cluster/submit_sweep.sh and sweep_parallel.sh (sourced): the options both take
# before "--", and what the reference is given of the sweep's options.
#   parse_cluster_options "$@": sets shards, dir (absolute, created), spp, onyx, and the array
#   sweep (SCENE and the sweep's options, after "--"), extra (the other options, for the caller);
#   reference_args: the options of `onyx reference` taken from the sweep's (the scene, --width,
#   --height, --set, --threads, --max-memory), into the array ref.
cluster_usage_error() {
  echo "$(basename "$0"): $1" >&2
  awk 'NR > 1 { if (!/^#/) exit; sub(/^# ?/, ""); print }' "$0" >&2  # the script's opening comment
  exit 2
}

parse_cluster_options() {
  shards='' dir='' spp=1 onyx=${ONYX:-onyx} sweep=() extra=()
  while [ $# -gt 0 ]; do
    case $1 in
      --shards) shards=${2:-}; shift 2 || cluster_usage_error "--shards needs N" ;;
      --dir) dir=${2:-}; shift 2 || cluster_usage_error "--dir needs a directory" ;;
      --spp) spp=${2:-}; shift 2 || cluster_usage_error "--spp needs N" ;;
      --onyx) onyx=${2:-}; shift 2 || cluster_usage_error "--onyx needs the executable" ;;
      --) shift; sweep=("$@"); break ;;
      *) extra+=("$1"); shift ;;
    esac
  done
  [[ $shards =~ ^[1-9][0-9]*$ ]] || cluster_usage_error "--shards N: expected a whole number >= 1, got '${shards}'"
  [[ $spp =~ ^[1-9][0-9]*$ ]] || cluster_usage_error "--spp N: expected a whole number >= 1, got '${spp}'"
  [ -n "$dir" ] || cluster_usage_error "--dir DIR is needed (shared by every node: the reference, the parts, the results)"
  [ ${#sweep[@]} -gt 0 ] || cluster_usage_error "the sweep is needed after --: -- SCENE --grid KEY=V1,V2 ..."
  for a in "${sweep[@]}"; do
    case $a in
      --out|--shard|--reference|--reference-ms|--reference-spp)
        cluster_usage_error "the sweep's $a is the script's to give (the reference and the parts go to --dir)" ;;
    esac
  done
  mkdir -p "$dir"
  dir=$(cd "$dir" && pwd)
  if [[ $onyx == */* ]]; then onyx=$(cd "$(dirname "$onyx")" && pwd)/$(basename "$onyx"); fi
}

reference_args() {
  ref=("${sweep[0]}")
  local i=1
  while [ $i -lt ${#sweep[@]} ]; do
    case ${sweep[$i]} in
      --width|--height|--set|--threads|--max-memory) ref+=("${sweep[$i]}" "${sweep[$((i + 1))]:-}"); i=$((i + 2)) ;;
      *) i=$((i + 1)) ;;
    esac
  done
}
