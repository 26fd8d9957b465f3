#!/usr/bin/env bash
# offlattice3d-large.sh [BUILD]: the 3D off-lattice model at L = 128 (h0 = 16,
# N = 500000), ell = 8, 16, 32, one seed, 100 cycles: local slopes of
# h_inf/h0 at larger ell and L than validate/offlattice3d.sh (which stops at
# ell = 16 with L = 64, only 4 boxes across).  Slow: about half an hour of CPU.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bin=$build/fragsed
seeds=${SEEDS:-"1"}
jobs=${JOBS:-2}
out=${OUT:-$here/runs}
mkdir -p "$out"
N=500000
h0=$(awk -v n=$N 'BEGIN { printf "%.10g", n * 3.14159265358979 / 6 / 128 / 128 }')
jobs_list() {
    for ell in 32 16 8; do
        for s in $seeds; do echo "p3-$ell-dense-$s offlattice3d 128 $ell $N 100 dense $s"; done
    done
}
. "$here/lib.sh"
start=$(date +%s)
jobs_list | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
elapsed=$(( $(date +%s) - start ))
{
    echo "# 3D off-lattice model at L = 128: measured by validate/offlattice3d-large.sh"
    echo
    echo "Seeds: $seeds. Wall time of the runs: ${elapsed} s with $jobs parallel runs."
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report p3 "8 16 32" "$h0" dense | fit
} > "$here/results-offlattice3d-large.md"
cat "$here/results-offlattice3d-large.md"
