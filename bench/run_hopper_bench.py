#!/usr/bin/env python3
"""pkddem benchmark: the hopper of examples/hopper with pkddem and with stock LAMMPS styles.

This is a benchmark, not a test: it measures and reports, and asserts nothing.

Runs, for each hole diameter D, the same hopper twice:
  pkddem  examples/hopper/in.hopper               pair_style ssdem + fix wall/pkd
  stock   bench/hopper_stock/in.hopper_stock      pair_style granular (hooke, coeff_restitution,
                                                  linear_history) + fix wall/gran/region
Each run fills and settles its own bed (-var fresh 1), opens the hole and discharges, exactly
as examples/hopper does.  The steady flow rate W is measured as run_beverloo.py measures it (its
steady_rate() is imported), the time per step is read from the LAMMPS logs ('Loop time of' of
each stage, and the Pair / Modify breakdown of the discharge), and the table is written to
bench/results/hopper_stock.md.

    .venv/bin/python bench/run_hopper_bench.py                 # D = 0.12, 0.14 m, 2 ranks: ~4 min
    .venv/bin/python bench/run_hopper_bench.py --D 0.12 --np 2 --workdir DIR --out FILE
    .venv/bin/python bench/run_hopper_bench.py --no-run        # only re-read the logs in workdir
"""
import argparse
import datetime
import os
import re
import resource
import shlex
import subprocess
import sys
from pathlib import Path
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "examples", "hopper"))
import run_beverloo as rb  # noqa: E402  (steady_rate, beverloo, S12's fit, d and rho)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchlib import cpu_name, log_runs  # noqa: E402

LMP = os.path.join(ROOT, "bin", "lmp")
MPIRUN = os.path.join(ROOT, ".venv", "bin", "mpirun")
DECKS = {
    "pkddem": os.path.join(ROOT, "examples", "hopper", "in.hopper"),
    "stock": os.path.join(HERE, "hopper_stock", "in.hopper_stock"),
}
ENGINE_TEXT = {
    "pkddem": "`pair_style ssdem` + `fix wall/pkd`",
    "stock": "`pair_style granular` + `fix wall/gran/region`",
}


def lammps_cmd(engine, D, args):
    return [MPIRUN, "-np", str(args.np), LMP, "-in", DECKS[engine], "-var", "D", f"{D:.4f}",
            "-var", "seed", str(args.seed), "-var", "tdis", str(args.tdis), "-var", "fresh", "1",
            "-var", "traj_frames", "0",      # in.hopper's trajectory dump off: timings only
            "-log", f"log.D{D:.4f}", "-screen", "none"]


def cpu_times():
    """(busy, total) CPU time of the whole machine (all cores, /proc/stat, in clock ticks:
    steal counts as busy) and the CPU time of this process's finished children (s)."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
        busy, total = sum(v) - v[3] - v[4], sum(v)      # less idle and iowait
    except (OSError, ValueError, IndexError):
        busy = total = 0
    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return busy, total, ru.ru_utime + ru.ru_stime


def run(engine, D, args):
    """One run; writes wall.D<D>: wall time (s) and the share of the machine's CPU that other
    processes took meanwhile (0-1: the load the timings were measured under)."""
    cwd = os.path.join(args.workdir, engine)
    os.makedirs(cwd, exist_ok=True)
    b0, n0, own0 = cpu_times()
    t0 = time.time()
    subprocess.run(lammps_cmd(engine, D, args), cwd=cwd, check=True)
    wall = time.time() - t0
    b1, n1, own1 = cpu_times()
    tick = os.sysconf("SC_CLK_TCK")
    others = ((b1 - b0) / tick - (own1 - own0)) / ((n1 - n0) / tick) if n1 > n0 else float("nan")
    with open(os.path.join(cwd, f"wall.D{D:.4f}"), "w") as f:
        f.write(f"{wall:.2f} {max(others, 0.0):.3f}\n")
    cpus = [r["cpu"] for r in parse_log(os.path.join(cwd, f"log.D{D:.4f}")) if r["steps"] > 0]
    return wall, min(c for c in cpus if c is not None)


def parse_log(path):
    """The runs of a log (benchlib.log_runs)."""
    return log_runs(Path(path).read_text())


def mean_atoms(run_):
    """Atoms averaged over the run's steps (trapezoid over the thermo rows)."""
    rows = run_["rows"]
    if len(rows) < 2:
        return float(run_["atoms"])
    st = np.array([r["Step"] for r in rows])
    at = np.array([r["Atoms"] for r in rows])
    # the run ends at its last step (fix halt may stop it between thermo rows)
    end = st[0] + run_["steps"]
    if st[-1] < end:
        st, at = np.append(st, end), np.append(at, run_["atoms"])
    return float(np.trapezoid(at, st) / (st[-1] - st[0])) if st[-1] > st[0] else float(at[0])


def bed(engine_dir):
    """Settled bed from dump.settled.particles: top grain's centre, 2 <z> (the height of a
    uniform column with the same centroid) and its packing fraction in the hopper."""
    path = os.path.join(engine_dir, "dump.settled.particles")
    lines = open(path).read().splitlines()
    head = next(k for k, l in enumerate(lines) if l.startswith("ITEM: ATOMS"))
    a = np.loadtxt(lines[head + 1:])
    z, r = a[:, 3], a[:, 4]
    h = 2.0 * z.mean()
    R = 7 * rb.d   # default Rd
    phi = np.sum(4.0 / 3.0 * np.pi * r ** 3) / (np.pi * R * R * h)
    return z.max(), h, phi


def analyse(engine, D, args):
    cwd = os.path.join(args.workdir, engine)
    log = os.path.join(cwd, f"log.D{D:.4f}")
    runs = parse_log(log)
    zero = [k for k, r in enumerate(runs) if r["steps"] == 0]
    k0 = zero[-1]                      # the 'run 0 post no' that writes the settled bed
    settle, dis = runs[:k0], runs[-1]
    res = {"engine": engine, "D": D}
    W, dW, t1, t2, nwin, n0 = rb.steady_rate(D, out=cwd)
    res.update(W=W, dW=dW, t1=t1, t2=t2, nwin=nwin, n0=n0)
    t, m, n = np.loadtxt(os.path.join(cwd, f"flow.D{D:.4f}.dat"), unpack=True)
    res["monotonic"] = bool(np.all(np.diff(m) >= 0))
    res["mout_end"], res["t_end"] = m[-1], t[-1]
    res["frac_out"] = n[-1] / n0
    if settle:
        st = sum(r["steps"] for r in settle)
        lt = sum(r["loop"] for r in settle)
        res["fill_steps"], res["fill_loop"] = st, lt
        res["fill_step_ms"] = 1e3 * lt / st
        res["fill_us_as"] = 1e6 * lt / (st * settle[-1]["atoms"])
        res["fill_cpu"] = min(r["cpu"] or 100.0 for r in settle)
    row0 = runs[k0]["rows"][0] if runs[k0]["rows"] else {}
    fl = row0.get("f_floor[3]", row0.get("c_floorf[3]"))
    res["floor_load"] = abs(fl) if fl is not None else float("nan")
    res["ztop_thermo"] = row0.get("c_ztop", float("nan"))
    A = mean_atoms(dis)
    res.update(dis_steps=dis["steps"], dis_loop=dis["loop"], dis_atoms=A, dis_cpu=dis["cpu"])
    res["dis_step_ms"] = 1e3 * dis["loop"] / dis["steps"]
    res["dis_us_as"] = 1e6 * dis["loop"] / (dis["steps"] * A)
    for sec in ("Pair", "Neigh", "Comm", "Modify", "Other"):
        v = dis["sections"].get(sec, float("nan"))
        res[sec] = v
        res[sec + "_us_as"] = 1e6 * v / (dis["steps"] * A)
    res["ztop"], res["hbed"], res["phi"] = bed(cwd)
    text = open(log).read()
    lk = re.search(r"^leak check: (\S+) grains outside .*?, (\S+) lost from the box, (\S+) drained",
                   text, re.M)
    res["leak"] = (int(float(lk.group(1))), int(float(lk.group(2)))) if lk else None
    w = os.path.join(cwd, f"wall.D{D:.4f}")
    res["wall"], res["others"] = (
        [float(v) for v in open(w).read().split()] if os.path.exists(w) else (np.nan,) * 2)
    ver = re.search(r"^LAMMPS \((.*?)\)", text, re.M)
    res["lammps"] = ver.group(1) if ver else "?"
    res["refilled"] = bool(settle)
    return res




def fmt(v, p=3):
    return "n/a" if v is None or (isinstance(v, float) and np.isnan(v)) else f"{v:.{p}f}"


def report(results, args, command, total):
    Ds = sorted({r["D"] for r in results})
    by = {(r["engine"], r["D"]): r for r in results}
    L = []
    L.append("# Hopper discharge: pkddem against stock LAMMPS granular styles\n")
    L.append("Benchmark, not a test (nothing asserted). The hopper of `examples/hopper` "
             "(3131 grains, d = 2 cm, R = 7 d, kn = 2e4 N/m, en = et = 0.8, mus = 0.2, "
             "h = tau/30) run with pkddem (`examples/hopper/in.hopper`) and with stock styles "
             "(`bench/hopper_stock/in.hopper_stock`), each filling and settling its own bed. "
             "W as `examples/hopper/run_beverloo.py` measures it (`steady_rate`: a linear fit "
             "of mass out against time after 0.3 s and 5% of the grains, before 50%); the +- is "
             "that fit's statistical error only.\n")
    L.append(f"* Command: `{command}`")
    L.append(f"* Date: {datetime.datetime.now().strftime('%Y-%m-%d %H:%M')}; total wall time "
             f"{total:.0f} s")
    L.append(f"* Machine: {os.cpu_count()} cores (nproc), CPU \"{cpu_name()}\"; "
             f"LAMMPS {results[0]['lammps']}; {args.np} MPI ranks")
    others = [r["others"] for r in results]
    cpus = [r["dis_cpu"] for r in results if r["dis_cpu"]]
    loaded = max(others) > 0.05 or min(cpus) < args.min_cpu
    L.append(f"* Load: other processes used {min(others) * 100:.0f}-{max(others) * 100:.0f}% "
             f"of the machine's CPU time during the runs (/proc/stat less the runs' own); "
             f"LAMMPS \"% CPU use\" of the discharges {min(cpus):.1f}-{max(cpus):.1f}%"
             + (": **measured under load** (the machine was shared with other work)"
                if loaded else ": the machine was otherwise idle"))
    L.append("")
    L.append("## Flow rate\n")
    L.append("| D (cm) | engine | W (kg/s) | +- | window (s) | grains in window | "
             "out at end | S12's W-fit, extrapolated (kg/s) |")
    L.append("|---|---|---|---|---|---|---|---|")
    for D in Ds:
        for e in ("pkddem", "stock"):
            r = by.get((e, D))
            if not r:
                continue
            L.append(f"| {D * 100:.1f} | {e} | {r['W']:.3f} | {r['dW']:.3f} | "
                     f"{r['t1']:.2f}-{r['t2']:.2f} | {r['nwin']} | "
                     f"{r['frac_out'] * 100:.0f}% at {r['t_end']:.2f} s | "
                     f"{rb.beverloo(D, rb.S12_C, rb.S12_K):.3f} |")
        if ("pkddem", D) in by and ("stock", D) in by:
            a, b = by[("pkddem", D)], by[("stock", D)]
            L.append(f"| {D * 100:.1f} | pkddem/stock | {a['W'] / b['W']:.3f} | | | | | |")
    L.append("")
    L.append("## Time per step\n")
    L.append("Wall time of the whole run (all ranks) per step, and per atom-step (the discharge's "
             "atoms averaged over its thermo rows, as grains are drained). Fill = the two "
             "settling runs (3131 atoms); discharge breakdown from the LAMMPS timing table "
             "(average over ranks); Modify holds the walls, the integration, gravity, drain "
             "and output fixes (and pkddem's velocity prediction).\n")
    L.append("| D (cm) | engine | fill: ms/step | fill: us/atom-step | discharge steps | "
             "discharge: ms/step | us/atom-step | Pair us/atom-step | Modify us/atom-step | "
             "Comm us/atom-step | run wall (s) | % CPU fill, discharge | others' CPU |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for D in Ds:
        for e in ("pkddem", "stock"):
            r = by.get((e, D))
            if not r:
                continue
            L.append(f"| {D * 100:.1f} | {e} | {fmt(r.get('fill_step_ms'))} | "
                     f"{fmt(r.get('fill_us_as'), 4)} | {r['dis_steps']} | {r['dis_step_ms']:.3f} | "
                     f"{r['dis_us_as']:.4f} | {r['Pair_us_as']:.4f} | {r['Modify_us_as']:.4f} | "
                     f"{r['Comm_us_as']:.4f} | {r['wall']:.1f} | "
                     f"{fmt(r.get('fill_cpu'), 1)}, {fmt(r['dis_cpu'], 1)} | "
                     f"{r['others'] * 100:.0f}% |")
        if ("pkddem", D) in by and ("stock", D) in by:
            a, b = by[("pkddem", D)], by[("stock", D)]
            fr = (fmt(a["fill_step_ms"] / b["fill_step_ms"]) if "fill_step_ms" in a
                  and "fill_step_ms" in b else "n/a")
            L.append(f"| {D * 100:.1f} | pkddem/stock | {fr} | {fr} | | "
                     f"{a['dis_step_ms'] / b['dis_step_ms']:.3f} | "
                     f"{a['dis_us_as'] / b['dis_us_as']:.3f} | "
                     f"{a['Pair_us_as'] / b['Pair_us_as']:.3f} | "
                     f"{a['Modify_us_as'] / b['Modify_us_as']:.3f} | "
                     f"{a['Comm_us_as'] / b['Comm_us_as']:.3f} | {a['wall'] / b['wall']:.3f} "
                     f"| | |")
    L.append("")
    L.append("## Checks: settled bed and discharge\n")
    L.append("| D (cm) | engine | top grain z (cm) | bed height 2<z> (cm) | packing | "
             "floor load (N, of 128.7) | mass out rises | leak (outside R + d/2, lost) |")
    L.append("|---|---|---|---|---|---|---|---|")
    for D in Ds:
        for e in ("pkddem", "stock"):
            r = by.get((e, D))
            if not r:
                continue
            leak = f"{r['leak'][0]}, {r['leak'][1]}" if r["leak"] else "not checked"
            L.append(f"| {D * 100:.1f} | {e} | {r['ztop'] * 100:.1f} | {r['hbed'] * 100:.1f} | "
                     f"{r['phi']:.3f} | {r['floor_load']:.1f} | "
                     f"{'yes' if r['monotonic'] and r['mout_end'] > 0 else 'NO'} | {leak} |")
    L.append("")
    return "\n".join(L) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--D", type=float, nargs="+", default=[0.12, 0.14], help="hole diameters (m)")
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--seed", type=int, default=4821)
    ap.add_argument("--tdis", type=float, default=3.0, help="longest discharge simulated (s)")
    ap.add_argument("--engines", nargs="+", default=["pkddem", "stock"],
                    choices=["pkddem", "stock"])
    ap.add_argument("--workdir", default=os.path.join(HERE, "hopper_stock", "work"))
    ap.add_argument("--out", default=os.path.join(HERE, "results", "hopper_stock.md"))
    ap.add_argument("--no-run", action="store_true", help="only re-read the logs in workdir")
    ap.add_argument("--min-cpu", type=float, default=90.0,
                    help="a run whose LAMMPS '%% CPU use' is lower (in any stage) shared its "
                         "cores with other work and is run again (default 90)")
    ap.add_argument("--retries", type=int, default=0,
                    help="most re-runs of one run below --min-cpu (default 0: under a lasting "
                         "load a re-run doubles the run time and rarely helps)")
    args = ap.parse_args()
    args.workdir = os.path.abspath(args.workdir)
    command = " ".join(shlex.quote(a) for a in [".venv/bin/python", "bench/run_hopper_bench.py"]
                       + sys.argv[1:])
    t0 = time.time()
    if not args.no_run:
        for D in args.D:
            for e in args.engines:            # interleaved, so that a change of load hits both
                for attempt in range(1 + args.retries):
                    wall, cpu = run(e, D, args)
                    print(f"{e:7s} D = {D:.4f} m: {wall:.1f} s, {cpu:.1f}% CPU", flush=True)
                    if cpu >= args.min_cpu:
                        break
                    if attempt < args.retries:
                        print("  (shared its cores with other work: run again)", flush=True)
    results = [analyse(e, D, args) for D in args.D for e in args.engines]
    total = time.time() - t0 if not args.no_run else sum(r["wall"] for r in results)
    text = report(results, args, command, total)
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "w") as f:
        f.write(text)
    print(text)
    print(f"written {args.out}")


if __name__ == "__main__":
    sys.exit(main())
