#!/usr/bin/env bash
# GPU vs CPU timing of the ISPH step (needs a real GPU; lavapipe works but is slow).
#
#   tools/gpu_bench.sh [steps]
#
# Cases: CaseDambreakVal2D at dp = 0.005 and 0.0025, and the 3-D CaseDambreak (dp 0.0085, as
# in the GenCase fixture). The dp variants need a GenCase: set GENCASE to DualSPHysics's
# GenCase binary (or `isph gencase` once built); the command gets `<Def> <out> -save:all
# -dp:<dp>`. Without one, the fixture's dp = 0.01 Val2D case is benchmarked instead (said in
# the log). Each case runs examples/gpu_bench.rs: s/step, s per million particle-steps,
# PPE iterations, CPU/GPU difference. Output: stdout and $OUT_DIR/gpu_bench.txt.
set -euo pipefail
STEPS=${1:-50}
ROOT=$(cd "$(dirname "$0")/.." && pwd)
FIX=${FIXTURES:-/work/shared/fixtures/gencase}
OUT_DIR=${OUT_DIR:-$ROOT/target/gpu_bench}
GENCASE=${GENCASE:-}
mkdir -p "$OUT_DIR"
cd "$ROOT"
cargo build --release --example gpu_bench
BENCH=$ROOT/target/release/examples/gpu_bench
LOG=$OUT_DIR/gpu_bench.txt
: > "$LOG"

bench() { # bench <label> <case path without extension>
    echo "=== $1 ===" | tee -a "$LOG"
    "$BENCH" "$2" "$STEPS" 2>&1 | tee -a "$LOG"
}

VAL=CaseDambreakVal2D
if [ -n "$GENCASE" ]; then
    for dp in 0.005 0.0025; do
        out=$OUT_DIR/Val2D_dp$dp
        mkdir -p "$out"
        $GENCASE "$FIX/$VAL/${VAL}_Def" "$out/$VAL" -save:all -dp:$dp > "$out/gencase.log"
        bench "$VAL dp=$dp" "$out/$VAL"
    done
else
    echo "GENCASE not set: $VAL at the fixture's dp = 0.01 only" | tee -a "$LOG"
    bench "$VAL dp=0.01" "$FIX/$VAL/$VAL"
fi
bench "CaseDambreak (3-D) dp=0.0085" "$FIX/CaseDambreak/CaseDambreak"
echo "results in $LOG"
