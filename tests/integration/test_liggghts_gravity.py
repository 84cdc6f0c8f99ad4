"""fix gravity/tree in LIGGGHTS 3.8 (the pkddem-liggghts launcher), LAMMPS vs LIGGGHTS on the
block in a closed box: forces and energy at run 0, and 300 steps with ssdem.
The shared block, engines and skip: liggghts_engine.py.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import liggghts_engine  # noqa: E402
from liggghts_engine import (  # noqa: E402
    DT, FORCE, VARIANTS, dump_line, head, max_rel_diff, read_dump, run_lammps, run_liggghts,
    ssdem_lines, trajectory_error, wall_data)

# ---------------------------------------------------------------------------------------------
# fix gravity/tree, LAMMPS vs LIGGGHTS

# The block's spheres in an open box, self-gravitating: theta 0.7 with hexadecapoles and Plummer
# softening by the radius (the tree's approximation is the same code in both engines: the same
# atoms in the same order give the same tree). G is raised so that gravity competes with the
# contacts in the trajectory.
GRAVITY = "fix self all gravity/tree G {G!r} theta 0.7 order 4 softening plummer eps radius\n"
G_STRONG = 2.0e3


def gravity_deck(engine, steps, pair, G=G_STRONG):
    # without a pair style LIGGGHTS has no neighbor cutoff to sort atoms by: no sorting
    lines = (ssdem_lines(VARIANTS["all"]) if pair else "atom_modify sort 0 0.0\n") + \
        GRAVITY.format(G=G)
    return (head(engine, "f f f") + "read_data data.wall\n" + lines +
            f"timestep {DT!r}\nneighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
            "fix 1 all nve/sphere\nvariable pe equal f_self\nthermo 100\n"
            f"run {steps}\nprint \"GRAVITY ${{pe}}\"\n" + dump_line("atoms.dump", engine))


def gravity_energy(workdir, log):
    rows = [ln.split()[1] for ln in (workdir / log).read_text().splitlines()
            if ln.startswith("GRAVITY ")]
    assert rows, f"no GRAVITY line in {workdir / log}"
    return float(rows[-1])


def run_gravity_pair(name, steps, pair):
    files = {"data.wall": wall_data()}
    lam = run_lammps(gravity_deck("lammps", steps, pair), f"gravity_{name}", files)
    lig = run_liggghts(gravity_deck("liggghts", steps, pair), f"gravity_{name}", files=files)
    return (read_dump(lam / "atoms.dump"), gravity_energy(lam, "log.lammps"),
            read_dump(lig / "atoms.dump"), gravity_energy(lig, "log.liggghts"))


def test_gravity_tree_same_as_lammps():
    lam, e_lam, lig, e_lig = run_gravity_pair("run0", 0, pair=False)
    ef, fscale = max_rel_diff(lam, lig, FORCE)
    assert fscale > 0 and e_lam < 0
    de = abs(e_lam - e_lig) / abs(e_lam)
    if not (ef <= 1e-12 and de <= 1e-12):
        raise AssertionError(f"gravity/tree at run 0: forces differ by {ef:.3g}, energy {de:.3g}")
    steps = 300
    lam_t, _, lig_t, _ = run_gravity_pair("traj", steps, pair=True)
    err, note = trajectory_error(lam_t, lig_t)
    if not err <= 1e-8:
        raise AssertionError(f"gravity/tree + ssdem, LAMMPS vs LIGGGHTS after {steps} steps: {note}")
    return f"run 0: forces {ef:.1e}, energy {de:.1e}; {steps} steps with ssdem: {note}"


if __name__ == "__main__":
    liggghts_engine.main([test_gravity_tree_same_as_lammps])
