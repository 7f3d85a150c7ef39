#!/usr/bin/env bash
# Reproduces the dam-break figures of docs/validation.md: CaseDambreakVal2D in ISPH at
# dp = 0.02 (our gencase) and dp = 0.01 (the real GenCase output in ../shared/fixtures), surge
# front against Koshizuka & Oka (1996) for t <= 0.75 s, wall time, steps, PPE iterations.
# Usage: tools/validate_dambreak.sh [tmax=2.0] [outdir=validation_out]
# ISPH_BIN runs that build of isph instead of building one (a copy, so that cargo can rebuild).
set -euo pipefail
cd "$(dirname "$0")/.."
TMAX=${1:-2.0}
OUT=${2:-validation_out}
SHARED=${ISPH_SHARED:-../shared}
if [ -n "${ISPH_BIN:-}" ]; then BIN=$ISPH_BIN; else cargo build --release; BIN=$PWD/target/release/isph; fi
mkdir -p "$OUT"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')"
# dp = 0.02 from our gencase
"$BIN" gencase examples_dsph/01_DamBreak/CaseDambreakVal2D_Def "$OUT/dp002/CaseDambreakVal2D" -dp:0.02 >/dev/null
"$BIN" run "$OUT/dp002/CaseDambreakVal2D" "$OUT/dp002" -tmax:"$TMAX" -noprogress -quiet
# dp = 0.01 from the real GenCase output
"$BIN" run "$SHARED/fixtures/gencase/CaseDambreakVal2D/CaseDambreakVal2D" "$OUT/dp001" -tmax:"$TMAX" -noprogress -quiet
for d in dp002 dp001; do
  echo "== $d"
  grep -E "Total Runtime|Steps of simulation|PPE iterations per step|Excluded particles" "$OUT/$d/Run.out"
  "$BIN" front "$OUT/$d/data" "$SHARED/fixtures/experiments/dambreak_front_koshizuka_oka_1996.txt" 0.75 "$OUT/$d/front.png"
done
