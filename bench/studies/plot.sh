#!/usr/bin/env bash
# Draw figure descriptions (FIG.json, written by the studies' tools; format in bench/studies/figure.hpp)
# as FIG.svg and FIG.png with bench/studies/plot.py, installing Debian's python3-matplotlib first
# when it is missing (checked with dpkg-query, as tools/run checks the build's packages).
#   bench/studies/plot.sh FIG.json [FIG2.json ...] [--out-dir DIR]
# Exit status: plot.py's (0 every figure drawn, 1 a file missing or not a figure, 2 usage).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if command -v dpkg-query >/dev/null 2>&1 &&
   ! dpkg-query -W -f='${Status}' python3-matplotlib 2>/dev/null | grep -q 'install ok installed'; then
  echo "plot.sh: installing the missing Debian package python3-matplotlib" >&2
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends python3-matplotlib
fi
export MPLBACKEND=Agg
exec python3 "$here/plot.py" "$@"
