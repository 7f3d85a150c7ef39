#!/bin/sh
# Runs CaseDambreakVal2D (real GenCase output, dp = 0.01) in isph's WCSPH mode to t = 0.75 s and
# compares the surge front and the timing with the real DualSPHysics 5.4 CPU run
# (../shared/fixtures/dsph54_dambreak2d: 67,846 steps / 982 s for 2 s on 2 threads, i.e. 491 s
# per physical second, dt 3.19e-5 s at the start).
#   tools/validate_wcsph_dambreak.sh [extra args, e.g. --tmax 0.3 | --dp 0.02 | --symplectic]
set -e
cd "$(dirname "$0")/.."
cargo build --release --example wcsph_dambreak
exec ./target/release/examples/wcsph_dambreak --tmax 0.75 "$@"
