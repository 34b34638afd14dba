# The harness of the shell tests (sourced): a scratch folder $dir removed on exit, and
# check NAME CONDITION... counting $passes and $fails (a failure prints its name).
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fails=0
passes=0
check() {  # check NAME CONDITION...
  local name=$1; shift
  if "$@"; then passes=$((passes + 1)); else echo "FAIL: $name"; fails=$((fails + 1)); fi
}
