#!/usr/bin/env bash
# conflicts.sh [BUILD] [CASES...]: the conflict (recompute) rate of the
# parallel deposition (src/sdd_parallel.c) against the number of fragments in
# flight, and the speed-up it predicts.
#
# A case is L:ELL:N:WARM (default 128:8:200000:12 128:32:500000:8
# 512:8:2000000:6 512:32:4000000:4): a 3D off-lattice run of WARM cycles from
# the dense start brings the packing near its steady state (on all cores), then
# one cycle from that packing is deposited with K fragments settled per round
# (FRAGSED_INFLIGHT=K, on one thread: the rate does not depend on the threads,
# only on K), for K = 2 ... 512.  Prints a markdown table: K, fragments settled
# per round as measured, the share settled again (c), and the predicted
# speed-up on T = K/4 threads, S(T) = T (1 - c): every settling runs in
# parallel, the stale ones are wasted work; the cost of the barriers and the
# commits (serial, small against a drop) is left out, so S is an upper bound.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
shift || true
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(128:8:200000:12 128:32:500000:8 512:8:2000000:6 512:32:4000000:4)
bin=$build/fragsed
tmp=$(mktemp -d /tmp/fragsed-conflicts-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
echo "load: $(uptime | sed 's/.*load average/load average/')"
echo
echo "| L | ell | N | K | settled per round | settled again c | T = K/4 | S(T) = T (1 - c) |"
echo "|---|---|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
    IFS=: read -r L ell N warm <<<"$c"
    d=$tmp/warm-$L-$ell
    "$bin" run --model offlattice3d --L "$L" --ell "$ell" --N "$N" --cycles "$warm" --seed 1 \
        --threads 0 --checkpoint-every 100000 --quiet --out "$d" >/dev/null
    for K in 2 4 8 16 32 64 128 256 512; do
        o=$tmp/k-$L-$ell-$K
        FRAGSED_INFLIGHT=$K "$bin" run --model offlattice3d --L "$L" --ell "$ell" \
            --init "$d/packing.xyz" --cycles 1 --seed 2 --threads 1 --quiet --out "$o" >"$o.txt"
        # (the first cut of a file start is this packing: one cycle is one steady deposit)
        sed -n 's/.*parallel deposition: *\([0-9.]*\) fragments in flight per round, \([0-9.]*\) %.*/\1 \2/p' \
            "$o.txt" | awk -v L="$L" -v ell="$ell" -v N="$N" -v K="$K" '{
                c = $2 / 100; T = K / 4;
                printf "| %s | %s | %s | %d | %.1f | %.3f | %s | %s |\n", L, ell, N, K, $1, c,
                    T >= 1 ? T : "-", T >= 1 ? sprintf("%.1f", T * (1 - c)) : "-" }'
        rm -rf "$o"
    done
    rm -rf "$d"
done
