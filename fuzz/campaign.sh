#!/usr/bin/env bash
# campaign.sh BUILD SECONDS: run every libFuzzer target of BUILD (made with
# -DFS_FUZZ=ON) for SECONDS each, from a working copy of its seed corpus.
# New crash inputs go to fuzz/crashes/TARGET/ (commit them with the fix: make
# test replays them); a summary line per target gives executions and findings.
set -uo pipefail
build=$1
seconds=${2:-60}
here=$(cd "$(dirname "$0")" && pwd)
status=0
for bin in "$build"/fuzz/fuzz-*; do
    t=${bin##*/fuzz-}
    work=$build/fuzz/work-$t
    mkdir -p "$work" "$here/crashes/$t"
    cp -n "$here/corpus/$t"/* "$work"/ 2>/dev/null || true
    log=$build/fuzz/$t.log
    "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
        -artifact_prefix="$here/crashes/$t/" "$work" >"$log" 2>&1
    code=$?
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
    [ -n "$execs" ] || execs=$(grep -oE '^#[0-9]+' "$log" | tail -1 | tr -d '#')
    found=$(find "$here/crashes/$t" -type f ! -name ".*" | wc -l) # (not .keep)
    echo "fuzz $t: ${seconds} s, ${execs:-?} executions, exit $code, $found crash inputs in fuzz/crashes/$t"
    [ "$code" = 0 ] || status=1
done
exit $status
