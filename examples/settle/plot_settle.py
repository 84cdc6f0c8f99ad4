"""Plots examples/settle: kinetic energy decay and bed height against time -> settle.png."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

t, ke, rke, ztop = np.loadtxt("settle.dat", unpack=True)
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
a.semilogy(t, ke, label="translational")
a.semilogy(t, rke, label="rotational")
a.set_ylim(bottom=ke.max() * 1e-5)
a.set_xlabel("time (s)")
a.set_ylabel("kinetic energy (J)")
a.legend()
b.plot(t, ztop * 100)
b.set_xlabel("time (s)")
b.set_ylabel("top of the bed (cm)")
fig.suptitle("pkddem pair_style ssdem: glass beads settling onto a floor")
fig.tight_layout()
fig.savefig("settle.png", dpi=100)
print(f"settle.png written; final bed top {ztop[-1] * 100:.2f} cm, kinetic energy {ke[-1]:.3e} J")
