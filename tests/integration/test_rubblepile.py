"""examples/rubblepile at reduced size: a spinning cloud of grains collapses
under fix gravity/tree into a pile held by pair_style ssdem contacts.

Checks: it collapses (radius of gyration down by more than 15%) and settles (the kinetic energy
left is steady over the last 20% of the run: the pile rotates rigidly); the angular momentum is
conserved within 1e-3 (contacts conserve it to round-off; the tree's forces are not exactly
pairwise, so its torque error is of the order of its force error, 1e-4 at theta 0.8); the
ssdem overlap alarm never fires (kn was chosen for the impact speeds).
"""

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402


def test_reduced_rubblepile():
    work = pkdtest.copy_example("rubblepile")
    deck = (work / "in.rubblepile").read_text()
    deck = deck.replace("variable        N     index 400", "variable        N     index 150")
    deck = deck.replace("variable        Rc    index 5.5", "variable        Rc    index 4.0")
    deck = deck.replace("variable        tend  index 3.0", "variable        tend  index 2.0")
    r = pkdtest.run(deck, "rubblepile", nprocs=2)
    alarms = [line for line in r.output.splitlines() if "WARNING" in line and "overlap" in line]
    assert not alarms, alarms[:3]
    t, ekin, epot, rg, lz = np.loadtxt(r.workdir / "rubblepile.dat", unpack=True)
    assert rg[-1] < 0.85 * rg[0], f"radius of gyration {rg[0]:.3f} -> {rg[-1]:.3f}"
    tail = t > 0.8 * t[-1]
    steady = np.ptp(ekin[tail]) / ekin[tail].mean()
    assert steady < 0.02, f"kinetic energy still changing by {steady:.3g} at the end"
    dl = np.abs(lz / lz[0] - 1).max()
    assert dl < 1e-3, f"angular momentum changed by {dl:.3g}"
    return f"Rg {rg[0]:.2f} -> {rg[-1]:.2f}, final KE steady to {steady:.1g}, L_z kept to {dl:.1g}"


if __name__ == "__main__":
    pkdtest.main([test_reduced_rubblepile])
