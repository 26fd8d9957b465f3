#!/usr/bin/env bash
# cycles.sh OLD NEW STEADY3D STEADY2D [REPEATS]: the issue-10 steady cycles,
# each binary alone on the machine, one run after the other (REPEATS times
# each, default 2):
#   3D off-lattice, N = 10^6, L = 128, ell = 8: one cycle from STEADY3D (a
#   packing of such a run after a few cycles), old and new on 1 and on 2
#   threads, then two 1-thread runs of new at once (what two cores give for
#   work that needs no coordination at all: the ceiling of 2 threads here);
#   2D off-lattice, N = 2e5, L = 1024, ell = 32: three cycles from STEADY2D,
#   old and new on 1 thread.
# Prints the cycle times (the seconds column of cycles.csv, t >= 1), the particle-
# cycles per second, the deposition CPU line of the new binary's summary and
# the packing's hash (identical for the runs of one binary and model, on any
# thread count; old and new differ since the footprint release height).
set -euo pipefail
old=$1 new=$2 s3=$3 s2=$4 rep=${5:-2}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
one() { # label bin threads model L ell cycles init
    local label=$1 bin=$2 t=$3 model=$4 L=$5 ell=$6 cyc=$7 init=$8
    rm -rf "$work/r"
    "$bin" run --model "$model" --init "$init" --L "$L" --ell "$ell" --cycles "$cyc" --seed 2 \
        --threads "$t" --save-initial 0 --quiet --out "$work/r" >"$work/out.txt"
    local secs n
    secs=$(awk -F, 'NR > 2 { printf "%s%s", sep, $NF; sep = " " }' "$work/r/cycles.csv")
    n=$(grep -oE 'N = [0-9]+' "$work/out.txt" | head -1 | cut -d' ' -f3)
    echo "$label|$secs|$n|$(grep -oE '[0-9.]+ s on all threads, [0-9.]+ s on the critical path' "$work/out.txt" || true)|$(sha256sum "$work/r/packing.xyz" | cut -c1-12)" |
        awk -F'|' '{ k = split($2, s, " "); m = 0; for (i = 1; i <= k; i++) m += s[i]; m /= k
                     printf "%-34s cycles %-24s mean %.3f s  %.3g particle-cycles/s  %s  %s\n", $1, $2, m, $3 / m, $4, $5 }'
}
for ((i = 0; i < rep; i++)); do
    one "3D N=1e6 old, 1 thread" "$old" 1 offlattice3d 128 8 1 "$s3"
    one "3D N=1e6 new, 1 thread" "$new" 1 offlattice3d 128 8 1 "$s3"
    one "3D N=1e6 old, 2 threads" "$old" 2 offlattice3d 128 8 1 "$s3"
    one "3D N=1e6 new, 2 threads" "$new" 2 offlattice3d 128 8 1 "$s3"
    # two independent 1-thread cycles at once: each one's cycle time
    rm -rf "$work/a" "$work/b"
    for x in a b; do
        "$new" run --model offlattice3d --init "$s3" --L 128 --ell 8 --cycles 1 --seed 2 \
            --threads 1 --save-initial 0 --quiet --out "$work/$x" >/dev/null &
    done
    wait
    echo "3D N=1e6 new, two 1-thread runs at once: cycles $(tail -1 "$work/a/cycles.csv" | cut -d, -f9)" \
        "and $(tail -1 "$work/b/cycles.csv" | cut -d, -f9) s"
done
for ((i = 0; i < rep; i++)); do
    one "2D N=2e5 old, 1 thread" "$old" 1 offlattice2d 1024 32 3 "$s2"
    one "2D N=2e5 new, 1 thread" "$new" 1 offlattice2d 1024 32 3 "$s2"
done
