#!/usr/bin/env bash
# make_corpus.sh FRAGSED: the seed corpora of the fuzz targets, made by fragsed
# itself: the params file, the checkpoint and the packing.xyz of a tiny run of
# every model (plain and dust-free), the packing.xyz of small depositions (also
# the cluster files: one deposited cluster is a valid --shape file), and the
# example sweep files.  Rerun after a format
# change; the files are small and committed (fuzz/corpus/).
set -euo pipefail
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$here/corpus/params" "$here/corpus/sweep" "$here/corpus/checkpoint" \
    "$here/corpus/xyz" "$here/corpus/cluster" "$here/corpus/rundir"
run() { # name, options
    local name=$1
    shift
    # (a relative --out, and no host or start lines: no machine paths or
    # names go into the committed corpus)
    (cd "$tmp" && "$bin" run --quiet --threads 1 --out "$name" "$@" >/dev/null)
    grep -Ev '^# (host|start|commit) =' "$tmp/$name/params" >"$here/corpus/params/$name"
    cp "$tmp/$name/checkpoint" "$here/corpus/checkpoint/$name"
    cp "$tmp/$name/packing.xyz" "$here/corpus/xyz/$name.xyz"
}
# deposit name, options: its packing.xyz for the xyz target; with --count 1 the
# packing is one cluster, a --shape file for the cluster target
dep() {
    local name=$1
    shift
    (cd "$tmp" && "$bin" deposit --out "dep-$name" "$@" >/dev/null)
    cp "$tmp/dep-$name/packing.xyz" "$here/corpus/xyz/dep-$name.xyz"
    case " $* " in *" --count 1 "*) cp "$tmp/dep-$name/packing.xyz" "$here/corpus/cluster/$name.xyz" ;; esac
}
# rundir: cycles.csv, a line "--", fragments.csv of the run fuzz_rundir.c's
# fixed params describe
(cd "$tmp" && "$bin" run --quiet --threads 1 --out rd --model lattice2d --L 16 --ell 4 --N 64 \
    --cycles 4 --seed 1 --steady-from 2 >/dev/null)
{ cat "$tmp/rd/cycles.csv"; echo "--"; cat "$tmp/rd/fragments.csv"; } >"$here/corpus/rundir/lat2"
cp "$tmp/rd/cycles.csv" "$here/corpus/rundir/lat2-cycles-only"
run lat3 --model lattice3d --L 8 --ell 4 --N 200 --cycles 3
run lat2 --model lattice2d --L 16 --ell 4 --N 200 --cycles 3
run off3 --model offlattice3d --L 8 --ell 4 --N 60 --cycles 2
run off2 --model offlattice2d --L 16 --ell 4 --N 60 --cycles 2
run lat2-dust --model lattice2d --L 16 --ell 4 --N 300 --cycles 6 --dust-free 1 --dust-threshold 3
run off2-dust --model offlattice2d --L 16 --ell 4 --N 80 --cycles 3 --dust-free 1 --dust-threshold 2
dep spheres --count 20 --L 6
dep disks --dim 2 --count 20 --L 8
dep hexapod2 --shape hexapod:2 --count 1 --L 8
dep shell3 --shape shell:3 --count 1 --L 8
dep chain4 --dim 2 --shape chain:4 --count 1 --L 8
for f in "$here"/../examples/sweep/*.sweep; do
    cp "$f" "$here/corpus/sweep/$(basename "$f")"
done
echo "make_corpus: $(find "$here/corpus" -type f | wc -l) seed files"
