#!/usr/bin/env bash
# sweep_kill.sh FRAGSED: a sweep interrupted in three ways and resumed gives
# the same files as an uninterrupted sweep (packing.xyz, fragments.csv, and
# cycles.csv without its seconds column), and the resume reruns no finished job:
#   1. SIGKILL of the sweep and of all its jobs at once (a power cut);
#   2. SIGINT of the sweep: forwarded to the jobs, which write checkpoints;
#      the sweep exits 130 and says how to resume;
#   3. SIGKILL of the sweep alone: its jobs get SIGTERM (parent-death signal)
#      and stop with a checkpoint; the resume waits for them (the lock).
set -euo pipefail
bin=$1
tmp=$(mktemp -d /tmp/fragsed-sweepkill-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
cat > k.sweep <<'EOF'
model = lattice3d
L = 64
ell = 8,16
seeds = 1..2
N = 200000
cycles = 40
checkpoint-every = 3
knife-shift = 1
EOF
jobs=(model=lattice3d_ell=8_seed=1 model=lattice3d_ell=8_seed=2
      model=lattice3d_ell=16_seed=1 model=lattice3d_ell=16_seed=2)
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

"$bin" sweep k.sweep --out ref --jobs 2 --quiet
for j in "${jobs[@]}"; do [ -f "ref/$j/packing.xyz" ] || fail "reference job $j missing"; done

compare() {   # compare DIR WHAT
    for j in "${jobs[@]}"; do
        for f in fragments.csv packing.xyz; do
            cmp -s "ref/$j/$f" "$1/$j/$f" || fail "$j/$f differs after $2"
        done
        cmp -s <(cut -d, -f1-6 "ref/$j/cycles.csv") <(cut -d, -f1-6 "$1/$j/cycles.csv") ||
            fail "$j/cycles.csv differs after $2"
    done
    grep -q $'\tdone\t0\t' "$1/sweep/status.tsv" || fail "status.tsv has no done job after $2"
    ! grep -qE $'\t(running|pending|interrupted|failed)\t' "$1/sweep/status.tsv" ||
        fail "status.tsv has unfinished jobs after $2"
}

# Wait until the first job has finished and another has a checkpoint past cycle 0.
wait_mid() {   # wait_mid DIR
    for _ in $(seq 1 600); do
        local fin=0 mid=0
        for j in "${jobs[@]}"; do
            if [ -f "$1/$j/packing.xyz" ]; then fin=1
            elif [ -f "$1/$j/cycles.csv" ]; then
                local n
                n=$(wc -l < "$1/$j/cycles.csv")
                # past its first checkpoints, far from its end
                [ "$n" -gt 6 ] && [ "$n" -lt 30 ] && mid=1
            fi
        done
        [ $fin = 1 ] && [ $mid = 1 ] && return 0
        sleep 0.02
    done
    return 1
}

children() { ps -o pid= --ppid "$1" 2>/dev/null || true; }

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

# 1. SIGKILL of everything.
"$bin" sweep k.sweep --out a --jobs 2 --quiet &
pid=$!
wait_mid a || fail "case 1: the sweep did not get going"
kids=$(children "$pid")
kill -9 "$pid" $kids 2>/dev/null || true
wait "$pid" 2>/dev/null || true
before=$(finished_ids a)
[ -n "$before" ] || echo "note: case 1: no job was recorded as done before the kill"
"$bin" sweep --resume a --jobs 2 --quiet
after=$(finished_ids a)
while read -r line; do
    [ -z "$line" ] || echo "$after" | grep -qxF "$line" || fail "case 1: finished job rerun: $line"
done <<< "$before"
compare a "SIGKILL of the sweep and its jobs, then --resume"

# 2. SIGINT of the sweep.
"$bin" sweep k.sweep --out b --jobs 2 2> b.err &
pid=$!
wait_mid b || fail "case 2: the sweep did not get going"
kill -INT "$pid"
set +e
wait "$pid"
code=$?
set -e
if ls b/*/packing.xyz 2>/dev/null | wc -l | grep -qx 4; then
    echo "note: case 2: the sweep finished before SIGINT"
else
    [ "$code" = 130 ] || fail "case 2: SIGINT exit status $code, expected 130"
    grep -q "fragsed sweep --resume b" b.err || fail "case 2: no resume hint after SIGINT"
    grep -q $'\tinterrupted\t130\t' b/sweep/status.tsv ||
        fail "case 2: no job recorded as interrupted (exit 130)"
    # (a job caught in its first milliseconds, before fragsed run handles
    # signals, dies without a checkpoint: the resume starts it afresh)
    stopped=0
    for j in "${jobs[@]}"; do
        if [ -f "b/$j/checkpoint" ] && [ ! -f "b/$j/packing.xyz" ]; then stopped=1; fi
    done
    [ $stopped = 1 ] || fail "case 2: no job stopped with a checkpoint"
fi
"$bin" sweep k.sweep --out b --resume --quiet
compare b "SIGINT, then SWEEPFILE --out DIR --resume"

# 3. SIGKILL of the sweep alone: the jobs stop by themselves with a checkpoint.
"$bin" sweep k.sweep --out c --jobs 2 --quiet &
pid=$!
wait_mid c || fail "case 3: the sweep did not get going"
kids=$(children "$pid")
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
"$bin" sweep --resume c --jobs 2 --quiet
for k in $kids; do
    st=$(ps -o stat= -p "$k" 2>/dev/null || true)
    [ -z "$st" ] || [[ $st == Z* ]] || fail "case 3: job process $k still running after the resume"
done
grep -q "fragsed run: interrupted after cycle" c/sweep/log/*.log ||
    fail "case 3: no job stopped with a checkpoint when the sweep was killed"
compare c "SIGKILL of the sweep alone, then --resume"

if [ "$fails" -gt 0 ]; then
    echo "sweep_kill: $fails failures"
    exit 1
fi
echo "sweep_kill: 3 cases passed"
