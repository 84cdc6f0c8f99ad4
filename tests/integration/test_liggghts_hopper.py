"""The hopper example in LIGGGHTS 3.8 (the pkddem-liggghts launcher):
examples/hopper/in.hopper.liggghts, reduced (about 230 grains, 2 ranks): grains flow out and
out + in = total; again from the settled bed it wrote.
The shared engines and skip: liggghts_engine.py.
"""

import shutil
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pkdtest  # noqa: E402
import liggghts_engine  # noqa: E402
from liggghts_engine import (  # noqa: E402
    LAUNCHER, OMPI_MPIRUN, WORK, liggghts_env)

# ---------------------------------------------------------------------------------------------
# examples/hopper/in.hopper.liggghts, reduced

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


if __name__ == "__main__":
    liggghts_engine.main([test_hopper_example])
