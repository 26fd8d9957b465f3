#!/usr/bin/env bash
# symbols.sh: every symbol the library exports starts with fs_ (STYLE.md: one
# prefix for everything public, static for the rest), so that fragsed links
# into other programs without clashing.
# For the shared library it also checks that the exports are exactly the
# functions declared in the public header (hidden visibility, FS_API).
#   symbols.sh LIBRARY.a
#   symbols.sh LIBRARY.so include/fragsed.h
set -euo pipefail
lib=$1
header=${2:-}
dyn=
case $lib in *.so | *.so.*) dyn=-D ;; esac
# (names starting with a dot or __odr_asan are made by the compiler itself:
# clang's OpenMP reduction locks, ASan's one-definition-rule markers)
names=$(nm $dyn -g --defined-only "$lib" | awk 'NF == 3 && $3 !~ /^(\.|__odr_asan)/ { print $3 }' | sort -u)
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
if [ -n "$header" ]; then
    declared=$(grep -o 'FS_API[^(]*(' "$header" | grep -o 'fs_[a-z0-9_]*($' | tr -d '(' | sort -u)
    extra=$(comm -23 <(echo "$names") <(echo "$declared"))
    missing=$(comm -13 <(echo "$names") <(echo "$declared"))
    if [ -n "$extra$missing" ]; then
        echo "symbols: $lib exports what $header does not declare with FS_API:" $extra >&2
        echo "symbols: declared with FS_API but not exported:" $missing >&2
        exit 1
    fi
fi
echo "symbols: $(wc -l <<<"$names") exported symbols, all start with fs_${header:+, exactly the FS_API functions of $header}"
