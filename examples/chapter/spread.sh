#!/usr/bin/env bash
# spread.sh SIZE EXAMPLE [REPLICAS]: the spread over seeds from which an
# example's tolerance at that size is derived (examples/chapter/README.md).
#
# Runs EXAMPLE/SIZE.sweep with REPLICAS (default 3) times its seeds (seeds
# 1..R*n, n the seeds of the file), analyses each block of n seeds as one
# replica with `fragsed analyze`, reads every quantity of EXAMPLE/expected.tsv
# from each replica with `fragsed compare`, and prints per quantity the
# replicas' values, their mean and standard deviation s, the median error that
# analyze quoted, and the tolerance rule's value 3 sqrt(s_eff^2 + chapter_err^2)
# with s_eff = max(s, quoted error).  The rule's second term, for rows
# flagged _two_points, is not computed here: it is |value - the last local
# value| from the local-exponent table of each replica's report.md
# (OUT/EXAMPLE-SIZE-rR/report.md).  Resumable like run.sh (the sweep skips
# finished jobs).  Environment: FRAGSED, OUT (default chapter-spread), JOBS.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
size=${1:?usage: spread.sh quick|full EXAMPLE [REPLICAS]}
ex=${2:?usage: spread.sh quick|full EXAMPLE [REPLICAS]}
reps=${3:-3}
case $ex in */*) d=$ex ;; *) d=$here/$ex ;; esac
bin=${FRAGSED:-$here/../../build/fragsed}
out=${OUT:-chapter-spread}
jobs=${JOBS:-2}
sweep=$d/$size.sweep
[ -f "$sweep" ] && [ -f "$d/expected.tsv" ] || { echo "spread.sh: $d: no $size.sweep or expected.tsv" >&2; exit 2; }
if ls "$d/$size"-*.sweep >/dev/null 2>&1; then
    echo "spread.sh: $d has further parts ($size-*.sweep); spread.sh replicates one sweep file only" >&2
    exit 2
fi
seedline=$(grep -E '^ *seeds? *=' "$sweep") || { echo "spread.sh: $sweep has no seeds line" >&2; exit 2; }
range=${seedline#*=}
range=${range// /}
first=${range%..*}
last=${range#*..}
case "$first$last" in *[!0-9]*) echo "spread.sh: the seeds of $sweep must be a range A..B" >&2; exit 2 ;; esac
n=$((last - first + 1))
mkdir -p "$out" || exit 3
name=$(basename "$d")
wide=$out/$name-$size.sweep
sed -E "s/^ *seeds? *=.*/seeds = $first..$((first + reps * n - 1))/" "$sweep" >"$wide"
runs=$out/runs-$(cksum <"$wide" | cut -d' ' -f1)
"$bin" sweep "$wide" --out "$runs" --resume --jobs "$jobs" --quiet || exit 1
for r in $(seq 1 "$reps"); do
    lo=$((first + (r - 1) * n))
    sel=()
    for s in $(seq "$lo" $((lo + n - 1))); do
        for j in "$runs"/*seed="$s" "$runs"/*seed="$s"_*; do
            [ -d "$j" ] && sel+=("$j")
        done
    done
    "$bin" analyze "${sel[@]}" --out "$out/$name-$size-r$r" --no-gnuplot --no-snapshots --quiet \
        >/dev/null 2>&1 || { echo "spread.sh: analyze of replica $r failed" >&2; exit 1; }
    "$bin" compare "$out/$name-$size-r$r" "$d/expected.tsv" --size "$size" --markdown \
        >"$out/$name-$size-r$r.md"
done
echo "$name, $size size, $reps replicas of $n seeds:"
printf '%-20s %-34s %-10s %-9s %-9s %-9s\n' quantity values mean s quoted tolerance
# Rows of compare's Markdown table: | series | quantity | measured | chapter | ...
awk -F'|' -v reps="$reps" '
    FNR == 1 { file++ ; row = 0 }
    /^\| / && !/^\| series/ && !/^\|---/ {
        row++
        q[row] = $3
        split($4, m, "±")
        v[row, file] = m[1] + 0
        e[row, file] = (m[2] == "" ? 0 : m[2] + 0)
        split($5, c, "±")
        ce[row] = (c[2] == "" ? 0 : c[2] + 0)
        nrow = row
    }
    END {
        for (i = 1; i <= nrow; i++) {
            s1 = 0; vals = ""
            for (f = 1; f <= reps; f++) { s1 += v[i, f]; vals = vals sprintf("%.4g ", v[i, f]) }
            mean = s1 / reps; ss = 0
            for (f = 1; f <= reps; f++) ss += (v[i, f] - mean) ^ 2
            sd = reps > 1 ? sqrt(ss / (reps - 1)) : 0
            # the median quoted error
            nq = 0
            for (f = 1; f <= reps; f++) eq[++nq] = e[i, f]
            for (a = 1; a <= nq; a++) for (b = a + 1; b <= nq; b++) if (eq[b] < eq[a]) { t = eq[a]; eq[a] = eq[b]; eq[b] = t }
            med = nq % 2 ? eq[(nq + 1) / 2] : (eq[nq / 2] + eq[nq / 2 + 1]) / 2
            se = sd > med ? sd : med
            printf "%-20s %-34s %-10.4g %-9.3g %-9.3g %-9.3g\n", q[i], vals, mean, sd, med, 3 * sqrt(se * se + ce[i] * ce[i])
        }
    }' $(for r in $(seq 1 "$reps"); do echo "$out/$name-$size-r$r.md"; done)
