#!/usr/bin/env bash
# readme.sh SRC FRAGSED: the README agrees with what the command does.
#   1. Every snapshot that a `fragsed render DIR/packing-{T1,T2,...}.xyz` line
#      of README.md reads is written by a `fragsed run ... --save-at LIST ...
#      --out DIR` line of the README, so that a reader who runs the commands in
#      order gets no "cannot read".
#   2. Every file in a run directory (with --vtk 1 and snapshots) has its row
#      in the README's table "The run directory".
set -euo pipefail
src=$1
bin=${2:-}
readme=$src/README.md
fail() {
    echo "readme: $*" >&2
    exit 1
}
# the run commands, each on one line (continuations joined)
runs=$(sed -e ':a' -e '/\\$/N; s/\\\n//; ta' "$readme" | grep -E 'fragsed run .*--out ' || true)
checked=0
while read -r dir list; do
    [ -n "$dir" ] || continue
    line=$(grep -E -- "--out $dir( |\$)" <<<"$runs" | head -1) ||
        fail "render reads $dir/packing-{$list}.xyz but no README run writes $dir"
    at=$(sed -n 's/.*--save-at \([0-9,]*\).*/\1/p' <<<"$line")
    [ -n "$at" ] || fail "render reads $dir/packing-{$list}.xyz but the run of $dir has no --save-at"
    for t in ${list//,/ }; do
        grep -qE "(^|,)$t(,|\$)" <<<"$at" ||
            fail "render reads $dir/packing-$t.xyz but the run of $dir saves only $at"
    done
    checked=$((checked + 1))
done < <(grep -oE 'fragsed render [^ ]+/packing-\{[0-9,]+\}\.xyz' "$readme" |
    sed -E 's/.*render ([^ ]+)\/packing-\{([0-9,]+)\}\.xyz/\1 \2/')
[ "$checked" -gt 0 ] || fail "no render of snapshots found in README.md"
echo "readme: $checked render line(s) read snapshots that the README's runs write"

[ -n "$bin" ] || exit 0
tmp=$(mktemp -d /tmp/fragsed-readme-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
"$bin" run --model lattice2d --L 32 --ell 8 --N 300 --cycles 4 --save-at 2 --vtk 1 --quiet \
    --out "$tmp/r" >/dev/null
table=$(sed -n '/^## The run directory/,/^## /p' "$readme" | grep '^| `')
files=0
for f in $(ls "$tmp/r"); do
    name=${f/packing-2./packing-T.}
    [ "$f" = packing-0.xyz ] || [ "$f" = packing-0.vtp ] && name=$f
    grep -qF "\`$name\`" <<<"$table" || fail "the run directory holds $f, which the README's table lacks"
    files=$((files + 1))
done
[ "$files" -gt 5 ] || fail "the run wrote only $files files"
echo "readme: the $files files of a run directory are in the README's table"
