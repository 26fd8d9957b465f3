#!/usr/bin/env bash
# bench_sdd2.sh: speed of `fragsed deposit --dim 2` (the 2D steepest-descent
# engine, docs/model.md §7 in the x-z plane): 10^6 single disks at L = 1000 (issue 4's
# target: >= 10^6 disks per second on one core) and 2*10^5 chain:5 clusters
# (10^6 disks) at L = 1000.  A benchmark, not a test: it prints disks per second
# (wall and CPU time of the deposition loop; allocation, contact counting and
# writing packing.xyz are outside the clock), the solid fraction, events per
# cluster and the remedies used.
#
# usage: bench/bench_sdd2.sh [path/to/fragsed] [seed] [repeats]
set -euo pipefail
BIN=${1:-build/fragsed}
SEED=${2:-1}
REP=${3:-1}
if [[ ! -x "$BIN" ]]; then
  echo "bench_sdd2.sh: $BIN is not an executable (build first: make, or give its path)" >&2
  exit 2
fi
TMP=$(mktemp -d "${TMPDIR:-/tmp}/bench_sdd2.XXXXXX")
trap 'rm -rf "$TMP"' EXIT

get() { sed -n "s/^$1 = //p" "$2"; }

printf '%-8s %8s %8s %12s %13s %8s %10s %6s %6s %6s %6s %6s\n' \
  shape clusters disks 'disks/s' 'disks/cpu-s' phi 'ev/cluster' \
  frust tilts stalls redrop freeze
for spec in disk:1000000 chain:5:200000; do
  count=${spec##*:}
  shape=${spec%:*}
  for ((r = 1; r <= REP; r++)); do
    out="$TMP/$shape-$r"
    "$BIN" deposit --dim 2 --shape "$shape" --count "$count" --L 1000 --seed "$SEED" \
      --out "$out" > /dev/null
    s="$out/summary.txt"
    printf '%-8s %8s %8s %12.0f %13.0f %8.4f %10.3f %6s %6s %6s %6s %6s\n' \
      "$shape" "$count" "$(get N "$s")" "$(get disks_per_second "$s")" \
      "$(get disks_per_cpu_second "$s")" "$(get phi "$s")" \
      "$(get events_per_cluster "$s")" "$(get frustrated_steps "$s")" \
      "$(get tilts "$s")" "$(get stalls "$s")" "$(get redrops "$s")" "$(get freezes "$s")"
    rm -rf "$out"
  done
done
