#!/usr/bin/env bash
# bench_sdd.sh: speed of `fragsed deposit` (the 3D steepest-descent engine, docs/model.md §7)
# for the cases of issue 3: 2e5 single spheres, 5000 hexapod:3 and 5000 shell:3,
# all at L = 30, with 1 and 2 threads.  A benchmark, not a test: it prints
# spheres per second (wall and CPU), events per cluster and the remedies used.
#
# usage: bench/bench_sdd.sh [path/to/fragsed] [seed]
set -euo pipefail
BIN=${1:-build/fragsed}
SEED=${2:-1}
if [[ ! -x "$BIN" ]]; then
  echo "bench_sdd.sh: $BIN is not an executable (build first: make, or give its path)" >&2
  exit 2
fi
TMP=$(mktemp -d "${TMPDIR:-/tmp}/bench_sdd.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

get() { sed -n "s/^$1 = //p" "$2"; }

printf '%-10s %8s %7s %9s %12s %12s %8s %10s %6s %6s %7s %7s %7s\n' \
  shape clusters threads spheres 'spheres/s' 'sph/cpu-s' phi 'ev/cluster' \
  frust tilts stalls redrop freeze
for threads in 1 2; do
  for spec in sphere:200000 hexapod:3:5000 shell:3:5000; do
    count=${spec##*:}
    shape=${spec%:*}
    out="$TMP/$shape-$threads"
    "$BIN" deposit --shape "$shape" --count "$count" --L 30 --seed "$SEED" \
      --threads "$threads" --out "$out" > /dev/null
    s="$out/summary.txt"
    printf '%-10s %8s %7s %9s %12.0f %12.0f %8.4f %10.2f %6s %6s %7s %7s %7s\n' \
      "$shape" "$count" "$threads" "$(get N "$s")" "$(get spheres_per_second "$s")" \
      "$(get spheres_per_cpu_second "$s")" "$(get phi "$s")" \
      "$(get events_per_cluster "$s")" "$(get frustrated_steps "$s")" \
      "$(get tilts "$s")" "$(get stalls "$s")" "$(get redrops "$s")" "$(get freezes "$s")"
  done
done
