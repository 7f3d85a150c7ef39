#!/usr/bin/env bash
# CPU ISPH benchmark for docs/benchmarks.md: time per step, per particle-step and PPE iterations
# with Jacobi and with AMG, on CaseDambreakVal2D at dp = 0.01 and 0.005 and the 3-D CaseDambreak
# (first NSTEPS steps from rest), plus the wall time of 1 s simulated at dp = 0.01 (FULL=1).
# Usage: tools/bench_isph.sh [nsteps=50] [outdir=bench_out]
set -euo pipefail
cd "$(dirname "$0")/.."
N=${1:-50}
OUT=${2:-bench_out}
cargo build --release
BIN=$PWD/target/release/isph
mkdir -p "$OUT"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), $(date -u +%F)"
echo
echo "| case | dp | particles | precond | steps | s/step | µs/particle-step | PPE iters/step |"
echo "|---|---|---|---|---|---|---|---|"
run_case () { # name def dp
  local name=$1 def=$2 dp=$3
  local dir="$OUT/${name}_${dp}"
  "$BIN" gencase "$def" "$dir/$name" -dp:"$dp" >/dev/null
  for pc in jacobi amg; do
    "$BIN" run "$dir/$name" "$dir/$pc" -nsteps:"$N" -isph_precond:$pc -noprogress -quiet
    local np
    np=$(sed -n 's/^Particles of simulation (initial)\.*: //p' "$dir/$pc/Run.out" | tr -d ,)
    awk -F';' -v name="$name" -v dp="$dp" -v np="$np" -v pc="$pc" 'NR>1 {n++; t+=$8; it+=$4}
      END {printf "| %s | %s | %s | %s | %d | %.4f | %.2f | %.1f |\n", name, dp, np, pc, n, t/n, 1e6*t/n/np, it/n}' \
      "$dir/$pc/RunSteps.csv"
  done
}
run_case CaseDambreakVal2D examples_dsph/01_DamBreak/CaseDambreakVal2D_Def 0.01
run_case CaseDambreakVal2D examples_dsph/01_DamBreak/CaseDambreakVal2D_Def 0.005
run_case CaseDambreak examples_dsph/01_DamBreak/CaseDambreak_Def 0.0085
if [ "${FULL:-0}" = 1 ]; then
  d="$OUT/full_001"
  "$BIN" gencase examples_dsph/01_DamBreak/CaseDambreakVal2D_Def "$d/CaseDambreakVal2D" -dp:0.01 >/dev/null
  "$BIN" run "$d/CaseDambreakVal2D" "$d" -tmax:1.0 -noprogress -quiet
  echo
  grep -E "Total Runtime|Steps of simulation|PPE iterations per step" "$d/Run.out"
fi
