"""Stress battery (stress_battery.py) of fix hsdem: spheres of diameter 1 and mass 1 (lj
units), coincident, touching, on hard walls, at 300 m/s, many events in one step.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import stress_battery  # noqa: E402
from stress_battery import (  # noqa: E402
    INF, INF_ATOM, NAN_ATOM, OUT_OF_RANGE, Case, above, all_of, atoms_count, dump, energy_kept,
    momentum_kept, not_a_number, unmoved, velocity_of)

# checks of this style's finite runs (stress_battery.py holds the shared ones)


def mass_kept(tol=1e-14):
    def check(r, before, after):
        m0 = sum(a["mass"] for a in before.values())
        m1 = sum(a["mass"] for a in after.values())
        assert abs(m1 - m0) <= tol * m0, f"mass {m0!r} -> {m1!r}"
        return f"mass kept ({len(before)} -> {len(after)} bodies)"
    check.what = f"mass kept to {tol:g}"
    return check


def separated(a, b, distance, tol=1e-12):
    """Atoms a and b at least `distance` apart (no longer overlapping)."""
    def check(r, before, after):
        d = pkdtest.norm(tuple(after[b][c] - after[a][c] for c in ("x", "y", "z")))
        assert d >= distance * (1.0 - tol), f"atoms {a} and {b} {d!r} apart, < {distance!r}"
        return f"{d:.6g} apart"
    check.what = f"atoms {a}, {b} at least {distance:g} apart"
    return check


# --------------------------------------------------------------------------------------------
# fix hsdem: spheres of diameter 1 and mass 1, lj units, skin 1

def hs_deck(atoms, args="", dt=0.01, steps=100, extra="", box=5, skin=1.0, walls=""):
    return (f"units lj\natom_style sphere\natom_modify map array\nboundary f f f\n"
            f"comm_modify vel yes\nregion box block {-box} {box} {-box} {box} {-box} {box}\n"
            f"create_box 1 box\n{atoms}neighbor {skin!r} bin\n"
            f"neigh_modify delay 0 every 1 check yes\n"
            f"{extra}{walls}fix hs all hsdem {args}\ntimestep {dt!r}\n"
            f"thermo_style custom step atoms ke f_hs[1] f_hs[2] f_hs[3] f_hs[4] f_hs[5]\n"
            f"thermo 50\n{dump('init')}run {steps}\n{dump('final')}"
            f'print "PKD bounces $(f_hs[1])"\nprint "PKD walls $(f_hs[2])"\n'
            f'print "PKD merges $(f_hs[3])"\nprint "PKD collapses $(f_hs[5])"\n')


def hs_atoms(rows):
    """rows: (x y z, vx vy vz, diameter) per atom; mass 1."""
    out = []
    for k, (x, v, d) in enumerate(rows, start=1):
        out.append(f"create_atoms 1 single {x}\nset atom {k} diameter {d!r}\n"
                   f"set atom {k} mass 1.0\n"
                   f"group a{k} id {k}\nvelocity a{k} set {v}\n")
    return "".join(out)


HS_TWO = hs_atoms([("-1 0 0", "1 0 0", 1.0), ("1 0 0", "-1 0 0", 1.0)])
HS_ONE = "create_atoms 1 single 0 0 0\nset atom 1 diameter 1.0\nset atom 1 mass 1.0\n"
HS_BAD = hs_deck(HS_ONE, steps=1)
HS_COINCIDENT = hs_atoms([("0 0 0", "0.5 0 0", 1.0), ("0 0 0", "-0.5 0 0", 1.0)])
HS_ROUGH = "en 1 et 0.5"
HS_FLOOR = "fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1\n"


def hs_bad(args):
    return HS_BAD.replace("fix hs all hsdem ", f"fix hs all hsdem {args}")


def bounces(n):
    def check(r, before, after):
        assert r["bounces"] + r["walls"] >= n, f"{r['bounces']} + {r['walls']} collisions < {n}"
        return None
    check.what = f"at least {n} collisions"
    return check


HSDEM_CASES = [
    # values that are not numbers or not finite
    Case("hs_en_nan", "hsdem", hs_bad("en nan"), error=[r"hsdem en nan", not_a_number("nan")]),
    Case("hs_et_inf", "hsdem", hs_bad("et inf"), error=[r"hsdem et inf", not_a_number("inf")]),
    Case("hs_en_1e400", "hsdem", hs_bad("en 1e400"), error=[r"hsdem en 1e400", OUT_OF_RANGE]),
    Case("hs_G_inf_variable", "hsdem", INF + hs_bad("outcome merge/escape 1 G ${inf}"),
         error=[r"G \$\{inf\}", not_a_number("inf")]),
    Case("hs_G_1e400", "hsdem", hs_bad("outcome merge/escape 1 G 1e400"),
         error=[r"G 1e400", OUT_OF_RANGE]),
    Case("hs_G_zero", "hsdem", hs_bad("outcome merge/escape 1 G 0"),
         error=[r"Fix hsdem: G must be > 0, not 0"]),
    Case("hs_merge_escape_zero", "hsdem", hs_bad("outcome merge/escape 0"),
         error=[r"Fix hsdem: merge/escape F must be > 0, not 0"]),
    Case("hs_merge_escape_nan", "hsdem", hs_bad("outcome merge/escape nan"),
         error=[r"merge/escape nan", not_a_number("nan")]),
    Case("hs_collapse_huge", "hsdem", hs_bad("collapse 1e12"),
         error=[r"collapse 1e12", r"Expected integer parameter instead of '1e12'"]),
    Case("hs_collapse_negative", "hsdem", hs_bad("collapse -5"),
         error=[r"Fix hsdem: collapse must be >= 1, not -5"]),
    # coincident spheres, each overlap policy
    Case("hs_coincident", "hsdem", hs_deck(HS_COINCIDENT, steps=1),
         error=[r"Fix hsdem hs: atoms 1 and 2 overlap by 1 at step 1"]),
    Case("hs_coincident_adjust", "hsdem", hs_deck(HS_COINCIDENT, "overlap adjust", steps=10),
         check=all_of(separated(1, 2, 1.0), momentum_kept(1e-14), energy_kept(1e-14))),
    Case("hs_coincident_repel", "hsdem", hs_deck(HS_COINCIDENT, "overlap repel", steps=10),
         check=all_of(momentum_kept(1e-14), energy_kept(1e-14)),
         note="at r = 0 the pair neither approaches nor separates: they pass through"),
    Case("hs_coincident_ignore", "hsdem", hs_deck(HS_COINCIDENT, "overlap ignore", steps=10),
         check=all_of(momentum_kept(1e-14), energy_kept(1e-14))),
    Case("hs_coincident_merge", "hsdem", hs_deck(HS_COINCIDENT, "outcome merge overlap repel",
                                                 steps=10),
         check=all_of(mass_kept(), momentum_kept(1e-14), atoms_count(2)),
         note="not merged: at r = 0 they neither approach nor separate, and pass through"),
    Case("hs_coincident_at_rest_adjust", "hsdem", hs_deck(hs_atoms(
        [("0 0 0", "0 0 0", 1.0), ("0 0 0", "0 0 0", 1.0)]), "overlap adjust", steps=10),
         check=all_of(separated(1, 2, 1.0), momentum_kept(1e-14))),
    # radii
    Case("hs_zero_radius", "hsdem", hs_deck(hs_atoms([("-1 0 0", "1 0.2 0", 1.0),
                                                      ("1 0 0", "-1 0 0", 0.0)]), HS_ROUGH),
         error=[r"Fix hsdem hs: atom 2 has a radius that is not > 0", r"radius > 0"]),
    Case("hs_zero_radius_pair", "hsdem", hs_deck(hs_atoms([("-1 0 0", "1 0 0", 0.0),
                                                           ("1 0 0", "-1 0 0", 0.0)])),
         error=[r"Fix hsdem hs: atom 1 has a radius that is not > 0"]),
    Case("hs_huge_radius", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1e6),
                                                      ("5e5 0 1e6", "0 0 0", 1.0)]),
                                            box=1e7, steps=10),
         check=momentum_kept(0.0)),
    Case("hs_huge_mass_ratio", "hsdem", hs_deck(HS_TWO + "set atom 1 mass 1e300\n", HS_ROUGH),
         check=all_of(bounces(1), velocity_of(2, "vx", 3.0, 1e-12))),
    # 300 m/s
    Case("hs_impact_300", "hsdem", hs_deck(hs_atoms([("-1 0 0", "300 0 0", 1.0),
                                                     ("1 0 0", "-300 0 0", 1.0)]), dt=1e-3,
                                           skin=1.0, steps=10),
         check=all_of(bounces(1), momentum_kept(1e-14), energy_kept(1e-14))),
    Case("hs_impact_300_small_skin", "hsdem", hs_deck(hs_atoms([("-1 0 0", "300 0 0", 1.0),
                                                                ("1 0 0", "-300 0 0", 1.0)]),
                                                      dt=1e-3, skin=0.1, steps=10),
         error=[r"Fix hsdem: an atom moves 0.3 in one step; "
                r"the neighbor skin must be at least 0.6"]),
    Case("hs_impact_300_wall", "hsdem", hs_deck(hs_atoms([("0 0 1", "0 0 -300", 1.0)]),
                                                "walls floor", dt=1e-3, walls=HS_FLOOR, steps=10),
         check=all_of(bounces(1), velocity_of(1, "vz", 300.0, 1e-14))),
    # many events in one step (h long against the flights), inelastic collapse
    Case("hs_cradle_one_step", "hsdem", hs_deck(hs_atoms(
        [("-3 0 0", "1 0 0", 1.0), ("-1.5 0 0", "0 0 0", 1.0), ("0 0 0", "0 0 0", 1.0),
         ("1.5 0 0", "0 0 0", 1.0), ("3 0 0", "0 0 0", 1.0)]), dt=2.5, skin=5.0, steps=1),
         check=all_of(bounces(4), momentum_kept(1e-14), energy_kept(1e-14),
                      velocity_of(5, "vx", 1.0, 1e-14))),
    Case("hs_en0_collapse", "hsdem", hs_deck(hs_atoms(
        [("-1.2 0 0", "1 0 0", 1.0), ("0 0 0", "0 0 0", 1.0), ("1.2 0 0", "-1 0 0", 1.0)]),
        "en 0", steps=50), check=momentum_kept(1e-14)),
    Case("hs_en0_on_floor", "hsdem", hs_deck(hs_atoms([("0 0 0.6", "0 0 0", 1.0)]),
                                             "en 0 walls floor", walls=HS_FLOOR,
                                             extra="fix grav all gravity 1 vector 0 0 -1\n",
                                             steps=200),
         check=above(1, "z", 0.5 - 1e-9)),
    # spheres on hard walls' planes, axes, edges and corners
    Case("hs_on_plane", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1.0)]), "walls floor",
                                         walls=HS_FLOOR, steps=1),
         error=[r"Fix hsdem hs: atom 1 overlaps wall 1 \(plane\) of fix wall/pkd floor by 0.5"]),
    Case("hs_on_plane_repel", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 -1", 1.0)]),
                                               "overlap repel walls floor", walls=HS_FLOOR,
                                               steps=5),
         check=velocity_of(1, "vz", 1.0, 1e-14)),
    Case("hs_on_cylinder_axis", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1.0)]),
                                                 "overlap repel walls can",
                                                 walls="fix can all wall/pkd cylinder-infinite "
                                                       "origin 0 0 0 orient 0 0 1 radius 0.4\n",
                                                 steps=5), check=momentum_kept(0.0)),
    Case("hs_on_shell_centre", "hsdem", hs_deck(hs_atoms([("0 0 0", "0 0 0", 1.0)]),
                                                "overlap repel walls ball",
                                                walls="fix ball all wall/pkd shell origin 0 0 0 "
                                                      "orient 0 0 1 radius 0.4\n", steps=5),
         check=momentum_kept(0.0)),
    Case("hs_to_rectangle_edge", "hsdem", hs_deck(hs_atoms([("0.5 -0.5 0", "0 1 0", 1.0)]),
                                                  "walls plate",
                                                  walls="fix plate all wall/pkd rectangle "
                                                        "origin 0 0 0 vertex1 1 0 0 "
                                                        "vertex2 0 0 1\n",
                                                  dt=0.01, steps=50),
         check=all_of(bounces(1), energy_kept(1e-14))),
    Case("hs_to_rectangle_corner", "hsdem", hs_deck(hs_atoms([("-0.6 -0.8 0", "0.6 0.8 0", 1.0)]),
                                                    "walls plate",
                                                    walls="fix plate all wall/pkd rectangle origin "
                                                          "0 0 0 vertex1 1 0 0 vertex2 0 1 0\n",
                                                    steps=100),
         check=all_of(bounces(1), energy_kept(1e-14))),
    Case("hs_touching_at_rest", "hsdem", hs_deck(hs_atoms([("-0.5 0 0", "0 0 0", 1.0),
                                                           ("0.5 0 0", "0 0 0", 1.0)])),
         check=unmoved()),
    Case("hs_grazing", "hsdem", hs_deck(hs_atoms([("-1 0 0", "1 0 0", 1.0),
                                                  ("1 1 0", "-1 0 0", 1.0)]), "en 1 et -1"),
         check=all_of(momentum_kept(1e-14), energy_kept(1e-14)),
         note="impact parameter exactly the contact distance: u_n = 0"),
    # not finite velocities
    Case("hs_nan_velocity", "hsdem", hs_deck(HS_TWO, extra=NAN_ATOM + "set atom 1 vx v_nan\n"),
         error=[r"Fix hsdem hs: atom 1 has a position or velocity that is not finite"]),
    Case("hs_inf_velocity", "hsdem", hs_deck(HS_TWO, extra=INF_ATOM + "set atom 2 vy v_infa\n"),
         error=[r"Fix hsdem hs: atom 2 has a position or velocity that is not finite"]),
    # N = 0 and 1; 2 ranks
    Case("hs_no_atoms", "hsdem", hs_deck("", steps=10), check=atoms_count(0)),
    Case("hs_one_atom", "hsdem", hs_deck(hs_atoms([("0 0 0", "0.1 0 0", 1.0)]), steps=10),
         check=momentum_kept(0.0)),
    Case("hs_impact_300_2ranks", "hsdem", hs_deck(hs_atoms([("-1 0.1 0", "300 0 0", 1.0),
                                                            ("1 -0.1 0", "-300 0 0", 1.0)]),
                                                  HS_ROUGH, dt=1e-3, steps=10),
         check=all_of(bounces(1), momentum_kept(1e-14)), nprocs=2),
    Case("hs_G_huge_merge", "hsdem", hs_deck(HS_TWO, "outcome merge/escape 1 G 1e300"),
         check=all_of(mass_kept(), momentum_kept(1e-14), atoms_count(1))),
]


if __name__ == "__main__":
    stress_battery.main("hsdem", HSDEM_CASES)
