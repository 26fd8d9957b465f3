#!/usr/bin/env bash
# run.sh [BUILD]: speed benchmarks of fragsed (not tests).  Prints a table and
# writes bench/results-lattice.md.
#
# 3D lattice model, L = 256, ell = 16, N = 10^5, 10^6, 10^7, on 1 and 2 threads:
# the rate is N / (mean wall time of one cycle) over the last half of the
# cycles (the steady state, where fragments are many and small: the costly
# regime), from the seconds column of cycles.csv.  Peak memory is the maximum
# resident set size reported by the run (getrusage), divided by N.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build}
bin=$build/fragsed
tmp=$(mktemp -d /tmp/fragsed-bench-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cycles=${CYCLES:-60}

rate() { # dir N -> particle-cycles per second over rows t > T/2
    awk -F, -v N="$2" 'NR > 1 { t[NR] = $1; s[NR] = $7; n = NR }
        END { T = t[n]; sum = 0; c = 0; for (i = 2; i <= n; i++) if (t[i] > T / 2) { sum += s[i]; c++ }
              printf "%.3g", N / (sum / c) }' "$1/cycles.csv"
}

out=$here/results-lattice.md
{
    echo "| N | threads | particle-cycles/s (steady state) | peak RSS | bytes/particle | h at the end |"
    echo "|---|---|---|---|---|---|"
} > "$out"
for N in 100000 1000000 10000000; do
    for th in 1 2; do
        d=$tmp/n$N-t$th
        "$bin" run --model lattice3d --L 256 --ell 16 --N "$N" --cycles "$cycles" --seed 1 \
            --threads "$th" --checkpoint-every 1000000 --quiet --out "$d" > "$d.summary"
        rss=$(awk '/peak memory/ { print $3 }' "$d.summary")
        h=$(tail -1 "$d/cycles.csv" | cut -d, -f2)
        r=$(rate "$d" "$N")
        bpp=$(awk -v r="$rss" -v n="$N" 'BEGIN { printf "%.1f", r * 1048576 / n }')
        echo "| $N | $th | $r | ${rss} MiB | $bpp | $h |" | tee -a "$out"
    done
done
echo
echo "Where the time of one steady-state cycle goes (bench_phases, minimum of 10 repetitions after 40 warm-up cycles):" | tee -a "$out"
echo '```' >> "$out"
for th in 1 2; do
    "$build/bench/bench_phases" 3 256 16 1000000 40 10 "$th" | tee -a "$out"
done
echo '```' >> "$out"
echo
echo "Steepest-descent deposition (fragsed deposit):" | tee -a "$out"
echo '```' >> "$out"
"$here/bench_sdd.sh" --dim 3 "$bin" | tee -a "$out"
"$here/bench_sdd.sh" --dim 2 "$bin" | tee -a "$out"
echo '```' >> "$out"
echo
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')" | tee -a "$out"
