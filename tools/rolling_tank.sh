#!/bin/bash
# Rolling tank of docs/validation.md (examples_dsph/04_Sloshing/CaseSloshingRoll2D_Def.xml,
# +-2 deg at 0.4 Hz): gencase at dp, isph run to tmax with any extra run options (e.g.
# -isph_densrc:0.05, -wcsph), then how far it got and the largest fluid speed per second of
# simulated time from RunSteps.csv.
# Usage: [FREQ=0.651 AMPL=4] tools/rolling_tank.sh [dp=0.006] [tmax=6] [extra run options...]
# FREQ (Hz) and AMPL (degrees) replace the Def's mvrotsinu forcing (0.4 Hz, 2 deg), e.g. SPHERIC
# Test 10's own 4 deg at 0.651 Hz.
# Output in target/rolling_tank/dp<dp><options>[_f<FREQ>_a<AMPL>]: Run.out, RunSteps.csv,
# summary.txt. ISPH_BIN runs another build of isph (a copy, so that cargo can rebuild meanwhile).
set -e
dp=${1:-0.006}
tmax=${2:-6}
shift 2 || true
root=$(cd "$(dirname "$0")/.." && pwd)
bin="${ISPH_BIN:-$root/target/release/isph}"
tag=$(echo "$*" | tr -c 'A-Za-z0-9.' '_')
out="$root/target/rolling_tank/dp${dp}${tag}${FREQ:+_f$FREQ}${AMPL:+_a$AMPL}"
[ -x "$bin" ] || (cd "$root" && cargo build --release)
rm -rf "$out" && mkdir -p "$out"
sed -e "s/<freq v=\"0.4\"/<freq v=\"${FREQ:-0.4}\"/" -e "s/<ampl v=\"2\"/<ampl v=\"${AMPL:-2}\"/" \
  "$root/examples_dsph/04_Sloshing/CaseSloshingRoll2D_Def.xml" > "$out/Roll_Def.xml"
"$bin" gencase "$out/Roll_Def" "$out/Case" -dp:$dp > "$out/gencase.log"
load0=$(cut -d' ' -f1-3 /proc/loadavg)
set +e
/usr/bin/time -f "%e" -o "$out/wall.txt" "$bin" run "$out/Case" "$out" -tmax:$tmax -noprogress "$@" > "$out/run.log" 2>&1
rc=$?
set -e
{
  echo "dp = $dp, options: $*; $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $load0 -> $(cut -d' ' -f1-3 /proc/loadavg); wall $(tail -1 "$out/wall.txt") s"
  [ $rc -eq 0 ] && echo "finished tmax = $tmax s" || echo "stopped: $(grep -m1 -i 'exception\|error' "$out/Run.out" "$out/run.log" | head -1)"
  # Largest fluid speed in each second of simulated time (RunSteps.csv).
  awk -F';' 'NR == 1 { for (i = 1; i <= NF; i++) { if ($i ~ /^Time/) t = i; if ($i ~ /^MaxSpeed/) s = i }; next }
    { k = int($t); if ($s > m[k]) m[k] = $s; if (k > kmax) kmax = k; last = $t }
    END { printf "reached t = %s s; max fluid speed per second:", last; for (k = 0; k <= kmax; k++) printf " %.3f", m[k]; print "" }' "$out/RunSteps.csv"
} | tee "$out/summary.txt"
