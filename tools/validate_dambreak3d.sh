#!/usr/bin/env bash
# Reproduces the SPHERIC Test 2 figures of docs/validation.md: the MARIN dam break onto a box
# (Kleefsman et al. 2005; examples_dsph/07_DambreakObstacle) in ISPH and in isph's WCSPH at one
# particle spacing; water heights at H1-H4 and pressures at P1/P3 against the experiment;
# per-gauge RMS, first arrival and first peak; plots in OUT/plots.
# Heights: MeasureTool elevation (highest crossing of the kernel sum 0.5) of all particles, walls
# included, so that a film one particle thick on the floor counts (fluid alone never reaches 0.5
# in a single layer); the floor surface is the wall particles' plane + dp/2 (where the lowest
# fluid particle's volume starts), so the lines start there and dp/2 is subtracted.
# H_RULE=wetted (default) reads each line as a resistance wave probe does, the wetted length above
# the floor (measuretool -isph_wetted), so a jet crossing the line above a dry gap adds its
# thickness, not its height; H_RULE=highest is MeasureTool's own rule, the highest crossing.
# Pressures: Shepard interpolation of the fluid one dp in front of the face. -kclimit:0.1: P1
# sits in the corner of the floor and the face (0.021 m up, half a particle at dp = 0.04), where
# fluid can fill at most a quarter of the kernel (measured 0.11-0.26 while submerged, so the
# default 0.5 would read it dry); a dry probe, or one touched by a few droplets, reads 0.
# Usage: tools/validate_dambreak3d.sh [dp=0.04] [tmax=6] [outdir=validation_out/dambreak3d]
# Env: TOUT (Part output interval, default 0.005 s), WCSPH_TMAX (default tmax), SKIP_WCSPH=1,
# RUN_OPTS (more isph run options for every run, e.g. -gpu), REUSE=1 (keep runs whose Run.out says finished), POST_ONLY=1 (no run at all: post-process the
# Part files present, e.g. of runs stopped early; the tables then cover the time they reached),
# CONTINUE=1 (continue each run present from its last Part file to tmax, then post-process all),
# SKIP_ISPH=1, WCSPH_OPTS (more options for the WCSPH run only, e.g. -mdbc), ISPH_BIN (run that
# build of isph, e.g. a copy, so that cargo can rebuild meanwhile; no cargo build then).
set -euo pipefail
cd "$(dirname "$0")/.."
DP=${1:-0.04}
TMAX=${2:-6}
OUT=${3:-validation_out/dambreak3d}/dp$DP
TOUT=${TOUT:-0.005}
EX=examples_dsph/07_DambreakObstacle
REF=$EX/reference
if [ -n "${ISPH_BIN:-}" ]; then BIN=$ISPH_BIN; else cargo build --release; BIN=$PWD/target/release/isph; fi
mkdir -p "$OUT/plots"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'); load: $(uptime | sed 's/.*load average: //')"
"$BIN" gencase "$EX/CaseDambreakObstacle_Def" "$OUT/CaseDambreakObstacle" -dp:"$DP" >"$OUT/gencase.log"
grep -E "Total particles" "$OUT/CaseDambreakObstacle.out"
# Height lines from the floor surface (z = dp/2); pressure probes one dp into the fluid (+x).
awk -v d="$DP" '/^POINTSLIST/{print; b=1; next} b==1 && NF==3 {printf "%s %s %.6f\n", $1, $2, $3+d/2; b=0; next} {print}' \
  "$REF/Gauges_H.txt" >"$OUT/lines_H.txt"
awk -v d="$DP" '/^POINTS/{p=1; print; next} p && NF==3 {printf "%.6f %s %s\n", $1+d, $2, $3; next} {print}' \
  "$REF/Gauges_P.txt" >"$OUT/probes_P.txt"
case "${H_RULE:-wetted}" in
  wetted) hrule="-isph_wetted" ;;
  highest) hrule="" ;;
  *) echo "H_RULE: wetted or highest, not '$H_RULE'"; exit 2 ;;
esac
modes=""
[ "${SKIP_ISPH:-0}" = 1 ] || modes="isph"
[ "${SKIP_WCSPH:-0}" = 1 ] || modes="$modes wcsph"
for m in $modes; do
  flag=""
  [ "$m" = wcsph ] && flag="-wcsph ${WCSPH_OPTS:-}"
  tm=$TMAX
  [ "$m" = wcsph ] && tm=${WCSPH_TMAX:-$TMAX}
  if [ "${CONTINUE:-0}" = 1 ] && [ -d "$OUT/$m/data" ]; then
    # Continue the run from its last Part file to tmax (isph run -partbegin); the new Part
    # files join the old ones, the continuation's own log stays in $OUT/${m}_cont.
    last=$(ls "$OUT/$m/data" | sed -n 's/^Part_\([0-9]*\)\.bi4$/\1/p' | sort -n | tail -1)
    last=$((10#$last))
    echo "== $m: continuing from Part $last of $OUT/$m/data to t = $tm s"
    rm -rf "$OUT/${m}_cont"
    "$BIN" run "$OUT/CaseDambreakObstacle" "$OUT/${m}_cont" $flag -partbegin:"$last" "$OUT/$m/data" \
      -tmax:"$tm" -tout:"$TOUT" -noprogress -quiet ${RUN_OPTS:-} || echo "== $m: the continuation stopped early"
    for f in "$OUT/${m}_cont/data"/Part_*.bi4; do
      n=$(basename "$f" .bi4); n=$((10#${n#Part_}))
      [ "$n" -gt "$last" ] && mv "$f" "$OUT/$m/data/"
    done
    grep -E "Total Runtime|Steps of simulation|PPE iterations per step|Excluded particles" "$OUT/${m}_cont/Run.out" || true
  elif [ "${POST_ONLY:-0}" = 1 ] || { [ "${REUSE:-0}" = 1 ] && grep -q "Finished execution" "$OUT/$m/Run.out" 2>/dev/null; }; then
    echo "== $m: post-processing the Part files in $OUT/$m/data (last: $(ls "$OUT/$m/data" | grep -c '^Part_') files)"
  else
    rm -rf "$OUT/$m"
    "$BIN" run "$OUT/CaseDambreakObstacle" "$OUT/$m" $flag -tmax:"$tm" -tout:"$TOUT" -noprogress -quiet ${RUN_OPTS:-}
  fi
  echo "== $m"
  grep -E "Total Runtime|Steps of simulation|PPE iterations per step|Excluded particles" "$OUT/$m/Run.out" || true
  "$BIN" measuretool -dirdata "$OUT/$m/data" -points "$OUT/lines_H.txt" \
    -elevation:0.5 $hrule -savecsv "$OUT/$m/H" >"$OUT/$m/measure_H.log"
  "$BIN" measuretool -dirdata "$OUT/$m/data" -points "$OUT/probes_P.txt" -onlytype:-all,+fluid \
    -kclimit:0.1 -vars:-all,+press -savecsv "$OUT/$m/P" >"$OUT/$m/measure_P.log"
done
runs_h=() runs_p=()
for m in $modes; do
  label=$(echo "$m" | tr a-z A-Z)
  runs_h+=("$label=$OUT/$m/H_Elevation.csv")
  runs_p+=("$label=$OUT/$m/P_Press.csv")
done
echo "== water heights (m), dp $DP"
"$BIN" gauges "$REF/EXP_H_Kleefsman2005.txt" "${runs_h[@]}" -png:"$OUT/plots/H" -ylabel:"water height [m]" \
  -shift:"-$(awk -v d="$DP" 'BEGIN{print d/2}')"
echo "== pressures (Pa), dp $DP, from 0.38 s (the record of the first impact)"
"$BIN" gauges "$REF/EXP_P_Kleefsman2005.txt" "${runs_p[@]}" -t0:0.38 -png:"$OUT/plots/P" -ylabel:"pressure [Pa]"
echo "load after: $(uptime | sed 's/.*load average: //')"
