#!/usr/bin/env bash
# hostile.sh FRAGSED: files that are not what they claim are refused at once,
# with exit status 2 and a message naming the file and what is wrong, and
# nothing is written (issue 12).  Every case has a time limit far above what
# a refusal takes, so a reader that blocks or reads forever fails the test
# instead of hanging it.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
tmp=$(mktemp -d /tmp/fragsed-hostile-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
cd "$tmp"
. "$here/lib.sh"
n=0

# expect NAME WORDS COMMAND...: exit 2 within 60 s, stderr contains WORDS.
expect() {
    local name=$1 words=$2
    shift 2
    n=$((n + 1))
    timeout 60 "$@" >"$name.out" 2>"$name.err"
    local code=$?
    [ "$code" = 2 ] || fail "$name: exit status $code, expected 2 ($(head -c 300 "$name.err"))"
    grep -qF -- "$words" "$name.err" || fail "$name: message lacks '$words': $(head -c 300 "$name.err")"
}

mkfifo fifo
mkdir zero && ln -s /dev/zero zero/checkpoint
expect resume-dev-zero "not a regular file" "$bin" run --resume zero
mkdir fifo-ck && mkfifo fifo-ck/checkpoint
expect resume-fifo "not a regular file" "$bin" run --resume fifo-ck
expect config-fifo "not a regular file" "$bin" run --config fifo --out never1
expect config-dir "it is a directory" "$bin" run --config zero --out never2
[ -e never1 ] || [ -e never2 ] && fail "a refused config left an output directory"

# sizes a file declares are bounded by its length before anything is allocated:
# 12 bytes announcing 866888888 particles asked for 20 GB (exit 5)
printf '866888888\nc\n' >huge.xyz
expect init-huge-lattice "the header says 866888888 particles but the file has room for at most 0" \
    "$bin" run --model lattice3d --L 8 --ell 4 --init huge.xyz --out never3
expect init-huge-offlattice "room for at most 0" \
    "$bin" run --model offlattice3d --L 8 --ell 4 --init huge.xyz --out never4
printf '99999\nc\n' >big-shape.xyz # (a cluster file holds at most 100000 spheres)
expect shape-huge "the header says 99999 particles but the file has room for at most 0" \
    "$bin" deposit --shape big-shape.xyz --out never5
expect shape-huge-2d "room for at most 0" "$bin" deposit --dim 2 --shape big-shape.xyz --out never6
[ -e never6 ] && fail "a refused 2D shape left an output"
[ -e never3 ] || [ -e never4 ] || [ -e never5 ] && fail "a refused file left an output"

# a line after the announced rows was ignored: a wrong count or a second frame
# loaded part of the file without a word
printf '2\nc\nX 0.5 0.5 0.5\nX 1.5 0.5 0.5\nX 2.5 0.5 0.5\n' >extra.xyz
expect init-extra-row "extra.xyz:5: line 5: more lines than the 2 particles the header announces" \
    "$bin" run --model lattice3d --L 8 --ell 4 --init extra.xyz --out never7
printf '1\nc\nS 0 0 0\nS 3 0 0\n\n' >extra-shape.xyz
expect shape-extra-row "extra-shape.xyz:4: line 4: more lines than the 1 particles" \
    "$bin" deposit --shape extra-shape.xyz --out never8
[ -e never7 ] || [ -e never8 ] && fail "a refused file left an output"

# every XYZ reader opens a regular file only: fopen on a FIFO waited for a
# writer forever, and /dev/zero is a file that never ends
expect init-fifo "not a regular file" "$bin" run --model lattice3d --L 8 --ell 4 --init fifo --out never9
expect init-fifo-offlattice "not a regular file" \
    "$bin" run --model offlattice2d --L 8 --ell 4 --init fifo --out never10
expect init-dev-zero "not a regular file" \
    "$bin" run --model lattice2d --L 8 --ell 4 --init /dev/zero --out never11
expect shape-fifo "not a regular file" "$bin" deposit --shape fifo --out never12
expect shape-fifo-2d "not a regular file" "$bin" deposit --dim 2 --shape fifo --out never13
if "$bin" render --help >/dev/null 2>&1; then # (built with GSL and libpng only)
    expect render-fifo "not a regular file" "$bin" render fifo --out never14.png
    # a FIFO named params beside the packing (render reads ell from it) must
    # not block: the caption just goes without ell
    n=$((n + 1))
    "$bin" run --quiet --model lattice2d --L 16 --ell 4 --N 64 --cycles 1 --out rp >/dev/null
    rm rp/params && mkfifo rp/params
    timeout 60 "$bin" render rp/packing.xyz --out rp.png >rp.out 2>&1 ||
        fail "render beside a FIFO params: exit $? ($(head -c 300 rp.out))"
fi
for o in never9 never10 never11 never12 never13 never14.png; do
    [ -e "$o" ] && fail "a refused file left $o"
done

if [ "$fails" -gt 0 ]; then
    echo "hostile: $fails of $n cases failed"
    exit 1
fi
echo "hostile: $n passed, 0 failed"
