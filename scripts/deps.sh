#!/usr/bin/env bash
# deps.sh: make sure the Debian packages the build needs are installed.
# As root it installs what is missing with apt-get; otherwise it names the
# missing packages in one error (required) or one warning (optional parts).
set -eu

required=(cmake gcc make libcmocka-dev zlib1g-dev)
# Optional parts: analysis fits (GSL), renderer (libpng), figures (gnuplot),
# the MPI sweep driver fragsed-mpi (OpenMPI), the clang UBSan test lane (clang),
# the format check (clang-format), the source checks of the tests (python3),
# the install test (pkgconf: pkg-config) and the Python module's tests
# (python3-numpy, python3-pytest, python3-venv with pip).
optional=(libgsl-dev libpng-dev gnuplot-nox libopenmpi-dev openmpi-bin clang clang-format python3
          pkgconf python3-numpy python3-pytest python3-venv python3-pip)

command -v dpkg-query >/dev/null 2>&1 || exit 0   # not Debian: CMake will tell

missing() {
    local out=()
    for p in "$@"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
            out+=("$p")
    done
    echo "${out[@]:-}"
}

need=$(missing "${required[@]}")
want=$(missing "${optional[@]}")
all="$need $want"
if [ -n "${all// /}" ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "fragsed: installing Debian packages:$all" >&2
        export DEBIAN_FRONTEND=noninteractive
        apt-get update -qq >/dev/null || true
        # shellcheck disable=SC2086
        apt-get install -y -qq --no-install-recommends $all >/dev/null ||
            { echo "fragsed: error: apt-get could not install:$all" >&2; exit 1; }
    else
        if [ -n "${need// /}" ]; then
            echo "fragsed: error: missing Debian packages:$need; install them with: sudo apt-get install$need" >&2
            exit 1
        fi
        echo "fragsed: warning: optional packages missing ($want): analysis, render, figures and fragsed-mpi are limited; install with: sudo apt-get install $want" >&2
    fi
fi
