#!/usr/bin/env python3
"""Plots planetesimals.dat (written by in.planetesimals) into planetesimals.png: the number of
bodies and the largest body's mass against time, and the total mass's relative change.

Usage (in this folder): ../../.venv/bin/python plot_planetesimals.py [planetesimals.dat]
"""
import math
import sys
from pathlib import Path

import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

here = Path(__file__).resolve().parent
path = Path(sys.argv[1]) if len(sys.argv) > 1 else here / "planetesimals.dat"
d = np.loadtxt(path, comments="#")
_, keep = np.unique(d[:, 0], return_index=True)      # a step printed twice (run boundary) once
d = d[np.sort(keep)]
t, n, M, mmax, ncol, nmrg, Lz = d.T
m0 = M[0] / n[0]
orbit = 2 * math.pi

fig, (a, b, c) = plt.subplots(1, 3, figsize=(13, 3.8))
a.plot(t / orbit, n, "C0-")
a.set_xlabel("time (orbits at r = 1)")
a.set_ylabel("bodies", color="C0")
a2 = a.twinx()
a2.plot(t / orbit, nmrg, "C1--")
a2.plot(t / orbit, ncol, "C2:")
a2.set_ylabel("merges (--), bouncing collisions (:)")
a.set_title("Bodies")
b.plot(t / orbit, mmax / m0, "C3-")
b.set_xlabel("time (orbits at r = 1)")
b.set_ylabel("largest mass / initial mass")
b.set_title("Largest body")
c.plot(t / orbit, M / M[0] - 1, "k-", label="total mass")
c.plot(t / orbit, Lz / Lz[0] - 1, "C4--", label="$L_z$ (orbital + spin)")
c.set_xlabel("time (orbits at r = 1)")
c.set_ylabel("relative change")
c.set_title("Conservation")
c.legend(fontsize=8)
fig.tight_layout()
fig.savefig(here / "planetesimals.png", dpi=110)
print(f"{int(n[0])} -> {int(n[-1])} bodies, {int(nmrg[-1])} merges, {int(ncol[-1])} bounces; "
      f"largest {mmax[-1] / m0:.0f} m0; total mass change {M[-1] / M[0] - 1:.3g}; "
      f"Lz change {Lz[-1] / Lz[0] - 1:.3g}")
