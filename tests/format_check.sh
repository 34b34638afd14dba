#!/usr/bin/env bash
# The C++ tree is formatted by the committed .clang-format (STYLE.md; Debian's clang-format 14,
# which tools/run installs): lists every file clang-format would change and fails if there is
# one. Fix with: git ls-files '*.cpp' '*.hpp' | xargs clang-format -i
#   tests/format_check.sh SOURCE_DIR
set -euo pipefail
src=${1:?usage: format_check.sh SOURCE_DIR}
cd "$src"
cf=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$cf" ]; then
  echo "format_check: clang-format is not installed (tools/run installs it): skipped"
  exit 77
fi
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t files < <(find . -path ./build -prune -o \( -name '*.cpp' -o -name '*.hpp' \) -print | sed 's#^\./##' | sort)
fi
bad=()
for f in "${files[@]}"; do
  [ -f "$f" ] || continue
  if ! "$cf" --dry-run --Werror "$f" >/dev/null 2>&1; then bad+=("$f"); fi
done
echo "format_check: ${#files[@]} files, ${#bad[@]} not formatted by .clang-format"
if [ ${#bad[@]} -gt 0 ]; then
  printf '  %s\n' "${bad[@]}"
  exit 1
fi
