#!/usr/bin/env bash
# offlattice3d.sh [BUILD]: the science check of the 3D off-lattice model
# (issue 3): L = 64, N = 125000 (h0 = 15.98), ell = 4, 8, 16, T = 60 + 10 ell
# cycles, seeds 1-3 (SEEDS), dense starts, and needle starts at ell = 8 (seeds
# 1-2).  Method as validate/lattice.sh (lib.sh).  Results go to
# validate/results-offlattice3d.md.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bin=$build/fragsed
seeds=${SEEDS:-"1 2 3"}
jobs=${JOBS:-2}
out=${OUT:-$here/runs}
mkdir -p "$out"
N=125000
h0=$(awk -v n=$N 'BEGIN { printf "%.10g", n * 3.14159265358979 / 6 / 64 / 64 }')

jobs_list() {
    for ell in 16 8 4; do   # longest first
        for s in $seeds; do echo "o3-$ell-dense-$s offlattice3d 64 $ell $N $((60 + 10 * ell)) dense $s"; done
    done
    for s in 1 2; do echo "o3-8-needle-$s offlattice3d 64 8 $N 140 needle $s"; done
}

. "$here/lib.sh"
start=$(date +%s)
jobs_list | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
elapsed=$(( $(date +%s) - start ))

{
    echo "# 3D off-lattice model: measured by validate/offlattice3d.sh"
    echo
    echo "Seeds: $seeds. Wall time of the runs: ${elapsed} s with $jobs parallel runs."
    echo
    echo "## L = 64, N = $N (h0 = $h0), T = 60 + 10 ell, dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report o3 "4 8 16" "$h0" dense | fit
    echo
    echo "## dense versus needle, ell = 8"
    echo
    echo "| init | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report o3 8 "$h0" dense | fit | grep '^|' | sed 's/^| 8 |/| dense |/'
    seeds="1 2" report o3 8 "$h0" needle | fit | grep '^|' | sed 's/^| 8 |/| needle |/'
} > "$here/results-offlattice3d.md"
cat "$here/results-offlattice3d.md"
