# shellcheck shell=bash
# cycle_case.sh: the case that bench/ab_cycle.sh and bench/threads.sh time,
# kept here once so that both time the same job (each script sources this
# file).  cycle_case BIN MODEL INIT L ELL THREADS OUT runs one cycle of MODEL
# from the packing INIT in a cell of period L cut on ELL (`fragsed run
# --cycles 1 --seed 2`) into the directory OUT, which it replaces, and prints
# the cycle's seconds (cycles.csv); it fails when the run fails.
cycle_case() {
    rm -rf "$7"
    "$1" run --model "$2" --init "$3" --L "$4" --ell "$5" --cycles 1 --seed 2 \
        --threads "$6" --save-initial 0 --quiet --out "$7" >/dev/null || return
    awk -F, 'NR > 2 { s += $NF } END { print s }' "$7/cycles.csv"
}
