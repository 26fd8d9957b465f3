#!/usr/bin/env bash
# ab_deposit.sh ROUNDS BIN_A BIN_B [BIN...] -- DEPOSIT_ARGS...: time one
# `fragsed deposit` job of two or more builds side by side.
#
# The deposit counterpart of ab_cycle.sh, for the same reason: on a shared
# machine consecutive runs drift by tens of per cent.  Each round runs every
# build once (`--threads 1`; THREADS=T for T), in an order that rotates from
# round to round; for each build the script prints the median over the rounds
# of the deposition loop's rate (the *_per_second line of summary.txt) and of
# the whole command's wall time as a user sees it (start-up, contact count and
# writing included), then for each build after the first the median of its
# round-by-round ratios to the first build.  It says when the builds' packings
# differ.  With PIN=CPU each run is pinned to that CPU (taskset), which keeps
# a VM's unequal vCPUs out of the comparison.
#
#   PIN=0 bench/ab_deposit.sh 7 old/fragsed build/fragsed -- --count 200000 --L 30 --seed 1
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 4 ]; then
    sed -n 2,16p "$0" >&2
    exit 2
fi
rounds=$1
shift
bins=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    bins+=("$1")
    shift
done
if [ $# -eq 0 ] || [ ${#bins[@]} -lt 2 ]; then
    sed -n 2,16p "$0" >&2
    exit 2
fi
shift
n=${#bins[@]}
pin=()
[ -n "${PIN:-}" ] && pin=(taskset -c "$PIN")
tmp=$(mktemp -d /tmp/fragsed-abd-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
declare -a hash
for ((i = 0; i < rounds; i++)); do
    declare -a rate=() wall=()
    for ((k = 0; k < n; k++)); do
        b=$(((i + k) % n))
        rm -rf "$tmp/d"
        t0=$(date +%s.%N)
        "${pin[@]}" "${bins[$b]}" deposit --threads "${THREADS:-1}" --out "$tmp/d" "$@" >/dev/null
        t1=$(date +%s.%N)
        wall[$b]=$(echo "$t0 $t1" | awk '{ printf "%.4f", $2 - $1 }')
        rate[$b]=$(awk -F' = ' '$1 ~ /^[a-z]+_per_second$/ { print $2 }' "$tmp/d/summary.txt")
        hash[$b]=$(sha256sum "$tmp/d/packing.xyz" | cut -c1-12)
    done
    echo "round $i: rate ${rate[*]} wall ${wall[*]}" | tee -a "$tmp/rounds"
done
# fields: round i: rate r_0 .. r_{n-1} wall w_0 .. w_{n-1}
for ((b = 0; b < n; b++)); do
    awk -v r=$((b + 4)) -v w=$((b + 5 + n)) -v name="${bins[$b]}" "$(cat "$here/median.awk")"'
        { x[++k] = $r; y[k] = $w }
        END { printf "%s: loop %.4g per second, whole command %.4f s (medians)\n",
                     name, median(x, k), median(y, k) }' "$tmp/rounds"
done
for ((b = 1; b < n; b++)); do
    awk -v r0=4 -v r=$((b + 4)) -v w0=$((5 + n)) -v w=$((b + 5 + n)) -v name="${bins[$b]}" \
        -v ref="${bins[0]}" "$(cat "$here/median.awk")"'
        { x[++k] = $r / $r0; y[k] = $w / $w0 }
        END { printf "%s over %s: loop rate ratio %.3f, whole-command time ratio %.3f (medians of rounds)\n",
                     name, ref, median(x, k), median(y, k) }' "$tmp/rounds"
    [ "${hash[$b]}" = "${hash[0]}" ] || echo "note: the packings differ (${hash[0]} against ${hash[$b]})"
done
