#!/usr/bin/env bash
# glTF by the validator's rules (issue 17): a deterministic corpus of mutants of the bundled
# scenes and of small seeds (tests/gltf-mutants/generate.py), the Khronos validator over each
# (one Node.js process, tests/gltf-mutants/validate.js), then onyx over each. Asserted: every file
# the validator reports with an ERROR is refused by onyx (non-zero exit, a message naming the
# file and no internal error, no output file); no file crashes onyx or hangs it; every seed is
# valid and accepted. Printed: the counts.
# usage: gltf_mutants_test.sh SOURCE_DIR BUILD_DIR ONYX [PYTHON3] [COUNT] [SEED]
# (ONYX may be another build's, to count what an older loader accepted; the exit is then 1.)
set -uo pipefail
SRC=$1
BUILD_DIR=$2
ONYX=$3
PYTHON=${4:-python3}
COUNT=${5:-300}
SEED=${6:-17}
# shellcheck source=support/gltf_validator.sh
source "$SRC/tests/support/gltf_validator.sh"
ensure_gltf_validator "$BUILD_DIR/npm" || exit 1

out="$BUILD_DIR/gltf-mutants"
rm -rf "$out"
mkdir -p "$out"
"$PYTHON" "$SRC/tests/gltf-mutants/generate.py" "$out" "$COUNT" "$SEED" \
  "$SRC"/scenes/data/{bathroom,frosted,glass-stack,mirrors,shadows}.gltf || exit 1
cut -f1 "$out/manifest.tsv" | sed "s|^|$out/|" > "$out/list.txt"
NODE_PATH="$BUILD_DIR/npm/node_modules" node "$SRC/tests/gltf-mutants/validate.js" "$out/list.txt" \
  > "$out/validator.tsv" || exit 1
[ "$(wc -l < "$out/validator.tsv")" -eq "$(wc -l < "$out/list.txt")" ] || { echo "the validator stopped early"; exit 1; }

declare -A mutation
while IFS=$'\t' read -r f _ m; do mutation[$f]=$m; done < "$out/manifest.tsv"
files=0 invalid=0 refused=0 refused_invalid=0 stricter=0 accepted_invalid=0 crashes=0 unclear=0 unclear_legal=0
left=0 seeds_bad=0
report=()
# The JSON statistics are the output file: --out's PNG would load OpenImageIO (0.3 s) for each
# accepted mutant, and the loader runs before any output either way.
stats="$out/stats.json"
while IFS=$'\t' read -r file errors codes; do
  name=${file##*/}
  what=${mutation[$name]}
  files=$((files + 1))
  [ -e "$stats" ] && rm "$stats"
  timeout 60 "$ONYX" render "$file" --width 32 --height 32 --threads 1 --stats "$stats" > /dev/null 2> "$out/err.txt"
  rc=$?
  msg=
  IFS= read -r msg < "$out/err.txt"
  msg=${msg:0:400}
  bad=0
  [ "$errors" != 0 ] && bad=1  # an error, or a file the validator could not read
  invalid=$((invalid + bad))
  if [ $rc -ge 124 ]; then
    crashes=$((crashes + 1))
    report+=("CRASH (exit $rc): $name [$what]: $msg")
  elif [ $rc -ne 0 ]; then
    refused=$((refused + 1))
    if [ "$bad" = 1 ]; then refused_invalid=$((refused_invalid + 1)); else stricter=$((stricter + 1)); fi
    if [ -e "$stats" ]; then
      left=$((left + 1))
      report+=("OUTPUT LEFT: $name [$what]: $msg")
    fi
    # A clear message names the file and is not an internal error; asserted for the files the
    # validator refuses, counted for the legal ones onyx refuses.
    clear=1
    case "$msg" in *"$name"*) ;; *) clear=0 ;; esac
    case "$msg" in *"internal error"* | *std::* | *bad_alloc* | *"-nan"* | *"parse error: unknown"*) clear=0 ;; esac
    if [ $clear = 0 ] && [ "$bad" = 1 ]; then
      unclear=$((unclear + 1))
      report+=("UNCLEAR: $name [$what]: $msg")
    elif [ $clear = 0 ]; then
      unclear_legal=$((unclear_legal + 1))
      report+=("(unclear refusal of a legal file, not asserted: $name [$what]: $msg)")
    fi
  elif [ "$bad" = 1 ]; then
    accepted_invalid=$((accepted_invalid + 1))
    report+=("ACCEPTED WITH VALIDATOR ERRORS: $name [$what]: $codes")
  fi
  if [[ $name == seed-* ]] && { [ "$bad" = 1 ] || [ $rc -ne 0 ]; }; then
    seeds_bad=$((seeds_bad + 1))
    report+=("SEED NOT VALID OR NOT ACCEPTED: $name: validator $codes; onyx $msg")
  fi
done < "$out/validator.tsv"

for line in "${report[@]}"; do echo "$line"; done
echo "glTF mutants: $files files ($COUNT random mutants; the seeds and the cases of issue 17 besides)"
echo "  validator errors: $invalid (files with an ERROR, or that the validator could not read)"
echo "  onyx refusals: $refused ($refused_invalid of them with validator errors, $stricter legal by the validator)"
echo "  accepted with validator errors: $accepted_invalid"
echo "  crashes or hangs: $crashes"
echo "  unclear refusals: $unclear (of legal files, not asserted: $unclear_legal)"
echo "  refusals that left an output file: $left; bad seeds: $seeds_bad"
[ $((accepted_invalid + crashes + unclear + left + seeds_bad)) -eq 0 ]
