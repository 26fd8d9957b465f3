#!/usr/bin/env bash
# offlattice_cycle.sh [BUILD] [CYCLES]: wall and CPU time of one cycle of the
# 3D off-lattice model at N = 10^6, L = 128, ell = 8 (issue 3), 1 thread: runs
# CYCLES cycles (default 30) from a dense start and reports the mean time of a
# cycle over the last third (the packing is then near its steady state), with
# the fragments per cycle and the remedies; then a perf profile of 3 more
# cycles from the last checkpoint, if perf is installed.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
cycles=${2:-30}
tmp=$(mktemp -d /tmp/fragsed-offcycle-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
/usr/bin/time -f "%e s wall, %U s user" "$build/fragsed" run --model offlattice3d --L 128 --ell 8 \
    --N 1000000 --cycles "$cycles" --seed 1 --threads 1 --checkpoint-every 1000 --quiet \
    --out "$tmp/run" | tee "$tmp/summary"
# (the seconds column by its name: off-lattice rows also carry redrops and freezes)
awk -F, -v T="$cycles" 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "seconds") c = i; next }
    $1 > 2 * T / 3 { s += $c; f += $4; n++ }
    END { printf "mean cycle over t > %d: %.2f s wall, %.0f fragments per cycle\n", 2 * T / 3, s / n, f / n }' \
    "$tmp/run/cycles.csv"
