"""fix hsdem in LIGGGHTS 3.8 (the pkddem-liggghts launcher) on a periodic granular gas of 125
spheres (en 0.8, et 0.5), LAMMPS vs LIGGGHTS: the same collisions (counts and
the per-event logs) and the same end state; outcome merge (atoms = N - merges, mass and
momentum conserved) in both; LIGGGHTS on 1 vs 2 ranks; and a restart round trip in LIGGGHTS
that carries the collision counters.
The shared engines and skip: liggghts_engine.py.
"""

import math
import random
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import liggghts_engine  # noqa: E402
from liggghts_engine import (  # noqa: E402
    POS, SPIN, VEL, head, read_dump, run_lammps, run_liggghts)

# ---------------------------------------------------------------------------------------------
# fix hsdem, LAMMPS vs LIGGGHTS

HS_CELLS, HS_SPACING = 5, 1.6    # 125 unit spheres in a periodic box of 8: packing 0.128
HS_L = HS_CELLS * HS_SPACING
HS_STEPS = 300
HS_COLUMNS = "id x y z vx vy vz omegax omegay omegaz mass radius"


def hsdem_gas_data(seed=8841):
    """A data file both engines read (units lj, atom_style sphere): unit spheres of mass 1
    (density 6/pi) on a jittered simple cubic lattice, Gaussian velocities (no net momentum)
    and spins."""
    rng = random.Random(seed)
    atoms, vel = [], []
    k = 0
    for i in range(HS_CELLS):
        for j in range(HS_CELLS):
            for l in range(HS_CELLS):
                k += 1
                x = [(c + 0.5) * HS_SPACING + rng.uniform(-0.2, 0.2) for c in (i, j, l)]
                atoms.append(f"{k} 1 1.0 {6.0 / math.pi!r} {x[0]!r} {x[1]!r} {x[2]!r}")
                vel.append([rng.gauss(0.0, 1.0) for _ in range(3)] +
                           [rng.uniform(-1.0, 1.0) for _ in range(3)])
    mean = [sum(v[d] for v in vel) / k for d in range(3)]
    rows = [f"{n + 1} " + " ".join(repr(c) for c in [v[d] - mean[d] for d in range(3)] + v[3:])
            for n, v in enumerate(vel)]
    head = (f"pkddem hsdem gas\n\n{k} atoms\n1 atom types\n\n0.0 {HS_L!r} xlo xhi\n"
            f"0.0 {HS_L!r} ylo yhi\n0.0 {HS_L!r} zlo zhi\n")
    return head + "\nAtoms\n\n" + "\n".join(atoms) + "\n\nVelocities\n\n" + "\n".join(rows) + "\n"


def hsdem_deck(engine, steps, fix="en 0.8 et 0.5", read="read_data data.gas", tail=""):
    # no pair style: LIGGGHTS must not sort atoms (docs/liggghts.md); the counters are printed
    # through equal-style variables (LIGGGHTS has no immediate $(...))
    fmt = "%d " + " ".join(["%.17g"] * (len(HS_COLUMNS.split()) - 1))
    line = "line " if engine == "lammps" else ""
    comm = "comm_modify vel yes" if engine == "lammps" else "communicate single vel yes"
    sort = "" if engine == "lammps" else "atom_modify sort 0 0.0\n"
    return (f"units lj\natom_style sphere\natom_modify map array\n{sort}boundary p p p\n"
            f"newton off\n{comm}\n{read}\nneighbor 1.0 bin\n"
            "neigh_modify delay 0 every 1 check yes\n"
            f"fix hs all hsdem {fix} log events.log\ntimestep 0.02\n"
            "variable ncoll equal f_hs[1]\nvariable nmerge equal f_hs[3]\n"
            "variable natoms equal count(all)\nvariable mass equal mass(all)\n"
            "variable px equal mass(all)*vcm(all,x)\n"
            'print "HS0 mass ${mass} px ${px}"\n' +
            f"thermo 50\nrun {steps}\n" +
            'print "HS collisions ${ncoll} merges ${nmerge} natoms ${natoms}"\n'
            'print "HS1 mass ${mass} px ${px}"\n' +
            f'write_dump all custom atoms.dump {HS_COLUMNS} modify format {line}"{fmt}"\n' + tail)


def hsdem_result(workdir, log):
    """the counters (the last HS line of the log), the HS0/HS1 totals, the dumped atoms and the
    event log's collisions (step, kind, ids; time)"""
    text = (workdir / log).read_text().splitlines()
    hs = [ln.split() for ln in text if ln.startswith("HS collisions ")]
    assert hs, f"no HS line in {workdir / log}"
    last = hs[-1]
    out = {"collisions": float(last[2]), "merges": float(last[4]), "natoms": float(last[6])}
    for tag in ("HS0", "HS1"):
        row = [ln.split() for ln in text if ln.startswith(tag + " mass ")][-1]
        out[tag] = (float(row[2]), float(row[4]))
    out["atoms"] = read_dump(workdir / "atoms.dump")
    events = [ln.split() for ln in (workdir / "events.log").read_text().splitlines()
              if not ln.startswith("#")]
    out["events"] = [e[:1] + e[2:5] for e in events]
    out["times"] = [float(e[1]) for e in events]
    return out


def hsdem_state_diff(a, b):
    """the largest difference of position (nearest image), velocity or spin over atoms"""
    assert set(a) == set(b), "different atoms"
    worst = 0.0
    for i, row in a.items():
        for k in POS:
            d = abs(row[k] - b[i][k])
            worst = max(worst, min(d, abs(d - HS_L)))
        for k in VEL + SPIN + ("mass", "radius"):
            worst = max(worst, abs(row[k] - b[i][k]))
    return worst


def run_hsdem_pair(name, steps, fix="en 0.8 et 0.5"):
    files = {"data.gas": hsdem_gas_data()}
    lam = run_lammps(hsdem_deck("lammps", steps, fix), f"hsdem_{name}", files)
    lig = run_liggghts(hsdem_deck("liggghts", steps, fix), f"hsdem_{name}", files=files)
    return hsdem_result(lam, "log.lammps"), hsdem_result(lig, "log.liggghts")


def test_hsdem_same_as_lammps():
    lam, lig = run_hsdem_pair("gas", HS_STEPS)
    assert lam["collisions"] > 300, f"only {lam['collisions']} collisions: not a test"
    assert lam["collisions"] == lig["collisions"], (lam["collisions"], lig["collisions"])
    assert lam["events"] == lig["events"], "LAMMPS and LIGGGHTS logged different collisions"
    dt_max = max(abs(p - q) for p, q in zip(lam["times"], lig["times"]))
    d = hsdem_state_diff(lam["atoms"], lig["atoms"])
    if not (d <= 1e-10 and dt_max <= 1e-10):
        raise AssertionError(f"LAMMPS vs LIGGGHTS after {HS_STEPS} steps: state {d:.3g}, "
                             f"collision times {dt_max:.3g}")
    return (f"{int(lam['collisions'])} collisions in both, the same sequence; state differs by "
            f"{d:.2g}, collision times by {dt_max:.2g}")


def test_hsdem_merge_same_as_lammps():
    """outcome merge (overlap repel: the merged, bigger spheres touch neighbours at once): each
    merge removes one atom (the merged-away atom is deleted through the atom style's copy in
    LIGGGHTS), mass and momentum are conserved, and the engines agree."""
    steps = 100
    lam, lig = run_hsdem_pair("merge", steps, "en 0.5 outcome merge overlap repel")
    notes = []
    for engine, r in (("LAMMPS", lam), ("LIGGGHTS", lig)):
        assert r["merges"] > 10, f"{engine}: only {r['merges']} merges"
        assert r["natoms"] == 125 - r["merges"] == len(r["atoms"]), \
            (engine, r["natoms"], r["merges"], len(r["atoms"]))
        mass = sum(a["mass"] for a in r["atoms"].values())
        px = sum(a["mass"] * a["vx"] for a in r["atoms"].values())
        pkdtest.assert_close(mass, r["HS0"][0], 1e-13, f"{engine}: total mass")
        pkdtest.assert_close(r["HS1"][0], r["HS0"][0], 1e-13, f"{engine}: total mass (mass(all))")
        assert abs(px - r["HS0"][1]) < 1e-12 * r["HS0"][0], f"{engine}: momentum {px} vs {r['HS0'][1]}"
    assert lam["merges"] == lig["merges"] and lam["events"] == lig["events"], \
        (lam["merges"], lig["merges"])
    d = hsdem_state_diff(lam["atoms"], lig["atoms"])
    if not d <= 1e-10:
        raise AssertionError(f"merge: LAMMPS vs LIGGGHTS differ by {d:.3g}")
    notes.append(f"{int(lig['merges'])} merges in both, {len(lig['atoms'])} atoms left, mass "
                 f"and momentum conserved; state differs by {d:.2g}")
    # LIGGGHTS on 2 ranks: merges across the rank boundary, atoms deleted on both ranks
    files = {"data.gas": hsdem_gas_data()}
    two = hsdem_result(run_liggghts(hsdem_deck("liggghts", steps,
                                               "en 0.5 outcome merge overlap repel"),
                                    "hsdem_merge_np2", 2, files), "log.liggghts")
    assert two["natoms"] == 125 - two["merges"] == len(two["atoms"]), \
        (two["natoms"], two["merges"], len(two["atoms"]))
    pkdtest.assert_close(sum(a["mass"] for a in two["atoms"].values()), two["HS0"][0], 1e-13,
                         "LIGGGHTS 2 ranks: total mass")
    assert two["events"] == lig["events"], "LIGGGHTS 1 and 2 ranks merged differently"
    notes.append(f"LIGGGHTS 2 ranks: the same {int(two['merges'])} merges")
    return "; ".join(notes)


def test_hsdem_ranks_and_restart():
    files = {"data.gas": hsdem_gas_data()}
    one = hsdem_result(run_liggghts(hsdem_deck("liggghts", HS_STEPS), "hsdem_np1", 1, files),
                       "log.liggghts")
    two = hsdem_result(run_liggghts(hsdem_deck("liggghts", HS_STEPS), "hsdem_np2", 2, files),
                       "log.liggghts")
    assert one["collisions"] == two["collisions"], (one["collisions"], two["collisions"])
    assert one["events"] == two["events"], "1 and 2 ranks logged different collisions"
    d12 = hsdem_state_diff(one["atoms"], two["atoms"])
    if not d12 <= 1e-10:
        raise AssertionError(f"LIGGGHTS 1 vs 2 ranks differ by {d12:.3g}")
    # restart round trip on 2 ranks: half, write_restart, read_restart in a new process, half
    half = HS_STEPS // 2
    run_liggghts(hsdem_deck("liggghts", half, tail="write_restart state.restart\n"),
                 "hsdem_restart_a", 2, files)
    b = hsdem_result(run_liggghts(hsdem_deck("liggghts", half,
                                             read="read_restart ../hsdem_restart_a/state.restart"),
                                  "hsdem_restart_b", 2), "log.liggghts")
    assert b["collisions"] == two["collisions"], \
        f"collision count carried through restart: {b['collisions']} vs {two['collisions']}"
    d = hsdem_state_diff(two["atoms"], b["atoms"])
    if not d <= 1e-10:
        raise AssertionError(f"restart round trip differs by {d:.3g}")
    return (f"{int(one['collisions'])} collisions on 1 and 2 ranks, states differ by {d12:.2g}; "
            f"restart (2 ranks): counters carried, state differs by {d:.2g}")


if __name__ == "__main__":
    liggghts_engine.main([test_hsdem_same_as_lammps, test_hsdem_merge_same_as_lammps,
                          test_hsdem_ranks_and_restart])
