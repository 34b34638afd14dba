#!/usr/bin/env bash
# Build onyx_study in Release and run the transparency comparison (bench/studies/transparency_study.cpp):
# every method on glass-stack and clip-probe (clip-probe with clip.mode=transparent) at
# 512x512, the median of 5 timed runs each, and the error-versus-iterations study on glass-stack.
# Writes out/transparency_study.json, out/transparency_study.md and the figure
# out/transparency_error_vs_iterations.json (its description, the study's numbers included),
# drawn as .svg and .png by bench/studies/plot.sh (which installs python3-matplotlib if missing).
#   bench/studies/transparency_study.sh [extra onyx_study arguments, e.g. --repeat 9]
# Environment: BUILD_DIR (default build-bench), ONYX_JOBS (build jobs, default nproc).
# The times are wall-clock on whatever else the machine is doing: run it on a quiet machine
# and compare medians; the load average is printed before the run.
study_default_build=build-bench
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
study_build onyx_study

mkdir -p out
echo "load average before the run: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown), $(nproc) cores"
"$build/bin/onyx_study" glass-stack clip-probe \
  --width 512 --height 512 --repeat 5 \
  --set clip-probe:clip.mode=transparent \
  --study glass-stack \
  --json out/transparency_study.json \
  --markdown out/transparency_study.md \
  --plot out/transparency_error_vs_iterations.json \
  "$@"
bench/studies/plot.sh out/transparency_error_vs_iterations.json >/dev/null
echo
cat out/transparency_study.md
