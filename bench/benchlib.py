"""Helpers shared by the benchmark scripts in bench/ (import with bench/ on sys.path)."""

import hashlib
import os
import re
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path


def cpu_name():
    """The CPU model from /proc/cpuinfo, for the results' headers."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def cpu_flags():
    """The instruction-set flags of /proc/cpuinfo's first CPU (avx2, avx512f, ...), as a set."""
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def run_on_own_core(run, min_cpu, describe, tries=3):
    """Calls run() (a timed benchmark run whose result has "cpu", its CPU use in percent of its
    wall time) until one had its core to itself (cpu >= min_cpu), at most `tries` times, printing
    describe(result) for each; returns the last result."""
    for attempt in range(tries):
        t = run()
        busy = t["cpu"] < min_cpu
        again = ", shared core: again" if busy and attempt < tries - 1 else ""
        print(f"{describe(t)} ({t['cpu']:.0f}% CPU{again})", flush=True)
        if not busy:
            break
    return t


def run_timed(cmd, cwd, env=None, idle=0.0):
    """Runs one engine; returns the process's CPU use, %: its CPU time over its wall time less
    `idle`, the engine's idle start-up (LIGGGHTS: Open MPI's singleton start, ~0.4 s; measured
    by startup_idle())."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.time()
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True,
                          stdin=subprocess.DEVNULL)
    wall = time.time() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.exit(f"failed ({proc.returncode}): {' '.join(map(str, cmd))}\n"
                 f"{(proc.stdout + proc.stderr)[-3000:]}")
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return 100.0 * cpu / max(wall - idle, cpu, 1e-9) if idle else 100.0 * cpu / wall


def startup_idle(binary, workdir, env):
    """Wall time less CPU time of `binary` (LIGGGHTS) on an empty deck (the smallest of 3): the
    idle part of its start-up, taken off each timed run's wall time for its CPU use."""
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.empty").write_text("units si\natom_style sphere\n")
    idle = []
    for _ in range(3):
        r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.time()
        subprocess.run([str(binary), "-in", "in.empty", "-log", "none", "-screen", "none"],
                       cwd=workdir, env=env, capture_output=True, stdin=subprocess.DEVNULL,
                       check=True)
        wall = time.time() - t0
        r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
        idle.append(wall - (r1.ru_utime - r0.ru_utime) - (r1.ru_stime - r0.ru_stime))
    return max(0.0, min(idle))


LOOP_TIME = re.compile(r"^Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)
_LIGGGHTS_SECTION = re.compile(r"^(\w+)\s+time \(%\) = (\S+)")
_COUNTS = {"neighbors": "Total # of neighbors = ", "builds": "Neighbor list builds = ",
           "dangerous": "Dangerous builds = "}


def _number(word):
    try:
        return float(word)
    except ValueError:
        return None


def log_runs(text):
    """Every run of a LAMMPS or LIGGGHTS log, in order, as a dict:
    loop, ranks, steps, atoms (at the run's end): from its "Loop time" line;
    cpu: its "% CPU use" (None where the log has none: LIGGGHTS 3.8);
    sections: the seconds of each section of its breakdown, by the name the log prints
      (LAMMPS: Pair Neigh Comm Output Modify Other, the avg column; LIGGGHTS 3.8: Pair Neigh
      Comm Outpt Other, where Other holds the fixes);
    neighbors, builds, dangerous: the counts printed after the breakdown (None if absent);
    rows: its thermo rows, as dicts by the header's column names."""
    runs, header, rows = [], None, []
    loops = list(LOOP_TIME.finditer(text))
    ends = [m.start() for m in loops[1:]] + [len(text)]    # a run's breakdown ends there
    before = 0
    for m, end in zip(loops, ends):
        for line in text[before:m.start()].splitlines():
            words = line.split()
            if words[:1] == ["Step"]:
                header, rows = words, []
            elif header is not None and len(words) == len(header):
                values = [_number(w) for w in words]
                if None not in values:
                    rows.append(dict(zip(header, values)))
        run = {"loop": float(m.group(1)), "ranks": int(m.group(2)), "steps": int(m.group(3)),
               "atoms": int(m.group(4)), "cpu": None, "sections": {}, "rows": rows}
        run.update(dict.fromkeys(_COUNTS))
        for line in text[m.end():end].splitlines():
            cells = line.split("|")
            liggghts = _LIGGGHTS_SECTION.match(line)
            if len(cells) >= 3 and re.fullmatch(r"\w+", cells[0].strip()):
                seconds = _number(cells[2].strip())    # min | avg | max ("Other": avg only)
                if seconds is not None:
                    run["sections"].setdefault(cells[0].strip(), seconds)
            elif liggghts:
                run["sections"].setdefault(liggghts.group(1), float(liggghts.group(2)))
            elif run["cpu"] is None and re.match(r"^\S+% CPU use", line):
                run["cpu"] = float(line.split("%")[0])
            for key, label in _COUNTS.items():
                if line.startswith(label) and run[key] is None:
                    run[key] = int(line[len(label):].split()[0])
        runs.append(run)
        header, rows, before = None, [], m.end()    # the next run's rows follow this line
    return runs


def last_timed_run(text):
    """The last run with steps > 0 of a log (log_runs): not a "run 0" that only sets up."""
    runs = [run for run in log_runs(text) if run["steps"] > 0]
    if not runs:
        raise ValueError("no Loop time in log")
    return runs[-1]


def loop_breakdown(text):
    """last_timed_run(text), flat: {loop, ranks, steps, atoms, cpu (NaN where not printed),
    neighbors, builds, dangerous} and each section's seconds under its name in lower case."""
    run = last_timed_run(text)
    out = {k: v for k, v in run.items() if k not in ("sections", "rows")}
    out["cpu"] = float("nan") if run["cpu"] is None else run["cpu"]
    out.update((name.lower(), seconds) for name, seconds in run["sections"].items())
    return out


def best_and_median(values):
    """(best, median) of repeated timings."""
    return min(values), statistics.median(values)


def git_commit(root):
    """The short commit of the checkout at root, for the results' headers."""
    try:
        return subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, text=True,
                              capture_output=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def git_commit_marked(root, outputs=("bench/results",)):
    """git_commit(root), with "+dirty" where tracked files differ from that commit (the results
    folders in `outputs` aside: a benchmark rewrites its own tables there)."""
    commit = git_commit(root)
    cmd = ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no", "--", "."]
    cmd += [f":(exclude){path}" for path in outputs]
    out = subprocess.run(cmd, capture_output=True, text=True).stdout
    return commit + ("+dirty" if out.strip() else "")


def plugin_snapshot(root, snap_dir, plugin="pkddemplugin.so"):
    """A copy of root/build/<plugin> taken now, under the build lock (or, if the lock does not
    come within a minute, once the library has been left untouched for a minute), so that one
    build measures everything even if build/ is rebuilt meanwhile. Returns (lmp, env, info):
    the wheel's lmp executable, the environment bin/pkddem-env would set with the copy as the
    only plugin folder, and {"built": UTC time of the library, "md5": its md5}."""
    root, snap_dir = Path(root), Path(snap_dir)
    snap_dir.mkdir(parents=True, exist_ok=True)
    src, dest = root / "build" / plugin, snap_dir / plugin
    locked = subprocess.run(["flock", "-w", "60", "/tmp/pkddem-build.lock", "cp", "-p", str(src),
                             str(dest)]).returncode == 0
    while not locked:
        if time.time() - src.stat().st_mtime > 60:
            shutil.copy2(src, dest)
            if src.stat().st_mtime == dest.stat().st_mtime:
                break
        time.sleep(10)
    exe = sorted(root.glob(".venv/lib/python3*/site-packages/lammps/lmp"))[0]
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = str(root / ".venv" / "lib") + (
        ":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    env["LAMMPS_PLUGIN_PATH"] = str(snap_dir)
    env["LAMMPS_POTENTIALS"] = str(root / "potentials")
    env["OMP_NUM_THREADS"] = "1"
    info = {"built": time.strftime("%Y-%m-%d %H:%M", time.gmtime(dest.stat().st_mtime)),
            "md5": hashlib.md5(dest.read_bytes()).hexdigest()}
    return exe, env, info


def src_dirty(root):
    """Whether the checkout's src/ has uncommitted changes (a build of it is not its commit's)."""
    out = subprocess.run(["git", "-C", str(root), "status", "--porcelain",
                          "--untracked-files=no", "src"], capture_output=True, text=True).stdout
    return bool(out.strip())
