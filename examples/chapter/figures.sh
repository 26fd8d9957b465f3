#!/usr/bin/env bash
# figures.sh OUT DEST: the figures of docs/results.md, small, from the reports
# that run.sh wrote into OUT (chapter-full, or chapter-quick).
#
# For each figure listed below: its gnuplot script and data from
# OUT/EXAMPLE/report/figures/ are copied to a scratch directory, the terminal
# is set to 600 x 430 pixels, gnuplot draws the PNG, and it is copied to
# DEST/EXAMPLE--FIGURE.png.  A figure whose report is missing is skipped with a
# line on stderr (a campaign not yet finished).  Needs gnuplot (make deps).
set -uo pipefail
out=${1:?usage: figures.sh OUT DEST}
dest=${2:?usage: figures.sh OUT DEST}
command -v gnuplot >/dev/null || { echo "figures.sh: gnuplot is not installed (make deps)" >&2; exit 2; }
mkdir -p "$dest" || exit 3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# EXAMPLE FIGURE (the name of the figure's files in report/figures/, without suffix)
list="
table1-lattice2d hinf_lattice2d_standard_dense_L1024
table1-lattice2d tau_lattice2d_standard_dense_L1024
table1-lattice2d collapse_lattice2d_standard_dense_L1024
dense-vs-needle ht_dense_needle_lattice2d_standard_L1024_ell64
table1-lattice3d hinf_lattice3d_standard_dense_L256
table1-lattice3d fm_lattice3d_standard_dense_L256
table1-offlattice2d hinf_offlattice2d_standard_dense_L1024
table1-offlattice2d tau_offlattice2d_standard_dense_L1024
table1-dustfree2d tau_offlattice2d_dust-free_dense_L1024
table1-offlattice3d hinf_offlattice3d_standard_dense_L128
table1-offlattice3d fm_offlattice3d_standard_dense_L128
table1-offlattice3d tau_offlattice3d_standard_dense_L128
table1-offlattice3d collapse_offlattice3d_standard_dense_L128
fig4-height-evolution ht_dense_needle_offlattice3d_standard_L128_ell16
"
made=0
while read -r ex fig; do
    [ -n "$ex" ] || continue
    src=$out/$ex/report/figures
    if [ ! -f "$src/$fig.gp" ] || [ ! -f "$src/$fig.dat" ]; then
        echo "figures.sh: no $ex/report/figures/$fig.gp (not run yet?): skipped" >&2
        continue
    fi
    rm -rf "${tmp:?}"/*
    cp "$src/$fig.gp" "$src/$fig.dat" "$tmp/"
    sed -i -e 's/pngcairo size [0-9]*,[0-9]*/pngcairo size 800,570/' \
        -e 's/font "Sans,11"/font "Sans,10"/' "$tmp/$fig.gp"
    if ! (cd "$tmp" && gnuplot "$fig.gp" >gp.log 2>&1); then
        echo "figures.sh: gnuplot failed on $ex/$fig:" >&2
        tail -3 "$tmp/gp.log" >&2
        exit 1
    fi
    cp "$tmp/$fig.png" "$dest/$ex--$fig.png" || exit 3
    made=$((made + 1))
done <<<"$list"
echo "figures.sh: $made figures in $dest"
