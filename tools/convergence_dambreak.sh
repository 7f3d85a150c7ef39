#!/usr/bin/env bash
# Observed order of convergence of the dam-break surge front (docs/validation.md,
# "Convergence"): CaseDambreakVal2D generated at dp = 0.04, 0.02, 0.01 and run in ISPH to TMAX,
# twice — with the case's artificial viscosity (converted to nu = alpha h c0 / (2(d+2)), so the
# model itself changes with dp) and with one laminar nu for all three (-viscolam:, the value
# the case gives at dp = 0.01) — then `isph convergence` on each triple: RMS differences
# between neighbouring resolutions over the output times, the observed order and the
# Richardson estimate of the finest run's error, plus each run's error against Koshizuka & Oka.
# Usage: tools/convergence_dambreak.sh [tmax=0.75] [nu=3.124252e-3] [out=convergence_out]
# Env: DPS (three spacings, coarsest first; default "0.04 0.02 0.01"), VISCS ("case fixed").
# Finished runs (a `done` marker) are reused, so DPS="0.02 0.01 0.005" adds one resolution.
set -euo pipefail
cd "$(dirname "$0")/.."
TMAX=${1:-0.75}
NU=${2:-3.124252e-3}
OUT=${3:-convergence_out}
DEF=examples_dsph/01_DamBreak/CaseDambreakVal2D_Def
EXP="examples_dsph/01_DamBreak/EXP_X-DamTipPosition_Koshizuka&Oka1996.txt"
cargo build --release
BIN=$PWD/target/release/isph
mkdir -p "$OUT"
echo "machine: $(nproc) cores, $(sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo | head -1), $(date -u '+%F %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg)"
for visc in ${VISCS:-case fixed}; do
  dirs=()
  for dp in ${DPS:-0.04 0.02 0.01}; do
    d="$OUT/${visc}_dp$dp"
    dirs+=("$d/data")
    if [ ! -f "$d/done" ]; then
      rm -rf "$d"
      "$BIN" gencase "$DEF" "$d/CaseDambreakVal2D" -dp:"$dp" > /dev/null
      extra=()
      [ "$visc" = fixed ] && extra=(-viscolam:"$NU")
      "$BIN" run "$d/CaseDambreakVal2D" "$d" -tmax:"$TMAX" -noprogress -quiet "${extra[@]}" > "$d/run.log" 2>&1
      touch "$d/done"
    fi
    printf '%s dp %s: %s, wall %s s\n' "$visc" "$dp" "$(grep -m1 '^Viscosity=' "$d/Run.out")" "$(sed -n 's/^Total Runtime\.*: *\([0-9.]*\).*/\1/p' "$d/Run.out" | head -1)"
  done
  echo "== viscosity: $visc"
  # The front is taken below 0.12 m (3 dp of the coarsest lattice) in all three runs, so that
  # the definition does not change with dp (ISPH's front moves by < 1 mm between 0.03 and
  # 0.12 m at dp = 0.01; docs/validation.md).
  "$BIN" convergence "${dirs[@]}" "$TMAX" -zmax:0.12 -xmax:4 -exp:"$EXP"
done
