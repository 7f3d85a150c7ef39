#!/bin/bash
# SPHERIC Test 6 (moving square): gencase + isph run of examples_dsph/05_MovingSquare, then
# C_D = -F_x / (0.5 rho U^2 L) (rho = U = L = 1) from BlockForces.csv: the start-up peak and
# the mean over 2-7 s against the reference of spec/isph.md section 13.3 (Colagrossi, Re = 100:
# peak 8.92 at 0.561 s, mean 1.88), and a plot of C_D(t) against the reference curve
# (examples_dsph/05_MovingSquare/Force_Re100_Colagrossi.csv).
# Usage: tools/moving_square.sh [dp] [tmax] [Re] [cpu|gpu]   (defaults 0.05, 8, 100 and cpu; Re
# sets the viscosity nu = U L / Re in a copy of the Def.xml; the reference numbers are for Re = 100
# only; gpu runs `isph run -gpu`, on whatever adapter that opens, lavapipe included). RUN_OPTS in
# the environment adds run options (e.g. RUN_OPTS=-isph_densrc:0.05) and a tag to the output folder;
# COEFH replaces the Def's coefh (1.0: h = 1.41 dp) in a copy, and tags the folder _h<COEFH>.
# Output in target/moving_square/dp<dp>_re<Re>[_gpu]: cd.csv (t;cd;cd_p;cd_v), cd.png, Run.out,
# summary.txt (particles, wall time, machine load, C_D peak and 2-7 s mean). ISPH_BIN runs another
# build of isph (a copy, so that cargo can rebuild meanwhile).
set -e
dp=${1:-0.05}
tmax=${2:-8}
re=${3:-100}
device=${4:-cpu}
case "$device" in
  cpu) devflag=""; suffix="" ;;
  gpu) devflag="-gpu"; suffix="_gpu" ;;
  *) echo "device: cpu or gpu, not '$device'"; exit 2 ;;
esac
root=$(cd "$(dirname "$0")/.." && pwd)
bin="${ISPH_BIN:-$root/target/release/isph}"
out="$root/target/moving_square/dp${dp}_re$re$suffix${COEFH:+_h$COEFH}$(echo "${RUN_OPTS:-}" | tr -c 'A-Za-z0-9.\n' '_')"
[ -x "$bin" ] || (cd "$root" && cargo build --release)
rm -rf "$out" && mkdir -p "$out"
def="$root/examples_dsph/05_MovingSquare/MovingSquare_Def.xml"
if [ "$re" != "100" ]; then
  nu=$(awk -v re="$re" 'BEGIN { printf "%.10g", 1 / re }')
  sed -E "s|(key=\"Visco\" value=\")[^\"]*\"|\1$nu\"|" "$def" > "$out/MovingSquare_Def.xml"
  grep -q "key=\"Visco\" value=\"$nu\"" "$out/MovingSquare_Def.xml" || { echo "could not set Visco in the Def.xml copy"; exit 1; }
  def="$out/MovingSquare_Def.xml"
fi
if [ -n "${COEFH:-}" ]; then
  sed -e "s|<coefh value=\"1.0\"|<coefh value=\"$COEFH\"|" "$def" > "$out/MovingSquare_h_Def.xml"
  grep -q "<coefh value=\"$COEFH\"" "$out/MovingSquare_h_Def.xml" || { echo "could not set coefh in the Def.xml copy"; exit 1; }
  def="$out/MovingSquare_h_Def.xml"
fi
"$bin" gencase "${def%.xml}" "$out/MovingSquare" -dp:$dp > "$out/gencase.log"
set +e
/usr/bin/time -f "%e" -o "$out/wall.txt" "$bin" run "$out/MovingSquare" "$out" -tmax:$tmax $devflag ${RUN_OPTS:-} > "$out/run.log" 2>&1
rc=$?
set -e
[ $rc -eq 0 ] || echo "run stopped early (see $out/Run.out): $(grep -m1 Exception "$out/Run.out")"
np=$(grep -m1 '^CaseNp=' "$out/Run.out" | cut -d= -f2)
nf=$(grep -m1 '^CaseNfluid=' "$out/Run.out" | cut -d= -f2)
awk -F';' 'NR == 1 { print "t;cd;cd_p;cd_v"; next } { printf "%s;%.6g;%.6g;%.6g\n", $1, -2 * ($5 + $8), -2 * $5, -2 * $8 }' \
  "$out/BlockForces.csv" > "$out/cd.csv"
{
  echo "Re = $re, dp = $dp on $(grep -m1 '^Device=' "$out/Run.out" | cut -d'"' -f2): $np particles ($nf fluid), $(tail -1 "$out/wall.txt") s wall, load $(cut -d' ' -f1-3 /proc/loadavg) (1/5/15 min) at the end"
  awk -F';' -v dp="$dp" 'NR > 1 {
      t = $1; c = $2; cp = $3; cv = $4
      if (c > best) { best = c; bt = t; bp = cp; bv = cv }
      if (t >= 2 && t <= 7) { s += c; sp += cp; sv += cv; ss += c * c; n++ }
      last = t
    }
    END {
      printf "dp = %s: ran to t = %.3f s\n", dp, last
      printf "C_D peak %.3f (pressure %.3f, viscous %.3f) at t = %.3f s; reference (Re = 100) 8.92 (8.31 + 0.62) at 0.561 s\n", best, bp, bv, bt
      if (n > 0) {
        m = s / n
        printf "C_D mean over 2-7 s: %.3f (pressure %.3f, viscous %.3f), std %.3f over %d steps; reference (Re = 100) 1.88 (1.69 + 0.19), std 0.05\n", m, sp / n, sv / n, sqrt(ss / n - m * m), n
      } else print "C_D mean over 2-7 s: not reached"
    }' "$out/cd.csv"
  # The viscous part against time, means over +-0.1 s, with the reference's (Re = 100).
  ref="$root/examples_dsph/05_MovingSquare/Force_Re100_Colagrossi.csv"
  line="viscous C_D (mean of t +- 0.1 s), run / reference (Re = 100):"
  for t in 0.5 1 1.5 2 3 4 5 6 7; do
    line="$line $(awk -F';' -v t=$t '!/^#/ && $1 + 0 >= t - 0.1 && $1 + 0 <= t + 0.1 && $1 != "t" { s += $4; n++ }
      END { if (n) printf "%.3f", s / n; else printf "-" }' "$out/cd.csv")"
    line="$line/$(awk -F';' -v t=$t '!/^#/ && $1 + 0 >= t - 0.1 && $1 + 0 <= t + 0.1 && $1 != "t" { s += $3; n++ }
      END { if (n) printf "%.3f", s / n; else printf "-" }' "$ref") at $t s;"
  done
  echo "$line"
} | tee "$out/summary.txt"
scheme="ISPH"
case " ${RUN_OPTS:-} " in *" -wcsph "*) scheme="WCSPH" ;; esac
"$bin" plot-csv "$out/cd.png" \
  "$root/examples_dsph/05_MovingSquare/Force_Re100_Colagrossi.csv:t:cd_p+cd_v:Colagrossi Re = 100 (reference)" \
  "$out/cd.csv:t:cd:isph $scheme Re = $re, dp = $dp" \
  -title "SPHERIC Test 6: drag of the moving square" -x "t [s]" -y "C_D"
echo "plot: $out/cd.png"
