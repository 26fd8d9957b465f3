#!/usr/bin/env bash
# kill_resume.sh FRAGSED: a run killed with SIGKILL at an arbitrary moment and
# resumed gives the same results as an uninterrupted run; a run stopped with
# SIGINT writes a checkpoint and exits 130.  (cycles.csv is compared without its
# seconds column, which is a measurement.)
set -euo pipefail
bin=$1
tmp=$(mktemp -d /tmp/fragsed-kill-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
args=(--model lattice3d --L 64 --ell 8 --N 1000000 --cycles 60 --seed 4 --checkpoint-every 3 --knife-shift 1 --quiet)

"$bin" run "${args[@]}" --out "$tmp/a" >/dev/null

compare() {
    for f in fragments.csv packing.xyz; do
        cmp "$tmp/a/$f" "$tmp/$1/$f" || { echo "FAIL: $f differs after $2"; exit 1; }
    done
    cmp <(cut -d, -f1-6 "$tmp/a/cycles.csv") <(cut -d, -f1-6 "$tmp/$1/cycles.csv") ||
        { echo "FAIL: cycles.csv differs after $2"; exit 1; }
}

# SIGKILL once a checkpoint beyond cycle 0 exists.
"$bin" run "${args[@]}" --out "$tmp/b" >/dev/null &
pid=$!
for _ in $(seq 1 400); do
    [ -f "$tmp/b/checkpoint" ] && [ "$(wc -l < "$tmp/b/cycles.csv")" -gt 8 ] && break
    sleep 0.02
done
kill -9 "$pid" 2>/dev/null || true
wait "$pid" 2>/dev/null || true
if [ -f "$tmp/b/packing.xyz" ]; then
    echo "note: the run finished before the kill; resume is then a no-op"
fi
"$bin" run --resume "$tmp/b" --threads 2 --quiet >/dev/null
compare b "SIGKILL and resume"

# SIGINT: checkpoint and exit 130, then resume.
"$bin" run "${args[@]}" --out "$tmp/c" >/dev/null 2>"$tmp/c.err" &
pid=$!
for _ in $(seq 1 400); do
    [ -f "$tmp/c/cycles.csv" ] && [ "$(wc -l < "$tmp/c/cycles.csv")" -gt 5 ] && break
    sleep 0.02
done
kill -INT "$pid"
set +e
wait "$pid"
code=$?
set -e
if [ ! -f "$tmp/c/packing.xyz" ]; then
    [ "$code" = 130 ] || { echo "FAIL: SIGINT exit status $code, expected 130"; exit 1; }
    grep -q "resume" "$tmp/c.err" || { echo "FAIL: no resume hint after SIGINT"; exit 1; }
fi
"$bin" run --resume "$tmp/c" --quiet >/dev/null
compare c "SIGINT and resume"
echo "kill_resume: 2 passed, 0 failed"
