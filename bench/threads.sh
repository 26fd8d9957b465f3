#!/usr/bin/env bash
# threads.sh ROUNDS T MODEL INIT L ELL [BUILD]: one build on 1 and on T
# threads, side by side: the speed-up of the parallel deposition on one
# steady off-lattice cycle.
#
# The case of ab_cycle.sh (cycle_case.sh: one cycle of MODEL from the packing
# INIT in a cell of period L cut on ELL, `fragsed run --cycles 1 --seed 2`,
# the cycle's seconds in cycles.csv), run alternately on 1 and on T threads,
# the order turning from round to round, so that the host's drift meets both
# alike.
# Prints each round's times and ratio (1 thread over T), then the median of the
# ratios, their range and the ratio of the median times.  It says when the
# packings differ (they must not: the result does not depend on the threads).
# BUILD: the build directory or the binary (default: build).
#
#   bench/threads.sh 9 2 offlattice3d steady1e6.xyz 128 8
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=bench/cycle_case.sh
. "$here/cycle_case.sh"
if [ $# -lt 6 ]; then
    sed -n 2,16p "$0" >&2
    exit 2
fi
rounds=$1 threads=$2 model=$3 init=$4 L=$5 ell=$6
bin=${7:-$here/../build}
[ -d "$bin" ] && bin=$bin/fragsed
[ -x "$bin" ] || { echo "threads.sh: no fragsed binary at $bin" >&2; exit 2; }
tmp=$(mktemp -d /tmp/fragsed-threads-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
one() { cycle_case "$bin" "$model" "$init" "$L" "$ell" "$1" "$tmp/t$1"; } # on $1 threads
for ((i = 0; i < rounds; i++)); do
    if ((i % 2 == 0)); then
        a=$(one 1)
        b=$(one "$threads")
    else
        b=$(one "$threads")
        a=$(one 1)
    fi
    cmp -s "$tmp/t1/packing.xyz" "$tmp/t$threads/packing.xyz" ||
        echo "note: round $i: the packings of 1 and $threads threads differ"
    echo "$i $a $b" >>"$tmp/rounds"
    awk -v t="$threads" '{ printf "round %d: 1 thread %.3f s, %d threads %.3f s, x%.3f\n",
        $1, $2, t, $3, $2 / $3 }' <(tail -n 1 "$tmp/rounds")
done
awk -v t="$threads" "$(cat "$here/median.awk")"'
    { r[++k] = $2 / $3; a[k] = $2; b[k] = $3; lo = k == 1 || r[k] < lo ? r[k] : lo
      hi = k == 1 || r[k] > hi ? r[k] : hi }
    END {
        printf "%d threads over 1: median ratio x%.3f (x%.3f to x%.3f over %d rounds); " \
            "median times %.3f and %.3f s, x%.3f\n", t, median(r, k), lo, hi, k,
            median(a, k), median(b, k), median(a, k) / median(b, k) }' "$tmp/rounds"
