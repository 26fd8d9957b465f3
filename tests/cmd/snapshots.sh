#!/usr/bin/env bash
# snapshots.sh FRAGSED: the snapshots packing-T.xyz of --save-every and
# --save-at.
#   1. For a lattice and an off-lattice model, every snapshot is byte-identical
#      to the packing.xyz of a separate run of the same seed stopped at cycle T
#      (--cycles T), and no other snapshot is written.
#   2. After a SIGKILL (FRAGSED_FAULT, src/fault.h: at an exact point, never
#      after a sleep) and --resume, the run directory holds the same snapshots,
#      byte for byte, as the uninterrupted run: the resume takes the options
#      from the checkpoint.
#   3. Bad values exit with status 2, name the option, and write nothing.
#   4. (when render is built) the snapshots as panels of one PNG: its size
#      from the PNG header; --slab reports the particles drawn in the slab of
#      a hand-made file; --color cluster without the column: exit 2 naming it.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
bin=$1
tmp=$(mktemp -d /tmp/fragsed-snap-XXXXXX)
trap 'rm -rf "$tmp"' EXIT
. "$here/lib.sh"
passed=0
ok() { passed=$((passed + 1)); }

snaps() { (cd "$1" && ls packing-*.xyz | sort -t- -k2 -n | tr '\n' ' '); }

# 1. snapshots = separate runs stopped at T
lat=(--model lattice2d --L 64 --ell 4 --N 2000 --seed 5 --quiet --threads 1)
off=(--model offlattice3d --L 16 --ell 4 --N 1200 --seed 7 --quiet --threads 1)
check_model() { # NAME CYCLES WANT-LIST then the model's options
    local name=$1 cycles=$2 want=$3
    shift 3
    "$bin" run "$@" --cycles "$cycles" --save-every 5 --save-at 1,3,2 --out "$tmp/$name" >/dev/null
    [ "$(snaps "$tmp/$name")" = "$want" ] ||
        fail "$name: snapshots '$(snaps "$tmp/$name")', expected '$want'"
    local t
    for t in $want; do
        t=${t#packing-}
        t=${t%.xyz}
        "$bin" run "$@" --cycles "$t" --out "$tmp/$name-stop$t" >/dev/null
        cmp -s "$tmp/$name/packing-$t.xyz" "$tmp/$name-stop$t/packing.xyz" ||
            fail "$name: packing-$t.xyz differs from the packing.xyz of a run of $t cycles"
    done
    # the snapshots are not all the same packing (the test could not see a
    # writer that always wrote the initial one)
    cmp -s "$tmp/$name/packing-1.xyz" "$tmp/$name/packing-2.xyz" &&
        fail "$name: packing-1.xyz and packing-2.xyz are identical"
    grep -q '^save-at = 1,2,3$' "$tmp/$name/params" || fail "$name: params lacks save-at = 1,2,3"
    grep -q '^save-every = 5$' "$tmp/$name/params" || fail "$name: params lacks save-every = 5"
    ok
}
check_model lat 12 "packing-0.xyz packing-1.xyz packing-2.xyz packing-3.xyz packing-5.xyz \
packing-10.xyz " "${lat[@]}"
check_model off 6 "packing-0.xyz packing-1.xyz packing-2.xyz packing-3.xyz packing-5.xyz " \
    "${off[@]}"

# 2. kill and resume: the same snapshots as the uninterrupted run
args=(--model lattice3d --L 16 --ell 4 --N 3000 --cycles 14 --seed 4 --checkpoint-every 3
      --save-every 4 --save-at 0,7,9,14 --save-initial 0 --quiet)
"$bin" run "${args[@]}" --out "$tmp/ref" >/dev/null
same_snaps() { # DIR WHAT
    [ "$(snaps "$tmp/ref")" = "$(snaps "$tmp/$1")" ] ||
        fail "$2: snapshots '$(snaps "$tmp/$1")', expected '$(snaps "$tmp/ref")'"
    local f
    for f in "$tmp"/ref/packing-*.xyz; do
        cmp -s "$f" "$tmp/$1/$(basename "$f")" || fail "$2: $(basename "$f") differs"
    done
    same_run "$tmp/ref" "$tmp/$1" "$2"
}
[ "$(snaps "$tmp/ref")" = "packing-0.xyz packing-4.xyz packing-7.xyz packing-8.xyz packing-9.xyz \
packing-12.xyz packing-14.xyz " ] || fail "ref: snapshots '$(snaps "$tmp/ref")'"
for fault in run.after-cycle:8:kill checkpoint.write:9:kill run.after-cycle:4:kill; do
    d=k${fault//[^0-9]/}
    set +e
    FRAGSED_FAULT=$fault "$bin" run "${args[@]}" --out "$tmp/$d" >/dev/null 2>&1
    code=$?
    set -e
    [ "$code" = 137 ] || fail "$fault: exit status $code, expected 137"
    [ -e "$tmp/$d/packing-12.xyz" ] && fail "$fault: the run went on past the kill"
    "$bin" run --resume "$tmp/$d" --quiet >/dev/null
    same_snaps "$d" "$fault and resume"
    ok
done

# 3. bad values: exit 2, the option named, nothing written
bad() { # PATTERN then options
    local pat=$1
    shift
    set +e
    "$bin" run "${lat[@]}" --cycles 12 "$@" --out "$tmp/bad" >/dev/null 2>"$tmp/bad.err"
    local code=$?
    set -e
    [ "$code" = 2 ] || fail "$*: exit status $code, expected 2"
    grep -q -- "$pat" "$tmp/bad.err" || fail "$*: message '$(cat "$tmp/bad.err")' lacks '$pat'"
    [ -e "$tmp/bad" ] && fail "$*: left $tmp/bad behind"
    rm -rf "$tmp/bad"
    ok
}
bad 'save-at: every cycle must be in \[0, cycles = 12\], got 13' --save-at 0,13
bad 'save-at must be none or at most [0-9]* cycles in \[0, 100000000\] separated by commas or blanks' --save-at 1,,2
bad "save-at must be none or cycles in \[0, 100000000\] separated by commas or blanks.*'-3' is not one" --save-at 2,-3
bad 'save-at must be none or at most [0-9]* cycles in \[0, 100000000\] separated by commas or blanks' --save-at 4,
bad 'save-every must be 0 or in \[1, cycles = 12\], got 13' --save-every 13
bad 'save-every must be an integer in \[0, 100000000\]' --save-every -1
printf 'model = lattice2d\nsave-at = 3,x\n' >"$tmp/bad.conf"
bad "bad.conf:2: save-at must be none or cycles in \[0, 100000000\] separated by commas or blanks" --config "$tmp/bad.conf"

# 4. render the snapshots side by side
pngsize() { od -An -tu1 -j16 -N8 "$1" | awk '{print $1*16777216+$2*65536+$3*256+$4 "x" \
    $5*16777216+$6*65536+$7*256+$8}'; }
if "$bin" render --help >/dev/null 2>&1; then
    # lattice2d L = 64 at 64 pixels per panel: 1 pixel per d; three panels in
    # two columns: 64 + 8 + 64 wide, two rows of the highest frame
    out=$("$bin" render "$tmp"/lat/packing-{0,5,10}.xyz --out "$tmp/p.png" --width 64 \
        --columns 2 --zrange 0:40)
    top=$(awk 'NR > 2 { if ($4 + 0.5 > t) t = $4 + 0.5 } END { print int(t + 0.999999) }' \
        "$tmp"/lat/packing-{0,5,10}.xyz)
    [ "$(pngsize "$tmp/p.png")" = "136x$((2 * top + 8))" ] ||
        fail "panels: PNG $(pngsize "$tmp/p.png"), expected 136x$((2 * top + 8))"
    echo "$out" | grep -q "3 panels, 6000 particles drawn;" || fail "panels: '$out'"
    ok
    printf '3\nLattice="8 0 0 0 8 0 0 0 4" Properties=species:S:1:pos:R:3 model=offlattice3d\n%s\n' \
        "X 1.5 0.5 0.5
X 3.5 2.5 0.5
X 5.5 4.5 0.5" >"$tmp/slab.xyz"
    out=$("$bin" render "$tmp/slab.xyz" --slab 2:5 --out "$tmp/slab.png")
    echo "$out" | grep -q "2 particles drawn of 3;" || fail "slab: '$out'"
    ok
    set +e
    "$bin" render "$tmp/slab.xyz" --color cluster --out "$tmp/cl.png" 2>"$tmp/cl.err"
    code=$?
    set -e
    [ "$code" = 2 ] || fail "color cluster without the column: exit $code, expected 2"
    grep -q "no per-particle integer column 'cluster'" "$tmp/cl.err" ||
        fail "color cluster: '$(cat "$tmp/cl.err")'"
    [ -e "$tmp/cl.png" ] && fail "color cluster: a PNG was written"
    ok
fi

if [ "$fails" -gt 0 ]; then
    echo "snapshots: $passed passed, $fails failed"
    exit 1
fi
echo "snapshots: $passed passed, 0 failed"
