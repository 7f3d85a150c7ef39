#!/usr/bin/env bash
# Taylor-Green vortex figures of docs/validation.md (spec/isph.md 13.4): 25^2, 50^2 and 100^2
# particles to t = 2 s; |u|max decay against e^{bt}, fitted decay-rate error, L1 and Linf
# velocity errors at t = 2 s, the observed order of the L1 error, and the plot
# docs/img/taylor_green_umax.png (or $1).
# Usage: tools/validate_taylor_green.sh [png]
#        tools/validate_taylor_green.sh -gpu   (25² and 40² on the GPU and the CPU: the GPU row)
#        tools/validate_taylor_green.sh -wcsph (25², 50², 100² in the WCSPH mode; ISPH_TG_DPS
#                                               picks other spacings, ISPH_TG_WCSPH_SHIFTING /
#                                               _DDT / _STEP replace the case's Shifting,
#                                               DensityDT, StepAlgorithm)
set -euo pipefail
cd "$(dirname "$0")/.."
# -gpu and -wcsph run one ignored test each and keep its figure lines.
case "${1:-}" in
  -gpu) test=taylor_green_gpu; keep="^(CPU|GPU) dp |GPU |test result" ;;
  -wcsph) test=taylor_green_wcsph; keep="^ *dp |test result" ;;
  *) test="" ;;
esac
if [ -n "$test" ]; then
  echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
  cargo test --release --test taylor_green "$test" -- --ignored --nocapture 2>&1 | grep -E "$keep"
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  exit 0
fi
PNG=${1:-$PWD/docs/img/taylor_green_umax.png}
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
ISPH_TG_PNG="$PNG" cargo test --release --test taylor_green taylor_green_convergence -- --ignored --nocapture 2>&1 \
  | grep -E "^dp |observed order|plot:|test result"
