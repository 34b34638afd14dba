#!/usr/bin/env bash
# onyx as a library (issue 19): the build installed into a temporary prefix (cmake --install), the
# examples/ folder configured as an outside project against it (find_package(onyx)), built with
# the compiler of this build, and run: their own tests (the peel technique's pixel-exact test, the
# demo, a scene's passes), the installed onyx command and its bundled scenes.
#   tests/examples_test.sh SOURCE_DIR BUILD_DIR CXX [CXXFLAGS]   (CXXFLAGS: the sanitizer build's)
set -euo pipefail
src=$1
build=$2
cxx=$3
flags=${4:-}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "examples_test: FAIL: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$dir/prefix" >"$dir/install.log" || { cat "$dir/install.log"; fail "cmake --install"; }
for f in include/onyx/pipeline/api.hpp lib/cmake/onyx/onyxConfig.cmake lib/cmake/onyx/onyxConfigVersion.cmake \
         lib/libonyx_pipeline.a lib/onyx/onyx_oiio.so bin/onyx share/onyx/scenes/bathroom.gltf \
         include/onyx/tests/support/layers.hpp; do
  [ -e "$dir/prefix/$f" ] || fail "the install has no $f"
done
"$dir/prefix/bin/onyx" scenes | grep -qx bathroom || fail "the installed onyx lists no bundled scenes"

cmake -S "$src/examples" -B "$dir/examples" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" \
      -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" -DCMAKE_PREFIX_PATH="$dir/prefix" >"$dir/configure.log" 2>&1 || { cat "$dir/configure.log"; fail "configuring examples/"; }
cmake --build "$dir/examples" -j 2 >"$dir/build.log" 2>&1 || { tail -40 "$dir/build.log"; fail "building examples/"; }
(cd "$dir/examples" && ctest --output-on-failure) || fail "the examples' tests"
json=$("$dir/examples/scene_passes" mirrors reflection.depth=2)
grep -q '"specular_image"' <<<"$json" || fail "scene_passes printed no specular_image passes: $json"
demo=$("$dir/examples/peel_demo" 3 5)
grep -q '"tz_roles": true' <<<"$demo" || fail "peel_demo with 3 Z buffers did not take the TZ roles: $demo"
if "$dir/examples/scene_passes" mirrors reflection.depth=99 2>"$dir/err"; then fail "a bad setting was accepted"; fi
grep -q "reflection.depth" "$dir/err" || fail "the bad setting is not named: $(cat "$dir/err")"
# The Python module as installed (lib/python3/dist-packages), when this build has it.
if [ -n "$(ls "$dir/prefix/lib/python3/dist-packages/"onyx*.so 2>/dev/null)" ]; then
  hash=$(PYTHONPATH="$dir/prefix/lib/python3/dist-packages" /usr/bin/python3 -c \
    "import onyx; print(onyx.render('mirrors', width=32, height=24)['stats']['color_hash'])") ||
    fail "the installed Python module does not render"
  want=$("$dir/prefix/bin/onyx" render mirrors --width 32 --height 24 --stats - 2>/dev/null |
         sed -n 's/.*"color_hash": "\([0-9a-f]*\)".*/\1/p')
  [ "$hash" = "$want" ] || fail "the installed Python module's frame ($hash) is not onyx render's ($want)"
fi
echo "examples_test: all passed"
