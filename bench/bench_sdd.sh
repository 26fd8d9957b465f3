#!/usr/bin/env bash
# bench_sdd.sh: speed of `fragsed deposit`, the steepest-descent engine
# (docs/model.md §7), in either dimension.  A benchmark, not a test: it prints
# particles per second (wall and CPU time of the deposition loop; allocation,
# contact counting and writing packing.xyz are outside the clock), the solid
# fraction, events per cluster and the remedies used.
#   --dim 3 (default; issue 3): 2e5 single spheres, 5000 hexapod:3 and 5000
#           shell:3, all at L = 30, with 1 and 2 threads.
#   --dim 2 (issue 4; target >= 10^6 disks per second on one core): 10^6 single
#           disks and 2*10^5 chain:5 clusters (10^6 disks), at L = 1000.
#
# usage: bench/bench_sdd.sh [--dim 2|3] [path/to/fragsed] [seed] [repeats]
set -euo pipefail
DIM=3
args=()
while (($#)); do
  case $1 in
    --dim) DIM=${2:-}; shift 2 || { echo "bench_sdd.sh: --dim needs 2 or 3" >&2; exit 2; } ;;
    *) args+=("$1"); shift ;;
  esac
done
if [[ $DIM != 2 && $DIM != 3 ]]; then
  echo "bench_sdd.sh: --dim $DIM: must be 2 or 3" >&2
  exit 2
fi
BIN=${args[0]:-build/fragsed}
SEED=${args[1]:-1}
REP=${args[2]:-1}
if [[ ! -x "$BIN" ]]; then
  echo "bench_sdd.sh: $BIN is not an executable (build first: make, or give its path)" >&2
  exit 2
fi
TMP=$(mktemp -d "${TMPDIR:-/tmp}/bench_sdd.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

get() { sed -n "s/^$1 = //p" "$2"; }

# The cases, and the columns each dimension has always printed.
if [[ $DIM == 3 ]]; then
  cases=(sphere:200000 hexapod:3:5000 shell:3:5000)
  L=30
  thread_counts=(1 2)
  printf '%-10s %8s %7s %9s %12s %12s %8s %10s %6s %6s %7s %7s %7s\n' \
    shape clusters threads spheres 'spheres/s' 'sph/cpu-s' phi 'ev/cluster' \
    frust tilts stalls redrop freeze
else
  cases=(disk:1000000 chain:5:200000)
  L=1000
  thread_counts=(1)
  printf '%-8s %8s %8s %12s %13s %8s %10s %6s %6s %6s %6s %6s\n' \
    shape clusters disks 'disks/s' 'disks/cpu-s' phi 'ev/cluster' \
    frust tilts stalls redrop freeze
fi

row() { # shape count threads summary
  local s=$4 remedies
  remedies=("$(get frustrated_steps "$s")" "$(get tilts "$s")" "$(get stalls "$s")"
    "$(get redrops "$s")" "$(get freezes "$s")")
  if [[ $DIM == 3 ]]; then
    printf '%-10s %8s %7s %9s %12.0f %12.0f %8.4f %10.2f %6s %6s %7s %7s %7s\n' \
      "$1" "$2" "$3" "$(get N "$s")" "$(get spheres_per_second "$s")" \
      "$(get spheres_per_cpu_second "$s")" "$(get phi "$s")" \
      "$(get events_per_cluster "$s")" "${remedies[@]}"
  else
    printf '%-8s %8s %8s %12.0f %13.0f %8.4f %10.3f %6s %6s %6s %6s %6s\n' \
      "$1" "$2" "$(get N "$s")" "$(get disks_per_second "$s")" \
      "$(get disks_per_cpu_second "$s")" "$(get phi "$s")" \
      "$(get events_per_cluster "$s")" "${remedies[@]}"
  fi
}

for threads in "${thread_counts[@]}"; do
  for spec in "${cases[@]}"; do
    count=${spec##*:}
    shape=${spec%:*}
    for ((r = 1; r <= REP; r++)); do
      out="$TMP/$shape-$threads-$r"
      "$BIN" deposit --dim "$DIM" --shape "$shape" --count "$count" --L "$L" --seed "$SEED" \
        --threads "$threads" --out "$out" > /dev/null
      row "$shape" "$count" "$threads" "$out/summary.txt"
      rm -rf "$out"
    done
  done
done
