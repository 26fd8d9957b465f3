#!/usr/bin/env bash
# sweep_mpi.sh MPIRUN FRAGSED_MPI FRAGSED: the MPI sweep on 3 ranks produces
# the same directories and the same files as the local sweep (packing.xyz,
# fragments.csv, cycles.csv without its seconds column), spreads the jobs over
# more than one rank, reruns nothing on --resume of a finished sweep, rejects
# bad input with exit 2 writing nothing, and resumes an interrupted MPI sweep
# (SIGTERM of mpirun) to the same files.
set -euo pipefail
mpirun=$1
mpibin=$2
here=$(cd "$(dirname "$0")" && pwd)
bin=$3
tmp=$(mktemp -d /tmp/fragsed-sweepmpi-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
mpiopts=(--oversubscribe)
[ "$(id -u)" = 0 ] && mpiopts+=(--allow-run-as-root)
# One machine, no network fabric needed: keep OpenMPI to shared memory.
export OMPI_MCA_btl=self,vader OMPI_MCA_pml=ob1 OMPI_MCA_btl_vader_single_copy_mechanism=none
# Under AddressSanitizer (make test-asan), OpenMPI's own allocations at exit
# count as leaks: leak checking is off for the MPI processes only (and so for
# their jobs; the jobs' code is leak-checked by the other tests).
mpi() { ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" "$mpirun" "${mpiopts[@]}" "$@"; }
. "$here/lib.sh"

cat > m.sweep <<'EOF'
model = lattice2d
L = 64
ell = 4,8,16
seeds = 1..2
N = 20000
cycles = 30
EOF
"$bin" sweep m.sweep --out local --jobs 2 --quiet
mpi -n 3 "$mpibin" sweep m.sweep --out mpi --quiet

compare() {   # compare DIR WHAT
    [ "$(ls local | sort)" = "$(ls "$1" | sort)" ] || fail "$2: other directories than the local sweep"
    cmp -s local/sweep/jobs.tsv "$1/sweep/jobs.tsv" || fail "$2: jobs.tsv differs"
    for d in local/model=*; do
        j=${d#local/}
        same_run "local/$j" "$1/$j" "$2: $j"
    done
    [ "$(grep -c $'\tdone\t0\t' "$1/sweep/status.tsv")" = 6 ] || fail "$2: not 6 jobs done"
}
compare mpi "MPI sweep"
ranks=$(grep -o $'\t[^\t]*:rank[0-9]*$' mpi/sweep/status.tsv | sort -u | wc -l)
[ "$ranks" -ge 2 ] || fail "the jobs ran on $ranks rank(s), expected at least 2"

# A resume of the finished sweep reruns nothing.
before=$(stat -c '%n %i %y' mpi/model=*/packing.xyz)
mpi -n 3 "$mpibin" sweep --resume mpi --quiet
[ "$before" = "$(stat -c '%n %i %y' mpi/model=*/packing.xyz)" ] || fail "resume reran finished jobs"

# Bad input: exit 2, a message naming the key, nothing written.
printf 'model = lattice2d\nL = 64\nell = 4,6\n' > bad.sweep
set +e
mpi -n 3 "$mpibin" sweep bad.sweep --out bad 2> bad.err
code=$?
set -e
[ "$code" = 2 ] || fail "bad sweep file: exit $code, expected 2"
grep -q "L must be a multiple of ell" bad.err || fail "bad sweep file: no message"
[ ! -e bad ] || fail "bad sweep file: bad/ was written"

# SIGTERM of mpirun mid-sweep, then --resume: the same files.
sed -e 's/^cycles = 30/cycles = 30\ncheckpoint-every = 2/' -e 's/^N = 20000/N = 300000/' m.sweep > big.sweep
rm -rf local
"$bin" sweep big.sweep --out local --jobs 2 --quiet
# (mpirun itself in the background, not a subshell, so that $! is mpirun)
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    "$mpirun" "${mpiopts[@]}" -n 3 "$mpibin" sweep big.sweep --out stop --quiet 2> stop.err &
pid=$!
for _ in $(seq 1 500); do
    n=$(cat stop/model=*/cycles.csv 2>/dev/null | wc -l || true)
    [ "$n" -gt 20 ] && break
    sleep 0.02
done
kill -TERM "$pid" 2>/dev/null || true
set +e
wait "$pid"
code=$?
set -e
if [ "$(ls stop/model=*/packing.xyz 2>/dev/null | wc -l)" = 6 ]; then
    echo "note: the MPI sweep finished before SIGTERM"
else
    [ "$code" != 0 ] || fail "SIGTERM of mpirun: exit status 0 with unfinished jobs"
    ls stop/model=*/checkpoint >/dev/null 2>&1 || fail "SIGTERM of mpirun: no checkpoint at all"
fi
cat stop.err
mpi -n 3 "$mpibin" sweep --resume stop --quiet
compare stop "SIGTERM of mpirun, then --resume"

# A rank that dies (kill -9 of rank 2): OpenMPI ends the whole MPI job, the
# jobs stop with checkpoints as their parents die; the resume names the job
# that was running on rank 2 and finishes the sweep with the same files.
ASAN_OPTIONS="${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0" \
    "$mpirun" "${mpiopts[@]}" -n 3 "$mpibin" sweep big.sweep --out dead --quiet 2> dead.err &
pid=$!
rank2=
for _ in $(seq 1 500); do
    for p in $(ps -o pid= --ppid "$pid" 2>/dev/null || true); do
        if tr '\0' '\n' < "/proc/$p/environ" 2>/dev/null | grep -qx OMPI_COMM_WORLD_RANK=2; then
            rank2=$p
        fi
    done
    n=$(cat dead/model=*/cycles.csv 2>/dev/null | wc -l || true)
    [ -n "$rank2" ] && grep -q $'rank2$' dead/sweep/status.tsv 2>/dev/null && [ "$n" -gt 20 ] && break
    sleep 0.02
done
if [ -z "$rank2" ]; then
    fail "rank death: rank 2 not found"
else
    ran_on_2=$(awk -F'\t' '$3 == "running" && $6 ~ /:rank2$/ { print $2 }' dead/sweep/status.tsv)
    kill -9 "$rank2"
    set +e
    wait "$pid"
    code=$?
    set -e
    [ "$code" != 0 ] || fail "rank death: mpirun exit status 0"
    mpi -n 3 "$mpibin" sweep --resume dead --quiet 2> dead2.err
    if [ -n "$ran_on_2" ]; then
        grep -q "job $ran_on_2 was running on .*:rank2" dead2.err ||
            fail "rank death: the resume did not report $ran_on_2 (rank 2)"
    else
        echo "note: rank death: rank 2 had no job running when it was killed"
    fi
    compare dead "kill -9 of rank 2, then --resume"
fi

if [ "$fails" -gt 0 ]; then
    echo "sweep_mpi: $fails failures"
    exit 1
fi
echo "sweep_mpi: all checks passed"
