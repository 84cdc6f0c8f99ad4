#!/usr/bin/env python3
"""pkddem benchmark: instructions executed by pair_style ssdem against the stock LAMMPS granular
styles (valgrind's callgrind), on run_ssdem_bench.py's bed and scenes, for each build of ssdem's
contact blocks.

Why: on a shared virtual machine one style's timings spread by up to 1.6x between repeats
(docs/bench_ssdem.md), while the instructions a run executes do not depend on what else the
machine runs. So these counts compare builds, and a change against its parent, where timings
on such a machine cannot. They are not time: a vector instruction does more than a scalar one,
and a cache miss or a mispredicted branch costs no instruction. The issue's targets stay the
timed ratios of run_ssdem_bench.py.

Each run is the bed deck (bench/ssdem_bed/in.bed) under `valgrind --tool=callgrind`, from the
settled state that run_ssdem_bench.py writes (bench/results/ssdem_bed.data; made here if
missing): --warmup steps, then --steps. The figures are the inclusive instruction counts of the
pair style's compute() (Pair) and of the integrator's run (Loop), over every force evaluation
of the three runs (warm-up, timed run, and the zero-step run that counts contacts: each run's
setup evaluates the forces once more), and the Pair count per contact and evaluation.
valgrind runs no AVX-512, so the x86-64-v4 builds cannot be counted.

Usage: .venv/bin/python bench/run_ssdem_instructions.py [--scenes settled chute]
           [--builds generic x86-64-v3 x86-64-v3-gather] [--steps 40] [--warmup 20]
           [--root CHECKOUT]   (another checkout or worktree: its build/pkddemplugin.so)
Writes bench/results/ssdem_instructions.md (logs and callgrind files: bench/results/callgrind/,
git-ignored). A run takes about a minute.
"""

import argparse
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import run_ssdem_bench as bench  # noqa: E402  (the bed, its scenes, builds and log reader)
from benchlib import cpu_name, git_commit_marked, plugin_snapshot  # noqa: E402

OUT = bench.RESULTS / "callgrind"
# (ssdem style, the stock style with the same terms)
PAIRS = [("ssdem_plain", "hooke_history"), ("ssdem_full", "granular")]
COUNTED_BUILDS = ["generic", "x86-64-v3", "x86-64-v3-gather"]    # valgrind: no AVX-512
PAIR_COMPUTE = re.compile(r"^\s*([\d,]+) .*LAMMPS_NS::Pair\w+::compute\(int, int\)", re.M)
LOOP = re.compile(r"^\s*([\d,]+) .*LAMMPS_NS::Verlet::run\(int\)", re.M)


def count(text, pattern, what):
    m = pattern.search(text)
    if not m:
        sys.exit(f"callgrind_annotate printed no {what}")
    return int(m.group(1).replace(",", ""))


def counted_run(exe, env, style, build, scene, args):
    """One run under callgrind: {"pair", "loop": instructions, "contacts", "evaluations",
    "build_ran", "ke"}."""
    tag = f"{scene}.{style}.{build or 'stock'}"
    log, cg = OUT / f"{tag}.log", OUT / f"{tag}.callgrind"
    run_env = dict(env)
    if build:
        run_env["PKDDEM_BATCH_BUILD"] = build
    cmd = ["valgrind", "--tool=callgrind", f"--callgrind-out-file={cg}", str(exe),
           "-in", str(bench.BED_DECK), "-log", str(log), "-screen", "none", "-nocite",
           "-var", "style", style, "-var", "scene", scene, "-var", "data", str(bench.BED_DATA),
           "-var", "warmup", str(args.warmup), "-var", "steps", str(args.steps),
           "-var", "theta", str(args.theta), "-var", "vtop", str(args.vtop)]
    proc = subprocess.run(cmd, cwd=OUT, env=run_env, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"{tag}: LAMMPS under valgrind failed (rc {proc.returncode}):\n"
                 f"{proc.stderr[-2000:]}")
    text = log.read_text()
    timing = bench.parse_timing(text)
    annotated = subprocess.run(["callgrind_annotate", "--inclusive=yes", str(cg)],
                               capture_output=True, text=True, check=True).stdout
    return {"pair": count(annotated, PAIR_COMPUTE, "Pair compute()"),
            "loop": count(annotated, LOOP, "Verlet::run"),
            "contacts": timing["contacts"], "evaluations": args.warmup + args.steps + 3,
            "build_ran": timing["build_ran"], "ke": timing["ke"]}


def per_contact(r):
    return r["pair"] / (r["contacts"] * r["evaluations"])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", nargs="+", choices=bench.SCENES, default=bench.SCENES)
    ap.add_argument("--builds", nargs="+", choices=COUNTED_BUILDS, default=COUNTED_BUILDS)
    ap.add_argument("--steps", type=int, default=40)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--theta", type=float, default=30.0, help="the chute's tilt (degrees)")
    ap.add_argument("--vtop", type=float, default=0.25, help="the chute's initial shear (m/s)")
    ap.add_argument("--root", type=Path, default=bench.ROOT,
                    help="the checkout whose build/pkddemplugin.so is counted")
    ap.add_argument("--out", type=Path, default=bench.RESULTS / "ssdem_instructions.md")
    args = ap.parse_args()
    for tool in ("valgrind", "callgrind_annotate"):
        if not shutil.which(tool):
            sys.exit(f"run_ssdem_instructions.py needs {tool} (Debian package valgrind)")
    start = time.time()
    OUT.mkdir(parents=True, exist_ok=True)
    if not bench.BED_DATA.exists():
        print(f"settling the bed (once): {bench.BED_DATA}", flush=True)
        bench.lammps(bench.BED_DECK, bench.RESULTS / "bed_settle.log",
                     {"style": "settle", "data": bench.BED_DATA})
    root = args.root.resolve()
    exe, env, info = plugin_snapshot(root, OUT / "plugin")
    commit = git_commit_marked(root)

    runs = {}
    for scene in args.scenes:
        for ssdem, stock in PAIRS:
            runs[(scene, stock, None)] = counted_run(exe, env, stock, None, scene, args)
            for build in args.builds:
                r = counted_run(exe, env, ssdem, build, scene, args)
                if r["build_ran"] != build:
                    sys.exit(f"PKDDEM_BATCH_BUILD={build} ran the {r['build_ran']} build")
                runs[(scene, ssdem, build)] = r
                base = runs[(scene, stock, None)]
                print(f"{scene} {ssdem} {build}: Pair {r['pair'] / base['pair']:.3f} of "
                      f"{stock}'s instructions, Loop {r['loop'] / base['loop']:.3f}", flush=True)

    lines = ["# Instructions executed: pair ssdem against the stock styles (callgrind)", "",
             f"`bench/run_ssdem_instructions.py`, {time.strftime('%Y-%m-%d')}, on {cpu_name()} "
             f"(the counts depend on the compiled code, not on the CPU that runs it), checkout {root.name} at commit {commit}, plugin built "
             f"{info['built']} UTC; 1 rank, newton on; {args.warmup} + {args.steps} steps, "
             f"{args.warmup + args.steps + 3} force evaluations (each run's setup adds one). "
             "Counts are not time: see the script's head.", "",
             "| scene | style | build | Pair instructions | per contact and evaluation "
             "| Pair / stock | Loop / stock |",
             "|---|---|---|---|---|---|---|"]
    for scene in args.scenes:
        for ssdem, stock in PAIRS:
            base = runs[(scene, stock, None)]
            lines.append(f"| {scene} | {stock} | (stock) | {base['pair']:,} | "
                         f"{per_contact(base):.0f} | 1 | 1 |")
            for build in args.builds:
                r = runs[(scene, ssdem, build)]
                lines.append(f"| {scene} | {ssdem} | {build} | {r['pair']:,} | "
                             f"{per_contact(r):.0f} | {r['pair'] / base['pair']:.3f} | "
                             f"{r['loop'] / base['loop']:.3f} |")
    lines += ["", f"({time.time() - start:.0f} s in all.)", ""]
    args.out.write_text("\n".join(lines))
    print("\n".join(lines))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
