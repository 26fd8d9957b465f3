# lib.sh: what the command-level shell tests share; sourced by them.
#   fail MESSAGE             count a failure (the script exits 1 at its end)
#   same_run REF DIR WHAT    the results of two run directories are the same
#                            bytes: fragments.csv, packing.xyz, and cycles.csv
#                            without its seconds column (a measurement)
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

same_run() {
    local f
    for f in fragments.csv packing.xyz; do
        cmp -s "$1/$f" "$2/$f" || fail "$3: $f differs"
    done
    cmp -s <(cut -d, -f1-6 "$1/cycles.csv") <(cut -d, -f1-6 "$2/cycles.csv") ||
        fail "$3: cycles.csv differs"
}
