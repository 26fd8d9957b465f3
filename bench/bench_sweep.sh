#!/usr/bin/env bash
# bench_sweep.sh [BUILD]: throughput of a sweep of 8 short lattice jobs
# (lattice3d, L = 128, ell = 8, N = 10^6, 250 cycles, seeds 1..8, one thread each, about
# 10 s each on one core) on 1 and 2 local workers and on 2 MPI ranks (when
# BUILD has fragsed-mpi and mpirun is found), and the scheduling overhead per
# job:
#   overhead = (sweep wall time - sum of the jobs' own times / workers) / jobs
# with two measures of "own time": the wall time of the job's process (from
# DIR/sweep/status.tsv) and the sum of its cycles.csv seconds column (the
# cycles only: no process start, no final files).  The first isolates what the
# sweep adds; the second also counts fragsed run's own start and finish.
# The target: under 1% of a 10-second job (100 ms).
# Environment: CYCLES (default 250), N (default 1000000), JOBS (default 8).
set -euo pipefail
build=${1:-build}
bin=$build/fragsed
mpibin=$build/fragsed-mpi
cycles=${CYCLES:-250}
n=${N:-1000000}
njobs=${JOBS:-8}
tmp=$(mktemp -d /tmp/fragsed-benchsweep-XXXXXX)
trap 'rm -rf "$tmp"' EXIT

cat > "$tmp/b.sweep" <<EOF
model = lattice3d
L = 128
ell = 8
N = $n
cycles = $cycles
seeds = 1..$njobs
checkpoint-every = 100
EOF

now() { date +%s.%N; }

report() {   # report LABEL DIR WALL WORKERS [LAUNCH]
    local label=$1 dir=$2 wall=$3 workers=$4 launch=${5:-0}
    local proc cyc
    proc=$(awk -F'\t' '$3 == "done" { s += $5 } END { printf "%.3f", s }' "$dir/sweep/status.tsv")
    cyc=$(for c in "$dir"/model=*/cycles.csv; do
              awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "seconds") k = i; next }
                       { s += $k } END { printf "%.6f\n", s }' "$c"
          done | awk '{ s += $1 } END { printf "%.3f", s }')
    awk -v l="$label" -v w="$wall" -v p="$proc" -v c="$cyc" -v k="$workers" -v j="$njobs" \
        -v la="$launch" '
        BEGIN {
            op = (w - p / k) / j; oc = (w - c / k) / j
            printf "%-22s wall %7.2f s  jobs/hour %7.1f  mean job %6.2f s (process) %6.2f s (cycles)\n",
                   l, w, 3600 * j / w, p / j, c / j
            printf "%-22s overhead per job: %6.3f s vs process time (%.2f%% of a job), %6.3f s vs cycle time (%.2f%%)\n",
                   "", op, 100 * op / (p / j), oc, 100 * oc / (c / j)
            if (la > 0) {
                ol = (w - la - p / k) / j
                printf "%-22s without the MPI launch (%.2f s once per sweep): %6.3f s per job (%.2f%% of a job)\n",
                       "", la, ol, 100 * ol / (p / j)
            }
        }'
}

echo "bench_sweep: $njobs jobs of lattice3d L=128 ell=8 N=$n cycles=$cycles, 1 thread each"
echo "host: $(nproc) cores; load average now: $(cut -d' ' -f1-3 /proc/loadavg)"

for workers in 1 2; do
    t0=$(now)
    "$bin" sweep "$tmp/b.sweep" --out "$tmp/w$workers" --jobs "$workers" --threads-per-job 1 --quiet
    t1=$(now)
    report "local, $workers worker(s)" "$tmp/w$workers" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" "$workers"
done

mpirun=$(command -v mpirun || true)
if [ -x "$mpibin" ] && [ -n "$mpirun" ]; then
    opts=(--oversubscribe)
    [ "$(id -u)" = 0 ] && opts+=(--allow-run-as-root)
    # The launch and shutdown of the MPI job itself, paid once per sweep.
    launch=$(for _ in 1 2 3; do
                 a=$(now)
                 OMPI_MCA_btl=self,vader "$mpirun" "${opts[@]}" -n 2 "$mpibin" --help >/dev/null
                 b=$(now)
                 awk -v a="$a" -v b="$b" 'BEGIN { print b - a }'
             done | sort -n | sed -n 2p)
    t0=$(now)
    OMPI_MCA_btl=self,vader "$mpirun" "${opts[@]}" -n 2 "$mpibin" sweep "$tmp/b.sweep" \
        --out "$tmp/mpi2" --threads-per-job 1 --quiet
    t1=$(now)
    report "MPI, 2 ranks" "$tmp/mpi2" "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" 2 "$launch"
    for d in "$tmp"/w1/model=*; do
        cmp -s "$d/packing.xyz" "$tmp/mpi2/${d##*/}/packing.xyz" ||
            echo "warning: ${d##*/}: MPI and local packings differ"
    done
else
    echo "MPI, 2 ranks: skipped (no fragsed-mpi in $build or no mpirun)"
fi
