#!/usr/bin/env bash
# offlattice2d.sh [BUILD]: the science check of the 2D off-lattice model and
# its dust-free variant (issue 4): L = 512 (>= 8 ell), N = 41723 (h0 = 64),
# ell = 4 ... 64, T = 100 + 4 ell, seeds 1-3 (SEEDS), dense starts; needle
# starts at ell = 16; the dust-free variant with the automatic threshold
# (warm-up T/4) at every ell.  Method as validate/lattice.sh (lib.sh); the
# exponents tau come from `fragsed analyze` on the same runs.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bin=$build/fragsed
seeds=${SEEDS:-"1 2 3"}
jobs=${JOBS:-2}
out=${OUT:-$here/runs}
mkdir -p "$out"
N=41723
h0=$(awk -v n=$N 'BEGIN { printf "%.10g", n * 3.14159265358979 / 4 / 512 }')

jobs_list() {
    for ell in 64 32 16 8 4; do
        for s in $seeds; do
            echo "o2-$ell-dense-$s offlattice2d 512 $ell $N $((100 + 4 * ell)) dense $s"
            echo "d2-$ell-dense-$s offlattice2d 512 $ell $N $((100 + 4 * ell)) dense $s --dust-free 1"
        done
    done
    for s in 1 2; do echo "o2-16-needle-$s offlattice2d 512 16 $N 164 needle $s"; done
}

. "$here/lib.sh"
start=$(date +%s)
jobs_list | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
elapsed=$(( $(date +%s) - start ))

{
    echo "# 2D off-lattice model: measured by validate/offlattice2d.sh"
    echo
    echo "Seeds: $seeds. Wall time of the runs: ${elapsed} s with $jobs parallel runs."
    echo
    echo "## L = 512, N = $N (h0 = $h0), T = 100 + 4 ell, dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report o2 "4 8 16 32 64" "$h0" dense | fit
    echo
    echo "## Dust-free variant, automatic threshold, same runs otherwise"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report d2 "4 8 16 32 64" "$h0" dense | fit
    echo
    echo "Thresholds m* (from the summary of each dust-free run): $(for ell in 4 8 16 32 64; do
        printf 'ell %s: %s; ' "$ell" "$(for s in $seeds; do sed -n 's/.*threshold m\* = \([0-9]*\).*/\1/p' "$out/d2-$ell-dense-$s.summary"; done | tr '\n' ' ')"; done)"
    echo
    echo "## dense versus needle, ell = 16"
    echo
    echo "| init | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report o2 16 "$h0" dense | fit | grep '^|' | sed 's/^| 16 |/| dense |/'
    seeds="1 2" report o2 16 "$h0" needle | fit | grep '^|' | sed 's/^| 16 |/| needle |/'
} > "$here/results-offlattice2d.md"
cat "$here/results-offlattice2d.md"
