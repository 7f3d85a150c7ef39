#!/usr/bin/env bash
# Taylor-Green vortex figures of docs/validation.md (spec/isph.md 13.4): 25^2, 50^2 and 100^2
# particles to t = 2 s; |u|max decay against e^{bt}, fitted decay-rate error, L1 and Linf
# velocity errors at t = 2 s, the observed order of the L1 error, and the plot
# docs/img/taylor_green_umax.png (or $1).
# Usage: tools/validate_taylor_green.sh [png]
#        tools/validate_taylor_green.sh -gpu   (25² and 40² on the GPU and the CPU: the GPU row)
#        tools/validate_taylor_green.sh -wcsph (25², 50², 100² in the WCSPH mode; ISPH_TG_DPS
#                                               in the environment picks other spacings)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" = "-gpu" ]; then
  echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
  cargo test --release --test taylor_green taylor_green_gpu -- --ignored --nocapture 2>&1 \
    | grep -E "^(CPU|GPU) dp |GPU |test result"
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  exit 0
fi
if [ "${1:-}" = "-wcsph" ]; then
  echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
  cargo test --release --test taylor_green taylor_green_wcsph -- --ignored --nocapture 2>&1 \
    | grep -E "^dp |test result"
  echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
  exit 0
fi
PNG=${1:-$PWD/docs/img/taylor_green_umax.png}
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'), load $(cut -d' ' -f1-3 /proc/loadavg)"
ISPH_TG_PNG="$PNG" cargo test --release --test taylor_green taylor_green_convergence -- --ignored --nocapture 2>&1 \
  | grep -E "^dp |observed order|plot:|test result"
