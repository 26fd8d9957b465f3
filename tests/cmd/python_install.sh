#!/usr/bin/env bash
# python_install.sh: `pip install ./python` offline, in a virtual environment
# that sees the system's numpy (--system-site-packages, as docs/api.md
# advises on Debian, where pip refuses system-wide installs: PEP 668), with
# pip's default build isolation and no index.  Then the installed module,
# imported from outside the source tree, finds libfragsed.so installed under
# a prefix through pkg-config (no FRAGSED_LIBRARY) and runs a model.
#   python_install.sh PYTHON BUILD_DIR SOURCE_DIR
set -euo pipefail
python=$1
build=$2
src=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "python_install: $*" >&2; exit 1; }

"$python" -m venv --system-site-packages "$tmp/venv" || fail "$python -m venv failed (Debian: python3-venv)"
cp -r "$src/python" "$tmp/src"
"$tmp/venv/bin/python" -m pip install --no-index --no-cache-dir --disable-pip-version-check -q \
    "$tmp/src" >"$tmp/pip.log" 2>&1 || { cat "$tmp/pip.log" >&2; fail "pip install ./python failed offline"; }
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
pc=$(dirname "$(find "$tmp/prefix" -name fragsed.pc)")
cd "$tmp"
env -u FRAGSED_LIBRARY -u PYTHONPATH PKG_CONFIG_PATH="$pc" VENV="$tmp/venv" PREFIX="$tmp/prefix" \
    "$tmp/venv/bin/python" - <<'PY' || fail "the installed module failed"
import os, numpy as np, fragsed, fragsed._lib as L
assert fragsed.__file__.startswith(os.environ["VENV"]), fragsed.__file__
r = fragsed.Run(model="lattice2d", L=64, ell=8, N=2000, cycles=3, seed=1, out="run")
assert L.lib().fragsed_path.startswith(os.environ["PREFIX"]), L.lib().fragsed_path
r.run()
q = r.positions
assert q.shape == (2000, 2) and abs(2 * q[:, 1].mean() - r.rows["h"][-1]) < 1e-9 * q[:, 1].max()
assert fragsed.read_run("run").histogram.sum() == r.histogram().sum() > 0
print("python_install: pip installed fragsed %s offline into a venv; it loaded %s and ran lattice2d"
      % (fragsed.__version__, L.lib().fragsed_path.replace(os.environ["PREFIX"], "PREFIX")))
PY
