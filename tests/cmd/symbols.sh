#!/usr/bin/env bash
# symbols.sh: every symbol the library exports starts with fs_ (STYLE.md: one
# prefix for everything public, static for the rest), so that fragsed links
# into other programs without clashing.
#   symbols.sh LIBRARY.a
set -euo pipefail
lib=$1
# (names starting with a dot or __odr_asan are made by the compiler itself:
# clang's OpenMP reduction locks, ASan's one-definition-rule markers)
names=$(nm -g --defined-only "$lib" | awk 'NF == 3 && $3 !~ /^(\.|__odr_asan)/ { print $3 }' | sort -u)
if [ -z "$names" ]; then
    echo "symbols: no exported symbols found in $lib (nm failed?)" >&2
    exit 1
fi
bad=$(grep -v '^fs_' <<<"$names" || true)
if [ -n "$bad" ]; then
    echo "symbols: exported without the fs_ prefix (make them static or rename):" >&2
    echo "$bad" >&2
    exit 1
fi
echo "symbols: $(wc -l <<<"$names") exported symbols, all start with fs_"
