#!/usr/bin/env bash
# bench_patch.sh SOURCE_DIR: bench/sweep_counts.patch (the counters of what
# the engine's gathers and sweeps find, bench/README.md) still applies to
# src/, so that the counts can be taken again on the current engine.  It
# rotted once, when gather() changed; this catches it at the next change.
#   bench_patch.sh SOURCE_DIR
set -euo pipefail
src=$1
if ! command -v git >/dev/null 2>&1; then
    echo "bench_patch: skipped: git is not installed (it checks the patch)"
    exit 0
fi
cd "$src"
if git apply --check bench/sweep_counts.patch; then
    echo "bench_patch: bench/sweep_counts.patch applies to src/"
else
    echo "bench_patch: bench/sweep_counts.patch no longer applies to src/: make it again" \
        "on the current code (bench/README.md says what it counts)" >&2
    exit 1
fi
