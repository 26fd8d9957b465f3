#!/usr/bin/env bash
# sweep_kill.sh FRAGSED: a sweep interrupted in three ways and resumed gives
# the same files as an uninterrupted sweep (packing.xyz, fragments.csv, and
# cycles.csv without its seconds column), and the resume reruns no finished job:
#   1. SIGKILL of the sweep and of all its jobs at once (a power cut), right
#      after status.tsv records the first finished job;
#   2. SIGINT of the sweep, sent by the first job to finish its cycle 7: the
#      sweep forwards it to the jobs, which write checkpoints; it exits 130 and
#      says how to resume;
#   3. SIGKILL of the sweep alone, sent by the first job to finish its cycle 7:
#      its jobs get SIGTERM (parent-death signal) and stop with a checkpoint;
#      the resume waits for them (the lock).
# The faults are injected at those exact points with FRAGSED_FAULT
# (src/fault.h), never after a sleep or a poll: the test does not depend on
# the machine's speed or load.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
tmp=$(mktemp -d /tmp/fragsed-sweepkill-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
cat > k.sweep <<'EOF'
model = lattice3d
L = 32
ell = 4,8
seeds = 1..2
N = 30000
cycles = 20
checkpoint-every = 3
knife-shift = 1
EOF
jobs=(model=lattice3d_ell=4_seed=1 model=lattice3d_ell=4_seed=2
      model=lattice3d_ell=8_seed=1 model=lattice3d_ell=8_seed=2)
. "$here/lib.sh"

"$bin" sweep k.sweep --out ref --jobs 2 --quiet
for j in "${jobs[@]}"; do [ -f "ref/$j/packing.xyz" ] || fail "reference job $j missing"; done

compare() {   # compare DIR WHAT
    for j in "${jobs[@]}"; do
        same_run "ref/$j" "$1/$j" "$j after $2"
    done
    grep -q $'\tdone\t0\t' "$1/sweep/status.tsv" || fail "status.tsv has no done job after $2"
    ! grep -qE $'\t(running|pending|interrupted|failed)\t' "$1/sweep/status.tsv" ||
        fail "status.tsv has unfinished jobs after $2"
}

# Identity (inode and mtime) of the packing.xyz of every job that status.tsv
# records as done (a packing.xyz alone is not enough: a job killed between
# writing it and its final checkpoint is resumed, and rightly so).
finished_ids() {
    for j in "${jobs[@]}"; do
        if grep -qF "$j"$'\tdone\t' "$1/sweep/status.tsv"; then
            stat -c "$j %i %y" "$1/$j/packing.xyz"
        fi
    done
    return 0
}

# A process of this test's that still runs a job of DIR.
job_left() { pgrep -f -- "--out $tmp/$1/" >/dev/null 2>&1 || pgrep -f -- "$tmp/$1/model=" >/dev/null 2>&1; }

# 1. SIGKILL of everything (the sweep in a session of its own, so that the
# fault's kill of the process group reaches it and its jobs and nothing else).
set +e
FRAGSED_FAULT=sweep.job-done:1:kill-group setsid --wait "$bin" sweep k.sweep --out a --jobs 2 --quiet
code=$?
set -e
[ "$code" = 137 ] || fail "case 1: the sweep exited $code, expected 137 (killed)"
before=$(finished_ids a)
[ -n "$before" ] || fail "case 1: no job was recorded as done before the kill"
"$bin" sweep --resume a --jobs 2 --quiet
after=$(finished_ids a)
while read -r line; do
    [ -z "$line" ] || echo "$after" | grep -qxF "$line" || fail "case 1: finished job rerun: $line"
done <<< "$before"
compare a "SIGKILL of the sweep and its jobs, then --resume"

# 2. SIGINT of the sweep.
set +e
FRAGSED_FAULT=run.after-cycle:7:int-parent "$bin" sweep k.sweep --out b --jobs 2 2> b.err
code=$?
set -e
[ "$code" = 130 ] || fail "case 2: SIGINT exit status $code, expected 130"
grep -q "fragsed sweep --resume b" b.err || fail "case 2: no resume hint after SIGINT"
grep -q $'\tinterrupted\t130\t' b/sweep/status.tsv ||
    fail "case 2: no job recorded as interrupted (exit 130)"
stopped=0
for j in "${jobs[@]}"; do
    if [ -f "b/$j/checkpoint" ] && [ ! -f "b/$j/packing.xyz" ]; then stopped=1; fi
done
[ $stopped = 1 ] || fail "case 2: no job stopped with a checkpoint"
"$bin" sweep k.sweep --out b --resume --quiet
compare b "SIGINT, then SWEEPFILE --out DIR --resume"

# 3. SIGKILL of the sweep alone: the jobs stop by themselves with a checkpoint.
set +e
FRAGSED_FAULT=run.after-cycle:7:kill-parent "$bin" sweep k.sweep --out c --jobs 2 --quiet
code=$?
set -e
[ "$code" = 137 ] || fail "case 3: the sweep exited $code, expected 137 (killed)"
"$bin" sweep --resume c --jobs 2 --quiet
job_left c && fail "case 3: a job process of the killed sweep still runs after the resume"
grep -q "fragsed run: interrupted after cycle" c/sweep/log/*.log ||
    fail "case 3: no job stopped with a checkpoint when the sweep was killed"
compare c "SIGKILL of the sweep alone, then --resume"

if [ "$fails" -gt 0 ]; then
    echo "sweep_kill: $fails failures"
    exit 1
fi
echo "sweep_kill: 3 cases passed"
