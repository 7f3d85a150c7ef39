#!/usr/bin/env bash
# Lid-driven cavity figures of docs/validation.md (spec/isph.md 13.6): gencases
# examples_dsph/06_LidDrivenCavity at spacing dp, runs Re = 100 or 1000 to tmax, prints every
# `every` seconds how much the centre-line profiles changed and their errors against Ghia, Ghia &
# Shin (1982) (Linf and RMS over their interior points, relative to U), and plots the final
# profiles against the tables to docs/img/cavity_re<Re>_<n>.png (or $5).
# Usage: tools/validate_cavity.sh [Re=100] [dp=0.02] [tmax=20] [every=2] [png]
# With ISPH_CAVITY_GPU=1 in the environment the GPU solver runs the case (any adapter, lavapipe
# included; the first line then names it). ISPH_CAVITY_WALLSRC=wall runs it with the walls' own
# velocity in the PPE source (-isph_wallsrc:wall), ISPH_CAVITY_DENSRC=<a> with that source α.
# ISPH_CAVITY_WCSPH=1 runs the WCSPH mode instead (mDBC no-slip walls; no plot).
set -euo pipefail
cd "$(dirname "$0")/.."
RE=${1:-100}
DP=${2:-0.02}
TMAX=${3:-20}
EVERY=${4:-2}
N=$(awk -v dp="$DP" 'BEGIN { printf "%d", 1 / dp + 0.5 }')
PNG=${5:-$PWD/docs/img/cavity_re${RE}_${N}.png}
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
if [ "${ISPH_CAVITY_WCSPH:-0}" = "1" ]; then
  ISPH_CAVITY_RE="$RE" ISPH_CAVITY_DP="$DP" ISPH_CAVITY_TMAX="$TMAX" ISPH_CAVITY_EVERY="$EVERY" \
    cargo test --release --test lid_driven_cavity cavity_wcsph -- --ignored --nocapture 2>&1 \
    | grep --line-buffered -E "t = |^WCSPH|test result|panicked"
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  exit 0
fi
ISPH_CAVITY_RE="$RE" ISPH_CAVITY_DP="$DP" ISPH_CAVITY_TMAX="$TMAX" ISPH_CAVITY_EVERY="$EVERY" \
  ISPH_CAVITY_PNG="$PNG" \
  cargo test --release --test lid_driven_cavity cavity_validate -- --include-ignored --nocapture 2>&1 \
  | grep --line-buffered -E "^on the GPU|^Re |t = |^errors|^    step|plot:|test result|panicked|^step"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
