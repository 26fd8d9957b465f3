#!/usr/bin/env bash
# run.sh SIZE [EXAMPLE...]: the chapter's examples, run and checked.
#
# SIZE is quick or full.  For each example (a directory name under
# examples/chapter/, or the path of any directory laid out the same way;
# default: every directory here with an expected.tsv):
#   1. fragsed sweep EXAMPLE/SIZE.sweep --out OUT/runs/KEY --resume
#      (KEY: the sweep file's checksum, so examples with identical sweep files
#      share their runs, and a rerun skips every finished job), and the same
#      for each further part EXAMPLE/SIZE-*.sweep (runs that one sweep file
#      cannot express, such as a second L with its own N);
#   2. fragsed analyze OUT/runs/KEY... --out OUT/EXAMPLE/report (all parts);
#   3. with EXAMPLE/hopper.args: fragsed hopper --report OUT/EXAMPLE/report ARGS;
#   4. fragsed compare OUT/EXAMPLE/report EXAMPLE/expected.tsv --size SIZE,
#      its table printed and kept in OUT/EXAMPLE/compare.txt (and .md).
# At the end: one line per example and OUT/results.md (every table).
# Exit status: 0 every row of every example passes, 1 a row misses or a sweep
# failed, 2 bad input (an unknown example, a bad expected.tsv).
#
# Environment: FRAGSED (default: build/fragsed of this tree), OUT (default
# chapter-SIZE in the current directory), JOBS (runs at the same time,
# default 2), ANALYZE_ARGS (more options for fragsed analyze).
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
size=${1:-}
if [ "$size" != quick ] && [ "$size" != full ]; then
    echo "usage: examples/chapter/run.sh quick|full [EXAMPLE...]" >&2
    exit 2
fi
shift
bin=${FRAGSED:-$here/../../build/fragsed}
out=${OUT:-chapter-$size}
jobs=${JOBS:-2}
if [ ! -x "$bin" ]; then
    echo "run.sh: no fragsed at $bin (make build, or set FRAGSED)" >&2
    exit 2
fi
bin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")

# The examples: the arguments, else every directory here with an expected.tsv.
declare -a dirs=()
if [ $# -gt 0 ]; then
    for n in "$@"; do
        case $n in */*) d=$n ;; *) d=$here/$n ;; esac
        if [ ! -f "$d/expected.tsv" ] || [ ! -f "$d/$size.sweep" ]; then
            echo "run.sh: $n: not an example (it needs expected.tsv and $size.sweep)" >&2
            exit 2
        fi
        dirs+=("$(cd "$d" && pwd)")
    done
else
    for d in "$here"/*/; do
        [ -f "$d/expected.tsv" ] && [ -f "$d/$size.sweep" ] && dirs+=("${d%/}")
    done
fi
mkdir -p "$out/runs" || exit 3
out=$(cd "$out" && pwd)

status=0
summary=()
t_all=$(date +%s)
for d in "${dirs[@]}"; do
    name=$(basename "$d")
    rep=$out/$name
    mkdir -p "$rep"
    t0=$(date +%s)
    declare -a runs=()
    failed=0
    for sw in "$d/$size.sweep" "$d/$size"-*.sweep; do
        [ -f "$sw" ] || continue
        key=$(cksum <"$sw" | cut -d' ' -f1)
        runs+=("$out/runs/$key")
        echo "== $name ($size): $sw -> runs/$key"
        if ! "$bin" sweep "$sw" --out "$out/runs/$key" --resume --jobs "$jobs" --quiet; then
            echo "run.sh: $name: the sweep failed (see $out/runs/$key/sweep/status.tsv; rerun to resume)" >&2
            failed=1
            break
        fi
    done
    if [ "$failed" = 1 ]; then
        summary+=("$name: sweep failed")
        status=1
        continue
    fi
    t1=$(date +%s)
    # shellcheck disable=SC2086
    if ! "$bin" analyze "${runs[@]}" --out "$rep/report" --no-snapshots --quiet ${ANALYZE_ARGS:-} \
        >"$rep/analyze.log" 2>&1; then
        echo "run.sh: $name: fragsed analyze failed:" >&2
        tail -3 "$rep/analyze.log" >&2
        summary+=("$name: analyze failed")
        status=1
        continue
    fi
    if [ -f "$d/hopper.args" ]; then
        # shellcheck disable=SC2046
        "$bin" hopper --report "$rep/report" $(grep -v '^#' "$d/hopper.args") --out "$rep/hopper" \
            >"$rep/hopper.txt" 2>&1 || { echo "run.sh: $name: fragsed hopper failed" >&2; status=1; }
    fi
    "$bin" compare "$rep/report" "$d/expected.tsv" --size "$size" | tee "$rep/compare.txt"
    rc=${PIPESTATUS[0]}
    "$bin" compare "$rep/report" "$d/expected.tsv" --size "$size" --markdown >"$rep/compare.md"
    t2=$(date +%s)
    verdict=PASS
    [ "$rc" = 0 ] || verdict=MISS
    [ "$rc" = 2 ] && verdict="ERROR (bad input)"
    summary+=("$name: $verdict (runs $((t1 - t0)) s, analysis $((t2 - t1)) s)")
    if [ "$rc" = 2 ]; then
        status=2
    elif [ "$rc" != 0 ] && [ "$status" = 0 ]; then
        status=1
    fi
done
elapsed=$(($(date +%s) - t_all))

{
    echo "# The chapter's examples, $size size"
    echo
    echo "\`examples/chapter/run.sh $size\`, $(date -u +%Y-%m-%d), fragsed $("$bin" --version | cut -d' ' -f2-), $elapsed s wall."
    for d in "${dirs[@]}"; do
        name=$(basename "$d")
        [ -f "$out/$name/compare.md" ] || continue
        echo
        echo "## $name"
        echo
        cat "$out/$name/compare.md"
    done
} >"$out/results.md"

echo
echo "== summary ($size size, $elapsed s wall; tables in $out/results.md)"
for s in "${summary[@]}"; do
    echo "  $s"
done
exit "$status"
