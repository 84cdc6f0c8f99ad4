"""Stress battery (stress_battery.py) of fix gravity/tree: point masses, G = 1 (lj units),
forces at run 0 against the direct sum; N = 0, 1 and 2, theta 0 and 1.5, atoms on the
tree's cell boundaries, coincident atoms, periodic boxes.
"""

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import stress_battery  # noqa: E402
from stress_battery import (  # noqa: E402
    INF, NAN_ATOM, OUT_OF_RANGE, Case, all_of, dump, momentum_kept, not_a_number)

# checks of this style's finite runs (stress_battery.py holds the shared ones)


def newton_forces(G=1.0, tol=1e-12, eps=0.0, softening="none"):
    """Each atom's force against the direct sum over the others, written here (Plummer
    softening when asked); tol is relative to the largest force."""
    def check(r, before, after):
        ids = sorted(after)
        x = np.array([[after[i][c] for c in ("x", "y", "z")] for i in ids])
        m = np.array([after[i]["mass"] for i in ids])
        got = np.array([[after[i][c] for c in ("fx", "fy", "fz")] for i in ids])
        d = x[None, :, :] - x[:, None, :]                # d[i, j] = x_j - x_i
        r2 = (d ** 2).sum(-1) + (eps * eps if softening == "plummer" else 0.0)
        safe = np.where(r2 > 0.0, r2, 1.0)
        # (d / r) / r^2: no r^3, which overflows for r ~ 1e150
        unit_over_r2 = np.where(r2[:, :, None] > 0.0,
                                d / np.sqrt(safe)[:, :, None] / safe[:, :, None], 0.0)
        f = G * m[:, None] * (m[None, :, None] * unit_over_r2).sum(1)
        worst = float(np.abs(got - f).max()) if len(ids) else 0.0
        fmax = float(np.abs(f).max()) if len(ids) else 0.0    # (f ~ 1e200: no squares)
        if fmax == 0.0:
            assert worst == 0.0, f"forces {worst!r} where the direct sum is zero"
            return "zero force, as the direct sum"
        assert worst <= tol * fmax, f"force off the direct sum by {worst / fmax:.3g} (> {tol:g})"
        assert fmax < math.inf, "the direct sum overflowed"
        return f"direct sum to {worst / fmax:.2g}"
    check.what = f"forces = direct sum to {tol:g} of the largest"
    return check


def net_force_small(tol):
    """The tree's forces sum to nearly zero (momentum): |sum F| <= tol sum |F|."""
    def check(r, before, after):
        total = [sum(a[c] for a in after.values()) for c in ("fx", "fy", "fz")]
        scale = sum(pkdtest.norm((a["fx"], a["fy"], a["fz"])) for a in after.values())
        d = pkdtest.norm(total) / max(scale, 1e-300)
        assert d <= tol, f"net force {d:.3g} of sum |F| (> {tol:g})"
        return f"net force {d:.2g} of sum |F|"
    check.what = f"|sum F| <= {tol:g} sum |F| (momentum)"
    return check


def forces_below(bound):
    def check(r, before, after):
        worst = max((pkdtest.norm((a["fx"], a["fy"], a["fz"])) for a in after.values()),
                    default=0.0)
        assert worst <= bound, f"force {worst!r} > {bound!r}"
        return f"largest force {worst:.2g}"
    check.what = f"|F| <= {bound:g}"
    return check


def pkd_value(key, expected, tol):
    def check(r, before, after):
        got = r[key]
        assert abs(got - expected) <= tol * max(abs(expected), 1.0), \
            f"{key} = {got!r}, expected {expected!r}"
        return f"{key} = {got:.6g}"
    check.what = f"{key} = {expected:g}"
    return check

# --------------------------------------------------------------------------------------------
# fix gravity/tree: point masses (atom_style sphere, diameter 0.01), G = 1, lj units; forces
# at run 0 against the direct sum


def g_deck(points, args="", masses=None, box=10, extra="", steps=0, boundary="f f f", dt=0.001):
    lines = [f"units lj\natom_style sphere\natom_modify map array\nboundary {boundary}\n"
             f"region box block {-box} {box} {-box} {box} {-box} {box}\ncreate_box 1 box\n"]
    for k, p in enumerate(points, start=1):
        m = masses[k - 1] if masses else 1.0
        lines.append(f"create_atoms 1 single {p}\nset atom {k} diameter 0.01\n"
                     f"set atom {k} mass {m!r}\n")
    lines.append(f"{extra}fix g all gravity/tree {args}\nfix_modify g energy yes\n"
                 f"thermo_style custom step atoms pe f_g\nthermo_modify format float %.17g\n")
    if steps:
        lines.append(f"fix move all nve\ntimestep {dt!r}\n{dump('init')}run {steps}\n")
    else:
        lines.append(f"{dump('init')}run 0\n")
    lines.append(f'print "PKD energy $(f_g:%.17g)"\n{dump("final")}')
    return "".join(lines)


G_BAD = g_deck(["0 0 0", "1 0 0"])


def g_cloud(args, n=800):
    """n atoms of unit mass at random in a unit cube (the tree opens cells: multipoles act)."""
    return g_deck([], args, extra=f"region cube block 0 1 0 1 0 1\ncreate_atoms 1 random {n} "
                  "5817 cube\nset type 1 diameter 0.01\nset type 1 mass 1.0\n")


def g_bad(args):
    return G_BAD.replace("fix g all gravity/tree ", f"fix g all gravity/tree {args}")


LATTICE3 = [f"{x} {y} {z}" for x in (0, 1, 2) for y in (0, 1, 2) for z in (0, 1, 2)]
LATTICE4 = [f"{x} {y} {z}" for x in range(4) for y in range(4) for z in range(4)]
SCATTER = [f"{0.37 * k % 1.9 - 0.9:.6f} {0.71 * k % 1.7 - 0.8:.6f} {0.53 * k % 1.3 - 0.6:.6f}"
           for k in range(1, 41)]
LINE = [f"{0.3 * k:.1f} 0 0" for k in range(12)]
PLANE_PTS = [f"{k % 5} {k // 5} 0" for k in range(25)]
SAME = ["0.5 0.5 0.5"] * 20


def zero_forces(r, before, after):
    worst = max((abs(a[c]) for a in after.values() for c in ("fx", "fy", "fz")), default=0.0)
    assert worst == 0.0, f"force {worst!r}, expected 0"
    return "zero forces"


zero_forces.what = "every force exactly 0"


GRAVITY_CASES = [
    # values that are not numbers or not finite, zero and out of range
    Case("g_G_inf_literal", "gravity", g_bad("G inf"),
         error=[r"gravity/tree G inf", not_a_number("inf")]),
    Case("g_G_nan", "gravity", g_bad("G nan"), error=[r"gravity/tree G nan", not_a_number("nan")]),
    Case("g_G_1e400", "gravity", g_bad("G 1e400"), error=[r"gravity/tree G 1e400", OUT_OF_RANGE]),
    Case("g_G_inf_variable", "gravity", INF + g_bad("G ${inf}"),
         error=[r"gravity/tree G \$\{inf\}", not_a_number("inf")]),
    Case("g_G_zero", "gravity", g_bad("G 0"), error=[r"Fix gravity/tree: G must be > 0, not 0"]),
    Case("g_theta_nan", "gravity", g_bad("theta nan"), error=[r"theta nan", not_a_number("nan")]),
    Case("g_theta_inf", "gravity", g_bad("theta inf"), error=[r"theta inf", not_a_number("inf")]),
    Case("g_theta_above_1p5", "gravity", g_bad("theta 1.5000001"),
         error=[r"Fix gravity/tree: theta must be in \[0, 1.5\], not 1.5000001"]),
    Case("g_eps_1e400", "gravity", g_bad("softening plummer eps 1e400"),
         error=[r"eps 1e400", OUT_OF_RANGE]),
    Case("g_eps_nan", "gravity", g_bad("softening spline eps nan"),
         error=[r"eps nan", not_a_number("nan")]),
    Case("g_bucket_257", "gravity", g_bad("bucket 257"),
         error=[r"Fix gravity/tree: bucket must be 1 to 256, not 257"]),
    Case("g_bucket_huge", "gravity", g_bad("bucket 1e400"),
         error=[r"bucket 1e400", r"Expected integer parameter instead of '1e400'"]),
    Case("g_replicas_zero", "gravity", g_bad("replicas 0"),
         error=[r"Fix gravity/tree: replicas must be 1 to 4, not 0"]),
    Case("g_order_nan", "gravity", g_bad("order nan"),
         error=[r"order nan", r"Expected integer parameter instead of 'nan'"]),
    # N = 0, 1, 2
    Case("g_no_atoms", "gravity", g_deck([]), check=pkd_value("energy", 0.0, 0.0)),
    Case("g_one_atom", "gravity", g_deck(["0.3 0.2 0.1"]),
         check=all_of(zero_forces, pkd_value("energy", 0.0, 0.0))),
    Case("g_empty_dynamic_group", "gravity", g_deck(["0 0 0", "1 0 0"], extra=(
        "variable far atom x>5\ngroup far dynamic all var far\n")).replace(
        "fix g all gravity/tree", "fix g far gravity/tree"),
         check=all_of(zero_forces, pkd_value("energy", 0.0, 0.0))),
    Case("g_one_atom_2ranks", "gravity", g_deck(["0.3 0.2 0.1"]), nprocs=2,
         check=all_of(zero_forces, pkd_value("energy", 0.0, 0.0))),
    Case("g_two_theta0", "gravity",
         g_deck(["0 0 0", "1.5 0.5 -0.25"], "theta 0", masses=[1.0, 3.0]),
         check=all_of(newton_forces(tol=1e-12),
                      pkd_value("energy", -3.0 / math.sqrt(2.5625), 1e-14))),
    Case("g_two_default_theta", "gravity", g_deck(["0 0 0", "1.5 0.5 -0.25"], masses=[1.0, 3.0]),
         check=newton_forces(tol=2e-7), note="theta > 0: particle terms in single precision"),
    Case("g_two_theta0_2ranks", "gravity", g_deck(["-2 0 0", "3 0.5 0"], "theta 0"), nprocs=2,
         check=newton_forces(tol=1e-12)),
    Case("g_two_huge_distance", "gravity", g_deck(["-1e10 0 0", "1e10 1 0"], "theta 0", box=2e10),
         check=newton_forces(tol=1e-12)),
    Case("g_two_tiny_distance", "gravity", g_deck(["0 0 0", "1e-100 0 0"], "theta 0"),
         check=newton_forces(tol=1e-12)),
    Case("g_huge_coordinates", "gravity", g_deck(["-1e150 0 0", "1e150 0 0", "0 3e149 0"],
                                                 "theta 0.5", box=2e150),
         check=newton_forces(tol=1e-6)),
    Case("g_two_huge_masses", "gravity",
         g_deck(["0 0 0", "1 1 0"], "theta 0", masses=[1e100, 1e100]),
         check=newton_forces(tol=1e-12)),
    # theta 0 and 1.5
    Case("g_theta0_direct_sum", "gravity", g_deck(SCATTER, "theta 0"),
         check=newton_forces(tol=1e-12)),
    Case("g_theta1p5", "gravity", g_cloud("theta 1.5"),
         check=all_of(newton_forces(tol=0.1), net_force_small(1e-2))),
    Case("g_theta1p5_order0_bucket1", "gravity", g_cloud("theta 1.5 order 0 bucket 1"),
         check=all_of(newton_forces(tol=0.5), net_force_small(0.1))),
    Case("g_theta0_cloud", "gravity", g_cloud("theta 0"), check=newton_forces(tol=1e-12)),
    # atoms on the tree's cell boundaries (midpoint splits through lattice planes), on a line,
    # in a plane
    Case("g_lattice_on_cell_boundaries", "gravity", g_deck(LATTICE3, "theta 0.5 bucket 1"),
         check=newton_forces(tol=1e-5)),
    Case("g_lattice_theta0", "gravity", g_deck(LATTICE4, "theta 0 bucket 2"),
         check=newton_forces(tol=1e-12)),
    Case("g_atoms_on_a_line", "gravity", g_deck(LINE, "theta 0.7 bucket 1"),
         check=all_of(newton_forces(tol=1e-5), net_force_small(1e-5))),
    Case("g_atoms_in_a_plane", "gravity", g_deck(PLANE_PTS, "theta 0.7 bucket 2"),
         check=newton_forces(tol=1e-5)),
    # coincident atoms
    Case("g_coincident_no_softening", "gravity", g_deck(["0 0 0", "0 0 0", "1 0 0"]),
         error=[r"Fix gravity/tree g: atoms \d and \d are at the same position", r"softening"]),
    Case("g_coincident_plummer", "gravity", g_deck(["0 0 0", "0 0 0", "1 0 0"],
                                                   "theta 0 softening plummer eps 0.1"),
         check=newton_forces(tol=1e-12, eps=0.1, softening="plummer")),
    Case("g_twenty_coincident_spline", "gravity", g_deck(SAME + ["2 2 2"],
                                                         "softening spline eps 0.1"),
         check=net_force_small(1e-6), note="20 atoms > bucket 16 at one point"),
    Case("g_twenty_coincident_bucket1", "gravity",
         g_deck(SAME, "softening plummer eps 0.1 bucket 1"),
         check=zero_forces),
    Case("g_eps_huge", "gravity", g_deck(SCATTER, "softening spline eps 1e300"),
         check=zero_forces),
    # not finite positions, periodic boundaries, orbits at coarse steps
    Case("g_nan_position", "gravity", g_deck(["0 0 0", "1 0 0"],
                                             extra=NAN_ATOM + "set atom 1 x v_nan\n"),
         error=[r"Non-numeric atom coords"], note="LAMMPS's own check, at the setup"),
    # one atom in a periodic box feels its images' pull, which cancels by symmetry; the
    # Ewald expansion about the box centre leaves a residue that grows towards the corners and
    # falls with replicas (measured 3.8e-3 and 2.1e-5 of G m^2 / L^2 * 4 here, L = 2)
    Case("g_ewald_one_atom_at_centre", "gravity", g_deck(["0 0 0"], "periodic ewald theta 0.5",
                                                         box=1, boundary="p p p"),
         check=forces_below(1e-6), note="tests/unit/test_gravity_ewald.cpp's bound"),
    Case("g_ewald_one_atom_on_corner", "gravity", g_deck(["-1 -1 -1"], "periodic ewald theta 0.5",
                                                         box=1, boundary="p p p"),
         check=forces_below(5e-3), note="the expansion's residue, replicas 1"),
    Case("g_ewald_one_atom_on_corner_r3", "gravity", g_deck(["-1 -1 -1"], "periodic ewald "
                                                            "theta 0.5 replicas 3", box=1,
                                                            boundary="p p p"),
         check=forces_below(5e-5), note="the expansion's residue, replicas 3"),
    Case("g_orbit_h_over_2", "gravity", g_deck(["-0.5 0 0", "0.5 0 0"], "theta 0",
                                               extra="velocity all set 0 0 0\ngroup b id 2\n"
                                                     "group a id 1\n"
                                                     "velocity a set 0 -0.7071067811865476 0\n"
                                                     "velocity b set 0 0.7071067811865476 0\n",
                                               steps=4, dt=math.pi / 1.4142135623730951 / 2),
         check=momentum_kept(1e-14), note="a circular orbit at h = T/2"),
]


if __name__ == "__main__":
    stress_battery.main("gravity", GRAVITY_CASES)
