#!/usr/bin/env bash
# api_doc.sh SRC: docs/api.md names every function that include/fragsed.h
# exports with FS_API (it says it "documents every C function").
set -euo pipefail
src=$1
missing=0
n=0
for f in $(grep -oE 'FS_API[^(]*\bfs_[a-z0-9_]+\(' "$src/include/fragsed.h" |
    grep -oE 'fs_[a-z0-9_]+\($' | tr -d '(' | sort -u); do
    n=$((n + 1))
    if ! grep -qE "\`$f[(\`]" "$src/docs/api.md"; then
        echo "api_doc: $f (include/fragsed.h) is not in docs/api.md" >&2
        missing=$((missing + 1))
    fi
done
[ "$n" -gt 20 ] || { echo "api_doc: found only $n FS_API functions" >&2; exit 1; }
[ "$missing" -eq 0 ] || exit 1
echo "api_doc: all $n FS_API functions are in docs/api.md"
