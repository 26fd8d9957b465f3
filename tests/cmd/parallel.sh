#!/usr/bin/env bash
# parallel.sh FRAGSED: the parallel deposition gives the sequential bytes.
# Off-lattice runs (3D plain, knife shift, dust-free, needle start; 2D) and
# `fragsed deposit` (3D and 2D) on 1, 2 and 4 threads (oversubscribed on a
# small machine: that is fine), with the window forced large in a narrow
# cell (FRAGSED_INFLIGHT: most settlings conflict and are settled again), all
# compared byte for byte with the sequential loop (FRAGSED_SEQUENTIAL=1).
set -uo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
. "$here/lib.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# the results of two run directories, every cycles.csv column but seconds
same_all() {
    same_run "$@"
    cmp -s <(sed 's/,[^,]*$//' "$1/cycles.csv") <(sed 's/,[^,]*$//' "$2/cycles.csv") ||
        fail "$3: cycles.csv (re-drops, freezes, dust) differs"
}

# run NAME OPTIONS...: the sequential reference, then the parallel variants.
run() {
    local name=$1
    shift
    local o=(--quiet --out)
    FRAGSED_SEQUENTIAL=1 "$bin" run "${o[@]}" "$work/$name-seq" --threads 4 "$@" >"$work/$name-seq.txt" ||
        fail "$name: sequential run failed"
    grep -q "parallel deposition" "$work/$name-seq.txt" &&
        fail "$name: FRAGSED_SEQUENTIAL=1 still settled in parallel"
    for t in 1 2 4; do
        "$bin" run "${o[@]}" "$work/$name-t$t" --threads "$t" "$@" >"$work/$name-t$t.txt" ||
            fail "$name: run on $t threads failed"
        same_all "$work/$name-seq" "$work/$name-t$t" "$name, $t threads"
    done
    grep -q "parallel deposition" "$work/$name-t2.txt" ||
        fail "$name: 2 threads did not settle in parallel"
    for t in 1 2; do
        FRAGSED_INFLIGHT=64 "$bin" run "${o[@]}" "$work/$name-k64t$t" --threads $t "$@" \
            >"$work/$name-k64t$t.txt" || fail "$name: run with 64 in flight on $t threads failed"
        same_all "$work/$name-seq" "$work/$name-k64t$t" "$name, 64 in flight, $t threads"
    done
    # the narrow cell with 64 in flight on one thread (the window settled
    # whole, then fixed: no timing): conflicts must have been recomputed
    local pct
    pct=$(sed -n 's/.*fragments in flight, \([0-9.]*\) % settled again.*/\1/p' "$work/$name-k64t1.txt")
    awk -v p="${pct:-0}" 'BEGIN { exit !(p > 10) }' ||
        fail "$name: 64 in flight in a narrow cell settled only ${pct:-no} % again"
}

off3=(--model offlattice3d --L 16 --ell 4 --N 2000 --cycles 5 --seed 7)
off2=(--model offlattice2d --L 48 --ell 4 --N 1200 --cycles 5 --seed 5)
run off3-plain "${off3[@]}"
run off3-shift "${off3[@]}" --knife-shift 1
run off3-dustfree "${off3[@]}" --dust-free 1 --dust-warmup 2
run off3-needle "${off3[@]}" --init needle
run off2-plain "${off2[@]}"
run off2-shift "${off2[@]}" --knife-shift 1 --init needle

# deposit: packing.xyz and the summary without its timings, threads and
# parallel counters (they describe the machine's work, not the result)
dep() {
    local name=$1
    shift
    local keep='^(seconds|cpu_seconds|[a-z]+_per_second|[a-z]+_per_cpu_second|threads|in_flight_per_round|recomputed) ='
    FRAGSED_SEQUENTIAL=1 "$bin" deposit --out "$work/$name-seq" --threads 4 "$@" >/dev/null ||
        fail "$name: sequential deposit failed"
    for v in t1 t2 t4 k64 k64t2; do
        local t=${v#t} env=()
        [ "$v" = k64 ] && t=1 env=(FRAGSED_INFLIGHT=64)
        [ "$v" = k64t2 ] && t=2 env=(FRAGSED_INFLIGHT=64)
        env "${env[@]}" "$bin" deposit --out "$work/$name-$v" --threads "$t" "$@" >/dev/null ||
            fail "$name: deposit ($v) failed"
        cmp -s "$work/$name-seq/packing.xyz" "$work/$name-$v/packing.xyz" ||
            fail "$name ($v): packing.xyz differs"
        cmp -s <(grep -Ev "$keep" "$work/$name-seq/summary.txt") \
            <(grep -Ev "$keep" "$work/$name-$v/summary.txt") || fail "$name ($v): summary differs"
    done
    grep -q '^recomputed = [1-9]' "$work/$name-k64/summary.txt" ||
        fail "$name: 64 in flight on one thread recomputed nothing"
}
dep hexapod --shape hexapod:3 --count 300 --L 12 --seed 2
dep sphere --shape sphere --count 2000 --L 10 --seed 1
dep chain --dim 2 --shape chain:5 --count 300 --L 30 --seed 5
dep disk --dim 2 --shape disk --count 2000 --L 20 --seed 4

[ "$fails" -eq 0 ] && echo "parallel: sequential bytes on 1, 2, 4 threads and 64 in flight"
exit $((fails > 0))
