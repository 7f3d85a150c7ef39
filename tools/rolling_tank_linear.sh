#!/bin/bash
# Rolling tank against linear potential-flow theory (docs/validation.md, "Rolling tank against
# linear theory"): examples_dsph/04_Sloshing/CaseSloshingRollLinear2D_Def.xml (0.6 m tank,
# 0.2 m of water, 1 deg at 0.6 Hz about the floor centre, from rest) at one dp, in ISPH and in
# the WCSPH mode; MeasureTool pressure at three probes fixed in space two dp in front of the
# walls' faces (left and right at mid-depth, left 4.5 cm below the still surface), then
# `isph roll-theory` prints each probe's errors against the theory computed from the same case
# (mean offset, RMS, RMS of the dynamic parts, highest/lowest dynamic pressure, amplitude and
# phase of the forced and of the free first-mode components), and a plot per mode.
# Pressures: Shepard interpolation of the fluid (-onlytype:-all,+fluid), kclimit 0.3. Two dp
# from the face the kernel (radius 2h = 2.8 dp) is nearly all fluid, and the rolling wall,
# which moves by theta (z - z_axis) = 1.7 mm at the probes' height, never reaches it.
# Usage: [IMG=docs/img/rolling_tank_linear] [POST_ONLY=1] tools/rolling_tank_linear.sh [dp=0.01]
#        [tmax=5] [modes="isph wcsph"] [extra run options...]
#        (modes: isph, wcsph (DBC walls, as the case), wcsph_mdbc (-wcsph -mdbc))
# POST_ONLY=1 skips the runs and post-processes the Part files already in the output folder.
# COEFSOUND replaces the Def's coefsound (20; c0 = coefsound * sqrt(g h_swl)), e.g. to see what
# WCSPH's compressibility does; ISPH ignores it. ISPH_BIN runs another build of isph.
# Output in target/rolling_tank_linear/dp<dp>[_cs<COEFSOUND>]: <mode>/Run.out, <mode>/P_Press.csv,
# <mode>/errors.txt, <mode>/theory.csv, <mode>/press.png (pressures), <mode>/press_dyn.png (each minus its mean), summary.txt.
set -e
IMG=${IMG:-}
POST_ONLY=${POST_ONLY:-0}
dp=${1:-0.01}
tmax=${2:-5}
modes=${3:-isph wcsph}
shift 3 || shift $#
root=$(cd "$(dirname "$0")/.." && pwd)
bin="${ISPH_BIN:-$root/target/release/isph}"
out="$root/target/rolling_tank_linear/dp${dp}${COEFSOUND:+_cs$COEFSOUND}"
[ -x "$bin" ] || (cd "$root" && cargo build --release)
mkdir -p "$out"
sed -e "s/<coefsound value=\"20\"/<coefsound value=\"${COEFSOUND:-20}\"/" \
  "$root/examples_dsph/04_Sloshing/CaseSloshingRollLinear2D_Def.xml" > "$out/Roll_Def.xml"
grep -q "<coefsound value=\"${COEFSOUND:-20}\"" "$out/Roll_Def.xml" || { echo "coefsound not set" >&2; exit 2; }
"$bin" gencase "$out/Roll_Def" "$out/Case" -dp:$dp > "$out/gencase.log"
np=$(grep -m1 "Total particles" "$out/gencase.log")
# The walls' inner faces are dp/2 beyond the outermost fluid particles (x = dp, 0.6 - dp),
# i.e. at dp/2 and 0.6 - dp/2; the probes 2 dp further in.
awk -v d=$dp 'BEGIN { print "POINTS"; printf "%.6f 0 0.1\n%.6f 0 0.1\n%.6f 0 0.16\n", 2.5*d, 0.6-2.5*d, 2.5*d }' > "$out/probes.txt"
summary="$out/summary.txt"
echo "dp = $dp: $np; $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p')" > "$summary"
for m in $modes; do
  flag=""
  [ "$m" = wcsph ] && flag="-wcsph"
  [ "$m" = wcsph_mdbc ] && flag="-wcsph -mdbc"
  if [ "$POST_ONLY" = 1 ]; then
    # Post-process the Part files of an earlier run (its wall time and loads as recorded).
    [ -d "$out/$m/data" ] || { echo "POST_ONLY: no run in $out/$m" >&2; exit 1; }
    grep -q "Finished execution" "$out/$m/Run.out" && rc=0 || rc=1
    read -r load0 load1 < "$out/$m/load.txt" || true
  else
    rm -rf "$out/$m" && mkdir -p "$out/$m"
    load0=$(cut -d' ' -f1 /proc/loadavg)
    set +e
    /usr/bin/time -f "%e" -o "$out/$m/wall.txt" "$bin" run "$out/Case" "$out/$m" $flag -tmax:$tmax -noprogress "$@" > "$out/$m/run.log" 2>&1
    rc=$?
    set -e
    load1=$(cut -d' ' -f1 /proc/loadavg)
    echo "$load0 $load1" > "$out/$m/load.txt"
  fi
  "$bin" measuretool -dirdata "$out/$m/data" -points "$out/probes.txt" -onlytype:-all,+fluid \
    -kclimit:0.3 -vars:-all,+press -savecsv "$out/$m/P" > "$out/$m/measure.log"
  {
    echo "== $m: $([ $rc -eq 0 ] && echo "finished tmax = $tmax s" || echo "stopped (rc $rc)"), wall $(tail -1 "$out/$m/wall.txt") s, load average (1 min) $load0 -> $load1"
    "$bin" roll-theory "$out/Case" -compare:"$out/$m/P_Press.csv" -from:0.1 -savecsv "$out/$m/theory.csv"
    # The same after the start-up transient (WCSPH's acoustic waves from the impulsive start
    # die out by t ~ 1.5 s; the theory's free modes do not, it has no damping).
    echo "from t = 1.5 s:"
    "$bin" roll-theory "$out/Case" -compare:"$out/$m/P_Press.csv" -from:1.5 | tail -n 3
  } | tee "$out/$m/errors.txt" >> "$summary"
  "$bin" plot-csv "$out/$m/press.png" -title "Rolling tank 1 deg 0.6 Hz, dp $dp: $m against linear theory" \
    -x "t [s]" -y "p [Pa]" \
    "$out/$m/theory.csv:Time [s]:Theory_0 [Pa]:theory left 0.10" "$out/$m/theory.csv:Time [s]:Measured_0 [Pa]:$m left 0.10" \
    "$out/$m/theory.csv:Time [s]:Theory_1 [Pa]:theory right 0.10" "$out/$m/theory.csv:Time [s]:Measured_1 [Pa]:$m right 0.10" \
    "$out/$m/theory.csv:Time [s]:Theory_2 [Pa]:theory left 0.16" "$out/$m/theory.csv:Time [s]:Measured_2 [Pa]:$m left 0.16" > /dev/null
  "$bin" plot-csv "$out/$m/press_dyn.png" -title "Dynamic pressure (minus the mean), dp $dp: $m against linear theory" \
    -x "t [s]" -y "p - mean [Pa]" \
    "$out/$m/theory.csv:Time [s]:TheoryDyn_0 [Pa]:theory left 0.10" "$out/$m/theory.csv:Time [s]:MeasuredDyn_0 [Pa]:$m left 0.10" \
    "$out/$m/theory.csv:Time [s]:TheoryDyn_2 [Pa]:theory left 0.16" "$out/$m/theory.csv:Time [s]:MeasuredDyn_2 [Pa]:$m left 0.16" > /dev/null
  # IMG=docs/img/rolling_tank_linear copies the dynamic plot to ${IMG}_dp<dp>_<mode>.png.
  [ -n "$IMG" ] && cp "$out/$m/press_dyn.png" "${IMG}_dp${dp}_$m.png"
done
cat "$summary"
