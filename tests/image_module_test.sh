#!/usr/bin/env bash
# The image file module (io/image_module.hpp): OpenImageIO is loaded by the commands that read or
# write an image file, on first use, and by no other; a missing or broken module is a clear error
# naming its path, never a crash.
set -u
onyx=$1
source "$(dirname "$0")/support/check.sh"  # $dir, check, $passes, $fails
expect_fail() {  # expect_fail NAME PATTERN ENV=VALUE ARGS...: exit 1, stderr matches PATTERN
  local name=$1 pattern=$2 env=$3; shift 3
  local err rc
  err=$(env "$env" "$onyx" "$@" 2>&1 >/dev/null); rc=$?
  if [ $rc -eq 1 ] && grep -qF -e "$pattern" <<<"$err"; then passes=$((passes + 1))
  else echo "FAIL: $name (exit $rc): $err"; fails=$((fails + 1)); fi
}
# (grep reads all of it: one that stopped at the first match would end the program by SIGPIPE.)
loads_oiio() { LD_DEBUG=files "$@" 2>&1 >/dev/null | grep 'file=libOpenImageIO' >/dev/null; }

check "onyx does not link OpenImageIO" bash -c "! ldd '$onyx' | grep -q OpenImageIO"
check "onyx scenes loads no OpenImageIO" bash -c "$(declare -f loads_oiio); ! loads_oiio '$onyx' scenes"
check "onyx --help loads no OpenImageIO" bash -c "$(declare -f loads_oiio); ! loads_oiio '$onyx' --help"
check "a render without --out loads no OpenImageIO" \
  bash -c "$(declare -f loads_oiio); ! loads_oiio '$onyx' render --width 16 --height 16"
check "a render with --out loads it" \
  bash -c "$(declare -f loads_oiio); loads_oiio '$onyx' render --width 16 --height 16 --out '$dir/a.png'"
check "and writes the file" test -s "$dir/a.png"
check "compare reads through it" bash -c "'$onyx' compare '$dir/a.png' '$dir/a.png' | grep -q '\"rmse\": 0.0'"

check "--help names the module this run loads" \
  bash -c "ONYX_OIIO_MODULE='$dir/m.so' '$onyx' --help | grep -qF '$dir/m.so'"
check "scenes runs without the module" bash -c "ONYX_OIIO_MODULE='$dir/missing.so' '$onyx' scenes | grep -q bathroom"
expect_fail "missing module, write" "cannot write '$dir/b.png': the image file module '$dir/missing.so' cannot be loaded: $dir/missing.so: cannot open shared object file" \
  ONYX_OIIO_MODULE="$dir/missing.so" render --width 16 --height 16 --out "$dir/b.png"
check "no file and no partial file after it" bash -c "! ls '$dir'/b.png* 2>/dev/null"
expect_fail "missing module, read" "read_rgb_image: '$dir/a.png' cannot be read: the image file module '$dir/missing.so' cannot be loaded" \
  ONYX_OIIO_MODULE="$dir/missing.so" compare "$dir/a.png" "$dir/a.png"
echo "not a library" >"$dir/text.so"
expect_fail "a module that is not a library" "the image file module '$dir/text.so' cannot be loaded: $dir/text.so:" \
  ONYX_OIIO_MODULE="$dir/text.so" render --width 16 --height 16 --out "$dir/c.png"
libm=$(ldd "$onyx" | awk '$1 ~ /^libm\.so/ { print $3 }')
expect_fail "a library that is not the module" "the image file module '$libm' is not an onyx image module: $libm: undefined symbol: onyx_image_module" \
  ONYX_OIIO_MODULE="$libm" render --width 16 --height 16 --out "$dir/d.png"
expect_fail "a texture file with the module missing" "load_texture: '$dir/a.png' cannot be read: the image file module" \
  ONYX_OIIO_MODULE="$dir/missing.so" render --width 16 --height 16 --set demo.texture="$dir/a.png"

echo "image_module_test: $passes passed, $fails failed"
[ "$fails" -eq 0 ]
