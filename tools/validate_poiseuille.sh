#!/usr/bin/env bash
# Poiseuille flow figures of docs/validation.md (spec/isph.md 13.5): 40 particles across the
# channel, Linf error of the velocity against the series solution at t = 0.1, 0.2 and 1 s
# (also the 20-across CI run), and the profile plot docs/img/poiseuille_profiles.png (or $1).
# Usage: tools/validate_poiseuille.sh [png]
#        tools/validate_poiseuille.sh -gpu   (20 across on the GPU and the CPU: the GPU row)
#        tools/validate_poiseuille.sh -wcsph (20 and 40 across in the WCSPH mode, mDBC no-slip;
#                                             ISPH_POIS_SLIP="1 2 3" also runs the other slip modes)
set -euo pipefail
cd "$(dirname "$0")/.."
# -gpu and -wcsph run one ignored test each and keep its figure lines.
case "${1:-}" in
  -gpu) test=poiseuille_gpu; keep="^(CPU |GPU )?dp |t = |test result" ;;
  -wcsph) test=poiseuille_wcsph; keep="^SlipMode|^dp |t = |test result" ;;
  *) test="" ;;
esac
if [ -n "$test" ]; then
  echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
  cargo test --release --test poiseuille "$test" -- --ignored --nocapture 2>&1 | grep -E "$keep"
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  exit 0
fi
PNG=${1:-$PWD/docs/img/poiseuille_profiles.png}
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
ISPH_POIS_PNG="$PNG" cargo test --release --test poiseuille poiseuille_ -- --include-ignored --nocapture 2>&1 \
  | grep -E "^dp |t = |plot:|test result"
