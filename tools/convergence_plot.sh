#!/usr/bin/env bash
# The convergence figure of docs/validation.md ("Convergence"): log10 of the error against
# log10 dp for the Taylor–Green vortex (L1 velocity error at t = 2 s, ISPH and the WCSPH mode,
# 25², 50², 100²) and the dam-break surge front with one viscosity (self-convergence: the RMS
# difference of neighbouring resolutions, plotted at the finer one's dp), with lines of slope 1
# and 2 for the eye. A straight series' slope is its observed order.
# Usage: tools/convergence_plot.sh [out=convergence_out] [png=docs/img/convergence.png]
# It runs the three studies (about 4 min on the 2-core machine when it is quiet; finished
# dam-break runs in out/dambreak are reused, as tools/convergence_dambreak.sh does).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-convergence_out}
PNG=${2:-docs/img/convergence.png}
mkdir -p "$OUT"
cargo build --release
BIN=$PWD/target/release/isph
echo "machine: $(nproc) cores, $(sed -n 's/^model name[[:space:]]*: *//p' /proc/cpuinfo | head -1), $(date -u '+%F %H:%M UTC'), load $(cut -d' ' -f1-3 /proc/loadavg)"

# "dp 0.04: ... L1 1.378 % of U, ..." -> "log10 dp;log10 L1"
tg_csv() {
  awk 'BEGIN { print "log10_dp;log10_err" }
       /^dp / { dp = $2; sub(":", "", dp)
                for (i = 1; i < NF; i++) if ($i == "L1") { l1 = $(i + 1) / 100 }
                printf "%.6f;%.6f\n", log(dp) / log(10), log(l1) / log(10) }' "$1"
}
cargo test --release --test taylor_green taylor_green_convergence -- --ignored --nocapture 2>&1 \
  | grep -E "^dp " | tee "$OUT/tg_isph.log"
cargo test --release --test taylor_green taylor_green_wcsph -- --ignored --nocapture 2>&1 \
  | grep -E "^dp " | tee "$OUT/tg_wcsph.log"
tg_csv "$OUT/tg_isph.log" > "$OUT/tg_isph.csv"
tg_csv "$OUT/tg_wcsph.log" > "$OUT/tg_wcsph.csv"

VISCS=fixed DPS="0.04 0.02 0.01" tools/convergence_dambreak.sh 0.75 3.124252e-3 "$OUT/dambreak" \
  | tee "$OUT/dambreak.log"
awk 'BEGIN { print "log10_dp;log10_err" }
     /^self-convergence/ {
       for (i = 1; i <= NF; i++) {
         if ($i == "coarse-medium") cm = $(i + 1)
         if ($i == "medium-fine") mf = $(i + 1)
       }
       printf "%.6f;%.6f\n", log(0.02) / log(10), log(cm) / log(10)
       printf "%.6f;%.6f\n", log(0.01) / log(10), log(mf) / log(10)
     }' "$OUT/dambreak.log" > "$OUT/dambreak.csv"
[ "$(wc -l < "$OUT/dambreak.csv")" -eq 3 ] || { echo "no self-convergence line in $OUT/dambreak.log"; exit 1; }

# Slopes 1 and 2 through the finest ISPH Taylor–Green point, over the plotted dp range.
awk -F';' 'NR > 1 { x = $1; y = $2 } END {
    print "log10_dp;order1;order2"
    for (k = 0; k <= 1; k++) { xx = x + k * 0.7; printf "%.6f;%.6f;%.6f\n", xx, y + (xx - x), y + 2 * (xx - x) } }' \
  "$OUT/tg_isph.csv" > "$OUT/slopes.csv"

"$BIN" plot-csv "$PNG" \
  "$OUT/tg_isph.csv:log10_dp:log10_err:Taylor-Green L1 at 2 s, ISPH" \
  "$OUT/tg_wcsph.csv:log10_dp:log10_err:Taylor-Green L1 at 2 s, WCSPH mode" \
  "$OUT/dambreak.csv:log10_dp:log10_err:dam-break front, one nu: difference to the coarser run (m)" \
  "$OUT/slopes.csv:log10_dp:order1:slope 1" \
  "$OUT/slopes.csv:log10_dp:order2:slope 2" \
  -title "Convergence: error against resolution" -x "log10 dp (dp in m; Taylor-Green: L = 1 m)" \
  -y "log10 error (TG: of U; dam break: m)"
echo "plot: $PNG"
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
