#!/usr/bin/env bash
# funclen.sh: no function in the library or the command is longer than 100
# lines (issue 9: long functions hid the twins of the engine).
#   funclen.sh SOURCE_DIR
set -euo pipefail
src=$1
mapfile -t files < <(find "$src/src" -name '*.c' -o -name '*.h' -o -name '*.inc' | sort)
if python3 "$src/scripts/funclen.py" --max 100 "${files[@]}"; then
    echo "funclen: ${#files[@]} files, no function over 100 lines"
else
    echo "funclen: the functions above are over 100 lines; split them" >&2
    exit 1
fi
