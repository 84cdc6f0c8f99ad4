"""pair_style ssdem in LIGGGHTS 3.8 (the pkddem-liggghts launcher, src/LIGGGHTS/) against the
LAMMPS plugin and against LIGGGHTS's own granular pair style.

Both engines read the same data file (a dense periodic block of polydisperse, overlapping
spheres with random velocities and spins), so the configurations are identical to the last bit.
1. Forces and torques at `run 0`, LAMMPS vs LIGGGHTS, for each kernel variant (elastic only;
   damping + friction; all terms): equal to 1e-12 of the largest force (torque). The two engines
   run the same core kernel on the same pairs; only the order in which each atom's contacts are
   summed differs (the engines build their neighbor lists differently): round-off, ~1e-16.
2. The trajectory over a short run with every term (springs, dashpots, friction, rolling and
   twisting friction, neighbor rebuilds that carry the contact history): LAMMPS vs LIGGGHTS.
3. LIGGGHTS on 1 and 2 Open MPI ranks: the same trajectory (atoms migrate, ghosts carry the
   predicted velocities, histories travel).
4. Restart round trip in LIGGGHTS: run, write_restart, run on; against read_restart and the
   same run: the same end state (history and velocity records come back from the file).
5. LIGGGHTS's stock `pair_style gran model hooke/stiffness tangential history` at `run 0` on the
   block with zero spins and equal radii, with the dashpots given as absolute coefficients
   C_n, C_t (absolute_damping on), and a step short enough that no contact began within it
   (ssdem's dashpot weighting of a contact's first step is not in stock): ssdem's forces and
   torques equal stock's to 1e-10 (both are k x + C u_n normal, C_t u_t tangential on an empty
   spring, with the lever arm to the contact point).
6. fix wall/pkd (a plane, a turning cylinder) on the block, LAMMPS vs LIGGGHTS: forces, torques
   and the walls' vectors at run 0 (1e-12) and over 600 steps (1e-8); in LIGGGHTS, 1 vs 2 ranks
   and a restart round trip of the walls' histories.
7. examples/hopper/in.hopper.liggghts, reduced (about 230 grains, 2 ranks): grains flow out and
   out + in = total; again from the settled bed it wrote.
8. fix gravity/tree, LAMMPS vs LIGGGHTS: forces and energy at run 0, and 300 steps with ssdem.
9. fix hsdem on a periodic granular gas of 125 spheres (en 0.8, et 0.5), LAMMPS vs LIGGGHTS: the
   same collisions (counts and the per-event logs) and the same end state; outcome merge
   (atoms = N - merges, mass and momentum conserved) in both; LIGGGHTS on 1 vs 2 ranks; and a
   restart round trip in LIGGGHTS that carries the collision counters.

Where LIGGGHTS is not installed the test is skipped: it prints the reason and exits with
pkdtest.SKIP (ctest shows "Skipped", never "Passed"), unless the set-up promised LIGGGHTS
(PKDDEM_REQUIRE_LIGGGHTS=1, or CI=true: scripts/bootstrap.sh installs it there), where its absence
fails. Where it is installed, a missing launcher is a failure.
"""

import math
import os
import random
import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

LIGGGHTS_HEADERS = Path("/usr/include/liggghts/lammps.h")
LAUNCHER = Path(os.environ.get("PKDDEM_LIGGGHTS", pkdtest.BUILD / "liggghts" / "pkddem-liggghts"))
OMPI_MPIRUN = Path("/usr/bin/mpirun")
WORK = pkdtest.WORK / "liggghts"

KN, KT, EN, ET, MUS, MUR, MUT = 1.0e4, 3.0e3, 0.7, 0.5, 0.4, 0.05, 0.05
DENSITY = 1000.0
DT = 3.0e-7    # tau/50: tau = pi (m_eff/kn)^1/2 = 1.6e-5 s for these mm spheres


def liggghts_env():
    """The environment without the MPICH wheel: the launcher is an Open MPI program."""
    e = dict(os.environ)
    venv = str(pkdtest.ROOT / ".venv")
    for var in ("PATH", "LD_LIBRARY_PATH"):
        if var in e:
            e[var] = os.pathsep.join(p for p in e[var].split(os.pathsep) if not p.startswith(venv))
    e["LAMMPS_POTENTIALS"] = str(pkdtest.ROOT / "potentials")
    e["OMP_NUM_THREADS"] = "1"
    e.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    e.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
    return e


def run_liggghts(deck, name, nprocs=1, files=None, timeout=600):
    workdir = WORK / name
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.deck").write_text(deck)
    for fname, text in (files or {}).items():
        (workdir / fname).write_text(text)
    cmd = [str(LAUNCHER), "-in", "in.deck", "-log", "log.liggghts"]
    if nprocs > 1:
        cmd = [str(OMPI_MPIRUN), "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs)] + cmd
    proc = subprocess.run(cmd, cwd=workdir, env=liggghts_env(), capture_output=True, text=True,
                          timeout=timeout, stdin=subprocess.DEVNULL)
    if proc.returncode != 0:
        raise AssertionError(f"LIGGGHTS failed ({proc.returncode}) in {workdir}:\n"
                             f"{(proc.stdout + proc.stderr)[-3000:]}")
    return workdir


def run_lammps(deck, name, files=None):
    return pkdtest.run(deck, f"liggghts_lammps_{name}", files=files).workdir


# ---------------------------------------------------------------------------------------------
# the shared configuration

NX, NY, NZ, SPACING = 5, 5, 4, 0.98e-3


def block_data(seed=4271, polydisperse=True, spins=True, margin=0.0, drift=(0.0, 0.0, 0.0)):
    """A data file (atom_style sphere) both engines read: SI units, mm spheres overlapping by up
    to a few % of their radius. margin: room around the block in the box (for fixed boundaries
    and walls); drift: added to every velocity."""
    rng = random.Random(seed)
    lines = []
    vel = []
    k = 0
    for i in range(NX):
        for j in range(NY):
            for l in range(NZ):
                k += 1
                d = 1.0e-3 * (rng.uniform(0.96, 1.04) if polydisperse else 1.0)
                x = [(c + 0.5) * SPACING + rng.uniform(-0.02, 0.02) * SPACING for c in (i, j, l)]
                lines.append(f"{k} 1 {d!r} {DENSITY!r} {x[0]!r} {x[1]!r} {x[2]!r}")
                v = [rng.uniform(-0.5, 0.5) + u for u in drift]
                w = [rng.uniform(-500.0, 500.0) if spins else 0.0 for _ in range(3)]
                vel.append(f"{k} " + " ".join(repr(c) for c in v + w))
    lo = -margin
    head = (f"pkddem block\n\n{k} atoms\n1 atom types\n\n"
            f"{lo!r} {NX * SPACING + margin!r} xlo xhi\n{lo!r} {NY * SPACING + margin!r} ylo yhi\n"
            f"{lo!r} {NZ * SPACING + margin!r} zlo zhi\n")
    return head + "\nAtoms\n\n" + "\n".join(lines) + "\n\nVelocities\n\n" + "\n".join(vel) + "\n"


COLUMNS = "id x y z vx vy vz omegax omegay omegaz fx fy fz tqx tqy tqz"


def dump_line(fname, engine="liggghts"):
    # LIGGGHTS 3.8 takes one format string for all columns, LAMMPS the same after "line"
    fmt = "%d " + " ".join(["%.17g"] * (len(COLUMNS.split()) - 1))
    line = "line " if engine == "lammps" else ""
    return f'write_dump all custom {fname} {COLUMNS} modify format {line}"{fmt}"\n'


def head(engine, boundary="p p p"):
    comm = "comm_modify vel yes" if engine == "lammps" else "communicate single vel yes"
    return (f"units si\natom_style sphere\natom_modify map array\nboundary {boundary}\n"
            f"newton off\n{comm}\n")


def ssdem_lines(terms):
    coeff = f"kn {KN!r}"
    if "damping" in terms:
        coeff += f" en {EN!r} et {ET!r}"
    coeff += f" kt {KT!r}"
    if "friction" in terms:
        coeff += f" mus {MUS!r}"
    if "rolling" in terms:
        coeff += f" mur {MUR!r} mut {MUT!r}"
    return f"pair_style ssdem overlap/warn 0.5 overlap/error 0.9\npair_coeff * * {coeff}\n"


def ssdem_deck(engine, terms, steps, data="data.block", extra=""):
    return (head(engine) + f"read_data {data}\n" + ssdem_lines(terms) +
            f"timestep {DT!r}\nneighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
            "fix 1 all nve/sphere\nthermo 50\n" + extra +
            f"run {steps}\n" + dump_line("atoms.dump", engine))


def read_dump(path):
    return pkdtest.read_atoms(path)


def max_rel_diff(a, b, keys):
    """max over atoms of |a - b| / (largest |a| in the system) for the vector `keys`."""
    scale = max(math.sqrt(sum(row[k] ** 2 for k in keys)) for row in a.values())
    if scale == 0.0:
        return max(math.sqrt(sum(row[k] ** 2 for k in keys)) for row in b.values()), 0.0
    worst = 0.0
    for i, row in a.items():
        d = math.sqrt(sum((row[k] - b[i][k]) ** 2 for k in keys))
        worst = max(worst, d / scale)
    return worst, scale


FORCE, TORQUE = ("fx", "fy", "fz"), ("tqx", "tqy", "tqz")
POS, VEL, SPIN = ("x", "y", "z"), ("vx", "vy", "vz"), ("omegax", "omegay", "omegaz")

# ---------------------------------------------------------------------------------------------
# 1: run 0, LAMMPS vs LIGGGHTS

VARIANTS = {"elastic": (), "damping_friction": ("damping", "friction"),
            "all": ("damping", "friction", "rolling")}


def test_run0_same_forces_as_lammps():
    files = {"data.block": block_data()}
    notes = []
    for name, terms in VARIANTS.items():
        lam = read_dump(run_lammps(ssdem_deck("lammps", terms, 0), f"run0_{name}", files) /
                        "atoms.dump")
        lig = read_dump(run_liggghts(ssdem_deck("liggghts", terms, 0), f"run0_{name}", files=files)
                        / "atoms.dump")
        assert sorted(lam) == sorted(lig) and len(lam) == NX * NY * NZ
        ef, fscale = max_rel_diff(lam, lig, FORCE)
        et, tscale = max_rel_diff(lam, lig, TORQUE)
        assert fscale > 0 and (tscale > 0 or terms == ())
        if not ef <= 1e-12:
            raise AssertionError(f"{name}: run-0 forces LAMMPS vs LIGGGHTS differ by {ef:.3g}")
        if tscale > 0 and not et <= 1e-12:
            raise AssertionError(f"{name}: run-0 torques LAMMPS vs LIGGGHTS differ by {et:.3g}")
        notes.append(f"{name} F {ef:.1e} T {et:.1e}")
    return "; ".join(notes)


# ---------------------------------------------------------------------------------------------
# 2 + 3: trajectories

STEPS = 600    # 12 contact times: contacts open and close, atoms cross the skin (the lists are
               # rebuilt, carrying the history), rolling and twisting friction act (age > tau)


def trajectory_error(a, b):
    ex, xs = max_rel_diff(a, b, POS)
    ev, vs = max_rel_diff(a, b, VEL)
    ew, ws = max_rel_diff(a, b, SPIN)
    return max(ex, ev, ew), f"x {ex:.1e} v {ev:.1e} w {ew:.1e}"


_TRAJ = {}


def liggghts_trajectory(nprocs):
    if nprocs not in _TRAJ:
        files = {"data.block": block_data()}
        deck = ssdem_deck("liggghts", VARIANTS["all"], STEPS)
        _TRAJ[nprocs] = read_dump(run_liggghts(deck, f"traj_np{nprocs}", nprocs, files) /
                                  "atoms.dump")
    return _TRAJ[nprocs]


def moved(a, b):
    """how far the run took the state: the largest change of velocity, relative"""
    return max_rel_diff(a, b, VEL)[0]


def test_short_run_same_trajectory_as_lammps():
    files = {"data.block": block_data()}
    lam = read_dump(run_lammps(ssdem_deck("lammps", VARIANTS["all"], STEPS), "traj", files) /
                    "atoms.dump")
    lig = liggghts_trajectory(1)
    start = read_dump(run_lammps(ssdem_deck("lammps", VARIANTS["all"], 0), "traj0", files) /
                      "atoms.dump")
    change = moved(start, lam)
    assert change > 0.1, f"the run barely changed the state ({change:.3g}): not a test"
    # Round-off of the different summation orders (~1e-16) grows through the dense bed's
    # collisions; over 600 steps it stays many decades below any modelling difference (a
    # missing term or a wrong history changes velocities by > 1e-3 here).
    err, note = trajectory_error(lam, lig)
    if not err <= 1e-8:
        raise AssertionError(f"LAMMPS vs LIGGGHTS after {STEPS} steps: {note}")
    return f"{STEPS} steps (velocities changed by {change:.2f} of their scale): {note}"


def test_one_vs_two_ranks():
    one, two = liggghts_trajectory(1), liggghts_trajectory(2)
    err, note = trajectory_error(one, two)
    if not err <= 1e-8:
        raise AssertionError(f"LIGGGHTS 1 vs 2 ranks after {STEPS} steps: {note}")
    return f"1 vs 2 Open MPI ranks: {note}"


# ---------------------------------------------------------------------------------------------
# 4: restart round trip

def test_restart_round_trip():
    files = {"data.block": block_data()}
    n1, n2 = 200, 200
    straight = (head("liggghts") + "read_data data.block\n" + ssdem_lines(VARIANTS["all"]) +
                f"timestep {DT!r}\nneighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
                f"fix 1 all nve/sphere\nrun {n1}\nwrite_restart state.restart\n"
                "write_data state.data\n"
                f"run {n2}\n" +
                dump_line("atoms.dump"))
    wd = run_liggghts(straight, "restart_a", 2, files)
    a = read_dump(wd / "atoms.dump")
    restarted = ("newton off\nread_restart ../restart_a/state.restart\n"
                 "communicate single vel yes\n"
                 f"neighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
                 f"timestep {DT!r}\nfix 1 all nve/sphere\nrun {n2}\n" + dump_line("atoms.dump"))
    b = read_dump(run_liggghts(restarted, "restart_b", 2) / "atoms.dump")
    err, note = trajectory_error(a, b)
    # the same ranks, the same atoms in the same order: the same arithmetic up to the
    # order of atoms after the restart's re-read (round-off only)
    if not err <= 1e-10:
        raise AssertionError(f"run on vs restarted run: {note}")
    # and without the history and velocity records (a fresh start from write_data's positions
    # and velocities) the end state is measurably different: the check above does see them
    fresh = (head("liggghts") + "read_data ../restart_a/state.data\n" +
             ssdem_lines(VARIANTS["all"]) +
             f"neighbor {0.05e-3!r} bin\nneigh_modify delay 0 every 1 check yes\n"
             f"timestep {DT!r}\nfix 1 all nve/sphere\nrun {n2}\n" + dump_line("atoms.dump"))
    c = read_dump(run_liggghts(fresh, "restart_c", 2) / "atoms.dump")
    err_fresh, _ = trajectory_error(a, c)
    assert err_fresh > 1e3 * max(err, 1e-15), \
        f"a restart without history ends {err_fresh:.3g} from the straight run: not a test"
    return f"run on vs restarted (2 ranks): {note}; without history {err_fresh:.1e}"


# ---------------------------------------------------------------------------------------------
# 5: against LIGGGHTS's stock gran model hooke/stiffness tangential history

MUS_HIGH = 1.0e3    # the Coulomb limit is never reached at run 0
# ssdem weights a dashpot by the part of the step spent in contact where a contact began within
# the last drift (overlap < |u_n| h); stock does not. With h = DT/10 no contact of the block is
# that young, and the two laws are the same expression.
DT_STOCK = DT / 10.0


def stock_deck(meff):
    zn = pkdtest.damping_ratio(EN)
    zt = pkdtest.damping_ratio(ET)
    cn = 2.0 * zn * math.sqrt(KN * meff)
    ct = 2.0 * zt * math.sqrt(KT * meff)
    return (head("liggghts") + "read_data data.block\n"
            f"fix m1 all property/global kn peratomtypepair 1 {KN!r}\n"
            f"fix m2 all property/global kt peratomtypepair 1 {KT!r}\n"
            f"fix m3 all property/global gamman_abs peratomtypepair 1 {cn!r}\n"
            f"fix m4 all property/global gammat_abs peratomtypepair 1 {ct!r}\n"
            f"fix m5 all property/global coefficientFriction peratomtypepair 1 {MUS_HIGH!r}\n"
            "pair_style gran model hooke/stiffness tangential history absolute_damping on\n"
            "pair_coeff * *\n"
            f"timestep {DT_STOCK!r}\nfix 1 all nve/sphere\nrun 0\n" + dump_line("atoms.dump"))


def test_stock_hooke_stiffness_agreement():
    files = {"data.block": block_data(polydisperse=False, spins=False)}
    d = 1.0e-3
    meff = DENSITY * math.pi / 6.0 * d ** 3 / 2.0
    stock = read_dump(run_liggghts(stock_deck(meff), "stock_hooke", files=files) / "atoms.dump")
    deck = ssdem_deck("liggghts", ("damping", "friction"), 0).replace(
        f"mus {MUS!r}", f"mus {MUS_HIGH!r}").replace(f"timestep {DT!r}", f"timestep {DT_STOCK!r}")
    ours = read_dump(run_liggghts(deck, "stock_ssdem", files=files) / "atoms.dump")
    ef, fscale = max_rel_diff(stock, ours, FORCE)
    if not ef <= 1e-10:
        raise AssertionError(f"run-0 forces ssdem vs stock hooke/stiffness: {ef:.3g} of the force "
                             f"scale {fscale:.3g}")
    # torques: LIGGGHTS's lever arm is the distance to the contact point, R - overlap/2, which
    # is S12's l_p for equal radii (stock LAMMPS's gran/hooke/history uses R instead)
    et, tscale = max_rel_diff(stock, ours, TORQUE)
    assert tscale > 0
    if not et <= 1e-10:
        raise AssertionError(f"run-0 torques ssdem vs stock hooke/stiffness: {et:.3g}")
    return f"forces {ef:.1e} of |F|max, torques {et:.1e} of |T|max"


# ---------------------------------------------------------------------------------------------
# 6: fix wall/pkd, LAMMPS vs LIGGGHTS

# The block in a closed box, resting on a plane just below its lowest layer (overlaps of up to
# ~10% of a radius) and inside a cylinder about its vertical axis that its outer columns touch
# (corner atoms overlap it by ~15%). The cylinder turns, so that the wall's velocity at the
# contact and its spin enter.
WALL_MARGIN = 1.5e-3
CENTRE = 0.5 * NX * SPACING
WALLS = {
    "plane": "plane origin 0 0 2e-05 orient 0 0 1",
    "cylinder": f"cylinder-infinite origin {CENTRE!r} {CENTRE!r} 0 orient 0 0 1 radius 3.2e-3 "
                "ang-speed 300",
}
WALL_VECTOR = 7    # fx fy fz tx ty tz contacts


WALL_EVERY = 50
WALL_DRIFT = (0.0, 0.0, -0.5)    # the block is thrown at the plane: it stays on it for a while


def wall_data():
    return block_data(margin=WALL_MARGIN, drift=WALL_DRIFT)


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


# ---------------------------------------------------------------------------------------------
# 7: examples/hopper/in.hopper.liggghts, reduced

HOPPER = pkdtest.ROOT / "examples" / "hopper" / "in.hopper.liggghts"
# a hopper of radius 4 d and height 10 d (about 230 grains), settled for 0.4 s, discharging for
# 0.3 s through a hole of 4 d
HOPPER_VARS = {"Rd": 4, "Hd": 10, "D": 0.08, "tdrag": 0.3, "trest": 0.1, "tdis": 0.3}


def run_hopper(name, nprocs, extra=None, files=()):
    """runs the deck in WORK/name (emptied first, then given `files`, paths to copy in)"""
    workdir = WORK / name
    workdir.mkdir(parents=True, exist_ok=True)
    for old in workdir.glob("*"):
        if old.is_file():
            old.unlink()
    shutil.copy(HOPPER, workdir / "in.hopper.liggghts")
    for f in files:
        shutil.copy(f, workdir / Path(f).name)
    args = []
    for k, v in {**HOPPER_VARS, **(extra or {})}.items():
        args += ["-var", k, str(v)]
    cmd = [str(LAUNCHER), "-in", "in.hopper.liggghts", "-log", "log.liggghts"] + args
    if nprocs > 1:
        cmd = [str(OMPI_MPIRUN), "--allow-run-as-root", "--oversubscribe", "-np", str(nprocs)] + cmd
    proc = subprocess.run(cmd, cwd=workdir, env=liggghts_env(), capture_output=True, text=True,
                          errors="replace", timeout=600, stdin=subprocess.DEVNULL)
    if proc.returncode != 0:
        raise AssertionError(f"LIGGGHTS failed ({proc.returncode}) in {workdir}:\n"
                             f"{(proc.stdout + proc.stderr)[-3000:]}")
    log = (workdir / "log.liggghts").read_text()
    flow_line = [ln for ln in log.splitlines() if ln.startswith("FLOW ")]
    assert flow_line, f"no FLOW line in {workdir / 'log.liggghts'}"
    words = flow_line[-1].split()[1:]
    flow = {words[k]: float(words[k + 1]) for k in range(0, len(words), 2)}
    deleted = sum(int(ln.split()[1]) for ln in log.splitlines() if ln.startswith("Deleted "))
    rows = [[float(v) for v in ln.split()] for ln in
            (workdir / f"flow.D{HOPPER_VARS['D']}.dat").read_text().splitlines()
            if ln.strip() and not ln.startswith("#")]
    return flow, deleted, rows, log


def check_hopper(flow, deleted, rows):
    n0, m0 = flow["N0"], flow["M0"]
    m = m0 / n0
    assert n0 > 150, f"only {n0:g} grains in the hopper"
    # grains flowed out, steadily: n_out never decreases, and a good part of the bed left
    nouts = [r[2] for r in rows]
    assert all(b >= a for a, b in zip(nouts, nouts[1:])), "n_out decreased"
    assert flow["nout"] >= 0.1 * n0, f"only {flow['nout']:g} of {n0:g} grains flowed out"
    assert deleted > 0, "no grain reached the sink: the discharge was not followed far enough"
    # mass is conserved: out + in = total, and every grain not in the box was deleted by the
    # deck (none was lost through the box's faces)
    assert flow["nout"] + flow["nin"] == n0
    pkdtest.assert_close(flow["mout"] + flow["min"], m0, 1e-12, "mass out + in")
    assert flow["atoms"] + deleted == n0, \
        f"{flow['atoms']:g} grains left + {deleted} deleted != {n0:g}: grains were lost"
    pkdtest.assert_close(flow["mall"] + deleted * m, m0, 1e-12, "mass in the box + deleted")
    return (f"{n0:g} grains, {flow['nout']:g} out ({deleted} deleted below), "
            f"out + in = total to {abs(flow['mout'] + flow['min'] - m0) / m0:.1e}")


def test_hopper_example():
    """the LIGGGHTS version of the hopper deck, reduced: fill, settle, open, discharge on 2 ranks;
    then the discharge again from the settled bed it wrote (-var reuse 1)"""
    flow, deleted, rows, log = run_hopper("hopper", 2)
    note = check_hopper(flow, deleted, rows)
    assert "ERROR" not in log
    restarts = list((WORK / "hopper").glob("settled.*.liggghts.restart"))
    assert len(restarts) == 1, f"settled beds written: {restarts}"
    flow2, deleted2, rows2, _ = run_hopper("hopper_reuse", 2, {"reuse": 1}, restarts)
    assert flow2["N0"] == flow["N0"], "the re-used bed has other grains"
    note2 = check_hopper(flow2, deleted2, rows2)
    return f"{note}; from the settled bed: {note2}"


# ---------------------------------------------------------------------------------------------
# 8: fix gravity/tree, LAMMPS vs LIGGGHTS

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


# ---------------------------------------------------------------------------------------------
# 9: fix hsdem, LAMMPS vs LIGGGHTS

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


def main():
    if not LIGGGHTS_HEADERS.exists() or shutil.which("liggghts") is None:
        reason = ("LIGGGHTS 3.8 is not installed (Debian packages liggghts and libliggghts-dev; "
                  "scripts/bootstrap.sh installs them)")
        if pkdtest.liggghts_required():
            print(f"FAIL: {reason}, but the set-up promised it (CI or PKDDEM_REQUIRE_LIGGGHTS)")
            print("0 passed, 1 failed")
            sys.exit(1)
        pkdtest.skip(f"test_liggghts: {reason}")
    if not LAUNCHER.exists():
        print(f"FAIL: LIGGGHTS is installed but the launcher {LAUNCHER} was not built "
              "(cmake --build build builds target pkddem-liggghts)")
        print("0 passed, 1 failed")
        sys.exit(1)
    pkdtest.main([test_run0_same_forces_as_lammps, test_short_run_same_trajectory_as_lammps,
                  test_one_vs_two_ranks, test_restart_round_trip,
                  test_stock_hooke_stiffness_agreement, test_wall_run0_same_forces_as_lammps,
                  test_wall_short_run_same_trajectory_as_lammps, test_wall_ranks_and_restart,
                  test_hopper_example, test_gravity_tree_same_as_lammps,
                  test_hsdem_same_as_lammps, test_hsdem_merge_same_as_lammps,
                  test_hsdem_ranks_and_restart, test_citations_in_log_cite,
                  test_wall_output_same_as_lammps])


if __name__ == "__main__":
    main()
