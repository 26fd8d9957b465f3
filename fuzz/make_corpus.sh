#!/usr/bin/env bash
# make_corpus.sh FRAGSED: the seed corpora of the fuzz targets, made by fragsed
# itself: the params file and the checkpoint of a tiny run of every model
# (plain and dust-free), and the example sweep files.  Rerun after a format
# change; the files are small and committed (fuzz/corpus/).
set -euo pipefail
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$here/corpus/params" "$here/corpus/sweep" "$here/corpus/checkpoint"
run() { # name, options
    local name=$1
    shift
    # (a relative --out, and no host or start lines: no machine paths or
    # names go into the committed corpus)
    (cd "$tmp" && "$bin" run --quiet --threads 1 --out "$name" "$@" >/dev/null)
    grep -Ev '^# (host|start|commit) =' "$tmp/$name/params" >"$here/corpus/params/$name"
    cp "$tmp/$name/checkpoint" "$here/corpus/checkpoint/$name"
}
run lat3 --model lattice3d --L 8 --ell 4 --N 200 --cycles 3
run lat2 --model lattice2d --L 16 --ell 4 --N 200 --cycles 3
run off3 --model offlattice3d --L 8 --ell 4 --N 60 --cycles 2
run off2 --model offlattice2d --L 16 --ell 4 --N 60 --cycles 2
run lat2-dust --model lattice2d --L 16 --ell 4 --N 300 --cycles 6 --dust-free 1 --dust-threshold 3
run off2-dust --model offlattice2d --L 16 --ell 4 --N 80 --cycles 3 --dust-free 1 --dust-threshold 2
for f in "$here"/../examples/sweep/*.sweep; do
    cp "$f" "$here/corpus/sweep/$(basename "$f")"
done
echo "make_corpus: $(find "$here/corpus" -type f | wc -l) seed files"
