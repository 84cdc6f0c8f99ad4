"""Plots examples/rubblepile: energies, radius of gyration and angular momentum against time
(rubblepile.dat), and the final pile seen along its spin axis (rubblepile.dump).
Run from this folder after the deck:   ../../.venv/bin/python plot_rubblepile.py"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

t, ekin, epot, rg, lz = np.loadtxt("rubblepile.dat", unpack=True)
with open("rubblepile.dump") as f:
    lines = f.read().splitlines()
head = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
atoms = np.array([[float(v) for v in line.split()] for line in lines[head + 1:]])
x, y, z = atoms[:, 3], atoms[:, 4], atoms[:, 5]

fig, ax = plt.subplots(1, 3, figsize=(13, 4))
ax[0].plot(t, ekin, label="kinetic + rotational")
ax[0].plot(t, -epot, label="-potential")
ax[0].plot(t, -(ekin + epot), label="-(total)")
ax[0].set_yscale("log")
ax[0].set_xlabel("time")
ax[0].set_ylabel("energy")
ax[0].legend()
ax[1].plot(t, rg, color="k")
ax[1].set_xlabel("time")
ax[1].set_ylabel("radius of gyration")
ax2 = ax[1].twinx()
ax2.plot(t, lz / lz[0], color="tab:red")
ax2.set_ylabel("L_z / L_z(0)", color="tab:red")
order = np.argsort(z)
ax[2].scatter(x[order], y[order], c=z[order], s=40, cmap="viridis", edgecolors="none")
ax[2].set_aspect("equal")
ax[2].set_title("final pile along the spin axis (colour: z)")
fig.tight_layout()
fig.savefig("rubblepile.png", dpi=110)
print(f"radius of gyration {rg[0]:.3f} -> {rg[-1]:.3f}; L_z changed by {abs(lz[-1] / lz[0] - 1):.2e}")
