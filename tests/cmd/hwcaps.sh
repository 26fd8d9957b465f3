#!/usr/bin/env bash
# hwcaps.sh FRAGSED: the same bytes on every x86-64 machine (issue 12).  glibc
# picks FMA and AVX2 variants of its libm functions at run time by CPU, and a
# last-bit difference in an event angle changes an off-lattice packing; the
# engine's trigonometry is the project's own (src/fmath.h), so the golden
# hashes must not change when glibc is told the CPU has neither.
#
# The tunable on Debian's glibc 2.36 is glibc.cpu.hwcaps=-AVX2,-FMA; the names
# of glibc 2.32 and before (AVX2_Usable, FMA_Usable) are ignored silently, so
# the test first asks the dynamic loader (--list-diagnostics, glibc >= 2.33)
# whether the features really went off: FMA is bit 12 of ECX of CPUID leaf 1
# (features[0x0], register 2), AVX2 bit 5 of EBX of leaf 7 (features[0x1],
# register 1).  With the engine before fmath.h, 32 golden files differed.
set -euo pipefail
bin=$1
here=$(cd "$(dirname "$0")" && pwd)
tunable=glibc.cpu.hwcaps=-AVX2,-FMA
ldso=/lib64/ld-linux-x86-64.so.2

if [ "$(uname -m)" != x86_64 ] || [ ! -x "$ldso" ]; then
    echo "hwcaps: not x86-64 with glibc; nothing to switch off"
    exit 0
fi
# active FEATURE REGISTER BIT [TUNABLES]: the loader's active bit (0 or 1)
active() {
    local v
    v=$(GLIBC_TUNABLES=${4:-} "$ldso" --list-diagnostics |
        sed -n "s/^x86\.cpu_features\.features\[$1\]\.active\[$2\]=//p")
    if [ -z "$v" ]; then
        echo "hwcaps: $ldso --list-diagnostics does not list the CPU features" >&2
        exit 1
    fi
    echo $(((v >> $3) & 1))
}
fma=$(active 0x0 0x2 12)
avx2=$(active 0x1 0x1 5)
echo "hwcaps: this CPU, as glibc uses it: FMA $fma, AVX2 $avx2"
if [ "$(active 0x0 0x2 12 "$tunable")" != 0 ] || [ "$(active 0x1 0x1 5 "$tunable")" != 0 ]; then
    echo "hwcaps: GLIBC_TUNABLES=$tunable does not switch FMA and AVX2 off" >&2
    exit 1
fi
[ "$fma$avx2" = 00 ] && echo "hwcaps: (no FMA or AVX2 to switch off: the golden run below is the plain one)"
GLIBC_TUNABLES=$tunable bash "$here/golden.sh" "$bin"
