#!/usr/bin/env bash
# targets.sh ROUNDS OLD NEW STEADY3D STEADY2D: the targets of issue 10, two
# builds side by side.
#
# Each round runs every job once with each build, each run alone on the
# machine, the builds' order alternating from round to round; the table gives
# for each job the median over the rounds of either build and the ratio of
# the medians.  The jobs (all `--threads 1` unless said):
#   fragsed deposit, whole command as a user times it (wall seconds) and the
#   loop's rate from summary.txt: 2e5 spheres, 5000 hexapod:3 and 5000
#   shell:3 at L = 30, 2e5 disks (`--dim 2`, L = 1000), seed 1;
#   one steady 3D off-lattice cycle from STEADY3D (N = 1e6, L = 128, ell = 8)
#   on 1 and 2 threads (the cycle's seconds in cycles.csv) and its memory per
#   particle (the summary `fragsed run` prints);
#   three steady 2D cycles from STEADY2D (N = 2e5, L = 1024, ell = 32) on 1 and
#   2 threads, in particle-cycles per second.
# STEADY3D and STEADY2D: packings of such runs after a few cycles (.xyz).
#
#   bench/targets.sh 5 old/fragsed build/fragsed steady1e6.xyz steady2d.xyz
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
if [ $# -ne 5 ]; then
    sed -n 2,19p "$0" >&2
    exit 2
fi
rounds=$1 s3=$4 s2=$5
bins=("$2" "$3")
tmp=$(mktemp -d /tmp/fragsed-targets-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
rec() { echo "$1|$2|${3:-0}" >>"$tmp/values"; } # job, build (0 or 1), value (0: none)

deposit() { # build, job name, arguments
    local b=$1 name=$2 t0 t1
    shift 2
    rm -rf "$tmp/d"
    t0=$(date +%s.%N)
    "${bins[$b]}" deposit --threads 1 --out "$tmp/d" "$@" >/dev/null
    t1=$(date +%s.%N)
    rec "$name, whole command (s)" "$b" "$(echo "$t0 $t1" | awk '{print $2 - $1}')"
    rec "$name, loop (per second)" "$b" "$(awk -F' = ' '$1 ~ /^[a-z]+_per_second$/ {print $2}' "$tmp/d/summary.txt")"
}

cycle() { # build, model, init, L, ell, cycles, threads
    rm -rf "$tmp/r"
    "${bins[$1]}" run --model "$2" --init "$3" --L "$4" --ell "$5" --cycles "$6" --seed 2 \
        --threads "$7" --save-initial 0 --quiet --out "$tmp/r" >"$tmp/out.txt"
    awk -F, 'NR > 2 { s += $NF; k++ } END { print k ? s / k : 0 }' "$tmp/r/cycles.csv"
}

for ((i = 0; i < rounds; i++)); do
    for k in 0 1; do
        b=$(((i + k) % 2))
        deposit $b "2e5 spheres" --count 200000 --L 30 --seed 1
        deposit $b "5000 hexapod:3" --shape hexapod:3 --count 5000 --L 30 --seed 1
        deposit $b "5000 shell:3" --shape shell:3 --count 5000 --L 30 --seed 1
        deposit $b "2e5 disks" --dim 2 --count 200000 --L 1000 --seed 1
        rec "3D cycle, 1 thread (s)" $b "$(cycle $b offlattice3d "$s3" 128 8 1 1)"
        rec "3D memory (bytes per particle)" $b \
            "$(grep -oE '[0-9.]+ bytes per particle' "$tmp/out.txt" | cut -d' ' -f1)"
        rec "3D cycle, 2 threads (s)" $b "$(cycle $b offlattice3d "$s3" 128 8 1 2)"
        for t in 1 2; do
            secs=$(cycle $b offlattice2d "$s2" 1024 32 3 $t)
            n=$(grep -m1 -oE '^N = [0-9]+' "$tmp/r/params" | cut -d' ' -f3)
            rec "2D cycle, $t thread$([ $t = 1 ] || echo s) (particle-cycles/s)" $b \
                "$(echo "$n $secs" | awk '{print $1 / $2}')"
        done
    done
    echo "round $((i + 1)) of $rounds done" >&2
done

# the medians, in the jobs' order
awk -F'|' -v old="${bins[0]}" -v new="${bins[1]}" "$(cat "$here/median.awk")"'
    function median_of(key,   a) { return median(a, split(v[key], a, " ")) }
    { if (!($1 in seen)) { seen[$1] = 1; order[++nj] = $1 }
      v[$1 SUBSEP $2] = v[$1 SUBSEP $2] " " $3 }
    END {
        printf "old = %s, new = %s, medians of the rounds\n", old, new
        printf "| %-40s | %12s | %12s | %9s |\n", "job", "old", "new", "new / old"
        for (k = 1; k <= nj; k++) {
            o = median_of(order[k] SUBSEP 0); m = median_of(order[k] SUBSEP 1)
            if (o > 0 && m > 0)
                printf "| %-40s | %12.4g | %12.4g | %9.3f |\n", order[k], o, m, m / o
            else # (an older build may not report it)
                printf "| %-40s | %12s | %12.4g | %9s |\n", order[k], (o > 0 ? sprintf("%.4g", o) : "-"), m, "-"
        }
        printf "\nround by round:\n"
        for (k = 1; k <= nj; k++)
            printf "%s: old%s; new%s\n", order[k], v[order[k] SUBSEP 0], v[order[k] SUBSEP 1]
    }' "$tmp/values"
