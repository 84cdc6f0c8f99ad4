"""One run of in.hopper in a folder of its own, as the S12 drivers (run_s12_baseline.py,
run_s12_trends.py) make them: the deck's log and flow file, and run.json (date, CPU, ranks,
commit, wall time).  A folder whose log is complete counts as done and is not run again."""
import datetime
import json
import os
import shutil
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import run_beverloo as rb  # noqa: E402  (the launcher and lmp)

sys.path.insert(0, os.path.join(ROOT, "bench"))
from benchlib import cpu_name, git_commit_marked, log_runs  # noqa: E402

SETTLED_DUMPS = ("dump.settled.particles", "dump.settled.network")


def log_path(folder, D):
    return os.path.join(folder, f"log.D{D:.4f}")


def complete(folder, D):
    path = log_path(folder, D)
    return os.path.isfile(path) and "grains out in" in open(path).read()


def run_case(folder, D, variables, np_, outputs):
    """Runs in.hopper with -var NAME VALUE for each of `variables` (and D, no trajectory) in
    folder; writes run.json.  `outputs`: the driver's results (its runs' folder, its table and
    plot), left out of the commit's dirty mark."""
    os.makedirs(folder, exist_ok=True)
    shutil.copy(os.path.join(HERE, "in.hopper"), folder)
    bed = variables.get("bed")
    filled_here = bed is None or not os.path.isfile(bed)
    cmd = [rb.MPIRUN, "-np", str(np_), rb.LMP, "-in", "in.hopper", "-var", "D", f"{D:.4f}",
           "-var", "traj_frames", "0"]
    for name, value in variables.items():
        cmd += ["-var", name, str(value)]
    cmd += ["-log", os.path.basename(log_path(folder, D)), "-screen", "none"]
    # the commit of the deck and the code as the run starts (later commits may land meanwhile)
    commit = git_commit_marked(ROOT, outputs=tuple(os.path.relpath(p, ROOT) for p in outputs))
    start = datetime.datetime.now()
    subprocess.run(cmd, cwd=folder, check=True)
    wall = (datetime.datetime.now() - start).total_seconds()
    record = {"date": start.date().isoformat(), "cpu": cpu_name(), "ranks": np_,
              "commit": commit, "wall_s": round(wall, 1), "filled_here": filled_here}
    with open(os.path.join(folder, "run.json"), "w") as f:
        json.dump(record, f, indent=1)
    for dump in SETTLED_DUMPS:       # about 10 MB each at S12's scale; the bed file has them
        path = os.path.join(folder, dump)
        if os.path.isfile(path):
            os.remove(path)
    return wall


def read_record(folder):
    with open(os.path.join(folder, "run.json")) as f:
        return json.load(f)


def loop_times(folder, D):
    """[seconds, steps, atom-steps, % CPU] of the fill and of the discharge, from the log's
    'Loop time' lines (the zero-step run that writes the settled bed separates them).  A run's
    atom-steps take the mean of its atoms at the start and at the end (the discharge drains
    them); % CPU is LAMMPS's "% CPU use" of the part's last run (under 100: the ranks shared
    their cores with other work)."""
    fill, discharge = [0.0, 0, 0.0, float("nan")], [0.0, 0, 0.0, float("nan")]
    part, atoms_before = fill, None
    with open(log_path(folder, D)) as f:
        runs = log_runs(f.read())
    for run in runs:
        start = run["atoms"] if atoms_before is None else atoms_before
        atoms_before = run["atoms"]
        if run["steps"] == 0:
            part = discharge
            continue
        part[0] += run["loop"]
        part[1] += run["steps"]
        part[2] += run["steps"] * 0.5 * (start + run["atoms"])
        if run["cpu"] is not None:
            part[3] = run["cpu"]
    return fill, discharge


def core_us_per_grain_step(part, ranks):
    """The CPU cost of a part of loop_times: core-microseconds per grain-step."""
    return part[0] * ranks / max(part[2], 1) * 1e6


def mean_and_error(values):
    """Mean and standard error of the mean (nan for one value)."""
    v = np.asarray(values, dtype=float)
    return v.mean(), (v.std(ddof=1) / np.sqrt(len(v)) if len(v) > 1 else float("nan"))
