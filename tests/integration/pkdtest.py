"""Shared helpers of the integration tests: run LAMMPS decks with the pkddem plugin and check
numbers they print. A deck reports results with  print "PKD name value"  lines; run() returns
them as a dict of floats. Each test file is a ctest test that runs its cases and exits non-zero
if any fails."""

import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import traceback
from pathlib import Path

ROOT = Path(os.environ.get("PKDDEM_ROOT", Path(__file__).resolve().parents[2]))
BUILD = Path(os.environ.get("PKDDEM_BUILD", ROOT / "build"))
LMP = Path(os.environ.get("PKDDEM_LMP", ROOT / "bin" / "lmp"))
MPIRUN = Path(os.environ.get("PKDDEM_MPIRUN", ROOT / ".venv" / "bin" / "mpirun"))
# A command each LAMMPS runs under, inside mpirun (valgrind, for scripts/memcheck.py), and the
# factor it stretches the runs' time limits by
LMP_PREFIX = shlex.split(os.environ.get("PKDDEM_LMP_PREFIX", ""))
TIMEOUT_SCALE = float(os.environ.get("PKDDEM_TIMEOUT_SCALE", "1"))
PLUGIN = BUILD / "pkddemplugin.so"
WORK = Path(os.environ.get("PKDDEM_WORK", ROOT / "tests" / "integration" / "work"))
# Options for the launcher before -np (Open MPI run as root: --allow-run-as-root --oversubscribe).
MPIRUN_ARGS = shlex.split(os.environ.get("PKDDEM_MPIRUN_ARGS", ""))
# PKDDEM_PLUGIN_LOAD=1: each deck begins with "plugin load PLUGIN", for a LAMMPS that does not
# load plugins from LAMMPS_PLUGIN_PATH at start-up (29 Sep 2021; scripts/test_site_lammps.sh)
PLUGIN_LOAD = os.environ.get("PKDDEM_PLUGIN_LOAD", "0") == "1"

# The head of a deck of granular spheres in an open box (SI units), as pair_style ssdem needs.
SPHERES_HEAD = """units si
atom_style sphere
atom_modify map array
boundary f f f
comm_modify vel yes
"""

_RESULT = re.compile(r"^PKD\s+(\S+)\s+(\S+)\s*$", re.M)


class Run:
    def __init__(self, proc, workdir):
        self.returncode = proc.returncode
        self.output = proc.stdout + proc.stderr
        self.workdir = workdir
        self.values = {k: float(v) for k, v in _RESULT.findall(proc.stdout)}

    def __getitem__(self, key):
        if key not in self.values:
            raise KeyError(f"deck printed no 'PKD {key}' line; output tail:\n{self.output[-3000:]}")
        return self.values[key]

    def error_message(self):
        """The first LAMMPS ERROR line, or None."""
        for line in self.output.splitlines():
            if "ERROR" in line:
                return line.strip()
        return None

    def error_text(self):
        """The first ERROR with the lines that continue it (up to its '(src/...)' tag), or None:
        some LAMMPS messages list details on the lines after the ERROR line."""
        lines = self.output.splitlines()
        for k, line in enumerate(lines):
            if "ERROR" in line:
                out = [line.strip()]
                for more in lines[k + 1:k + 8]:
                    if "(src/" in out[-1]:
                        break
                    out.append(more.strip())
                return " ".join(out)
        return None


def malformed_input_problem(name, run, hang, expected):
    """What is wrong with how a malformed deck failed, or None: it must exit non-zero, not by a
    signal, with an ERROR naming each of `expected` (a word or a list of words). `run` and
    `hang` are what running it gave: a Run, or None with a description of the hang."""
    if hang:
        return f"{name}: {hang}"
    words = [expected] if isinstance(expected, str) else list(expected)
    msg = run.error_text()
    if run.returncode == 0:
        return f"{name}: accepted (returncode 0); expected an ERROR naming {words}"
    if crashed(run.returncode):
        return f"{name}: crashed (returncode {run.returncode})\n{run.output[-1500:]}"
    if msg is None:
        return f"{name}: returncode {run.returncode} but no ERROR line\n{run.output[-1500:]}"
    missing = [w for w in words if w.lower() not in msg.lower()]
    if missing:
        return f"{name}: ERROR line does not name {missing}: {msg}"
    return None


def malformed_decks_fail(cases, prefix, timeout=60):
    """Runs each (name, deck, expected) case in WORK/prefix/name and raises, listing them, for
    the cases that did not fail cleanly with an ERROR naming `expected` (see
    malformed_input_problem). Returns the number of cases."""
    problems = []
    for name, deck, expected in cases:
        try:
            r, hang = run(deck, f"{prefix}/{name}", check=False, timeout=timeout), None
        except subprocess.TimeoutExpired:
            r, hang = None, f"hung (no exit within {timeout} s)"
        problem = malformed_input_problem(name, r, hang, expected)
        if problem:
            problems.append(problem)
    if problems:
        raise AssertionError(f"{len(problems)} of {len(cases)} cases:\n" + "\n".join(problems))
    return len(cases)


def computes_current(*ids):
    """Deck lines that evaluate the per-atom computes `ids` at the end of every run (thermo
    prints their sums), so that a write_dump after the run may use them: LAMMPS 29 Sep 2021
    refuses a compute that the run did not evaluate at its last step ("Compute used in dump
    between runs is not current"); 22 Jul 2025 evaluates it for the dump."""
    columns = " ".join(f"c_{i}" for i in ids)
    sums = " ".join(f"c_pkd_current[{k + 1}]" for k in range(len(ids)))
    return f"compute pkd_current all reduce sum {columns}\nthermo_style custom step atoms {sums}\n"


def copy_example(name, ignore=("*.png", "*.dat", "*.dump", "dump.*", "log.*")):
    """A fresh copy of examples/name in WORK/name, without its outputs; returns the folder."""
    work = WORK / name
    if work.exists():
        shutil.rmtree(work)
    shutil.copytree(ROOT / "examples" / name, work, ignore=shutil.ignore_patterns(*ignore))
    return work


# Small 3-vector algebra on tuples, for checks written out by hand.
def vec(row, a, b, c):
    return (row[a], row[b], row[c])


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def scale(s, a):
    return tuple(s * x for x in a)


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def norm(a):
    return math.sqrt(dot(a, a))


def read_atoms(path):
    """A custom dump of one snapshot (write_dump) -> {atom ID: {column: value}}."""
    lines = Path(path).read_text().splitlines()
    head = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
    columns = lines[head].split()[2:]
    atoms = {}
    for line in lines[head + 1:]:
        row = dict(zip(columns, (float(v) for v in line.split())))
        atoms[int(row["id"])] = row
    return atoms


def crashed(returncode):
    """Killed by a signal: negative under subprocess; 128 + signal when a launcher relays it."""
    return returncode < 0 or returncode in (128 + 6, 128 + 9, 128 + 11, 128 + 7, 128 + 8)


def damping_ratio(e):
    """zeta of a linear spring-dashpot with restitution e: C = 2 zeta sqrt(k mu) (S12 eq. 15)."""
    ln_e = math.log(e)
    return -ln_e / math.sqrt(math.pi**2 + ln_e**2)


def contact_time(kn, en, mu):
    """Duration of a contact of the damped linear oscillator, tau = pi sqrt(mu/kn)/sqrt(1-zeta^2)."""
    return math.pi * math.sqrt(mu / kn) / math.sqrt(1.0 - damping_ratio(en) ** 2)


def env():
    e = dict(os.environ)
    e["LAMMPS_PLUGIN_PATH"] = str(BUILD)
    e["LAMMPS_POTENTIALS"] = str(ROOT / "potentials")
    e["OMP_NUM_THREADS"] = "1"
    return e


def lmp_command(args, nprocs=1):
    """The command line that runs LAMMPS with `args` on nprocs MPI ranks (mpirun for more than
    one), under LMP_PREFIX where one is set."""
    cmd = LMP_PREFIX + [str(LMP)] + list(args)
    return [str(MPIRUN)] + MPIRUN_ARGS + ["-np", str(nprocs)] + cmd if nprocs > 1 else cmd


def run(deck, name, nprocs=1, timeout=600, files=None, check=True, cite=None):
    """Runs deck (text) in WORK/name with nprocs MPI ranks. files: {filename: text} written
    beside it. check=True raises if LAMMPS fails. cite: None runs with -nocite (no citation
    reminder); a file name runs with -cite FILE, where LAMMPS writes the papers of the styles the
    deck used, in BibTeX."""
    workdir = WORK / name
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.deck").write_text((f"plugin load {PLUGIN}\n" if PLUGIN_LOAD else "") + deck)
    for fname, text in (files or {}).items():
        (workdir / fname).write_text(text)
    cmd = lmp_command(["-in", "in.deck", "-log", "log.lammps"]
                      + (["-cite", cite] if cite else ["-nocite"]), nprocs)
    proc = subprocess.run(cmd, cwd=workdir, env=env(), capture_output=True, text=True,
                          timeout=timeout * TIMEOUT_SCALE, stdin=subprocess.DEVNULL)
    result = Run(proc, workdir)
    if check and result.returncode != 0:
        raise AssertionError(f"LAMMPS failed ({result.returncode}) in {workdir}:\n"
                             f"{result.output[-3000:]}")
    return result


def assert_close(actual, expected, rel, what):
    err = abs(actual - expected) / max(abs(expected), 1e-300)
    if not err <= rel:
        raise AssertionError(f"{what}: {actual!r} vs expected {expected!r}: relative error "
                             f"{err:.3g} > {rel:g}")
    return err


# The exit status of a test file that could not run here: ctest reports it as skipped
# (SKIP_RETURN_CODE in tests/CMakeLists.txt), so a skip never shows as a pass.
SKIP = 77


def skip(reason):
    print(f"SKIP {reason}", flush=True)
    sys.exit(SKIP)


def liggghts_required():
    """The set-up promised LIGGGHTS: in CI (scripts/bootstrap.sh installs it, or fails there) or
    where PKDDEM_REQUIRE_LIGGGHTS=1."""
    return (os.environ.get("PKDDEM_REQUIRE_LIGGGHTS") == "1"
            or os.environ.get("CI", "").lower() == "true")


def main(cases):
    """Runs each case (a function); prints one line per case and 'N passed, M failed'."""
    passed = failed = 0
    for case in cases:
        try:
            note = case()
            passed += 1
            print(f"PASS {case.__name__}" + (f": {note}" if note else ""), flush=True)
        except Exception:  # noqa: BLE001 - report every failure, keep going
            failed += 1
            print(f"FAIL {case.__name__}\n{traceback.format_exc()}", flush=True)
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)
