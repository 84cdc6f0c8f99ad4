"""Stress battery (stress_battery.py) of fix wall/pkd: one sphere of diameter 1 against
each wall type, values not finite, zero or degenerate, spheres on planes, axes, edges,
corners, rims and poles.
"""

import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import stress_battery  # noqa: E402
from stress_battery import (  # noqa: E402
    NAN_ATOM, SI_MASS, Case, above, all_of, dump, not_a_number, velocity_of)

# checks of this style's finite runs (stress_battery.py holds the shared ones)


def pushed_along(atom, direction, tol=1e-9):
    """The atom moves away along `direction` (a unit vector): its velocity is parallel to it."""
    def check(r, before, after):
        a = after[atom]
        v = (a["vx"], a["vy"], a["vz"])
        speed = pkdtest.norm(v)
        assert speed > 0.0, f"atom {atom} was not pushed: v = {v}"
        along = pkdtest.dot(v, direction) / speed
        assert along > 1.0 - tol, f"atom {atom} pushed along {v}, not {direction}"
        return f"pushed along {direction}"
    check.what = f"pushed along {tuple(direction)}"
    return check


def pushed_off(atom):
    """The atom was pushed: a finite, non-zero velocity (its direction is the wall's choice)."""
    def check(r, before, after):
        a = after[atom]
        speed = pkdtest.norm((a["vx"], a["vy"], a["vz"]))
        assert speed > 0.0, f"atom {atom} was not pushed"
        return f"pushed off at {speed:.3g}"
    check.what = f"atom {atom} pushed off (a finite normal)"
    return check


# --------------------------------------------------------------------------------------------
# fix wall/pkd: one sphere of diameter 1, density 1 (m = pi/6), kn 1e4 (lj units); against a
# wall mu = m: tau = pi sqrt(m / kn) = 0.0227; h = 4e-4 (tau/57)

W_MASS = math.pi / 6.0
W_TAU = math.pi * math.sqrt(W_MASS / 1.0e4)


def w_deck(wall, pos="0 0 0.6", vel="0 0 -1", style="", coeff="", dt=4e-4, steps=400,
           extra="", units="lj", box=3, diam=1.0, density=1.0):
    return (f"units {units}\natom_style sphere\natom_modify map array\nboundary f f f\n"
            f"comm_modify vel yes\nregion box block {-box} {box} {-box} {box} {-box} {box}\n"
            f"create_box 1 box\ncreate_atoms 1 single {pos}\n"
            f"set atom 1 diameter {diam!r} density {density!r}\nvelocity all set {vel}\n"
            f"pair_style ssdem {style}\npair_coeff * * kn {1e8 if units == 'si' else 1e4} {coeff}\n"
            f"fix move all nve/sphere\n{extra}fix w all wall/pkd {wall}\ntimestep {dt!r}\n"
            f"thermo_style custom step atoms ke f_w[3] f_w[7]\nthermo 100\n{dump('init')}"
            f"run {steps}\n{dump('final')}")


PLANE = "plane origin 0 0 0 orient 0 0 1"
LOOSE = "overlap/warn 1 overlap/error 1"    # a centre on a surface overlaps by the radius

WALL_FILES = {"nan.walls": "wall\ntype disk\norigin 0 0 0\norient 0 0 1\nradius nan\n"}

WALL_CASES = [
    # values that are not numbers or not finite, in each kind of keyword
    Case("w_origin_nan", "wall", w_deck("plane origin nan 0 0 orient 0 0 1"),
         error=[r"Fix wall/pkd: value of origin is not a number: nan"]),
    Case("w_orient_inf", "wall", w_deck("plane origin 0 0 0 orient 0 0 inf"),
         error=[r"Fix wall/pkd: value of orient is not a number: inf"]),
    Case("w_radius_1e400", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 1e400"),
         error=[r"Fix wall/pkd: value of radius is not a number: 1e400"]),
    Case("w_vertex_inf", "wall", w_deck("rectangle origin 0 0 0 vertex1 inf 0 0 vertex2 0 1 0"),
         error=[r"Fix wall/pkd: value of vertex1 is not a number: inf"]),
    Case("w_velocity_nan", "wall", w_deck(PLANE + " velocity 0 nan 0"),
         error=[r"Fix wall/pkd: value of velocity is not a number: nan"]),
    Case("w_osc_ampl_inf", "wall", w_deck(PLANE + " osc-ampl inf osc-freq 1"),
         error=[r"Fix wall/pkd: value of osc-ampl is not a number: inf"]),
    Case("w_osc_freq_nan", "wall", w_deck(PLANE + " osc-ampl 0.1 osc-freq nan"),
         error=[r"Fix wall/pkd: value of osc-freq is not a number: nan"]),
    Case("w_osc_phase_1e400", "wall", w_deck(PLANE + " osc-ampl 0.1 osc-freq 1 osc-phase 1e400"),
         error=[r"Fix wall/pkd: value of osc-phase is not a number: 1e400"]),
    Case("w_ang_speed_inf", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                           "radius 2 ang-speed inf"),
         error=[r"Fix wall/pkd: value of ang-speed is not a number: inf"]),
    Case("w_kn_inf", "wall", w_deck(PLANE + " kn inf"),
         error=[r"Fix wall/pkd: value of kn is not a number: inf"]),
    Case("w_en_1e400", "wall", w_deck(PLANE + " en 1e400"),
         error=[r"Fix wall/pkd: value of en is not a number: 1e400"]),
    Case("w_open_angle_nan", "wall", w_deck("shell origin 0 0 0 orient 0 0 1 radius 2 "
                                            "open-angle nan"),
         error=[r"Fix wall/pkd: value of open-angle is not a number: nan"]),
    Case("w_taper_nan", "wall", w_deck("cylinder-finite origin 0 0 0 orient 0 0 1 radius 2 "
                                       "length 2 taper nan"),
         error=[r"Fix wall/pkd: value of taper is not a number: nan"]),
    Case("w_transparency_nan", "wall", w_deck(PLANE + " transparency nan"),
         error=[r"Fix wall/pkd: value of transparency is not a number: nan"]),
    Case("w_file_radius_nan", "wall", w_deck("file nan.walls"), files=WALL_FILES,
         error=[r"Fix wall/pkd: nan\.walls:5: value of radius is not a number: nan"]),
    # zero, negative and degenerate values
    Case("w_disk_radius_zero", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 0"),
         error=[r"Fix wall/pkd: disk: radius must be > 0, not 0"]),
    Case("w_cylinder_radius_zero", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                                  "radius 0"),
         error=[r"Fix wall/pkd: cylinder-infinite: radius must be > 0, not 0"]),
    Case("w_length_zero", "wall", w_deck("cylinder-finite origin 0 0 0 orient 0 0 1 radius 2 "
                                         "length 0"),
         error=[r"Fix wall/pkd: cylinder-finite: length must be > 0, not 0"]),
    Case("w_hole_negative", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 1 "
                                           "hole-radius -0.1"),
         error=[r"Fix wall/pkd: disk: hole-radius must lie in \[0, radius\), "
                r"not -0\.1 \(radius 1\)"]),
    Case("w_osc_freq_zero", "wall", w_deck(PLANE + " osc-ampl 0.1 osc-freq 0"),
         error=[r"Fix wall/pkd: osc-ampl needs osc-freq > 0", r"osc-freq 0$"]),
    Case("w_kn_zero", "wall", w_deck(PLANE + " kn 0"),
         error=[r"Fix wall/pkd: kn: kn must be > 0, not 0"]),
    Case("w_et_zero", "wall", w_deck(PLANE + " et 0"),
         error=[r"Fix wall/pkd: et: et must lie in \(0,1\], not 0"]),
    Case("w_mur_negative", "wall", w_deck(PLANE + " mur -1"),
         error=[r"Fix wall/pkd: mur: mur must be >= 0, not -1"]),
    Case("w_rectangle_zero_edge", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 "
                                                 "vertex2 0 0 0"),
         error=[r"Fix wall/pkd: rectangle: vertex1 and vertex2 must be nonzero vectors"]),
    Case("w_stl_scale_inf", "wall", w_deck("stl tri.stl scale inf"), files={
        "tri.stl": "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
                   "vertex 0 1 0\nendloop\nendfacet\nendsolid t\n"},
         error=[not_a_number("inf"),
                r"wall/pkd stl tri\.stl scale inf"]),
    # an orient too small or too large to square: made unit all the same (or refused)
    Case("w_orient_tiny", "wall", w_deck("plane origin 0 0 0 orient 0 0 1e-200"),
         check=all_of(pushed_along(1, (0.0, 0.0, 1.0)), velocity_of(1, "vz", 1.0, 1e-3))),
    Case("w_orient_huge", "wall", w_deck("plane origin 0 0 0 orient 0 0 1e200"),
         check=all_of(pushed_along(1, (0.0, 0.0, 1.0)), velocity_of(1, "vz", 1.0, 1e-3))),
    Case("w_osc_vec_tiny", "wall", w_deck(PLANE + " osc-ampl 0.01 osc-freq 1 osc-vec 0 0 1e-200"),
         check=velocity_of(1, "vz", 1.0991054365141364, 1e-15),
         note="made unit: the rebound off the moving floor is osc-vec 0 0 1's, 1.0991054365141364"),
    # particles on planes, axes, edges, corners, rims and poles
    Case("w_on_plane", "wall", w_deck(PLANE, pos="0 0 0", vel="0 0 0", steps=1),
         error=[r"atom 1 overlaps wall 1 \(plane\) of fix wall/pkd w", r"overlap/error"]),
    Case("w_on_plane_loose", "wall", w_deck(PLANE, pos="0 0 0", vel="0 0 0", style=LOOSE,
                                            steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0)), note="a centre on the plane: orient"),
    Case("w_on_cylinder_axis", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                              "radius 0.4", pos="0 0 0", vel="0 0 0", steps=1),
         check=all_of(pushed_off(1), velocity_of(1, "vz", 0.0, 0.0)),
         note="on the axis: a fixed direction normal to orient"),
    Case("w_on_finite_cylinder_axis", "wall", w_deck("cylinder-finite origin 0 0 0 orient 1 1 0 "
                                                     "radius 0.4 length 2", pos="0 0 0",
                                                     vel="0 0 0", steps=1),
         check=pushed_off(1)),
    Case("w_on_shell_centre", "wall", w_deck("shell origin 0 0 0 orient 0 0 1 radius 0.4",
                                             pos="0 0 0", vel="0 0 0", steps=1),
         check=pushed_off(1), note="the shell's centre: its pole's direction"),
    Case("w_on_shell_pole", "wall", w_deck("shell origin 0 0 0 orient 0 0 1 radius 2 "
                                           "open-angle 90", pos="0 0 -2", vel="0 0 0",
                                           style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, -1.0)), note="on a curved surface: its outward normal"),
    Case("w_on_rectangle_edge", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 vertex2 0 1 0",
                                               pos="0.5 0 0", vel="0 0 0", style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_on_rectangle_corner", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 "
                                                 "vertex2 0 1 0", pos="1 1 0", vel="0 0 0",
                                                 style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_beside_rectangle_corner", "wall", w_deck("rectangle origin 0 0 0 vertex1 1 0 0 "
                                                     "vertex2 0 1 0", pos="1.3 1.4 0",
                                                     vel="0 0 0", steps=1),
         check=pushed_along(1, (0.6, 0.8, 0.0)), note="in the plane beyond the corner"),
    Case("w_on_triangle_vertex", "wall", w_deck("triangle origin 0 0 0 vertex1 1 0 0 "
                                                "vertex2 0 1 0", pos="0 1 0", vel="0 0 0",
                                                style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_on_disk_rim", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 1", pos="1 0 0",
                                         vel="0 0 0", style=LOOSE, steps=1),
         check=pushed_along(1, (0.0, 0.0, 1.0))),
    Case("w_on_hole_centre", "wall", w_deck("disk origin 0 0 0 orient 0 0 1 radius 2 "
                                            "hole-radius 0.4", pos="0 0 0", vel="0 0 0",
                                            steps=1),
         check=all_of(pushed_off(1), velocity_of(1, "vz", 0.0, 0.0)),
         note="the hole's centre: equidistant from its whole rim"),
    # 300 m/s onto a floor (si, 1 cm sphere, kn 1e8): a finite bounce at en 0.5
    Case("w_impact_300", "wall", w_deck(PLANE, pos="0 0 0.0055", vel="0 0 -300",
                                        coeff="en 0.5", units="si", box=0.1,
                                        dt=pkdtest.contact_time(1e8, 0.5, SI_MASS) / 50,
                                        steps=300, diam=0.01, density=2500),
         check=velocity_of(1, "vz", 150.0, 0.01)),
    # huge radius, huge and tiny stiffness, huge speed of the wall
    Case("w_huge_cylinder", "wall", w_deck("cylinder-infinite origin 0 0 0 orient 0 0 1 "
                                           "radius 1e8", pos="99999999.4 0 0", vel="1 0 0")
         .replace("region box block -3 3", "region box block 99999990 100000010"),
         check=velocity_of(1, "vx", -1.0, 1e-3)),
    Case("w_huge_sphere", "wall", w_deck(PLANE, pos="0 0 500000.05", vel="0 0 -1", diam=1e6,
                                         density=1.0 / (math.pi / 6.0 * 1e18), box=1e7),
         check=velocity_of(1, "vz", 1.0, 1e-3), note="radius 5e5, mass 1: an elastic bounce"),
    Case("w_ang_speed_huge", "wall", w_deck("rectangle origin -1 -1 0 vertex1 2 0 0 vertex2 0 2 0 "
                                            "ang-speed 1e300", steps=10),
         warn=[r"Pair style ssdem: the fastest sphere .* v_wall = [0-9.]+e\+300"],
         note="a rectangle spun at 1e300 rad/s: its corners' speed warns"),
    Case("w_kn_tiny", "wall", w_deck(PLANE + " kn 1e-300", steps=1000),
         error=[r"atom 1 overlaps wall 1 \(plane\) of fix wall/pkd w", r"overlap/error"]),
    Case("w_kn_huge", "wall", w_deck(PLANE + " kn 1e300"),
         error=[r"Fix wall/pkd w: timestep \S+ exceeds tau/5", r"kn 1e\+300"]),
    Case("w_osc_freq_huge", "wall", w_deck(PLANE + " osc-ampl 1e-3 osc-freq 1e12", steps=10),
         warn=[r"Pair style ssdem: the fastest sphere .* v_wall = 6.28\d*e\+09"]),
    Case("w_zero_radius_point", "wall", w_deck(PLANE, pos="0 0 0.2", diam=0.0, steps=1000)
         .replace("nve/sphere", "nve"),
         check=all_of(velocity_of(1, "vz", -1.0, 0.0), above(1, "z", -0.2 - 1e-12)),
         note="a point (radius 0) touches no wall: it passes through"),
    Case("w_nan_velocity", "wall", w_deck(PLANE, extra=NAN_ATOM + "set atom 1 vz v_nan\n"),
         error=[r"Pair style ssdem: atom 1 has a velocity or spin that is not finite"]),
]


if __name__ == "__main__":
    stress_battery.main("wall", WALL_CASES)
