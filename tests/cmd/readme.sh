#!/usr/bin/env bash
# readme.sh SRC: the README's commands fit together.  Every snapshot that a
# `fragsed render DIR/packing-{T1,T2,...}.xyz` line of README.md reads must be
# written by a `fragsed run ... --save-at LIST ... --out DIR` line of the
# README (or an --save-every), so that a reader who runs the commands in order
# gets no "cannot read".
set -euo pipefail
src=$1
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
