# The preamble every study script sources (bash): the working directory is the source tree's
# root, `build` and `jobs` come from BUILD_DIR (default: the script's own, else build) and
# ONYX_JOBS (default: the cores), and these helpers:
#   study_help LAST        print the script's header comment (lines 2..LAST) as its --help
#   study_fail MSG         "SCRIPT: MSG" on stderr, exit status 2 (a usage error)
#   study_positive OPT V   refuse V unless it is a positive integer (the option OPT named)
#   study_size WxH         set width and height, refusing anything but two positive integers
#   study_build TARGET...  configure $build (Release, Ninja) if it is not, then build the targets
#
#   source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
set -euo pipefail
study_script=$(basename "$0")
cd "$(dirname "${BASH_SOURCE[0]}")/../.."
build=${BUILD_DIR:-${study_default_build:-build}}
jobs=${ONYX_JOBS:-$(nproc)}

study_help() { sed -n "2,$1p" "$0" | sed 's/^# \{0,1\}//'; }
study_fail() { echo "$study_script: $*" >&2; exit 2; }
study_positive() {
  case "$2" in ''|*[!0-9]*|0) study_fail "$1 needs a positive integer, got '$2'" ;; esac
}
study_size() {
  case "$1" in *x*) ;; *) study_fail "--size expects WxH, got '$1'" ;; esac
  width=${1%x*}
  height=${1#*x}
  study_positive --size "$width"
  study_positive --size "$height"
}
study_build() {
  if [ ! -f "$build/CMakeCache.txt" ]; then
    cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  fi
  cmake --build "$build" -j "$jobs" --target "$@" >/dev/null
}
