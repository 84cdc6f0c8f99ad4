"""fix hsdem's outcome merge and merge/escape in real decks: what a merge conserves, the escape
speed's threshold, merged-away atoms' slots refilled by migrating atoms, bodies grown by
merges meeting others across ranks and periodic faces, within the step of the merge.
"""

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
from hsdem_decks import DUMP, HEAD, event_rows, final_rows, two_body_deck  # noqa: E402

def merge_deck(outcome, speed, spin=0.0, G="G 1.0"):
    return two_body_deck([(np.array([-1.0, 0.05, 0.0]), np.array([speed, 0.0, 0.0]),
                           np.array([0.0, 0.0, spin]), 1.0, 0.5),
                          (np.array([1.0, -0.05, 0.0]), np.array([-speed, 0.1, 0.0]),
                           np.array([0.2, 0.0, 0.0]), 2.0, 0.6)],
                         0.5, 0.5, 100, 0.02, f"outcome {outcome} {G}")


def test_merge_conserves():
    r = pkdtest.run(merge_deck("merge", 0.5), "hsdem/merge")
    assert r["natoms"] == 1 and r["merges"] == 1, (r["natoms"], r["merges"])
    a = final_rows(r)
    (k, s), = a.items()
    assert k == 1, f"the merged atom keeps the lower ID, not {k}"
    m1, m2 = 1.0, 2.0
    pkdtest.assert_close(s["m"], 3.0, 1e-15, "merged mass")
    pkdtest.assert_close(s["R"], (0.5**3 + 0.6**3) ** (1 / 3), 1e-14, "merged radius (volume)")
    P0 = m1 * np.array([0.5, 0, 0]) + m2 * np.array([-0.5, 0.1, 0])
    assert np.abs(s["m"] * s["v"] - P0).max() < 1e-14, f"momentum {s['m'] * s['v']} vs {P0}"
    # angular momentum about the origin: orbital of both + spins, against the merged body's
    T = 2.0
    x1 = np.array([-1.0, 0.05, 0.0]) + T * np.array([0.5, 0, 0])
    x2 = np.array([1.0, -0.05, 0.0]) + T * np.array([-0.5, 0.1, 0])
    L0 = (m1 * np.cross(x1, [0.5, 0, 0]) + m2 * np.cross(x2, [-0.5, 0.1, 0]) +
          0.4 * m2 * 0.36 * np.array([0.2, 0, 0]))
    L1 = s["m"] * np.cross(s["x"], s["v"]) + 0.4 * s["m"] * s["R"] ** 2 * s["w"]
    assert np.abs(L1 - L0).max() < 1e-13, f"angular momentum {L1} vs {L0}"
    return "mass, momentum, angular momentum conserved; volume radius"


def test_merge_escape_threshold():
    """merge/escape 1: v_esc = sqrt(2 G M / (R1 + R2)) = sqrt(6 / 1.1) = 2.335 for G = 1; the
    impact speed here is |v2 - v1| = sqrt((2s)^2 + 0.01). Below: merge; above: bounce. A merged
    spin above sqrt(G M / R^3) also bounces."""
    vesc = math.sqrt(2 * 1.0 * 3.0 / 1.1)
    s_below = 0.5 * math.sqrt((0.97 * vesc) ** 2 - 0.01)
    s_above = 0.5 * math.sqrt((1.03 * vesc) ** 2 - 0.01)
    below = pkdtest.run(merge_deck("merge/escape 1.0", s_below), "hsdem/escape_below")
    above = pkdtest.run(merge_deck("merge/escape 1.0", s_above), "hsdem/escape_above")
    assert below["merges"] == 1 and below["natoms"] == 1, below.values
    assert above["merges"] == 0 and above["natoms"] == 2, above.values
    spinning = pkdtest.run(merge_deck("merge/escape 1.0", 0.3 * vesc, spin=40.0),
                           "hsdem/escape_spin")
    assert spinning["merges"] == 0 and spinning["natoms"] == 2, spinning.values
    return f"v_esc {vesc:.4f}: 0.97 v_esc merges, 1.03 v_esc bounces, fast spin bounces"


# Two ranks split at x = 0. On rank 1, pair A (tags 1 and 4) merges in step 1: tag 4, the rank's
# last local atom, dies and its slot is freed; in the same step atom 5 crosses from rank 0 and
# lands in that slot. Pair B (tags 2 and 3) merges in step 10, which deletes rank 1's dead atoms
# again. (Before the fix the arriving atom took the freed slot's stale 'dead' flag and was
# deleted with pair B's: 2 atoms, mass 4 and x momentum 0 were left on 2 ranks.)
MIGRATE_DECK = HEAD.format(boundary="m m m", lo=-2, hi=2).replace(
    "comm_modify vel yes", "processors {nx} 1 1\ncomm_modify vel yes") + """\
create_atoms 1 single 1.0 0.5 0.0
create_atoms 1 single 1.0 -0.5 0.0
create_atoms 1 single 1.12 -0.5 0.0
create_atoms 1 single 1.105 0.5 0.0
create_atoms 1 single -0.003 0.0 0.5
set group all diameter 0.1
set group all mass 1.0
group A1 id 1
group B1 id 2
group B2 id 3
group A2 id 4
group C id 5
velocity A1 set 0.5 0 0
velocity A2 set -0.5 0 0
velocity B1 set 0.1 0 0
velocity B2 set -0.1 0 0
velocity C set 1.0 0.01 0
neighbor 0.1 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem outcome merge
timestep 0.01
run 20
print "PKD merges $(f_hs[3])"
print "PKD atoms $(atoms)"
""" + DUMP.format(name="final")

# A ring of 1000 planetesimals around a central mass (examples/planetesimals without
# self-gravity), read from one data file so that 1 and 2 ranks start from the same bodies.
RING_MAKE = HEAD.format(boundary="m m m", lo=-1.3, hi=1.3) + """\
region outer cylinder z 0 0 1.1 -0.002 0.002 side in
region inner cylinder z 0 0 0.9 -0.002 0.002 side out
region ring intersect 2 outer inner
create_atoms 1 random 1000 7243 ring overlap 0.015 maxtry 100
set group all diameter 0.01
set group all mass 1e-6
variable rc atom sqrt(x*x+y*y)
variable vk atom sqrt(1.0/v_rc)
variable vx0 atom -v_vk*y/v_rc+normal(0.0,0.002,7244)
variable vy0 atom v_vk*x/v_rc+normal(0.0,0.002,7245)
variable vz0 atom normal(0.0,0.001,7246)
set group all vx v_vx0
set group all vy v_vy0
set group all vz v_vz0
write_data {data}
"""

RING_RUN = """\
units lj
atom_style sphere
atom_modify map array
boundary m m m
comm_modify vel yes
read_data {data}
variable r3 atom (x*x+y*y+z*z)^1.5
variable fx atom -mass*x/v_r3
variable fy atom -mass*y/v_r3
variable fz atom -mass*z/v_r3
fix sun all addforce v_fx v_fy v_fz
neighbor 0.1 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem en 0.5 outcome merge/escape 1.0 G 1.0 overlap repel
timestep 0.01
compute wz all property/atom omegaz
variable lz atom mass*(x*vy-y*vx)+0.4*mass*radius*radius*c_wz
compute lz all reduce sum v_lz
run 0 post no
print "PKD mass0 $(mass(all):%.17g)"
print "PKD lz0 $(c_lz:%.17g)"
run 300
print "PKD merges $(f_hs[3])"
print "PKD atoms $(atoms)"
print "PKD mass $(mass(all):%.17g)"
print "PKD lz $(c_lz:%.17g)"
"""


def test_merges_with_migrating_atoms_on_two_ranks():
    """Merged-away atoms leave free slots that atoms migrating from the other rank fill: those
    must arrive alive. A deterministic 5-atom deck (MIGRATE_DECK): on 1 and 2 ranks 2 merges,
    3 atoms left, mass and momentum kept exactly. And a merging ring of 1000 bodies around a
    central mass over 300 steps, on 1 and 2 ranks from the same data file: the same merges,
    bodies = 1000 - merges, mass and L_z kept to round-off."""
    for nprocs in (1, 2):
        r = pkdtest.run(MIGRATE_DECK.format(nx=nprocs), f"hsdem/migrate_np{nprocs}",
                        nprocs=nprocs)
        rows = final_rows(r)
        assert r["merges"] == 2, f"np {nprocs}: {r['merges']} merges, expected 2"
        assert r["atoms"] == 5 - r["merges"] and len(rows) == 3, \
            f"np {nprocs}: {r['atoms']} atoms ({len(rows)} dumped) after 2 merges of 5"
        mass = sum(a["m"] for a in rows.values())
        p = sum(a["m"] * a["v"] for a in rows.values())
        pkdtest.assert_close(mass, 5.0, 1e-14, f"np {nprocs}: total mass")
        assert np.abs(p - np.array([1.0, 0.01, 0.0])).max() < 1e-14, f"np {nprocs}: momentum {p}"
    data = pkdtest.WORK / "hsdem" / "ring1000.data"
    data.parent.mkdir(parents=True, exist_ok=True)
    pkdtest.run(RING_MAKE.format(data=data), "hsdem/ring_data")
    ring = {}
    for nprocs in (1, 2):
        r = pkdtest.run(RING_RUN.format(data=data), f"hsdem/ring_np{nprocs}", nprocs=nprocs)
        assert r["atoms"] == 1000 - r["merges"], \
            f"ring np {nprocs}: {r['atoms']} bodies after {r['merges']} merges of 1000"
        pkdtest.assert_close(r["mass"], r["mass0"], 1e-13, f"ring np {nprocs}: total mass")
        pkdtest.assert_close(r["lz"], r["lz0"], 1e-12, f"ring np {nprocs}: L_z")
        ring[nprocs] = r
    assert ring[1]["merges"] > 50, f"only {ring[1]['merges']} merges in the ring"
    assert ring[1]["merges"] == ring[2]["merges"], \
        f"ring: {ring[1]['merges']} merges on 1 rank, {ring[2]['merges']} on 2"
    return (f"5 atoms: 2 merges, 3 left on 1 and 2 ranks; ring: {int(ring[1]['merges'])} merges "
            f"in 300 steps on 1 and 2 ranks")


# Two clusters of 27 spheres (radius 0.1, a 3x3x3 lattice of spacing 0.25) collapse onto their
# centres (velocity V0 - (x - c)) and merge into one body each, of radius 0.1 * 27^(1/3) = 0.3,
# three times the radius the ghost cutoff was set for at init (2 x 0.1 + 2 skin = 0.26). The two
# grown bodies then meet head on at |c_P - c_Q| = 0.6: through the face between 2 ranks, or
# through a periodic face, each 0.3 from it, beyond the other side's ghosts unless the cutoff
# follows the grown radius.
def clusters_deck(boundary, nprocs, centres, drift, steps):
    lines = [HEAD.format(boundary=f"{boundary} f f", lo=-2, hi=2).replace(
        "comm_modify vel yes", f"processors {nprocs} 1 1\ncomm_modify vel yes")]
    for c in centres:
        for i in (-1, 0, 1):
            for j in (-1, 0, 1):
                for k in (-1, 0, 1):
                    lines.append(f"create_atoms 1 single {c + 0.25 * i!r} {0.25 * j!r} {0.25 * k!r}\n")
    lines.append("set group all diameter 0.2\nset group all mass 1.0\ngroup P id 1:27\ngroup Q id 28:54\n")
    for g, c, v in (("P", centres[0], drift[0]), ("Q", centres[1], drift[1])):
        lines.append(f"variable vx{g} atom {v!r}-(x-({c!r}))\nvariable vy{g} atom -y\n"
                     f"variable vz{g} atom -z\nvelocity {g} set v_vx{g} v_vy{g} v_vz{g}\n")
    lines.append("neighbor 0.03 bin\nneigh_modify delay 0 every 1 check yes\n"
                 "fix hs all hsdem outcome merge overlap repel log events.log\ntimestep 0.01\n"
                 f"run {steps}\n"
                 'print "PKD merges $(f_hs[3])"\nprint "PKD overlaps $(f_hs[4])"\n'
                 'print "PKD atoms $(atoms)"\n' + DUMP.format(name="final"))
    return "".join(lines)


def test_grown_bodies_meet_across_ranks_and_periodic_faces():
    """Bodies grown by merges past the radius the ghost cutoff was set for at init still meet
    other bodies held by another rank or seen through a periodic face: the two grown bodies of
    clusters_deck merge at the analytic time (|c_P - c_Q| - 2 R) / (2 V0), on 1 and 2 ranks, open
    and periodic, with no overlap found on the way (before the fix: 2.49 instead of 2.40 on 2
    ranks, 1.50 instead of 1.40 through the periodic face on 1 rank, met as overlaps)."""
    R = 0.1 * 27 ** (1 / 3)
    notes = []
    for name, boundary, centres, drift, steps in (("open", "f", (-1.5, 1.5), (0.5, -0.5), 260),
                                                  ("periodic", "p", (-1.0, 1.0), (-0.5, 0.5), 160)):
        gap = 3.0 if boundary == "f" else 2.0    # between the centres, through the face
        t_meet = (gap - 2 * R) / 1.0
        sequences = {}
        for nprocs in (1, 2):
            r = pkdtest.run(clusters_deck(boundary, nprocs, centres, drift, steps),
                            f"hsdem/grown_{name}_np{nprocs}", nprocs=nprocs)
            what = f"{name} np {nprocs}"
            assert r["merges"] == 53 and r["atoms"] == 1, f"{what}: {r.values}"
            assert r["overlaps"] == 0, f"{what}: {r['overlaps']} overlaps found (missed contacts)"
            rows = event_rows(r)
            last = rows[-1]
            assert last[2:5] == ["merge", "1", "28"], f"{what}: last event {last}"
            assert abs(float(last[1]) - t_meet) < 1e-10, \
                f"{what}: the grown bodies met at {last[1]}, not at {t_meet!r}"
            (tag, body), = final_rows(r).items()
            pkdtest.assert_close(body["m"], 54.0, 1e-15, f"{what}: mass")
            pkdtest.assert_close(body["R"], 0.1 * 54 ** (1 / 3), 1e-14, f"{what}: radius")
            assert np.abs(body["v"]).max() < 1e-13, f"{what}: momentum {body['v']}"
            assert "WARNING: Fix hsdem" not in r.output, f"{what}: {r.output[-1500:]}"
            sequences[nprocs] = [e[:1] + e[2:5] for e in rows]
        assert sequences[1] == sequences[2], f"{name}: 1 and 2 ranks merged differently"
        notes.append(f"{name}: met at {t_meet:.2f} on 1 and 2 ranks")
    return "; ".join(notes)


# a (tag 1) and b (tag 2) merge at t = 0.002 at x = xa; the merged body (R = 2^(1/3) 0.5) then
# meets c (tag 3), which comes in along x and was within r + r + skin of neither a nor b. On 2
# ranks (split at x = 0) a and b are one rank's, c the other's.
SURVIVOR_DECK = HEAD.format(boundary="f f f", lo=-2, hi=2).replace(
    "comm_modify vel yes", "processors {nprocs} 1 1\ncomm_modify vel yes") + """\
create_atoms 1 single {xa!r} -0.502 0.0
create_atoms 1 single {xa!r} 0.502 0.0
create_atoms 1 single {xc!r} 0.0 0.0
set group all diameter 1.0
set group all mass 1.0
group a id 1
group b id 2
group c id 3
velocity a set 0 1 0
velocity b set 0 -1 0
velocity c set {vc!r} 0 0
neighbor {skin!r} bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem outcome merge overlap repel log events.log
timestep 0.01
run 5
print "PKD merges $(f_hs[3])"
print "PKD overlaps $(f_hs[4])"
""" + DUMP.format(name="final")

# (name, skin, xa, xc, vc): 'near': c is a ghost of the rank that executes the merge of a and b
# (the lower rank, which holds both); 'far': c is 1.132 from the face, beyond the ghost cutoff
# 2 r + 2 skin = 1.1 of a and b's rank, so only the rank that receives the merge can find it.
SURVIVOR_CASES = (("near", 0.1, -0.3, 0.854, -4.0), ("far", 0.05, -0.01, 1.132, -2.0))


def test_merged_body_meets_a_body_of_neither_constituent():
    """After a merge the survivor, larger and at the centre of mass, meets a body that was a
    candidate of neither constituent within the same step, at the analytic time, on 1 and 2
    ranks, found by the rank that executed the merge or by the one that received it, and
    mirrored (before the fix it was met at the start of the next step, t = 0.01, as an
    overlap)."""
    R, r = 0.5 * 2 ** (1 / 3), 0.5
    notes = []
    for name, skin, xa, xc, vc in SURVIVOR_CASES:
        t_meet = (xc - xa - (R + r)) / -vc
        # c is farther than r + r + skin from a and from b when the step starts
        assert math.hypot(xc - xa, 0.502) > 2 * r + skin
        for s in (1, -1):
            for nprocs in (1, 2):
                what = f"{name} side {s} np {nprocs}"
                run = pkdtest.run(SURVIVOR_DECK.format(nprocs=nprocs, xa=xa * s, xc=xc * s,
                                                       vc=vc * s, skin=skin),
                                  f"hsdem/survivor_{name}_{'plus' if s > 0 else 'minus'}_np{nprocs}",
                                  nprocs=nprocs)
                rows = event_rows(run)
                assert [e[:1] + e[2:5] for e in rows] == [["1", "merge", "1", "2"],
                                                          ["1", "merge", "1", "3"]], f"{what}: {rows}"
                assert abs(float(rows[0][1]) - 0.002) < 1e-15, f"{what}: {rows[0]}"
                assert abs(float(rows[1][1]) - t_meet) < 1e-14, \
                    f"{what}: met c at {rows[1][1]}, not at {t_meet!r}"
                assert run["overlaps"] == 0, f"{what}: {run['overlaps']} overlaps"
                (tag, body), = final_rows(run).items()
                pkdtest.assert_close(body["R"], r * 3 ** (1 / 3), 1e-14, f"{what}: radius")
                assert abs(body["m"] * body["v"][0] - vc * s) < 1e-13, \
                    f"{what}: momentum {body['v']}"
                assert "WARNING: Fix hsdem" not in run.output, f"{what}: {run.output[-1500:]}"
        notes.append(f"{name}: c met at t = {t_meet:.6f} in step 1")
    return "; ".join(notes) + " (1 and 2 ranks, both sides)"


# a (tag 1, at x = -1.062, deeper than the ghost cutoff 2 r + 2 skin = 1.05 from the face at 0)
# merges at t = 0.002 with the heavy b (tag 2, mass 100): the merged body jumps to b's side and
# meets p (tag 3, at 1.066: beyond rank 0's ghosts, and rank 1 holds no copy of a) in the same
# step. On 2 ranks no rank can see that pair within the step.
OUTGROWN_DECK = HEAD.format(boundary="f f f", lo=-2, hi=2).replace(
    "comm_modify vel yes", "processors {nprocs} 1 1\ncomm_modify vel yes {cutoff}") + """\
create_atoms 1 single -1.062 0.0 0.0
create_atoms 1 single -0.06 0.0 0.0
create_atoms 1 single 1.066 0.0 0.0
set group all diameter 1.0
set group all mass 1.0
set atom 2 mass 100.0
group a id 1
group p id 3
velocity all set 0 0 0
velocity a set 1 0 0
velocity p set -1 0 0
neighbor 0.025 bin
neigh_modify delay 0 every 1 check yes
fix hs all hsdem outcome merge overlap repel log events.log
timestep 0.01
run 3
print "PKD merges $(f_hs[3])"
print "PKD overlaps $(f_hs[4])"
"""


def test_growth_past_the_ghosts_within_a_step_is_warned():
    """The one case the fix cannot see within the step of a merge: a body that jumps and grows
    past every rank's ghosts at once (OUTGROWN_DECK). On 1 rank it meets p at the analytic time;
    on 2 ranks the fix WARNs, naming a comm_modify cutoff, and p is met as an overlap at the
    next step's start (t = 0.01); with that cutoff 2 ranks equal 1, without a warning."""
    R, r = 0.5 * 2 ** (1 / 3), 0.5
    # the merged body: centre of mass of a (at 0.002: -1.06) and b, velocity 1/101
    X0, V = (-1.06 + 100 * -0.06) / 101, 1.0 / 101
    t_meet = 0.002 + (1.066 - 0.002 - X0 - (R + r)) / (1.0 + V)
    one = pkdtest.run(OUTGROWN_DECK.format(nprocs=1, cutoff=""), "hsdem/outgrown_np1")
    rows = event_rows(one)
    assert [e[2:5] for e in rows] == [["merge", "1", "2"], ["merge", "1", "3"]], rows
    assert abs(float(rows[1][1]) - t_meet) < 1e-14, f"1 rank: met p at {rows[1][1]}, not {t_meet!r}"
    two = pkdtest.run(OUTGROWN_DECK.format(nprocs=2, cutoff=""), "hsdem/outgrown_np2", nprocs=2)
    warned = [line for line in two.output.splitlines() if "WARNING: Fix hsdem" in line]
    assert len(warned) == 1 and "comm_modify cutoff" in warned[0], two.output[-2000:]
    late = event_rows(two)
    assert late[1][:1] + late[1][2:5] == ["2", "merge", "1", "3"] and float(late[1][1]) == 0.01, late
    cutoff = float(warned[0].split("'comm_modify cutoff ")[1].split("'")[0])
    covered = pkdtest.run(OUTGROWN_DECK.format(nprocs=2, cutoff=f"cutoff {cutoff!r}"),
                          "hsdem/outgrown_np2_cutoff", nprocs=2)
    assert [e[:5] for e in event_rows(covered)] == [e[:5] for e in rows], event_rows(covered)
    assert "WARNING: Fix hsdem" not in covered.output, covered.output[-2000:]
    return (f"1 rank: met at {t_meet:.6f}; 2 ranks: warned, met at 0.01; with comm_modify "
            f"cutoff {cutoff}: as 1 rank")


if __name__ == "__main__":
    pkdtest.main([test_merge_conserves, test_merge_escape_threshold,
                  test_merges_with_migrating_atoms_on_two_ranks,
                  test_grown_bodies_meet_across_ranks_and_periodic_faces,
                  test_merged_body_meets_a_body_of_neither_constituent,
                  test_growth_past_the_ghosts_within_a_step_is_warned])
