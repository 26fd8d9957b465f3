#!/usr/bin/env bash
# pairs.sh OLD NEW [REPEATS]: the issue-10 deposit jobs, the old and the new
# binary run at the same time (one per core, so both see the same load), whole
# command as a user times it (wall seconds), REPEATS pairs each (default 3).
# Prints one line per job: old and new mean wall time, their ratio, and the
# deposition-loop rates of summary.txt.
set -euo pipefail
old=$1 new=$2 rep=${3:-3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
jobs=("--count 200000 --L 30 --seed 1"
      "--shape hexapod:3 --count 5000 --L 30 --seed 1"
      "--shape shell:3 --count 5000 --L 30 --seed 1"
      "--dim 2 --count 200000 --L 1000 --seed 1")
wall() { # bin, out, args: prints wall seconds
    local b=$1 o=$2
    shift 2
    local t0 t1
    t0=$(date +%s.%N)
    "$b" deposit --threads 1 --out "$o" "$@" >/dev/null
    t1=$(date +%s.%N)
    echo "$t0 $t1" | awk '{printf "%.3f", $2 - $1}'
}
rate() { awk -F' = ' '$1 ~ /_per_second$/ {print $2}' "$1/summary.txt"; }
for j in "${jobs[@]}"; do
    so=0 sn=0 ro=0 rn=0
    for ((i = 0; i < rep; i++)); do
        rm -rf "$work/o" "$work/n"
        # shellcheck disable=SC2086
        wall "$old" "$work/o" $j >"$work/to" &
        # shellcheck disable=SC2086
        wall "$new" "$work/n" $j >"$work/tn"
        wait
        so=$(echo "$so $(cat "$work/to")" | awk '{print $1 + $2}')
        sn=$(echo "$sn $(cat "$work/tn")" | awk '{print $1 + $2}')
        ro=$(echo "$ro $(rate "$work/o")" | awk '{print $1 + $2}')
        rn=$(echo "$rn $(rate "$work/n")" | awk '{print $1 + $2}')
    done
    echo "$j|$so|$sn|$ro|$rn|$rep" | awk -F'|' '{printf "%-48s old %.3f s  new %.3f s  x%.2f   loop %.3g -> %.3g /s\n", $1, $2/$6, $3/$6, $2/$3, $4/$6, $5/$6}'
done
