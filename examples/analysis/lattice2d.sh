#!/bin/sh
# lattice2d.sh: a small 2D lattice campaign and its analysis (docs/analysis.md).
# ell = 4..64, three seeds each, dense starts, plus needle starts at ell = 16;
# L = 1024, N = 5e5, 200 cycles.  About a minute on two cores.  Usage:
#   examples/analysis/lattice2d.sh [BUILD_DIR [WORK_DIR]]
# On the development VM this gave alpha = 0.416 +- 0.005 (chapter 0.398 +- 0.005),
# tau_fit(inf) = 1.16 +- 0.01, tau_mom = 1.324 +- 0.004, tau_col = 1.28 +- 0.01.
set -eu
BUILD=${1:-build}
WORK=${2:-lattice2d-campaign}
mkdir -p "$WORK/runs"
for ell in 4 8 16 32 64; do
  for seed in 1 2 3; do
    d="$WORK/runs/l${ell}_s${seed}"
    [ -f "$d/fragments.csv" ] || "$BUILD/fragsed" run --model lattice2d --L 1024 --ell "$ell" \
        --N 500000 --cycles 200 --seed "$seed" --out "$d"
  done
done
for seed in 1 2 3; do
  d="$WORK/runs/needle_l16_s${seed}"
  [ -f "$d/fragments.csv" ] || "$BUILD/fragsed" run --model lattice2d --L 1024 --ell 16 \
      --N 500000 --cycles 200 --seed "$seed" --init needle --out "$d"
done
"$BUILD/fragsed" analyze "$WORK/runs" --out "$WORK/report"
"$BUILD/fragsed" hopper --hamaker 1e-19 --density 2000 --gap 4e-10 --diameter 1e-8:1e-2 \
    --report "$WORK/report" --model lattice2d --out "$WORK/hopper"
echo "see $WORK/report/report.md"
