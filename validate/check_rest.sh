#!/usr/bin/env bash
# check_rest.sh [BUILD]: every fragment of every off-lattice cycle ends at rest
# by the rule of docs/model.md §7.4, and `--check 1` agrees (issue 12).
#   - 1200 small runs with --check 1: seeds 1..SEEDS (default 200) of the 3D
#     model with and without knife shift, of the 2D model, and of the 2D
#     dust-free variant (L = 16 or 48, ell = 4, 15 cycles), and of both
#     models from the needle start, whose straight rods come to lie along
#     each other (3D L = 32, ell = 8, N = 20000, 3 cycles; 2D L = 128,
#     ell = 8, N = 4000, 5 cycles);
#   - one long run of more than 10^6 fragment drops with --check 1 (3D,
#     L = 64, ell = 4, N = 60000, 100 cycles).
# Prints the failures, the remedies (re-drops, freezes) and the fragment drops,
# and writes validate/results-check-rest.md.  Exit 1 on any failure.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bin=$(cd "$build" && pwd)/fragsed
seeds=${SEEDS:-200}
jobs=${JOBS:-2}
tmp=$(mktemp -d /tmp/fragsed-checkrest-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
export bin tmp

one() { # name, then options: runs with --check 1; prints "name status redrops freezes drops"
    local name=$1
    shift
    "$bin" run --quiet --threads 1 --check 1 --out "$tmp/$name" "$@" >"$tmp/$name.out" 2>"$tmp/$name.err"
    local code=$?
    local rf drops
    rf=$(sed -n 's/^  re-drops, freezes: *\([0-9]*\), \([0-9]*\) .*/\1 \2/p' "$tmp/$name.out")
    drops=$(awk -F, 'NR > 1 && NR < n { s += $4 } END { print s }' n="$(wc -l <"$tmp/$name/cycles.csv" 2>/dev/null || echo 0)" \
        "$tmp/$name/cycles.csv" 2>/dev/null)
    echo "$name $code ${rf:-? ?} ${drops:-0}"
    [ "$code" = 0 ] || sed 's/^/    /' "$tmp/$name.err" | head -3
    rm -rf "${tmp:?}/$name"
}
export -f one

list() {
    for s in $(seq 1 "$seeds"); do
        echo "o3-$s --model offlattice3d --L 16 --ell 4 --N 2000 --cycles 15 --seed $s"
        echo "o3k-$s --model offlattice3d --L 16 --ell 4 --N 2000 --cycles 15 --seed $s --knife-shift 1"
        echo "o2-$s --model offlattice2d --L 48 --ell 4 --N 1200 --cycles 15 --seed $s"
        echo "o2d-$s --model offlattice2d --L 48 --ell 4 --N 1200 --cycles 15 --seed $s --dust-free 1"
        echo "o3n-$s --model offlattice3d --L 32 --ell 8 --N 20000 --cycles 3 --seed $s --init needle"
        echo "o2n-$s --model offlattice2d --L 128 --ell 8 --N 4000 --cycles 5 --seed $s --init needle"
    done
    echo "long --model offlattice3d --L 64 --ell 4 --N 60000 --cycles 100 --seed 1"
}

start=$(date +%s)
list | xargs -P "$jobs" -L 1 bash -c 'one "$@"' _ >"$tmp/results.txt"
elapsed=$(($(date +%s) - start))
sort -V "$tmp/results.txt" >"$tmp/sorted.txt"
summary=$(awk '/^ / { next } { runs++; if ($2 != 0) bad++; r += $3; f += $4; d += $5 }
    END { printf "%d runs, %d failed, %d fragment drops, %d re-drops, %d freezes", runs, bad, d, r, f }' \
    "$tmp/sorted.txt")
long=$(grep '^long ' "$tmp/sorted.txt")
{
    echo "# The rest rule under --check: measured by validate/check_rest.sh"
    echo
    echo "Command: \`validate/check_rest.sh build\` (SEEDS=$seeds), $elapsed s wall with $jobs parallel runs."
    echo
    echo "- all runs: $summary"
    echo "- the long run (offlattice3d L = 64, ell = 4, N = 60000, 100 cycles; status, re-drops, freezes, drops): ${long#long }"
    echo
    echo "Failed runs (name, exit status, re-drops, freezes, drops):"
    echo
    awk '$2 != 0 { print "- " $0 }' "$tmp/sorted.txt"
} >"$here/results-check-rest.md"
cat "$here/results-check-rest.md"
awk '!/^ / && $2 != 0 { bad = 1 } END { exit bad }' "$tmp/sorted.txt"
