# The Khronos glTF validator (npm package gltf-validator), sourced by the shell tests that run it:
# ensure_gltf_validator NPM_DIR installs Node.js (Debian's packages, where missing) and the
# package into NPM_DIR once; then NODE_PATH=NPM_DIR/node_modules finds it.
ensure_gltf_validator() {
  local npm_dir=$1
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    local sudo_cmd=()
    [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends nodejs npm >&2
  fi
  if [ ! -f "$npm_dir/node_modules/gltf-validator/package.json" ]; then
    mkdir -p "$npm_dir"
    npm install --silent --no-audit --no-fund --prefix "$npm_dir" gltf-validator >&2
  fi
}
