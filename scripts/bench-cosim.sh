#!/usr/bin/env bash
# Co-simulation throughput, Verilator against Icarus Verilog on the same vectors (issue 3).
#
#   scripts/bench-cosim.sh [W] [K]      (default W=16, K=200000 random vectors plus the hard cases)
#
# Each simulator runs the same vectors file with the same bubble/stall pattern; only the
# simulation loop is timed (vectors already in memory). Verilator is also run on a large
# exhaustive set (every c code for 8 exponents) on 1 thread and on every core. Verilator runs
# are repeated (REPS, default 3) and the best is kept, because other work on the machine only
# ever slows a run down; Icarus (about 10^4 vectors/s) runs once.
set -euo pipefail
W=${1:-16}
K=${2:-200000}
REPS=${REPS:-3}
BIN=${BIN:-target/release/schlick-rtl}
DIR=$(mktemp -d)
trap 'rm -rf "$DIR"' EXIT
best() { # best vectors/s of REPS runs of: cosim ARGS...
  local b=0 v
  for _ in $(seq "$REPS"); do
    v=$("$BIN" cosim "$@" | sed -n 's/.* of simulation: \([0-9.e+]*\) vectors\/s.*/\1/p' | tail -1)
    v=${v:-0}
    b=$(awk -v a="$b" -v c="$v" 'BEGIN{printf "%.0f", (c+0>a+0)?c:a}')
  done
  echo "$b"
}
echo "== same vectors on both simulators: W=$W, hard cases + $K random"
"$BIN" vectors --bits "$W" --random "$K" --out "$DIR/same.txt"
"$BIN" cosim --bits "$W" --vectors "$DIR/same.txt" --jobs 1 | tail -1
ver=$(best --bits "$W" --vectors "$DIR/same.txt" --jobs 1)
ica=$(REPS=1 best --bits "$W" --vectors "$DIR/same.txt" --sim icarus)
echo "verilator (1 thread): $ver vectors/s"
echo "icarus:               $ica vectors/s"
awk -v a="$ver" -v b="$ica" 'BEGIN{printf "ratio verilator/icarus: %.0fx\n", a/b}'
echo
echo "== Verilator on a large set: W=$W, every c code for n = 1,2,3,100,500,1000,1022,1023"
"$BIN" vectors --bits "$W" --exhaustive --n 1,2,3,100,500,1000,1022,1023 --out "$DIR/big.txt"
for jobs in 1 $(nproc); do
  v=$(best --bits "$W" --vectors "$DIR/big.txt" --jobs "$jobs")
  echo "verilator, $jobs thread(s), 5% bubbles + 5% stalls: $v vectors/s"
  v=$(best --bits "$W" --vectors "$DIR/big.txt" --jobs "$jobs" --bubbles 0 --stalls 0)
  echo "verilator, $jobs thread(s), no bubbles/stalls:    $v vectors/s"
done
echo "load average during the benchmark: $(cut -d' ' -f1-3 /proc/loadavg)"
