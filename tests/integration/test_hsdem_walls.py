"""fix hsdem's hard walls (fix wall/pkd named by its walls keyword): a still, a moving and a
wall-material plane; the faces of a disk, a rectangle and a triangle and the insides of
cylinders and a shell, against the analytic contact and rebound, on 1 and 2 ranks.
"""

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
from hsdem_decks import DUMP, HEAD, final_rows  # noqa: E402

WALL_DECK = HEAD.format(boundary="f f f", lo=-5, hi=5) + """\
create_atoms 1 single 0.3 -0.2 1.0
set group all diameter 0.5
set group all mass 2.0
velocity all set 0.4 0.1 -2.0
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix floor all wall/pkd plane origin 0 0 0 orient 0 0 1 {motion} {material}
fix hs all hsdem en {en} walls floor
timestep 0.01
run 100
print "PKD walls $(f_hs[2])"
""" + DUMP.format(name="final")


def test_hard_walls():
    """A sphere (radius 0.25) hits a plane wall: the normal velocity relative to the wall is
    reversed and scaled by en (the wall's own en when it gives one), the tangential part kept
    (smooth, et = 1); the contact time and final position follow from straight flights. Same
    for a wall moving at w toward the sphere: v_n' = w + en (w - v_n)."""
    notes = []
    for name, motion, material, en, w in (("still", "", "", 0.8, 0.0),
                                         ("wall_en", "", "en 0.5", 0.9, 0.0),
                                         ("moving", "velocity 0 0 0.3", "", 0.7, 0.3)):
        r = pkdtest.run(WALL_DECK.format(motion=motion, material=material, en=en),
                        f"hsdem/wall_{name}")
        e = 0.5 if material else en
        assert r["walls"] == 1, f"{name}: {r['walls']} wall collisions"
        a = final_rows(r)[1]
        vz = w + e * (w - (-2.0))
        assert np.abs(a["v"] - np.array([0.4, 0.1, vz])).max() < 1e-12, (name, a["v"], vz)
        # contact when z - 0.25 = w t: 1.0 - 2 t - 0.25 = w t
        tc = 0.75 / (2.0 + w)
        z = 1.0 - 2.0 * tc + vz * (1.0 - tc)
        assert abs(a["x"][2] - z) < 1e-9, (name, a["x"][2], z)
        notes.append(f"{name}: vz {a['v'][2]:.4f}")
    return ", ".join(notes)


# ---- hard walls other than planes ------------------------------------------------------

CURVED_WALL_DECK = HEAD.format(boundary="f f f", lo=-3, hi=3).replace(
    "comm_modify vel yes", "processors {nprocs} 1 1\ncomm_modify vel yes") + """\
create_atoms 1 single {x0[0]!r} {x0[1]!r} {x0[2]!r}
set group all diameter 0.5
set group all mass 2.0
velocity all set {v0[0]!r} {v0[1]!r} {v0[2]!r}
neighbor 0.5 bin
neigh_modify delay 0 every 1 check yes
fix w all wall/pkd {wall}
fix hs all hsdem en 0.7 walls w log events.log
timestep 0.01
run {steps}
print "PKD walls $(f_hs[2])"
""" + DUMP.format(name="final")

# wall, its axis projection (None: a flat face z = 0 hit from above), start, velocity
CURVED_WALLS = [
    ("disk", "disk origin 0.4 0 0 orient 0 0 1 radius 1.0", None),
    ("rectangle", "rectangle origin -1 -1 0 vertex1 2 0 0 vertex2 0 2 0", None),
    ("triangle", "triangle origin -1 -1 0 vertex1 3 0 0 vertex2 0 3 0", None),
    ("cylinder-infinite", "cylinder-infinite origin 0 0 0 orient 0 0 1 radius 1.0", "axis"),
    ("cylinder-finite", "cylinder-finite origin 0 0 0 orient 0 0 1 radius 1.0 length 2.0", "axis"),
    ("shell", "shell origin 0 0 0 orient 0 0 1 radius 1.0 open-angle 0", "centre"),
]


def curved_wall_bounce(kind, R=0.25, en=0.7):
    """The analytic first contact and rebound for CURVED_WALLS: flat faces (z = 0, from above)
    and the inside of a cylinder (axis z, radius 1) or a sphere (radius 1) about the origin:
    contact time t from |P (x0 + v t)| = 1 - R, normal n = P x / |P x| (P: the projection
    normal to the axis, or none for the shell), v' = v - (1 + en)(v.n) n (smooth: et = 1)."""
    if kind is None:
        x0, v0 = np.array([-0.3, 0.1, 1.0]), np.array([0.5, 0.0, -2.0])
        t = (x0[2] - R) / -v0[2]
        n = np.array([0.0, 0.0, 1.0])
    else:
        x0, v0 = np.array([-0.3, 0.1, 0.0]), np.array([1.5, 0.4, 0.3 if kind == "axis" else 0.6])
        P = np.diag([1.0, 1.0, 0.0 if kind == "axis" else 1.0])
        a, b, c = (P @ v0).dot(P @ v0), (P @ x0).dot(P @ v0), (P @ x0).dot(P @ x0) - (1 - R) ** 2
        t = (-b + math.sqrt(b * b - a * c)) / a
        n = P @ (x0 + v0 * t)
        n /= np.linalg.norm(n)
    v1 = v0 - (1 + en) * v0.dot(n) * n
    return x0, v0, t, x0 + v0 * t, v1, abs(v0.dot(n))


def test_hard_curved_walls():
    """A sphere (radius 0.25, en 0.7, smooth) bounces once off each wall type fix hsdem takes
    besides a still plane: the face of a disk, a rectangle and a triangle, and the inside of an
    infinite and a finite cylinder and of a closed shell, which are found by conservative
    advancement (docs/fix_wall_pkd.md: never past the contact; the gap left is below 1e-9 of
    the radius, so the contact comes at most 2.5e-10 / v_n = 1.7e-10 early). Against the
    analytic contact (curved_wall_bounce): the event log's time within 3e-10 and its normal
    speed to 1e-8 (the log prints 9 digits); the final velocity and position (straight flights
    before and after) to 1e-9 (a contact 1.7e-10 early turns the normal by ~3e-10 and shifts
    the flight by ~5e-10). Measured: time 3.5e-12 (faces) to 1.3e-11 (cylinders), velocity
    0 to 1.3e-11, position 9e-12 to 2.7e-11. On 1 and 2 ranks (the box split at x = 0, which
    the sphere crosses before or after the contact): the same. With the advancement's gap
    tolerance 1e4 times larger the disk's position is off by 1.35e-8."""
    worst = 0.0
    for name, wall, kind in CURVED_WALLS:
        x0, v0, tc, xc, v1, vn = curved_wall_bounce(kind)
        steps = int(math.ceil((tc + 0.25) / 0.01))
        T = 0.01 * steps
        for nprocs in (1, 2):
            r = pkdtest.run(CURVED_WALL_DECK.format(nprocs=nprocs, x0=x0.tolist(), v0=v0.tolist(),
                                                    wall=wall, steps=steps),
                            f"hsdem/curved_{name}_np{nprocs}", nprocs=nprocs)
            what = f"{name}, {nprocs} rank(s)"
            assert r["walls"] == 1, f"{what}: {r['walls']} wall collisions"
            events = [l.split() for l in (r.workdir / "events.log").read_text().splitlines()
                      if not l.startswith("#")]
            assert len(events) == 1 and events[0][2] == "wall", f"{what}: events {events}"
            t_log, speed = float(events[0][1]), float(events[0][5])
            a = final_rows(r)[1]
            errors = {"contact time": abs(t_log - tc) / 3e-10, "normal speed": abs(speed - vn) / 1e-8,
                      "velocity": np.abs(a["v"] - v1).max() / 1e-9,
                      "position": np.abs(a["x"] - (xc + v1 * (T - tc))).max() / 1e-9}
            for q, e in errors.items():
                assert e <= 1.0, f"{what}: {q} off by {e:.3g} of its tolerance"
            worst = max(worst, abs(t_log - tc))
    return f"6 wall types on 1 and 2 ranks; largest contact time error {worst:.2g}"


if __name__ == "__main__":
    pkdtest.main([test_hard_walls, test_hard_curved_walls])
