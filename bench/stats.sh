#!/usr/bin/env bash
# stats.sh SEEDS OLD NEW: the statistics that a change of the engine's bytes
# must keep (issue 10: "phi of the deposit jobs within 0.1 %, and h_inf/h0 of
# an off-lattice run within its error"), two builds side by side.
#
# For each seed 1..SEEDS and each build (on 2 threads: the bytes do not
# depend on the number):
#   phi of the four deposit jobs of targets.sh (2e5 spheres, 5000 hexapod:3
#   and 5000 shell:3 at L = 30; 2e5 disks, --dim 2, at L = 1000);
#   h_inf/h0 of two off-lattice runs from the dense start: 3D at L = 32,
#   ell = 8, N = 40000 and 2D at L = 512, ell = 16, N = 50000, 40 cycles
#   each; per run the mean of h/h0 = 1/phi over the cycles 20..40.
# Prints per job each build's mean over the seeds with its standard error,
# the relative difference, the difference in combined standard errors, and
# the verdict. A deposit passes when its means differ by at most 0.1 %; when
# they differ by more, it is "unresolved" within 2 combined standard errors
# (more seeds are needed) and MISS beyond. A run passes within 2 combined
# standard errors, else MISS. Also how many of the seeds gave the same
# packing with both builds (all of them when the bytes did not change).
# About 30 s per seed on the 2-core VM.
#
#   bench/stats.sh 8 old/fragsed build/fragsed
set -euo pipefail
if [ $# -ne 3 ]; then
    sed -n 2,22p "$0" >&2
    exit 2
fi
seeds=$1
bins=("$2" "$3")
tmp=$(mktemp -d /tmp/fragsed-stats-XXXXXX)
# (STATS_KEEP=DIR: the values and hashes of every run are also left in DIR)
trap '[ -z "${STATS_KEEP:-}" ] || cp "$tmp/values" "$tmp/hashes" "$STATS_KEEP"/ 2>/dev/null; rm -rf "$tmp"' EXIT
rec() { echo "$1|$2|$3|$4" >>"$tmp/values"; } # job, build, seed, value

deposit() { # build seed name arguments...
    local b=$1 s=$2 name=$3
    shift 3
    rm -rf "$tmp/d"
    "${bins[$b]}" deposit --threads 2 --seed "$s" --out "$tmp/d" "$@" >/dev/null
    rec "$name" "$b" "$s" "$(awk -F' = ' '$1 == "phi" {print $2}' "$tmp/d/summary.txt")"
    echo "$name|$s|$b|$(sha256sum "$tmp/d/packing.xyz" | cut -c1-16)" >>"$tmp/hashes"
}

run() { # build seed name arguments...
    local b=$1 s=$2 name=$3
    shift 3
    rm -rf "$tmp/r"
    "${bins[$b]}" run --threads 2 --seed "$s" --cycles 40 --save-initial 0 --quiet \
        --out "$tmp/r" "$@" >/dev/null
    rec "$name" "$b" "$s" "$(awk -F, 'NR > 1 && $1 >= 20 { s += 1 / $3; n++ } END { printf "%.10g", s / n }' \
        "$tmp/r/cycles.csv")"
    echo "$name|$s|$b|$(sha256sum "$tmp/r/packing.xyz" | cut -c1-16)" >>"$tmp/hashes"
}

for ((s = 1; s <= seeds; s++)); do
    for b in 0 1; do
        deposit "$b" "$s" "phi, 2e5 spheres" --count 200000 --L 30
        deposit "$b" "$s" "phi, 5000 hexapod:3" --count 5000 --shape hexapod:3 --L 30
        deposit "$b" "$s" "phi, 5000 shell:3" --count 5000 --shape shell:3 --L 30
        deposit "$b" "$s" "phi, 2e5 disks" --dim 2 --count 200000 --L 1000
        run "$b" "$s" "h_inf/h0, 3D L = 32, ell = 8" --model offlattice3d --L 32 --ell 8 --N 40000
        run "$b" "$s" "h_inf/h0, 2D L = 512, ell = 16" --model offlattice2d --L 512 --ell 16 --N 50000
    done
    echo "seed $s of $seeds done" >&2
done

echo "old = ${bins[0]}, new = ${bins[1]}, seeds 1..$seeds: mean ± standard error over the seeds"
printf '| %-32s | %-22s | %-22s | %-9s | %-6s | %-10s | %s |\n' job old new new/old-1 sigmas "same bytes" verdict
printf '|%s|%s|%s|%s|%s|%s|%s|\n' "$(printf -- '-%.0s' {1..34})" "$(printf -- '-%.0s' {1..24})" \
    "$(printf -- '-%.0s' {1..24})" "-----------" "--------" "------------" "---------"
awk -F'|' '
    FNR == NR { same[$1] += 0; h[$1 "|" $2 "|" $3] = $4; next }
    { n[$1, $2]++; s[$1, $2] += $4; q[$1, $2] += $4 * $4
      if (!($1 in order)) { order[$1] = ++no; name[no] = $1 } }
    END {
        for (k in h) { split(k, p, "|"); if (p[3] == 0 && h[p[1] "|" p[2] "|1"] == h[k]) same[p[1]]++ }
        for (i = 1; i <= no; i++) {
            j = name[i]
            for (b = 0; b < 2; b++) {
                m[b] = s[j, b] / n[j, b]
                var = n[j, b] > 1 ? (q[j, b] - n[j, b] * m[b] * m[b]) / (n[j, b] - 1) : 0
                se[b] = sqrt((var > 0 ? var : 0) / n[j, b])
            }
            d = m[1] / m[0] - 1
            cs = sqrt(se[0] * se[0] + se[1] * se[1])
            sig = cs > 0 ? (m[1] - m[0]) / cs : 0
            within = sig <= 2 && sig >= -2
            near = d <= 0.001 && d >= -0.001
            if (j ~ /^phi/)
                verdict = near ? "pass" : within ? "unresolved" : "MISS"
            else
                verdict = within ? "pass" : "MISS"
            printf "| %-32s | %10.6g ± %-9.2g | %10.6g ± %-9.2g | %+8.4f%% | %+6.2f | %4d of %-3d | %s |\n",
                j, m[0], se[0], m[1], se[1], 100 * d, sig, same[j], n[j, 0], verdict
        }
    }' "$tmp/hashes" "$tmp/values"
