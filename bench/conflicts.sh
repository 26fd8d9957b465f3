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
#
# The stream has no rounds: each settling begins with about K - 1 others in
# flight.  So each K is also deposited with FRAGSED_SLIDING=1 (the head
# fixed, then one more settled, in turn), which measures the share settled
# again in that window (c_s, of all settlings; a cluster is then stale with
# probability p = c_s / (1 - c_s), since a stale one is settled twice).  With
# W = 2T in flight (what keeps T threads busy) and a fresh commit costing R
# times a settling (R = t_c / t_d, 0.05 by default; RATIO=... to change it;
# build/bench/bench_commit measures it on one thread, where a commit is
# cheapest: bench/README.md), the stream fixes at most
# T / (1 + p) clusters per settling time on its threads and (1 + R) / (R + p)
# on its one committing thread (a stale head is settled again there):
# S_stream(T) = min(T / (1 + p), (1 + R) / (R + p)), c_s at K = 2T.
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
echo "| L | ell | N | K | settled per round n | settled again c (rounds) | settled again c_s (sliding) |"
echo "|---|---|---|---|---|---|---|"
pred=$tmp/pred
spred=$tmp/spred
ratio=${RATIO:-0.05}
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
        rm -rf "$o"
        FRAGSED_INFLIGHT=$K FRAGSED_SLIDING=1 "$bin" run --model offlattice3d --L "$L" \
            --ell "$ell" --init "$d/packing.xyz" --cycles 1 --seed 2 --threads 1 --quiet \
            --out "$o" >"$o.s.txt"
        row=$(sed -n 's/.*parallel deposition: *\([0-9.]*\) fragments in flight, \([0-9.]*\) %.*/\1 \2/p' \
            "$o.txt")
        srow=$(sed -n 's/.*parallel deposition: *[0-9.]* fragments in flight, \([0-9.]*\) %.*/\1/p' \
            "$o.s.txt")
        echo "$row $srow $K" >>"$tmp/rows"
        tail -1 "$tmp/rows" | awk -v L="$L" -v ell="$ell" -v N="$N" -v K="$K" \
            '{ printf "| %s | %s | %s | %d | %.1f | %.4f | %.4f |\n", L, ell, N, K, $1, $2 / 100, $3 / 100 }'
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
    awk -v L="$L" -v ell="$ell" -v R="$ratio" '{ cs[$4] = $3 / 100 }
        END { printf "| %s | %s | %.0f |", L, ell, L / ell
              split("2 8 32 128", Ts, " ")
              for (t = 1; t <= 4; t++) { T = Ts[t]; p = cs[2 * T] / (1 - cs[2 * T])
                  a = T / (1 + p); b = (1 + R) / (R + p)
                  printf " %.1f%s |", a < b ? a : b, a < b ? "" : " (commits)" }
              printf "\n" }' "$tmp/rows" >>"$spred"
    rm -rf "$d"
done
echo
echo "Predicted speed-up S(T) (upper bound, see the head of this script):"
echo
echo "| L | ell | L/ell | T = 2 | T = 8 | T = 32 | T = 128 |"
echo "|---|---|---|---|---|---|---|"
cat "$pred"
echo
echo "Predicted speed-up of the stream S_stream(T) (R = $ratio, see the head of this script):"
echo
echo "| L | ell | L/ell | T = 2 | T = 8 | T = 32 | T = 128 |"
echo "|---|---|---|---|---|---|---|"
cat "$spred"
