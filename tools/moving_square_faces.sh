#!/bin/bash
# Where the moving square's drag comes from: the pressure and viscous parts of C_D split by the
# region the fluid particle of each fluid-body pair lies in (front, back, top, bottom face, or
# a corner region), recomputed from the Part files of a tools/moving_square.sh run with the
# solver's pair terms (CpuIsph::block_forces: the pair form V_i V_b (p_i + p_b - 2 p_level) grad W
# with p_level the body's wet mean, and the Morris term with Adami's mirror u_b = 2U - u_bar).
# It is a diagnostic, not the solver's own sum: Part files hold r^{n+1} (the solver sums at r*)
# and it leaves out the viscous tau factor (clamped to [0.8, 1.25]), so its totals differ from
# BlockForces.csv by a few per cent (dp = 0.05, 2-7 s: viscous 0.138 against 0.135).
# In the continuum the viscous drag comes from the top and bottom faces alone: on a rigid no-slip
# face the normal viscous stress 2 mu du_n/dn = -2 mu div_t u_t vanishes.
# Usage: tools/moving_square_faces.sh [dp=0.05] [first=20] [last=70] [every=5] [Re=100]
# (Part numbers; TimeOut is 0.1 s, so the defaults average t = 2, 2.5, ..., 7 s.) RUN_OPTS and
# COEFH pick the run made with them, as in tools/moving_square.sh; h is read from its Case.xml.
# Needs python3 (standard library only). Output: faces.txt in the run's folder.
set -e
dp=${1:-0.05}
first=${2:-20}
last=${3:-70}
every=${4:-5}
re=${5:-100}
root=$(cd "$(dirname "$0")/.." && pwd)
bin="${ISPH_BIN:-$root/target/release/isph}"
run="$root/target/moving_square/dp${dp}_re$re${COEFH:+_h$COEFH}$(echo "${RUN_OPTS:-}" | tr -c 'A-Za-z0-9.\n' '_')"
[ -d "$run/data" ] || { echo "no run in $run: run tools/moving_square.sh $dp <tmax> $re first"; exit 2; }
csv="$run/faces_csv"
rm -rf "$csv" && mkdir -p "$csv"
"$bin" partvtk -dirdata "$run/data" -first:$first -last:$last -savecsv "$csv/P" -vars:+vel,+press,+mk > "$csv/partvtk.log"
files=$(for ((k = first; k <= last; k += every)); do printf "%s/P_%04d.csv " "$csv" $k; done)
# The smoothing length as the run used it (COEFH runs of tools/moving_square.sh change it).
h=$(grep -o '<h value="[^"]*"' "$run/MovingSquare.xml" | head -1 | cut -d'"' -f2)
python3 - "$dp" "$re" "$h" $files <<'EOF' | tee "$run/faces.txt"
import collections, math, sys

dp, re, h = float(sys.argv[1]), float(sys.argv[2]), float(sys.argv[3])
U, L = 1.0, 1.0
nu = U * L / re
alpha = 7.0 / (4.0 * math.pi * h * h)
eta2 = 0.01 * h * h
V = dp * dp
BODY_MK = 11  # setmkbound mk=1 -> Mk 11 (boundary mks follow the fluid count of 10)


def w(r):
    q = r / h
    return alpha * (1 - q / 2) ** 4 * (2 * q + 1) if q < 2 else 0.0


def fp(r):  # (dW/dr) / r
    q = r / h
    return alpha * (-5 * q * (1 - q / 2) ** 3) / (h * r) if q < 2 else 0.0


def read(fn):
    """Pos.x, Pos.z, Vel.x, Press and Mk of every particle, by the CSV header's names."""
    rows, col = [], None
    for line in open(fn):
        p = [c.strip() for c in line.split(";")]
        if col is None:
            if p[0].startswith("Pos.x"):
                names = [c.split(" [")[0] for c in p]
                col = [names.index(c) for c in ("Pos.x", "Pos.z", "Vel.x", "Press", "Mk")]
            continue
        if len(p) > max(col):
            v = [p[c] for c in col]
            rows.append(dict(x=float(v[0]), z=float(v[1]), ux=float(v[2]), p=float(v[3]), mk=int(v[4])))
    return rows


mean = collections.defaultdict(float)
names = ("front", "back", "top", "bottom", "corner")
print(f"dp = {dp}, h = {h}, Re = {re}: C_D parts by region of the fluid particle (pressure / viscous)")
for fn in sys.argv[4:]:
    rows = read(fn)
    body = [r for r in rows if r["mk"] == BODY_MK]
    fluid = [r for r in rows if r["mk"] < 10]
    x0 = min(b["x"] for b in body) - dp / 2
    x1 = max(b["x"] for b in body) + dp / 2
    z0 = min(b["z"] for b in body) - dp / 2
    z1 = max(b["z"] for b in body) + dp / 2
    cell = 2 * h
    grid = collections.defaultdict(list)
    for f in fluid:
        if x0 - cell < f["x"] < x1 + cell and z0 - cell < f["z"] < z1 + cell:
            grid[(int(f["x"] // cell), int(f["z"] // cell))].append(f)

    def region(f):
        cx = "back" if f["x"] < x0 else ("front" if f["x"] > x1 else "")
        cz = "bottom" if f["z"] < z0 else ("top" if f["z"] > z1 else "")
        return "corner" if cx and cz else (cx or cz)

    pairs = []  # (body particle, its fluid neighbours with distances)
    for b in body:
        near = []
        for i in (-1, 0, 1):
            for j in (-1, 0, 1):
                for f in grid.get((int(b["x"] // cell) + i, int(b["z"] // cell) + j), ()):
                    r = math.hypot(f["x"] - b["x"], f["z"] - b["z"])
                    if r < 2 * h:
                        near.append((f, r))
        if near:
            pairs.append((b, near))
    level = sum(b["p"] for b, _ in pairs) / len(pairs)  # the wet mean (enclosed gauge)
    fx = collections.defaultdict(lambda: [0.0, 0.0])
    for b, near in pairs:
        s = sum(V * w(r) for _, r in near)
        ubar = sum(V * w(r) * f["ux"] for f, r in near) / s
        ub = 2 * U - ubar
        for f, r in near:
            k = fp(r)
            part = fx[region(f)]
            part[0] += V * V * (f["p"] + b["p"] - 2 * level) * k * (f["x"] - b["x"])
            part[1] -= V * V * 2 * nu * k * r * r / (r * r + eta2) * (f["ux"] - ub)
    cd = {n: (-2 * fx[n][0] / (U * U * L), -2 * fx[n][1] / (U * U * L)) for n in names}
    tot = (sum(v[0] for v in cd.values()), sum(v[1] for v in cd.values()))
    cells = "  ".join(f"{n} {cd[n][0]:.3f}/{cd[n][1]:.4f}" for n in names)
    print(f"{fn.rsplit('/', 1)[-1]}: {cells}  total {tot[0]:.3f}/{tot[1]:.4f}")
    for n in names:
        mean[n + "p"] += cd[n][0] / (len(sys.argv) - 4)
        mean[n + "v"] += cd[n][1] / (len(sys.argv) - 4)
cells = "  ".join(f"{n} {mean[n + 'p']:.3f}/{mean[n + 'v']:.4f}" for n in names)
# Near-wall profiles of the last file (its particles and body edges are still in scope), one
# pass: mean u_x per dp-thick row on the middle 80 % of the front face (distance ahead of it)
# and of the top face (height above it); and along the top face, from the leading (+x) edge
# back in tenths of L, u_x - U of the first two rows (positive: reverse flow relative to the
# body).
prof = {"front": collections.defaultdict(list), "top": collections.defaultdict(list)}
along = [[[], []] for _ in range(10)]
xc, zc = (x0 + x1) / 2, (z0 + z1) / 2
for f in fluid:
    dx, dz = f["x"] - x1, f["z"] - z1
    if abs(f["z"] - zc) < 0.4 * L and 0 < dx < 6 * dp:
        prof["front"][int(dx / dp)].append(f["ux"])
    if abs(f["x"] - xc) < 0.4 * L and 0 < dz < 6 * dp:
        prof["top"][int(dz / dp)].append(f["ux"])
    tenth = math.floor(-dx / (0.1 * L))
    if 0 <= tenth < 10 and 0 < dz < 2 * dp:
        along[tenth][int(dz / dp)].append(f["ux"] - U)
last = fn.rsplit("/", 1)[-1]
cols = " ".join("/".join(f"{sum(v) / len(v):+.2f}" if v else "nan" for v in rel) for rel in along)
print(f"{last}: u_x - U of rows 1/2 over the top face, tenths of L from the leading edge back: {cols}")
for face, rows_ in prof.items():
    line = " ".join(f"{sum(v) / len(v):.3f}" for _, v in sorted(rows_.items()))
    print(f"{last}: u_x by row of dp off the {face} face (body at U = {U}): {line}")
tp = sum(mean[n + "p"] for n in names)
tv = sum(mean[n + "v"] for n in names)
print(f"mean: {cells}  total {tp:.3f}/{tv:.4f}")
EOF
