"""Stress battery: stiff, extreme and careless input for each of the four styles.
This module is what the battery's files share (the outcomes, the checks, the runner);
the cases are in test_stress_ssdem.py, test_stress_wall.py, test_stress_hsdem.py and
test_stress_gravity.py, one ctest test each; test_stress_docs.py checks docs/accuracy.md's
tables of them.

For pair_style ssdem, fix wall/pkd, fix hsdem and fix gravity/tree, a table of at least 30 small
decks each: NaN, inf, negative, zero and huge values (literal 'nan', 'inf', '1e400' and inf/NaN
made by variables), zero and huge radii, coincident particles, particles on wall planes, axes,
edges, corners, poles and tree-cell boundaries, 300 m/s impacts, timesteps from tau/200 to
tau/2, theta 0 and 1.5, N = 0, 1 and 2 for the tree. Each case states its outcome:

* `error`: the deck must exit non-zero, not by a signal, within the timeout, with an ERROR whose
  text (the ERROR line with its continuation, and LAMMPS's "Last input line") matches every
  regex given: the command, the keyword and the value;
* `finite`: the deck must run to its end, print no nan or inf (screen output and the dumps of
  the atoms before and after the run), give the warnings listed (if any), and pass the case's
  check: momentum or energy kept to a stated tolerance, or a force against Newton's law.

A hang (no exit within the case's timeout: the whole process group is killed) and a crash (a
signal, or an exit without an ERROR line) fail the case. The cases run on 2 workers. The cases
that other test files already hold (test_bad_input, test_guards, the styles' own tests) are not
repeated here.
"""

import concurrent.futures
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402

TIMEOUT = 40 * pkdtest.TIMEOUT_SCALE    # seconds per case: every deck takes under 2 s here
WORKERS = 2

STATE_COLUMNS = "id mass radius x y z vx vy vz omegax omegay omegaz"
DUMP_COLUMNS = STATE_COLUMNS + " fx fy fz"


def dump(name):
    """A dump of every atom; "init" (written before the first run) leaves forces out, since
    LAMMPS has not computed them yet and its force array holds whatever memory it was given
    (a NaN at times, on 2 ranks)."""
    columns = STATE_COLUMNS if name == "init" else DUMP_COLUMNS
    return f"write_dump all custom {name}.dump {columns} modify format float %.17g\n"


INF = "variable inf equal 1e300*1e300\n"                       # an equal-style inf
NAN_ATOM = "variable nan atom 1e300*1e300-1e300*1e300\n"        # an atom-style NaN
INF_ATOM = "variable infa atom 1e300*1e300\n"                   # an atom-style inf


# LAMMPS's own messages for a number it does not read (utils::numeric): they name the value;
# the command and keyword are in the "Last input line" that follows
def not_a_number(word):
    return r"Expected floating point parameter instead of '%s'" % word


OUT_OF_RANGE = r"Floating point number 1e400 .* is out of range"

# the mass of the 1 cm glass-like sphere (si) of the 300 m/s impacts
SI_MASS = 2500.0 * math.pi / 6.0 * 0.01 ** 3


class Case:
    def __init__(self, name, style, deck, error=None, check=None, warn=None, nprocs=1,
                 files=None, note=""):
        self.name, self.style, self.deck = name, style, deck
        self.error, self.check, self.warn = error, check, warn or []
        self.nprocs, self.files, self.note = nprocs, files or {}, note


# --------------------------------------------------------------------------------------------
# checks of finite runs: each takes (run, atoms before, atoms after) and raises if wrong

def momentum(atoms):
    return [sum(a["mass"] * a[c] for a in atoms.values()) for c in ("vx", "vy", "vz")]


def momentum_scale(atoms):
    return sum(a["mass"] * math.sqrt(a["vx"] ** 2 + a["vy"] ** 2 + a["vz"] ** 2)
               for a in atoms.values())


def kinetic(atoms):
    ke = 0.0
    for a in atoms.values():
        ke += 0.5 * a["mass"] * (a["vx"] ** 2 + a["vy"] ** 2 + a["vz"] ** 2)
        ke += 0.2 * a["mass"] * a["radius"] ** 2 * (a["omegax"] ** 2 + a["omegay"] ** 2 +
                                                     a["omegaz"] ** 2)
    return ke


def momentum_kept(tol):
    """Total linear momentum kept to tol of sum m|v| (pair forces are equal and opposite)."""
    def check(r, before, after):
        p0, p1 = momentum(before), momentum(after)
        scale = max(momentum_scale(before), momentum_scale(after), 1e-300)
        d = max(abs(a - b) for a, b in zip(p0, p1)) / scale
        assert d <= tol, f"momentum changed by {d:.3g} of sum m|v| (> {tol:g})"
        return f"momentum kept to {d:.2g}"
    check.what = f"momentum kept to {tol:g} of sum m|v|"
    return check


def energy_kept(tol):
    def check(r, before, after):
        e0, e1 = kinetic(before), kinetic(after)
        d = abs(e1 - e0) / max(e0, 1e-300)
        assert d <= tol, f"kinetic energy {e0!r} -> {e1!r}: {d:.3g} (> {tol:g})"
        return f"energy kept to {d:.2g}"
    check.what = f"kinetic energy kept to {tol:g}"
    return check


def all_of(*checks):
    def check(r, before, after):
        return "; ".join(filter(None, (c(r, before, after) for c in checks)))
    check.what = "; ".join(c.what for c in checks)
    return check


def unmoved(tol=0.0):
    """Every atom where it was and as fast as it was (no force acted)."""
    def check(r, before, after):
        for k, a in before.items():
            for c in ("x", "y", "z", "vx", "vy", "vz"):
                if abs(after[k][c] - a[c]) > tol:
                    raise AssertionError(f"atom {k} {c}: {a[c]!r} -> {after[k][c]!r}")
        return "no force acted"
    check.what = "no force: every atom where it was, as fast"
    return check


def velocity_of(atom, comp, expected, rel):
    def check(r, before, after):
        got = after[atom][comp]
        err = abs(got - expected) / max(abs(expected), 1e-300)
        assert err <= rel, f"atom {atom} {comp} = {got!r}, expected {expected!r} (rel {err:.3g})"
        return f"{comp} = {got:.6g}"
    check.what = f"atom {atom} {comp} = {expected:.6g} to {rel:g}"
    return check


def above(atom, comp, bound):
    def check(r, before, after):
        assert after[atom][comp] >= bound, f"atom {atom} {comp} = {after[atom][comp]!r} < {bound!r}"
        return f"{comp} = {after[atom][comp]:.6g} >= {bound:g}"
    check.what = f"atom {atom} {comp} >= {bound:g}"
    return check


def atoms_count(n):
    def check(r, before, after):
        assert len(after) == n, f"{len(after)} atoms, expected {n}"
        return None
    check.what = f"{n} atoms"
    return check



# --------------------------------------------------------------------------------------------
# the runner

_NUMBER_NOT_FINITE = re.compile(r"(?<![A-Za-z])[-+]?(nan|inf)(?![A-Za-z])", re.I)


def run_case(case):
    """Runs a case in its own process group; returns (Run or None, hang description or None)."""
    workdir = pkdtest.WORK / "stress" / case.name
    workdir.mkdir(parents=True, exist_ok=True)
    for stale in workdir.glob("*.dump"):
        stale.unlink()
    (workdir / "in.deck").write_text(case.deck)
    for fname, text in case.files.items():
        (workdir / fname).write_text(text)
    cmd = pkdtest.lmp_command(["-in", "in.deck", "-log", "log.lammps", "-nocite"], case.nprocs)
    proc = subprocess.Popen(cmd, cwd=workdir, env=pkdtest.env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL,
                            start_new_session=True)
    try:
        out, err = proc.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
        return None, f"hung (no exit within {TIMEOUT} s)"
    done = subprocess.CompletedProcess(cmd, proc.returncode, out, err)
    return pkdtest.Run(done, workdir), None


def error_problem(case, r):
    if r.returncode == 0:
        return f"accepted (returncode 0); expected an ERROR matching {case.error}"
    if pkdtest.crashed(r.returncode):
        return f"crashed (returncode {r.returncode})\n{r.output[-1500:]}"
    text = r.error_text()
    if text is None:
        return f"returncode {r.returncode} but no ERROR line\n{r.output[-1500:]}"
    last = [l.strip() for l in r.output.splitlines() if l.startswith("Last input line")]
    text = " ".join([text] + last[:1])
    missing = [p for p in case.error if not re.search(p, text, re.I)]
    if missing:
        return f"ERROR does not match {missing}: {text}"
    return None


def finite_problem(case, r):
    if r.returncode != 0:
        return (f"failed (returncode {r.returncode}): {r.error_text()}\n"
                + ("" if r.error_text() else r.output[-1500:]))
    bad = [l for l in r.output.splitlines() if _NUMBER_NOT_FINITE.search(l)]
    if bad:
        return f"nan or inf in the output: {bad[:3]}"
    for w in case.warn:
        if not any(re.search(w, l) for l in r.output.splitlines() if "WARNING" in l):
            return f"no WARNING matching {w!r}"
    atoms = {}
    for which in ("init", "final"):
        path = r.workdir / f"{which}.dump"
        if not path.exists():
            return f"no {which}.dump"
        atoms[which] = pkdtest.read_atoms(path) if path.read_text().count("\n") > 9 else {}
        for k, a in atoms[which].items():
            for col, v in a.items():
                if not math.isfinite(v):
                    return f"{which}.dump: atom {k} {col} = {v}"
    if case.check:
        try:
            case.measured = case.check(r, atoms["init"], atoms["final"])
        except AssertionError as e:
            return str(e)
    return None


def judge(case):
    start = time.monotonic()
    r, hang = run_case(case)
    seconds = time.monotonic() - start
    if hang:
        return case, hang, seconds
    if case.error:
        return case, error_problem(case, r), seconds
    return case, finite_problem(case, r), seconds


def run_battery(cases):
    problems = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=WORKERS) as pool:
        for case, problem, seconds in pool.map(judge, cases):
            status = "ok  " if problem is None else "FAIL"
            detail = problem or getattr(case, "measured", None)
            print(f"  {status} {case.name} ({seconds:.1f} s)"
                  + (f": {detail}" if detail else ""), flush=True)
            if problem:
                problems.append(f"{case.name}: {problem}")
    return problems


def make_style_test(style, cases):
    """The ctest case of one style's battery: every case passes (at least 30 of them)."""
    def test():
        assert len(cases) >= 30, f"{style}: only {len(cases)} cases"
        problems = run_battery(cases)
        if problems:
            raise AssertionError(f"{len(problems)} of {len(cases)} {style} cases:\n"
                                 + "\n".join(problems))
        errors = sum(1 for c in cases if c.error)
        return f"{len(cases)} cases: {errors} clear ERRORs, {len(cases) - errors} finite runs"
    test.__name__ = f"test_{style}_stress"
    return test


def readable(pattern):
    """A regex of an expected message as text for the docs."""
    text = re.sub(r"\\S\+|\.\*|\[0-9\.\]\+|\\d\*", "...", pattern)
    text = text.replace("\\d", "N").replace("\\b", "").replace("\\", "")
    return text.replace("|", " or ")


def style_table(title, cases):
    """One style's docs/accuracy.md table of its cases."""
    out = [f"**{title}** ({len(cases)} cases)", "", "| case | outcome |", "|---|---|"]
    for c in cases:
        if c.error:
            what = "ERROR: " + " / ".join(f"`{readable(p)}`" for p in c.error)
        else:
            what = "finite" + (": " + c.check.what if c.check else "")
            if c.warn:
                what += "; WARNING: " + " / ".join(f"`{readable(p)}`" for p in c.warn)
        if c.note:
            what += f" ({c.note})"
        what = what.replace("|", "\\|")    # (a table cell)
        ranks = " (2 ranks)" if c.nprocs > 1 else ""
        out.append(f"| `{c.name}`{ranks} | {what} |")
    out.append("")
    return out


def main(style, cases):
    """A style file's main: with NAME arguments, runs the cases whose names match them (exit 1
    if any fails); else the style's test, as ctest runs it."""
    names = {c.name for c in cases}
    assert len(names) == len(cases), "two cases share a name"
    only = [a for a in sys.argv[1:] if not a.startswith("-")]
    if only:
        sys.exit(1 if run_battery([c for c in cases if any(re.search(o, c.name) for o in only)])
                 else 0)
    pkdtest.main([make_style_test(style, cases)])
