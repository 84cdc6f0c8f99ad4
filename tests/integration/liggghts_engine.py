"""What the LIGGGHTS 3.8 test files (test_liggghts_*.py) share: the pkddem-liggghts launcher
(src/LIGGGHTS/) and how to run it and the LAMMPS plugin on the same deck, the data file both
engines read, the decks' heads and dumps, the comparisons of their states, and the main
that skips where LIGGGHTS is not installed.

Both engines read the same data file (a dense periodic block of polydisperse, overlapping
spheres with random velocities and spins), so the configurations are identical to the last bit.

Where LIGGGHTS is not installed each file's test is skipped: it prints the reason and exits with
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

VARIANTS = {"elastic": (), "damping_friction": ("damping", "friction"),
            "all": ("damping", "friction", "rolling")}


def trajectory_error(a, b):
    ex, xs = max_rel_diff(a, b, POS)
    ev, vs = max_rel_diff(a, b, VEL)
    ew, ws = max_rel_diff(a, b, SPIN)
    return max(ex, ev, ew), f"x {ex:.1e} v {ev:.1e} w {ew:.1e}"


def moved(a, b):
    """how far the run took the state: the largest change of velocity, relative"""
    return max_rel_diff(a, b, VEL)[0]


# The block in a closed box (fix wall/pkd's and fix gravity/tree's decks)
WALL_MARGIN = 1.5e-3
WALL_DRIFT = (0.0, 0.0, -0.5)    # the block is thrown at the plane: it stays on it for a while


def wall_data():
    return block_data(margin=WALL_MARGIN, drift=WALL_DRIFT)


def main(cases):
    """Runs `cases` (pkdtest.main) where LIGGGHTS and the launcher are here; else skips, or
    fails where the set-up promised LIGGGHTS."""
    name = Path(sys.argv[0]).stem
    if not LIGGGHTS_HEADERS.exists() or shutil.which("liggghts") is None:
        reason = ("LIGGGHTS 3.8 is not installed (Debian packages liggghts and libliggghts-dev; "
                  "scripts/bootstrap.sh installs them)")
        if pkdtest.liggghts_required():
            print(f"FAIL: {reason}, but the set-up promised it (CI or PKDDEM_REQUIRE_LIGGGHTS)")
            print("0 passed, 1 failed")
            sys.exit(1)
        pkdtest.skip(f"{name}: {reason}")
    if not LAUNCHER.exists():
        print(f"FAIL: LIGGGHTS is installed but the launcher {LAUNCHER} was not built "
              "(cmake --build build builds target pkddem-liggghts)")
        print("0 passed, 1 failed")
        sys.exit(1)
    pkdtest.main(cases)
