#!/bin/bash
# How strongly the moving tank walls set the water sloshing, ISPH against the WCSPH mode
# (docs/validation.md, "Rolling tank against linear theory", WCSPH's weak free mode).
#  1. CaseSloshingTilt2D (tilted 3 deg in 0.2 s, then held): both modes to TMAX, MeasureTool
#     elevation near both walls, the antisymmetric part (left - right)/2, its extrema after
#     0.4 s, the sloshing period and the decay rate fitted to them.
#  2. With ROLL=DP: the surface elevation near both walls of the 1-degree rolled tank of
#     tools/rolling_tank_linear.sh (its isph and wcsph runs at that DP must exist), fitted by
#     least squares at the forcing and the first natural frequency (the pressures of that
#     script measure the same split at the probes).
# Modes: isph, wcsph (DBC walls, as the case), wcsph_mdbc (-wcsph -mdbc); the rolled tank's
# wcsph_mdbc run is used where tools/rolling_tank_linear.sh made one.
# WCSPH_OPTS adds options to both WCSPH runs of the tilted tank (e.g. -ddt:1, -verlet).
# DP=<dp> runs the tilted tank at that spacing (default the case's 0.01); the fluid centroid's
# period against linear theory is printed for it too.
# Usage: [ROLL=0.01] [DP=0.005] [WCSPH_OPTS=...] tools/sloshing_response.sh [tmax=6]
# Needs python3 (standard library only) for the fits.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/target/release/isph"
tmax=${1:-6}
[ -x "$bin" ] || (cd "$root" && cargo build --release)
out="$root/target/sloshing_response"
rm -rf "$out" && mkdir -p "$out"
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
"$bin" gencase "$root/examples_dsph/04_Sloshing/CaseSloshingTilt2D_Def" "$out/Case" ${DP:+-dp:$DP} > /dev/null
# Vertical lines 2 cm inside each wall of the 0.4 m tank (fluid from x = 0 to 0.4 m).
cat > "$out/lines.txt" <<'EOF'
POINTSLIST
0.02 0 0.0
0 0 0.001
1 1 201
POINTSLIST
0.38 0 0.0
0 0 0.001
1 1 201
EOF
for m in isph wcsph wcsph_mdbc; do
  flag=""; [ $m = wcsph ] && flag="-wcsph ${WCSPH_OPTS:-}"
  [ $m = wcsph_mdbc ] && flag="-wcsph -mdbc ${WCSPH_OPTS:-}"
  /usr/bin/time -f "%e" -o "$out/wall_$m.txt" "$bin" run "$out/Case" "$out/$m" -tmax:"$tmax" $flag -noprogress -quiet > /dev/null
  "$bin" measuretool -dirdata "$out/$m/data" -points "$out/lines.txt" -elevation:0.5 -savecsv "$out/e_$m" > /dev/null
  mkdir -p "$out/c_$m"
  "$bin" partvtk -dirdata "$out/$m/data" -savecsv "$out/c_$m/P" -onlytype:-all,+fluid -vars:-all > /dev/null
  echo "$m: wall $(cat "$out/wall_$m.txt") s"
done
python3 - "$out" <<'EOF'
import math, sys
out = sys.argv[1]
for m in ("isph", "wcsph", "wcsph_mdbc"):
    rows = [l.strip().split(';') for l in open(f"{out}/e_{m}_Elevation.csv") if l[0].isdigit()]
    a = [[float(x) for x in r[1:4]] for r in rows if float(r[1]) >= 0.4]
    t = [r[0] for r in a]
    s = [0.5 * (r[1] - r[2]) for r in a]
    mu = sum(s) / len(s)
    s = [x - mu for x in s]
    ext = []
    for i in range(1, len(s) - 1):
        if (s[i] > s[i-1] and s[i] >= s[i+1]) or (s[i] < s[i-1] and s[i] <= s[i+1]):
            y0, y1, y2 = s[i-1], s[i], s[i+1]
            d = y0 - 2 * y1 + y2
            off = 0.5 * (y0 - y2) / d if d != 0 else 0.0
            e = (t[i] + off * (t[i+1] - t[i]), y1 - 0.25 * (y0 - y2) * off)
            # Crests and troughs alternate: a second extremum of the same sign (a ripple on
            # the slope) keeps only the larger one.
            if ext and (ext[-1][1] > 0) == (e[1] > 0):
                if abs(e[1]) > abs(ext[-1][1]):
                    ext[-1] = e
            else:
                ext.append(e)
    ext = [(tt, abs(v)) for tt, v in ext]
    print(f"{m}: |extrema| after 0.4 s (t: mm) " + " ".join(f"{tt:.2f}:{1e3*v:.2f}" for tt, v in ext))
    n = len(ext) - 1
    rate = math.log(ext[0][1] / ext[-1][1]) / (ext[-1][0] - ext[0][0])
    period = 2 * (ext[-1][0] - ext[0][0]) / n
    print(f"  first {1e3*ext[0][1]:.2f} mm, period {period:.3f} s, decay rate {rate:.3f} 1/s, damping ratio {rate*period/(2*math.pi):.4f}")
EOF
# The fluid's horizontal centroid after 0.4 s: its period from the zero crossings about its
# mean (the tank is held still after 0.2 s) against linear theory w1^2 = g k tanh(k h),
# k = pi/L, with L and h the particle-filled width and depth (walls dp/2 beyond the fluid).
python3 - "$out" <<'EOF'
import glob, math, sys
out = sys.argv[1]
def fluid(f):
    lines = open(f).read().split("\n")
    return float(lines[1].split(";")[0]), [[float(v) for v in l.split(";")[:3]] for l in lines[4:] if l.count(";") >= 3]
_, xs = fluid(f"{out}/c_isph/P_0000.csv")
x0 = sorted(set(round(p[0], 9) for p in xs))
dp = min(b - a for a, b in zip(x0, x0[1:]))
width = x0[-1] - x0[0] + dp
depth = len(xs) * dp * dp / width
k = math.pi / width
theory = 2 * math.pi / math.sqrt(9.81 * k * math.tanh(k * depth))
for m in ("isph", "wcsph", "wcsph_mdbc"):
    t, x = [], []
    for f in sorted(glob.glob(f"{out}/c_{m}/P_*.csv")):
        tt, xs = fluid(f)
        if tt >= 0.4:
            t.append(tt)
            x.append(sum(p[0] for p in xs) / len(xs))
    mu = sum(x) / len(x)
    y = [v - mu for v in x]
    zc = [t[i] - y[i] * (t[i+1] - t[i]) / (y[i+1] - y[i]) for i in range(len(y) - 1) if y[i] * y[i+1] < 0]
    per = 2 * (zc[-1] - zc[0]) / (len(zc) - 1)
    first = max(abs(v) for v, tt in zip(y, t) if tt < zc[1])
    print(f"{m}: centroid period {per:.4f} s ({100*(per/theory-1):+.1f} % against theory {theory:.4f} s, L {width:.3f} m, h {depth:.4f} m), first excursion {1e3*first:.2f} mm")
EOF
[ -n "${ROLL:-}" ] || exit 0
rl="$root/target/rolling_tank_linear/dp$ROLL"
roll_modes="isph wcsph"; [ -d "$rl/wcsph_mdbc/data" ] && roll_modes="$roll_modes wcsph_mdbc"
for m in isph wcsph; do
  [ -d "$rl/$m/data" ] || { echo "no $rl/$m: run tools/rolling_tank_linear.sh $ROLL 5 \"isph wcsph wcsph_mdbc\" first" >&2; exit 1; }
done
# Lines 2.5 dp inside the walls of the 0.6 m tank, around the 0.2 m still surface.
awk -v d="$ROLL" 'BEGIN { for (k = 0; k < 2; k++) { x = (k == 0) ? 2.5 * d : 0.6 - 2.5 * d;
  printf "POINTSLIST\n%.6f 0 0.10\n0 0 0.001\n1 1 201\n", x } }' > "$out/roll_lines.txt"
for m in $roll_modes; do
  "$bin" measuretool -dirdata "$rl/$m/data" -points "$out/roll_lines.txt" -elevation:0.5 -savecsv "$out/r_$m" > /dev/null
done
# The forcing and first-mode frequencies as isph roll-theory computes them from the case.
freqs=$("$bin" roll-theory "$rl/Case" -tmax:0.1 -point:0.1:0.1 2>/dev/null |
  sed -n 's/.*(w = \([0-9.]*\) rad\/s), first mode [0-9.]* Hz (w1 = \([0-9.]*\) rad\/s.*/\1 \2/p')
python3 - "$out" $freqs $roll_modes <<'EOF'
import math, sys
out, w, w1, modes = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4:]
def solve(A, b):
    n = len(b); M = [row[:] + [b[i]] for i, row in enumerate(A)]
    for i in range(n):
        p = max(range(i, n), key=lambda r: abs(M[r][i])); M[i], M[p] = M[p], M[i]
        for r in range(n):
            if r != i:
                f = M[r][i] / M[i][i]
                M[r] = [x - f * y for x, y in zip(M[r], M[i])]
    return [M[i][n] / M[i][i] for i in range(n)]
def amplitudes(t, z):
    cols = [[f(om * x) for x in t] for om in (w, w1) for f in (math.cos, math.sin)]
    A = [[sum(a * b for a, b in zip(ci, cj)) for cj in cols] for ci in cols]
    c = solve(A, [sum(a * y for a, y in zip(ci, z)) for ci in cols])
    return math.hypot(c[0], c[1]), math.hypot(c[2], c[3])
print(f"rolled tank, w = {w:.4f}, w1 = {w1:.4f} rad/s; elevation amplitudes over 0.1-5 s:")
for m in modes:
    rows = [l.strip().split(';') for l in open(f"{out}/r_{m}_Elevation.csv") if l[0].isdigit()]
    a = [[float(x) for x in r[1:4]] for r in rows if float(r[1]) >= 0.1]
    t = [r[0] for r in a]
    for k, side in ((1, "left"), (2, "right")):
        z = [r[k] for r in a]; mu = sum(z) / len(z); z = [x - mu for x in z]
        f, fr = amplitudes(t, z)
        print(f"  {m} {side}: forced {1e3*f:.2f} mm, free {1e3*fr:.2f} mm")
EOF
