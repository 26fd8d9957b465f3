#!/usr/bin/env python3
"""The steady-state height h_inf as a function of the fragmentation length ell
(2D lattice model), in the style of a notebook: each `# %%` cell can be run
on its own in Jupyter, VS Code or Spyder, or the whole file with

    python3 examples/python/h_inf_ell.py [--quick] [--out h_inf_ell.png]

It needs the fragsed module (python3 -m pip install ./python, see
docs/api.md) and, for the figure, matplotlib, an optional dependency:
    sudo apt-get install python3-matplotlib     (Debian)
    python3 -m pip install matplotlib           (in a venv)
Without matplotlib the script prints the table and the fit and says so.
"""

# %% Parameters: one run per ell, the same N and seed, L a multiple of ell.
import argparse

import numpy as np

import fragsed

ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
ap.add_argument("--quick", action="store_true", help="small runs (a few seconds)")
ap.add_argument("--out", default="h_inf_ell.png", help="the figure (PNG)")
args = ap.parse_args()

ells = [2, 4, 8, 16] if args.quick else [2, 4, 8, 16, 32, 64]
N = 20000 if args.quick else 200000
L = 256 if args.quick else 1024
cycles = 40 if args.quick else 120

# %% The runs: h_inf is the mean of h over the steady state (t >= T/2),
# h0 = N / L the height of the dense packing.
rows = []
for ell in ells:
    with fragsed.Run(model="lattice2d", L=L, ell=ell, N=N, cycles=cycles, seed=1) as r:
        r.run()
        s = r.summary()
        h0 = N / L
        rows.append((ell, s["h_mean"] / h0, s["h_sd"] / h0))
        print("ell = %3d   h_inf/h0 = %8.4f +- %.4f   (%d steady rows)"
              % (ell, s["h_mean"] / h0, s["h_sd"] / h0, s["rows"]))
ell, h, sd = (np.array(c) for c in zip(*rows))

# %% A power law h_inf/h0 ~ ell^a on the larger ell (least squares in log-log).
fit = ell >= 4
a, b = np.polyfit(np.log(ell[fit]), np.log(h[fit]), 1)
print("fit on ell >= 4: h_inf/h0 = %.3g ell^%.3f" % (np.exp(b), a))

# %% The figure.
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker
except ImportError:
    print("matplotlib is not installed: no figure (Debian: sudo apt-get install "
          "python3-matplotlib; or python3 -m pip install matplotlib)")
else:
    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    # error bars: the standard deviation of h over the steady state
    ax.errorbar(ell, h, yerr=sd, fmt="o", label="lattice2d, N = %d" % N)
    x = np.geomspace(ell[fit].min(), ell.max(), 50)
    ax.plot(x, np.exp(b) * x ** a, "-", label=r"$\propto \ell^{%.2f}$" % a)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(ell, [str(e) for e in ell])
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    ax.yaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.yaxis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.set_xlabel(r"fragmentation length $\ell$")
    ax.set_ylabel(r"$h_\infty / h_0$")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=150)
    print("wrote", args.out)
