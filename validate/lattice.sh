#!/usr/bin/env bash
# lattice.sh [BUILD]: the science check of the lattice models (issue 2).
#
# Runs the 3D lattice model (L = 64, ell = 4, 8, 16) and the 2D lattice model
# (L = 1024, ell = 4 ... 64) past the steady state with several seeds, and the
# dense and needle initial packings side by side; then fits alpha from
# h_inf/h0 versus ell.  h_inf of one run is the mean of h over its rows
# t >= T/2; the error of h_inf at one ell is the standard error over seeds;
# alpha is the slope of a weighted least-squares line through
# (ln ell, ln h_inf/h0), weights 1/sigma^2 of ln h_inf.  t_s is estimated as the
# first cycle where the seed-averaged h(t) has covered 1 - 1/e of the way from
# h(0) to h_inf.  Results go to validate/results-lattice.md.
#
# Environment: SEEDS (default "1 2 3 4 5"), JOBS (parallel runs, default 2),
# OUT (run directories, default validate/runs).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bin=$build/fragsed
seeds=${SEEDS:-"1 2 3 4 5"}
jobs=${JOBS:-2}
out=${OUT:-$here/runs}
mkdir -p "$out"

# name model L ell N cycles init
jobs_list() {
    for ell in 4 8 16; do
        for s in $seeds; do echo "l3-$ell-dense-$s lattice3d 64 $ell 262144 300 dense $s"; done
    done
    for s in $seeds; do echo "l3-8-needle-$s lattice3d 64 8 262144 300 needle $s"; done
    # finite-size check and a larger ell: L = 128 (h0 = 64)
    for ell in 4 8 16 32; do
        for s in $seeds; do echo "m3-$ell-dense-$s lattice3d 128 $ell 1048576 300 dense $s"; done
    done
    for ell in 4 8 16 32 64; do
        T=$(( ell * 10 > 300 ? ell * 10 : 300 ))
        for s in $seeds; do echo "l2-$ell-dense-$s lattice2d 1024 $ell 262144 $T dense $s"; done
    done
    for s in $seeds; do echo "l2-16-needle-$s lattice2d 1024 16 262144 300 needle $s"; done
}

. "$here/lib.sh"

start=$(date +%s)
jobs_list | xargs -P "$jobs" -I{} bash -c 'run_one "$@"' _ {}
elapsed=$(( $(date +%s) - start ))

{
    echo "# Lattice models: measured by validate/lattice.sh"
    echo
    echo "Seeds: $seeds. Wall time of all runs: ${elapsed} s with $jobs parallel runs."
    echo
    echo "## 3D lattice, L = 64, N = 262144 (h0 = 64), T = 300, dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report l3 "4 8 16" 64 dense | fit
    echo
    echo "## 3D lattice, L = 128, N = 1048576 (h0 = 64), T = 300, dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report m3 "4 8 16 32" 64 dense | fit
    echo
    echo "## 2D lattice, L = 1024, N = 262144 (h0 = 256), T = max(300, 10 ell), dense start"
    echo
    echo "| ell | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|"
    report l2 "4 8 16 32 64" 256 dense | fit
    echo
    echo "## dense versus needle"
    echo
    echo "| model, ell | init | h_inf | h_inf/h0 | t_s (cycles) | seeds |"
    echo "|---|---|---|---|---|---|"
    for init in dense needle; do
        report l3 8 64 "$init" | fit | grep '^|' | sed "s/^| 8 |/| 3D, 8 | $init |/"
        report l2 16 256 "$init" | fit | grep '^|' | sed "s/^| 16 |/| 2D, 16 | $init |/"
    done
} > "$here/results-lattice.md"
cat "$here/results-lattice.md"
