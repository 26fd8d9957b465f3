#!/usr/bin/env bash
# kill_resume.sh FRAGSED: a run that dies at an exact point and is resumed
# gives the same bytes as an uninterrupted run (fragments.csv, packing.xyz,
# cycles.csv without its seconds column).  The faults are injected with
# FRAGSED_FAULT (src/fault.h), never after a sleep or a poll, so the test does
# not depend on the machine's speed or load:
#   1. SIGKILL after cycle 8 (the last checkpoint is at cycle 6);
#   2. SIGKILL in the middle of the checkpoint write for cycle 9 (a torn
#      temporary file beside the intact checkpoint of cycle 6);
#   3. SIGKILL between packing.xyz and the final checkpoint;
#   4. SIGINT after cycle 5: a checkpoint, exit 130 and a resume hint;
#   5. a full disk at the first checkpoint (cycle 0): exit 3 with the OS
#      reason, and the directory is gone (or, when it existed empty, empty
#      again), so that the same command runs once the disk has room;
#   6. the off-lattice model (parallel deposition): a run on one thread
#      against one killed after cycle 4 and resumed on 2 threads with 8
#      fragments in flight (rounds, recomputed conflicts).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$1
tmp=$(mktemp -d /tmp/fragsed-kill-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
args=(--model lattice3d --L 32 --ell 4 --N 20000 --cycles 20 --seed 4 --checkpoint-every 3
      --knife-shift 1 --quiet)
. "$here/lib.sh"

"$bin" run "${args[@]}" --out "$tmp/ref" >/dev/null

compare() { same_run "$tmp/ref" "$tmp/$1" "after $2"; } # DIR WHAT

# run_fault NAME FAULT EXPECTED_STATUS: run with the fault armed, check how it ended.
run_fault() {
    set +e
    FRAGSED_FAULT=$2 "$bin" run "${args[@]}" --out "$tmp/$1" >/dev/null 2>"$tmp/$1.err"
    local code=$?
    set -e
    [ "$code" = "$3" ] || fail "$1 ($2): exit status $code, expected $3"
}

run_fault a run.after-cycle:8:kill 137
[ -f "$tmp/a/packing.xyz" ] && fail "a: the run went on past the injected kill"
"$bin" run --resume "$tmp/a" --threads 2 --quiet >/dev/null
compare a "SIGKILL after cycle 8 and resume on 2 threads"

run_fault b checkpoint.write:9:kill 137
[ -f "$tmp/b/checkpoint.tmp" ] || fail "b: no torn temporary checkpoint was left"
"$bin" run --resume "$tmp/b" --quiet >/dev/null
compare b "SIGKILL inside the checkpoint write and resume"

run_fault c run.before-final:1:kill 137
[ -f "$tmp/c/packing.xyz" ] || fail "c: packing.xyz missing before the final checkpoint"
"$bin" run --resume "$tmp/c" --quiet >/dev/null
compare c "SIGKILL between packing.xyz and the final checkpoint, and resume"

run_fault d run.after-cycle:5:int 130
grep -q "resume" "$tmp/d.err" || fail "d: no resume hint after SIGINT"
[ -f "$tmp/d/packing.xyz" ] && fail "d: the run went on after SIGINT"
"$bin" run --resume "$tmp/d" --quiet >/dev/null
compare d "SIGINT and resume"

run_fault e checkpoint.write:0:enospc 3
grep -q "No space left on device" "$tmp/e.err" || fail "e: the message lacks the OS reason"
[ -e "$tmp/e" ] && fail "e: a full disk before the first checkpoint left $tmp/e behind"
mkdir "$tmp/f"
run_fault f checkpoint.write:0:enospc 3
[ -z "$(ls -A "$tmp/f")" ] || fail "f: the empty directory was left with files: $(ls -A "$tmp/f")"
"$bin" run "${args[@]}" --out "$tmp/e" >/dev/null || fail "e: the rerun after the full disk failed"
compare e "a full disk before the first checkpoint, then the same command again"

off=(--model offlattice3d --L 12 --ell 4 --N 1500 --cycles 8 --seed 3 --checkpoint-every 2
     --knife-shift 1 --quiet)
"$bin" run "${off[@]}" --threads 1 --out "$tmp/oref" >/dev/null
set +e
FRAGSED_FAULT=run.after-cycle:4:kill "$bin" run "${off[@]}" --threads 1 --out "$tmp/o" \
    >/dev/null 2>"$tmp/o.err"
code=$?
set -e
[ "$code" = 137 ] || fail "o: exit status $code, expected 137"
FRAGSED_INFLIGHT=8 "$bin" run --resume "$tmp/o" --threads 2 --quiet >/dev/null
same_run "$tmp/oref" "$tmp/o" "off-lattice: SIGKILL after cycle 4, resume on 2 threads, 8 in flight"
# the resumed run's parallel counters cover the cycles since the resume, and say so
grep -q '^  parallel deposition: .*(cycles 5\.\.8, since the resume)$' "$tmp/o/summary.txt" ||
    fail "o: summary.txt does not say that the parallel counters cover cycles 5..8: $(grep parallel "$tmp/o/summary.txt")"
grep -q 'since the resume' "$tmp/oref/summary.txt" && fail "oref: an uninterrupted run's summary mentions a resume"

if [ "$fails" -gt 0 ]; then
    echo "kill_resume: $fails failed"
    exit 1
fi
echo "kill_resume: 6 passed, 0 failed"
