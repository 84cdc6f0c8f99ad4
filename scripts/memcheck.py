#!/usr/bin/env python3
"""Runs integration tests with every LAMMPS under valgrind's memcheck, and fails on any memory
error (invalid read or write, use of an uninitialised value, bad free) whose stack reaches
pkddem's own code. Not part of the default suite: about 20 minutes for the default tests on
2 cores.

    .venv/bin/python scripts/memcheck.py [TEST ...]      (TEST: test_single, test_friction, ...)

It builds build-memcheck/ (or --build DIR): Release with -g, the gravity kernels built as their
baseline alone (PKDDEM_KERNEL_ONLY=1: valgrind does not decode every x86-64-v3 instruction of
theirs); ssdem's contact blocks run as the x86-64-v3 build where the CPU has AVX2 (valgrind has
no AVX-512), else generic. The wheel's MPICH (UCX) reports errors of its own at start-up; they
are left out, since no frame of theirs is in pkddem. Each process under valgrind (LAMMPS, and
bin/lmp's shell before it) writes its report to tests/integration/work/memcheck/vg.PID."""

import argparse
import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))
from benchlib import cpu_flags  # noqa: E402
REPORTS = ROOT / "tests" / "integration" / "work" / "memcheck"
# one or two quick tests per style: the contact law and its single(), friction, restarts, hsdem
# with walls, gravity's and the walls' stress cases (1 and 2 ranks)
DEFAULT_TESTS = ["test_single", "test_friction", "test_restart_layout", "test_hsdem_collisions",
                 "test_hsdem_walls", "test_stress_gravity", "test_stress_wall"]
ERROR_KINDS = re.compile(r"Invalid (read|write|free)|uninitialised|Mismatched free|"
                         r"overlap in|Syscall param")


def build(folder):
    flags = "-g -DPKDDEM_KERNEL_ONLY=1"
    subprocess.run(["cmake", "-S", str(ROOT), "-B", str(folder), "-G", "Ninja",
                    "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_CXX_FLAGS={flags}",
                    f"-DPKDDEM_VENV={ROOT / '.venv'}"], check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", str(folder), "--target", "pkddemplugin"], check=True)


def our_sources():
    """The file names of pkddem's sources, as valgrind prints them in a frame ("(file.cpp:12)")."""
    names = [p.name for p in (ROOT / "src" / "USER-PKDDEM").rglob("*")
             if p.suffix in (".cpp", ".h")]
    return re.compile(r"\((?:%s):\d+\)" % "|".join(map(re.escape, names)))


def our_errors(reports, ours):
    """The error records of the reports with a frame in pkddem's code: (report, first lines)."""
    found = []
    for report in sorted(reports):
        for record in re.split(r"\n==\d+== \n", report.read_text(errors="replace")):
            if ERROR_KINDS.search(record) and ours.search(record):
                found.append((report.name, "\n".join(record.splitlines()[:12])))
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("tests", nargs="*", default=DEFAULT_TESTS)
    ap.add_argument("--build", type=Path, default=ROOT / "build-memcheck",
                    help="the build folder (made or brought up to date here)")
    args = ap.parse_args()
    if shutil.which("valgrind") is None:
        sys.exit("memcheck.py: valgrind not found (Debian: apt-get install valgrind)")
    build(args.build)
    REPORTS.mkdir(parents=True, exist_ok=True)
    for old in REPORTS.glob("vg.*"):
        old.unlink()
    env = dict(os.environ, PKDDEM_BUILD=str(args.build), PKDDEM_TIMEOUT_SCALE="40",
               PKDDEM_BATCH_BUILD="x86-64-v3" if "avx2" in cpu_flags() else "generic",
               PKDDEM_LMP_PREFIX=shlex.join([
                   "valgrind", "--tool=memcheck", "--trace-children=yes", "--track-origins=yes",
                   "--num-callers=40", "--error-limit=no", f"--log-file={REPORTS}/vg.%p"]))
    failed = []
    for test in args.tests:
        script = ROOT / "tests" / "integration" / f"{test}.py"
        print(f"== {test} under memcheck", flush=True)
        if subprocess.run([sys.executable, str(script)], env=env).returncode != 0:
            failed.append(test)
    reports = list(REPORTS.glob("vg.*"))
    errors = our_errors(reports, our_sources())
    for name, head in errors:
        print(f"\n-- {name}\n{head}")
    print(f"\n{len(reports)} processes under memcheck; {len(errors)} memory errors in "
          f"pkddem's code; tests failed under memcheck: {', '.join(failed) or 'none'}")
    sys.exit(1 if errors or failed else 0)


if __name__ == "__main__":
    main()
