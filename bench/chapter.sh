#!/usr/bin/env bash
# chapter.sh DIR [CASE...]: the 3D off-lattice runs at the chapter's scale
# (N = 5e6, L = 128), what one cycle costs and what a campaign would take.
#
# A case is ELL:WARM[:FROM] (default 8:12 32:30:8).  First WARM cycles on all
# cores bring the packing towards its steady state at that ell: from the dense
# start, or from the packing of the case ELL = FROM (closer to the steady state
# of a larger ell, whose h_inf does not depend on the start).  That run lives
# in DIR/warm-ELL and is kept: a later call reuses it, and one that was
# interrupted is resumed (--resume), so the warm-up of a large ell may span
# several calls.  Then CYCLES cycles (default 3) from its packing on each
# thread count of THREADS (default "1 2"), each run alone.
# Prints per case and thread count: h/h0 of the warm packing (h_inf/h0 grows
# as ell^0.79, docs/model.md section 13), the mean seconds of the timed cycles,
# the particle-cycles per second, the share of settlings done again on more
# than one thread (the parallel deposition's conflicts), the whole command's
# wall time (reading the packing, the CYCLES cycles, writing the result), the
# peak memory and bytes per particle (as the run's summary gives them), the
# re-drops per cycle, and the hours that 300 cycles would take at that speed.
# N and L may be set in the environment, FRAGSED the binary (default
# build/fragsed).
#
#   bench/chapter.sh /scratch/chapter            # both cases, about 25 minutes here
#   THREADS=2 bench/chapter.sh /scratch/chapter 8:12
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -lt 1 ]; then
    sed -n 2,24p "$0" >&2
    exit 2
fi
dir=$1
shift
cases=("$@")
[ ${#cases[@]} -gt 0 ] || cases=(8:12 32:30:8)
bin=${FRAGSED:-$here/../build/fragsed}
N=${N:-5000000} L=${L:-128} cycles=${CYCLES:-3} threads=${THREADS:-1 2}
mkdir -p "$dir"
echo "$(uname -m), $(nproc) cores, $("$bin" --version 2>/dev/null | head -1); $(uptime | sed 's/.*load average/load average/')"
echo
echo "| ell | warm cycles | h/h0 of the start | threads | s per cycle | particle-cycles/s | settled again (%) | whole command (s) | peak MiB | bytes per particle | re-drops per cycle | 300 cycles (h) |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|"
for c in "${cases[@]}"; do
    IFS=: read -r ell warm from <<<"$c"
    w=$dir/warm-$ell
    if [ ! -f "$w/summary.txt" ]; then
        if [ -f "$w/checkpoint" ]; then
            "$bin" run --resume "$w" --threads 0 --quiet >/dev/null
        else
            start=(--init dense --N "$N")
            [ -z "${from:-}" ] || start=(--init "$dir/warm-$from/packing.xyz")
            "$bin" run --model offlattice3d --L "$L" --ell "$ell" "${start[@]}" \
                --cycles "$warm" --seed 11 --threads 0 --save-initial 0 --quiet --out "$w" >/dev/null
        fi
    fi
    hh0=$(awk -F, 'END { printf "%.3f", 1 / $3 }' "$w/cycles.csv")
    for t in $threads; do
        r=$dir/timed-$ell-$t
        rm -rf "$r"
        t0=$(date +%s.%N)
        "$bin" run --model offlattice3d --L "$L" --ell "$ell" --init "$w/packing.xyz" \
            --cycles "$cycles" --seed 2 --threads "$t" --save-initial 0 --quiet --out "$r" >"$r.txt"
        whole=$(echo "$t0 $(date +%s.%N)" | awk '{ printf "%.1f", $2 - $1 }')
        conf=$(sed -n 's/.*parallel deposition: *[0-9.]* fragments in flight, \([0-9.]*\) %.*/\1/p' "$r.txt")
        mem=$(sed -n 's/.*peak memory: *\([0-9.]*\) MiB (\([0-9.]*\) bytes per particle).*/\1 \2/p' "$r.txt")
        n=$(head -1 "$w/packing.xyz")
        awk -F, -v ell="$ell" -v warm="$warm" -v hh0="$hh0" -v t="$t" -v mem="$mem" -v n="$n" -v whole="$whole" -v conf="${conf:--}" '
            NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
            $1 >= 1 { s += $col["seconds"]; rd += $col["redrops"]; k++ }
            END { split(mem, m, " "); sec = s / k
                  printf "| %s | %s | %s | %s | %.2f | %.3g | %s | %s | %.0f | %.1f | %.1f | %.1f |\n",
                      ell, warm, hh0, t, sec, n / sec, conf, whole, m[1], m[2], rd / k, 300 * sec / 3600 }' \
            "$r/cycles.csv"
        rm -rf "$r" "$r.txt"
    done
done
