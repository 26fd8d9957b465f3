#!/usr/bin/env bash
# ab_cycle.sh ROUNDS THREADS MODEL INIT L ELL BIN_A BIN_B [BIN...]: time one
# steady off-lattice cycle of two or more builds side by side.
#
# On a shared machine the speed of consecutive runs drifts by tens of per
# cent, more than most changes to the engine.  So each round runs every build
# once, in an order that rotates from round to round, and the builds are
# compared round by round: for each build after the first, the mean over the
# rounds of its time divided by the first build's time in the same round, the
# median of those ratios (a round disturbed by other work moves the mean, not
# the median), and in how many rounds it was slower.  A case is one cycle of MODEL
# (offlattice3d or offlattice2d; `fragsed run --cycles 1 --seed 2`) from the
# packing INIT (an .xyz file, e.g. a steady state written by an earlier run)
# in a cell of period L cut on the length ELL.  The time is the cycle's
# `seconds` in cycles.csv.  The builds' packings should be identical: the
# script says when they are not.
#
#   bench/ab_cycle.sh 10 2 offlattice3d steady1e6.xyz 128 8 old/fragsed build/fragsed
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=bench/cycle_case.sh
. "$here/cycle_case.sh"
if [ $# -lt 8 ]; then
    sed -n 2,17p "$0" >&2
    exit 2
fi
rounds=$1 threads=$2 model=$3 init=$4 L=$5 ell=$6
shift 6
bins=("$@")
n=${#bins[@]}
tmp=$(mktemp -d /tmp/fragsed-ab-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
declare -a hash
for ((i = 0; i < rounds; i++)); do
    declare -a t=()
    for ((k = 0; k < n; k++)); do
        b=$(((i + k) % n))
        t[$b]=$(cycle_case "${bins[$b]}" "$model" "$init" "$L" "$ell" "$threads" "$tmp/r")
        hash[$b]=$(sha256sum "$tmp/r/packing.xyz" | cut -c1-12)
    done
    echo "round $i: ${t[*]}" | tee -a "$tmp/rounds"
done
for ((b = 1; b < n; b++)); do
    awk -v c=$((b + 3)) -v name="${bins[$b]}" -v ref="${bins[0]}" "$(cat "$here/median.awk")"'
        { r[++k] = $c / $3; s += $c / $3; slower += $c > $3 }
        END {
            printf "%s over %s: mean ratio %.3f, median %.3f, slower in %d of %d rounds\n",
                name, ref, s / k, median(r, k), slower, k }' "$tmp/rounds"
    [ "${hash[$b]}" = "${hash[0]}" ] || echo "note: the packings differ (${hash[0]} against ${hash[$b]})"
done
