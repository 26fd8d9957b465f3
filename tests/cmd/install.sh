#!/usr/bin/env bash
# install.sh: the install tree.  Installs the build into a temporary prefix
# (cmake --install), checks what is there (command, libfragsed.so with its
# SONAME, libfragsed.a, fragsed.h, fragsed.pc, the CMake package), builds
# examples/c against it with pkg-config + make and with CMake's
# find_package (shared and static), runs each, and compares their runs with
# the installed command's: the same cycles.csv (apart from seconds),
# fragments.csv and packing.xyz, and the values the example prints.
#   install.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "install: $*" >&2; exit 1; }

prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >/dev/null
pc=$(find "$prefix" -name fragsed.pc)
[ -n "$pc" ] || fail "no fragsed.pc under the prefix"
libdir=$(dirname "$(dirname "$pc")")
for f in bin/fragsed include/fragsed.h; do
    [ -f "$prefix/$f" ] || fail "$f is not installed"
done
for f in libfragsed.a libfragsed.so cmake/fragsed/fragsedConfig.cmake \
         cmake/fragsed/fragsedConfigVersion.cmake cmake/fragsed/fragsedTargets.cmake; do
    [ -e "$libdir/$f" ] || fail "$libdir/$f is not installed"
done
soname=$(readelf -d "$libdir/libfragsed.so" | sed -n 's/.*SONAME.*\[\(.*\)\]/\1/p')
[ "$soname" = libfragsed.so.0 ] || fail "SONAME is '$soname', not libfragsed.so.0"
[ -e "$libdir/$soname" ] || fail "$soname is not installed"
grep -q 'FS_API fs_status fs_run_positions' "$prefix/include/fragsed.h" ||
    fail "the installed header lacks fs_run_positions"

# pkg-config + a plain Makefile (a copy of the example directory)
cp -r "$src/examples/c" "$tmp/mk"
PKG_CONFIG_PATH=$libdir/pkgconfig make -s -C "$tmp/mk" example >/dev/null ||
    fail "make with pkg-config failed"
# ... and as its README says, with the path as a make variable
cp -r "$src/examples/c" "$tmp/mkvar"
env -u PKG_CONFIG_PATH make -s -C "$tmp/mkvar" PKG_CONFIG_PATH="$libdir/pkgconfig" example \
    >/dev/null 2>&1 || fail "make PKG_CONFIG_PATH=PREFIX/lib/pkgconfig (examples/c/README.md) failed"
# CMake's find_package, shared and static
cmake -S "$src/examples/c" -B "$tmp/cm" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null ||
    fail "cmake with find_package(fragsed) failed"
cmake --build "$tmp/cm" >/dev/null || fail "the CMake build of the example failed"
[ -x "$tmp/cm/example_static" ] || fail "fragsed::fragsed_static was not found"
ldd "$tmp/cm/example" | grep "$libdir/libfragsed.so.0" >/dev/null ||
    fail "the CMake example does not load the installed libfragsed.so"
ldd "$tmp/cm/example_static" | grep libfragsed >/dev/null && fail "example_static loads libfragsed.so"

# the same job through the installed command
(cd "$tmp" && "$prefix/bin/fragsed" run --model lattice2d --L 128 --ell 8 --N 20000 \
    --cycles 10 --seed 1 --threads 1 --out cmd >/dev/null 2>&1) || fail "fragsed run failed"
strip_seconds() { sed 's/,[^,]*$//' "$1"; }
for ex in mk/example cm/example cm/example_static; do
    out=$tmp/$(tr / _ <<<"$ex")
    "$tmp/$ex" "$out" >"$out.txt" || { cat "$out.txt" >&2; fail "$ex failed its checks"; }
    grep -q '^N conserved = yes$' "$out.txt" || fail "$ex: N not conserved"
    [ "$(grep -c '^t = ' "$out.txt")" = 11 ] || fail "$ex: not 11 rows (t = 0 .. 10)"
    # h printed for each row is that of the command's cycles.csv
    paste -d' ' <(sed -n 's/^t = \([0-9]*\)  h = \([^ ]*\) .*/\1 \2/p' "$out.txt") \
        <(tail -n +2 "$tmp/cmd/cycles.csv" | cut -d, -f1,2 | tr , ' ') |
        awk '$1 != $3 || $2 != $4 { bad = 1; print "row " $1 ": h " $2 " vs " $4 } END { exit bad }' ||
        fail "$ex: h differs from the command's cycles.csv"
    cmp -s <(strip_seconds "$tmp/cmd/cycles.csv") <(strip_seconds "$out/cycles.csv") ||
        fail "$ex: cycles.csv differs from the command's"
    for f in fragments.csv packing.xyz; do
        cmp -s "$tmp/cmd/$f" "$out/$f" || fail "$ex: $f differs from the command's"
    done
done
echo "install: prefix with fragsed, libfragsed.so ($soname), libfragsed.a, fragsed.h, fragsed.pc, CMake package; the example built with pkg-config and with find_package (shared, static) reproduces fragsed run"
