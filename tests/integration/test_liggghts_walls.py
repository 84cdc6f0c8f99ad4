"""fix wall/pkd in LIGGGHTS 3.8 (the pkddem-liggghts launcher) against the LAMMPS plugin:
1. fix wall/pkd (a plane, a turning cylinder) on the block, LAMMPS vs LIGGGHTS: forces, torques
   and the walls' vectors at run 0 (1e-12) and over 600 steps (1e-8); in LIGGGHTS, 1 vs 2 ranks
   and a restart round trip of the walls' histories.
2. The walls' array, compute wall/pkd/atom and the vtk files: the numbers and files LAMMPS
   gives.
3. log.cite: the papers of pair ssdem and fix wall/pkd, each once.
The shared block, engines and skip: liggghts_engine.py.
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import liggghts_engine  # noqa: E402
from liggghts_engine import (  # noqa: E402
    DT, FORCE, NX, NY, NZ, SPACING, TORQUE, VARIANTS, WORK, dump_line, head, max_rel_diff,
    moved, read_dump, run_lammps, run_liggghts, ssdem_lines, trajectory_error, wall_data)

# ---------------------------------------------------------------------------------------------
# 1: fix wall/pkd, LAMMPS vs LIGGGHTS

# The block in a closed box, resting on a plane just below its lowest layer (overlaps of up to
# ~10% of a radius) and inside a cylinder about its vertical axis that its outer columns touch
# (corner atoms overlap it by ~15%). The cylinder turns, so that the wall's velocity at the
# contact and its spin enter.
CENTRE = 0.5 * NX * SPACING
WALLS = {
    "plane": "plane origin 0 0 2e-05 orient 0 0 1",
    "cylinder": f"cylinder-infinite origin {CENTRE!r} {CENTRE!r} 0 orient 0 0 1 radius 3.2e-3 "
                "ang-speed 300",
}
WALL_VECTOR = 7    # fx fy fz tx ty tz contacts
WALL_EVERY = 50


def wall_deck(engine, walls, terms, steps, data="data.wall"):
    lines = "".join(f"fix w_{name} all wall/pkd {WALLS[name]}\n" for name in walls)
    # the walls' global vectors, every WALL_EVERY steps (equal-style variables: LIGGGHTS 3.8
    # has no immediate $(...) expressions)
    prints = []
    for name in walls:
        for k in range(1, WALL_VECTOR + 1):
            lines += f"variable {name}_{k} equal f_w_{name}[{k}]\n"
            prints.append(f"${{{name}_{k}}}")
    lines += (f'fix walls all print {WALL_EVERY} "{" ".join(prints)}" file walls.txt '
              'screen no\n')
    return (head(engine, "f f f") + f"read_data {data}\n" + ssdem_lines(terms) +
            f"timestep {DT!r}\nneighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
            "fix 1 all nve/sphere\n" + lines + "thermo 100\n" + f"run {steps}\n" +
            f'print "WALLS {" ".join(prints)}"\n' + dump_line("atoms.dump", engine))


def wall_vectors(workdir, log):
    """the walls' vectors at the end of the run, and every WALL_EVERY steps of it"""
    text = (workdir / log).read_text()
    rows = [ln.split()[1:] for ln in text.splitlines() if ln.startswith("WALLS ")]
    assert rows, f"no WALLS line in {workdir / log}"
    series = [[float(v) for v in ln.split()] for ln in (workdir / "walls.txt").read_text()
              .splitlines() if ln.strip() and not ln.startswith("#")]
    return [float(v) for v in rows[-1]], series


def run_wall_pair(name, walls, terms, steps, nprocs=1):
    files = {"data.wall": wall_data()}
    lam_dir = run_lammps(wall_deck("lammps", walls, terms, steps), f"wall_{name}", files)
    lig_dir = run_liggghts(wall_deck("liggghts", walls, terms, steps), f"wall_{name}", nprocs,
                           files)
    return (read_dump(lam_dir / "atoms.dump"), wall_vectors(lam_dir, "log.lammps"),
            read_dump(lig_dir / "atoms.dump"), wall_vectors(lig_dir, "log.liggghts"))


def vector_rel_diff(a, b, scales=None):
    """per wall: the force and torque parts relative to their largest component (or to
    scales[wall][part]); the counts exactly. A wall without contacts gives 0 (checked by the
    caller)."""
    worst = 0.0
    for w in range(0, len(a), WALL_VECTOR):
        for p, part in enumerate((slice(w, w + 3), slice(w + 3, w + 6))):
            scale = scales[w // WALL_VECTOR][p] if scales else max(abs(v) for v in a[part])
            diff = max(abs(x - y) for x, y in zip(a[part], b[part]))
            worst = max(worst, diff / scale if scale > 0 else diff)
        assert a[w + 6] == b[w + 6], f"wall contacts {a[w + 6]} vs {b[w + 6]}"
    return worst


def series_rel_diff(a, b, nwalls):
    """the walls' vectors over a run, each part relative to its largest over the run; every
    wall must have touched the block at most of the samples. a: LAMMPS's, whose fix print
    also writes at the run's setup (step 0); LIGGGHTS's starts at step WALL_EVERY."""
    a = a[1:]
    assert len(a) == len(b) and len(a) > 2, f"{len(a)} vs {len(b)} samples"
    scales = [[max(max(abs(v) for v in row[w * WALL_VECTOR + 3 * p:w * WALL_VECTOR + 3 * p + 3])
                   for row in a) for p in (0, 1)] for w in range(nwalls)]
    for w in range(nwalls):
        touched = sum(1 for row in a if row[w * WALL_VECTOR + 6] > 0)
        assert touched > len(a) // 2, f"wall {w + 1} touched at {touched} of {len(a)} samples"
    return max(vector_rel_diff(x, y, scales) for x, y in zip(a, b))


def test_wall_run0_same_forces_as_lammps():
    notes = []
    for wall in WALLS:
        for variant in ("elastic", "all"):
            terms = VARIANTS[variant]
            lam, (lam_vec, _), lig, (lig_vec, _) = run_wall_pair(f"run0_{wall}_{variant}",
                                                                 [wall], terms, 0)
            assert sorted(lam) == sorted(lig) and len(lam) == NX * NY * NZ
            ef, _ = max_rel_diff(lam, lig, FORCE)
            et, tscale = max_rel_diff(lam, lig, TORQUE)
            ev = vector_rel_diff(lam_vec, lig_vec)
            assert tscale > 0 or terms == ()
            assert lam_vec[6] > 0, f"{wall}: no contacts at run 0"
            for what, err in (("forces", ef), ("torques", et), ("wall vector", ev)):
                if not err <= 1e-12:
                    raise AssertionError(f"{wall} {variant}: run-0 {what} LAMMPS vs LIGGGHTS "
                                         f"differ by {err:.3g}")
            notes.append(f"{wall}/{variant} F {ef:.1e} T {et:.1e} "
                         f"wall {ev:.1e} ({int(lam_vec[6])} contacts)")
    return "; ".join(notes)


WALL_STEPS = 600


def test_wall_short_run_same_trajectory_as_lammps():
    walls = list(WALLS)
    lam, (_, lam_series), lig, (_, lig_series) = run_wall_pair("traj", walls, VARIANTS["all"],
                                                               WALL_STEPS)
    files = {"data.wall": wall_data()}
    start = read_dump(run_lammps(wall_deck("lammps", walls, VARIANTS["all"], 0), "wall_traj0",
                                 files) / "atoms.dump")
    change = moved(start, lam)
    assert change > 0.1, f"the run barely changed the state ({change:.3g}): not a test"
    err, note = trajectory_error(lam, lig)
    if not err <= 1e-8:
        raise AssertionError(f"walls, LAMMPS vs LIGGGHTS after {WALL_STEPS} steps: {note}")
    ev = series_rel_diff(lam_series, lig_series, len(walls))
    if not ev <= 1e-8:
        raise AssertionError(f"walls' vectors over {WALL_STEPS} steps differ by {ev:.3g}")
    return (f"plane + turning cylinder, {WALL_STEPS} steps (velocities changed by {change:.2f}): "
            f"{note}, wall vectors over the run {ev:.1e}")


def test_wall_ranks_and_restart():
    """LIGGGHTS on 2 ranks against 1 (wall histories migrate with their atoms), and a restart
    round trip on 2 ranks: the walls' histories come back from the file to fixes of the same
    IDs; to fixes of other IDs they do not, and the end state differs."""
    walls = list(WALLS)
    files = {"data.wall": wall_data()}
    n1, n2 = 300, 300
    deck = wall_deck("liggghts", walls, VARIANTS["all"], n1 + n2)
    one = read_dump(run_liggghts(deck, "wall_np1", 1, files) / "atoms.dump")
    two = read_dump(run_liggghts(deck, "wall_np2", 2, files) / "atoms.dump")
    err_ranks, note_ranks = trajectory_error(one, two)
    if not err_ranks <= 1e-8:
        raise AssertionError(f"walls, LIGGGHTS 1 vs 2 ranks after {n1 + n2} steps: {note_ranks}")

    first = wall_deck("liggghts", walls, VARIANTS["all"], n1).replace(
        f"run {n1}\n", f"run {n1}\nwrite_restart state.restart\nrun {n2}\n")
    a = read_dump(run_liggghts(first, "wall_restart_a", 2, files) / "atoms.dump")

    def restarted(prefix):
        fixes = "".join(f"fix {prefix}{name} all wall/pkd {WALLS[name]}\n" for name in walls)
        return ("newton off\nread_restart ../wall_restart_a/state.restart\n"
                "communicate single vel yes\n"
                f"neighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
                f"timestep {DT!r}\nfix 1 all nve/sphere\n" + fixes + f"run {n2}\n" +
                dump_line("atoms.dump"))

    b = read_dump(run_liggghts(restarted("w_"), "wall_restart_b", 2) / "atoms.dump")
    err, note = trajectory_error(a, b)
    if not err <= 1e-10:
        raise AssertionError(f"walls: run on vs restarted run: {note}")
    c = read_dump(run_liggghts(restarted("other_"), "wall_restart_c", 2) / "atoms.dump")
    err_lost, _ = trajectory_error(a, c)
    assert err_lost > 1e3 * max(err, 1e-15), \
        f"a restart without the walls' histories ends {err_lost:.3g} from the run on: not a test"
    return (f"1 vs 2 ranks: {note_ranks}; run on vs restarted (2 ranks): {note}; "
            f"without the walls' histories {err_lost:.1e}")


def test_citations_in_log_cite():
    """LIGGGHTS writes log.cite (no -nocite here): the papers of pair ssdem and fix wall/pkd,
    each once (both styles cite S12), and none of the styles the deck does not use."""
    workdir = WORK / "citations"
    if (workdir / "log.cite").exists():
        (workdir / "log.cite").unlink()
    workdir = run_liggghts(wall_deck("liggghts", ["plane"], VARIANTS["elastic"], 0), "citations",
                           files={"data.wall": wall_data()})
    text = (workdir / "log.cite").read_text()
    expected = {"@Article{Schwartz12,": 1, "@Article{Richardson11,": 1,
                "@Article{Richardson00,": 0, "@PhdThesis{Stadel01,": 0, "@Article{Potter17,": 0}
    wrong = {key: text.count(key) for key, n in expected.items() if text.count(key) != n}
    if wrong:
        raise AssertionError(f"log.cite: {wrong} (expected {expected})\n{text[-2000:]}")
    return "S12 and Richardson et al. 2011, once each"


def wall_output_deck(engine):
    """two spheres resting on two of three walls (test_wall_output's), with the walls' array,
    compute wall/pkd/atom and the vtk files"""
    import test_wall_output as wo
    values = [f"f_w[{i}][{j}]" for i in (1, 2, 3) for j in range(1, 8)] + \
        [f"c_sum_wa[{j}]" for j in range(1, 5)]
    lines = "".join(f"variable out{k} equal {v}\n" for k, v in enumerate(values))
    prints = " ".join(f"${{out{k}}}" for k in range(len(values)))
    h = wo.tau(wo.mass(wo.RB)) / 50.0
    return (head(engine, "f f f") + "region box block -0.2 0.2 -0.2 0.2 -0.2 0.2\n"
            "create_box 1 box\n"
            f"create_atoms 1 single {wo.A[0]} {wo.A[1]} {wo.RA * 1.01!r}\n"
            f"create_atoms 1 single {wo.B[0]} {wo.B[1]} {wo.RECT_O[2] + wo.RB * 1.01!r}\n"
            f"set atom 1 diameter {2 * wo.RA!r} density {wo.DENSITY!r}\n"
            f"set atom 2 diameter {2 * wo.RB!r} density {wo.DENSITY!r}\n"
            "pair_style ssdem\npair_coeff * * kn 1e4 en 0.5 et 0.5 mus 0.5 mur 0 mut 0\n"
            "fix w all wall/pkd file three.walls vtk 1000 w.*.vtk\n"
            "fix g all gravity 9.81 vector 0 0 -1\nfix 1 all nve/sphere\n"
            "compute wa all wall/pkd/atom w\n"
            "compute sum_wa all reduce sum c_wa[1] c_wa[2] c_wa[3] c_wa[4]\n"
            "thermo_style custom step f_w[1][3] c_sum_wa[4]\nthermo 1000\n"
            f"timestep {h!r}\nrun 4000\n" + lines + f'print "OUT {prints}"\n')


def test_wall_output_same_as_lammps():
    """fix wall/pkd's array of one row per wall, compute wall/pkd/atom and the vtk keyword in
    LIGGGHTS: the numbers and files LAMMPS gives (compute wall/pkd/atom is registered in
    pkddem-liggghts too)."""
    import test_wall_output as wo
    files = {"three.walls": wo.THREE_WALLS}
    lam_dir = run_lammps(wall_output_deck("lammps"), "wall_output", files)
    lig_dir = run_liggghts(wall_output_deck("liggghts"), "wall_output", 1, files)
    out = {}
    for engine, d, log in (("lammps", lam_dir, "log.lammps"), ("liggghts", lig_dir,
                                                               "log.liggghts")):
        lines = [ln for ln in (d / log).read_text().splitlines() if ln.startswith("OUT ")]
        assert lines, f"no OUT line in {d / log}"
        out[engine] = [float(v) for v in lines[-1].split()[1:]]
    lam, lig = out["lammps"], out["liggghts"]
    scale = max(abs(v) for v in lam)
    diff = max(abs(a - b) for a, b in zip(lam, lig)) / scale
    assert diff < 1e-9, f"LAMMPS {lam} vs LIGGGHTS {lig}: {diff:.3g}"
    assert lam[2] < 0 and lam[9] < 0 and lam[6] == 1 and lam[13] == 1 and lam[-4] == 2, lam
    for step in (0, 4000):
        a = (lam_dir / f"w.{step}.vtk").read_text()
        b = (lig_dir / f"w.{step}.vtk").read_text()
        assert a == b, f"w.{step}.vtk differs between LAMMPS and LIGGGHTS"
    return f"rows, vector and compute within {diff:.1e}; the vtk files the same"


if __name__ == "__main__":
    liggghts_engine.main([test_wall_run0_same_forces_as_lammps,
                          test_wall_short_run_same_trajectory_as_lammps,
                          test_wall_ranks_and_restart, test_citations_in_log_cite,
                          test_wall_output_same_as_lammps])
