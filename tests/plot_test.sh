#!/usr/bin/env bash
# bench/studies/plot.py end to end: a figure description written by a tool (onyx_ward_fit: two
# panels of curves on log axes) and every figure description committed in docs/ (curves, bars,
# pictures cropped from their pixels) are drawn as non-empty SVG and PNG files; a missing file
# and a JSON file that is no figure are refused with a clear message and exit status 1, and the
# good figures given with them are still drawn. Skipped (exit 77) without matplotlib.
#   tests/plot_test.sh SOURCE_DIR ONYX_WARD_FIT
set -u
src=$1
ward_fit=$2
plot="$src/bench/studies/plot.py"
if ! python3 -c 'import matplotlib' 2>/dev/null && ! /usr/bin/python3 -c 'import matplotlib' 2>/dev/null; then
  echo "SKIP: matplotlib is not installed (Debian: apt-get install python3-matplotlib; tools/run test installs it)"
  exit 77
fi
export MPLBACKEND=Agg
source "$(dirname "$0")/support/check.sh"  # $dir, check, $passes, $fails
is_svg() { test -s "$1" && head -c 400 "$1" | grep -q '<svg'; }
is_png() { test -s "$1" && [ "$(head -c 8 "$1" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]; }

# A tool's figure: --plot W.png names the picture; the tool writes W.json, plot.py draws W.svg/W.png.
"$ward_fit" --alphas 4 --steps 21 --plot "$dir/ward.png" >/dev/null 2>"$dir/ward.err"
check "onyx_ward_fit writes the description, not the picture" test -s "$dir/ward.json" -a ! -e "$dir/ward.png"
python3 "$plot" "$dir/ward.json" >"$dir/out.txt" 2>&1
check "plot.py draws the tool's figure (exit 0)" test $? -eq 0
check "ward.svg is an SVG" is_svg "$dir/ward.svg"
check "ward.png is a PNG" is_png "$dir/ward.png"

# Every committed figure, drawn into another directory.
mapfile -t figures < <(grep -rl --include='*.json' '"format": "onyx-figure"' "$src/docs" | sort)
check "docs/ holds figure descriptions" test ${#figures[@]} -gt 0
python3 "$plot" "${figures[@]}" --out-dir "$dir/docs" >"$dir/docs.txt" 2>&1
rc=$?
check "plot.py draws every figure of docs/ (exit 0)" test $rc -eq 0
[ $rc -eq 0 ] || cat "$dir/docs.txt"
for f in "${figures[@]}"; do
  stem=$(basename "$f" .json)
  check "$stem.svg drawn" is_svg "$dir/docs/$stem.svg"
  check "$stem.png drawn" is_png "$dir/docs/$stem.png"
done

# Bad input: a clear message, exit 1, the good figure beside it still drawn.
echo '{"rows": []}' >"$dir/notfig.json"
echo '{"format": "onyx-figure", "version": 1, "panels": [' >"$dir/broken.json"
rm -f "$dir/ward.svg" "$dir/ward.png"
python3 "$plot" "$dir/missing.json" "$dir/notfig.json" "$dir/broken.json" "$dir/ward.json" >/dev/null 2>"$dir/bad.err"
rc=$?
check "bad files: exit 1" test $rc -eq 1
check "a missing file is named" grep -q "missing.json: no such file" "$dir/bad.err"
check "a JSON file that is no figure is named" grep -q "notfig.json: not an onyx figure description" "$dir/bad.err"
check "broken JSON is named with its line" grep -q "broken.json: not valid JSON (line" "$dir/bad.err"
check "the good figure beside them is drawn" is_svg "$dir/ward.svg"
python3 "$plot" >/dev/null 2>&1
check "no arguments: usage error (exit 2)" test $? -eq 2

echo "plot_test: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
