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
# only on K), for K = 2 ... 512.  Prints a markdown table: K, the fragments
# settled per round as measured (n: at most K; fewer when the window is full
# of settled fragments waiting for an earlier one), the share settled again
# (c), then the speed-up predicted for T = 2, 8, 32, 128 threads: a round of n
# settlings takes ceil(n / T) drop times and fixes n (1 - c) fragments, so
# S(T) = max over K of n (1 - c) / ceil(n / T).  The cost of the barriers, of
# the serial commits (small against a drop) and the spread of drop times are
# left out: S is an upper bound.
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
echo "| L | ell | N | K | settled per round n | settled again c |"
echo "|---|---|---|---|---|---|"
pred=$tmp/pred
for c in "${cases[@]}"; do
    IFS=: read -r L ell N warm <<<"$c"
    d=$tmp/warm-$L-$ell
    "$bin" run --model offlattice3d --L "$L" --ell "$ell" --N "$N" --cycles "$warm" --seed 1 \
        --threads 0 --checkpoint-every 100000 --quiet --out "$d" >/dev/null
    : >"$tmp/rows"
    for K in 2 4 8 16 32 64 128 256 512; do
        o=$tmp/k-$L-$ell-$K
        # (the first cut of a file start is that packing: one steady deposit)
        FRAGSED_INFLIGHT=$K "$bin" run --model offlattice3d --L "$L" --ell "$ell" \
            --init "$d/packing.xyz" --cycles 1 --seed 2 --threads 1 --quiet --out "$o" >"$o.txt"
        sed -n 's/.*parallel deposition: *\([0-9.]*\) fragments in flight, \([0-9.]*\) %.*/\1 \2/p' \
            "$o.txt" >>"$tmp/rows"
        tail -1 "$tmp/rows" | awk -v L="$L" -v ell="$ell" -v N="$N" -v K="$K" \
            '{ printf "| %s | %s | %s | %d | %.1f | %.4f |\n", L, ell, N, K, $1, $2 / 100 }'
        rm -rf "$o"
    done
    awk -v L="$L" -v ell="$ell" '{ n[NR] = $1; c[NR] = $2 / 100 }
        END { printf "| %s | %s | %.0f |", L, ell, L / ell
              split("2 8 32 128", Ts, " ")
              for (t = 1; t <= 4; t++) { T = Ts[t]; best = 0
                  for (i = 1; i <= NR; i++) { r = n[i] / T; r = r == int(r) ? r : int(r) + 1
                      s = n[i] * (1 - c[i]) / r; if (s > best) best = s }
                  printf " %.1f |", best }
              printf "\n" }' "$tmp/rows" >>"$pred"
    rm -rf "$d"
done
echo
echo "Predicted speed-up S(T) (upper bound, see the head of this script):"
echo
echo "| L | ell | L/ell | T = 2 | T = 8 | T = 32 | T = 128 |"
echo "|---|---|---|---|---|---|---|"
cat "$pred"
