#!/usr/bin/env bash
# golden.sh: the refactoring guard.  Runs a fixed set of fixed-seed jobs (every
# model plain, dust-free, knife-shifted and from a needle; `fragsed deposit` of
# five shapes; `fragsed analyze` of a small series) and compares the SHA-256 of
# their outputs with tests/cmd/golden.sha256.  Timings (the `seconds` column of
# cycles.csv, the timing lines of deposit's summary) are left out; everything
# else must stay byte-identical when code is moved.
#
#   golden.sh FRAGSED            check (exit 1 naming every file that differs)
#   golden.sh FRAGSED --record   rewrite tests/cmd/golden.sha256 (say why in the commit)
set -euo pipefail
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
mode=${2:-check}
here=$(cd "$(dirname "$0")" && pwd)
table=$here/golden.sha256
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
mkdir -p runs/series dep

q=(--quiet --threads 1)
run() { # name, then options
    local name=$1
    shift
    "$bin" run "${q[@]}" --out "runs/$name" "$@" >/dev/null
}

# The four models, each plain, dust-free, with knife shift and from a needle.
lat3=(--model lattice3d --L 16 --ell 4 --N 3000 --cycles 12 --seed 5)
lat2=(--model lattice2d --L 64 --ell 4 --N 3000 --cycles 12 --seed 5)
off3=(--model offlattice3d --L 16 --ell 4 --N 2000 --cycles 15 --seed 7)
off2=(--model offlattice2d --L 48 --ell 4 --N 1200 --cycles 12 --seed 5)
for m in lat3 lat2 off3 off2; do
    declare -n opts=$m
    run "$m-plain" "${opts[@]}"
    run "$m-dustfree" "${opts[@]}" --dust-free 1
    run "$m-shift" "${opts[@]}" --knife-shift 1
    run "$m-needle" "${opts[@]}" --init needle
done
# 2D needle starts whose rolls meet two roots closer than their rounding (or
# equal): which one a roll takes depends on the order in which its sweep
# meets the particles (docs/design.md, the SDD engine), which must not change.
for c in 8:13 16:7 16:14; do
    run "off2-tie-${c%:*}-${c#*:}" --model offlattice2d --L 64 --N 3000 --cycles 10 \
        --ell "${c%:*}" --seed "${c#*:}" --init needle
done
# A small series for analyze: 2D lattice, three ell, two seeds.
for ell in 4 8 16; do
    for seed in 1 2; do
        run "series/l$ell-s$seed" --model lattice2d --L 64 --ell "$ell" --N 2000 \
            --cycles $((10 + 2 * ell)) --seed "$seed"
    done
done
"$bin" analyze runs/series --out report --no-gnuplot --no-snapshots --quiet >/dev/null
# report.md names the version and commit that made it (provenance); that line
# changes with every commit, so it is left out of the hash.
sed -i '/^- fragsed version /d' report/report.md

dep() { # name, then options
    local name=$1
    shift
    "$bin" deposit --out "dep/$name" "$@" >/dev/null
}
dep sphere --shape sphere --count 3000 --L 20 --seed 1
dep hexapod3 --shape hexapod:3 --count 300 --L 20 --seed 2
dep shell3 --shape shell:3 --count 200 --L 20 --seed 3
dep disk --dim 2 --shape disk --count 3000 --L 60 --seed 4
dep chain5 --dim 2 --shape chain:5 --count 400 --L 60 --seed 5

# Normalise: drop timings.
for f in runs/*/cycles.csv runs/series/*/cycles.csv; do
    cut -d, -f1-6 "$f" >"$f.notime"
    rm "$f"
done
for f in dep/*/summary.txt; do
    grep -Ev '^(seconds|cpu_seconds|[a-z]+_per_second|[a-z]+_per_cpu_second) =' "$f" >"$f.notime"
    rm "$f"
done

list() {
    find runs dep report -type f \( -name 'packing*.xyz' -o -name fragments.csv \
        -o -name 'cycles.csv.notime' -o -name 'summary.txt.notime' \
        -o -name report.md -o -name summary.csv \) | LC_ALL=C sort
}
if [ "$mode" = --record ]; then
    list | xargs sha256sum >"$table"
    echo "golden: recorded $(wc -l <"$table") hashes in $table"
    exit 0
fi
list | xargs sha256sum >got.sha256
if diff -u "$table" got.sha256 >diff.txt; then
    echo "golden: $(wc -l <got.sha256) files identical"
    exit 0
fi
echo "golden: outputs differ from tests/cmd/golden.sha256:" >&2
cat diff.txt >&2
exit 1
