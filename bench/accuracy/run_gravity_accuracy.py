#!/usr/bin/env python3
"""pkddem accuracy: fix gravity/tree's force error against cost, and its energy drift.

a. Force error against CPU time on three particle sets of N (default 5e4) equal masses: a
   Plummer sphere, a thin exponential disk (thickness 0.02 of its scale length) and a clumpy
   rubble pile (20 lattice-packed clumps), from bench/gravity/run_gravity_bench.py's generators,
   evaluated by the engine-free tree (bench/gravity/gravity_bench.cpp, build + evaluate, G = 1,
   no softening, one core) over theta and multipole order. Reference: the same tool at theta 0
   (the exact direct sum in double, every particle; checked against numpy's direct sum on 200
   targets). Errors |a - a_exact| / |a_exact| over all particles: rms, 99th percentile, max.
b. Energy drift: a Plummer sphere of 2000 equal masses in equilibrium (Aarseth, Henon &
   Wielen 1974 velocities; G = M = a = 1, truncated at 10 a), fix gravity/tree (softening spline
   eps 0.05) + fix nve in LAMMPS (bench/accuracy/in.grav_drift), 1000 steps: |E(t) - E0| / |E0|,
   E = kinetic + the fix's potential energy (f_ID), against theta (h = 0.01) and against h
   (theta 0, exact forces, and theta 0.7).

Writes bench/results/accuracy_gravity.md, accuracy_gravity_force.png and
accuracy_gravity_drift.png; LAMMPS logs go to bench/results/accuracy_grav_*.log (git-ignored).

  ninja -C build pkddem_gravity_bench
  .venv/bin/python bench/accuracy/run_gravity_accuracy.py [--n 50000] [--skip-a] [--skip-b]
"""
import argparse
import datetime
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "bench" / "gravity"))
from benchlib import cpu_name, git_commit_marked, log_runs  # noqa: E402
import run_gravity_bench as grav  # noqa: E402

RESULTS = ROOT / "bench" / "results"
LMP = ROOT / "bin" / "lmp"

# a. (theta, order, bucket)
FORCE_GRID = [(0.3, 4, 16), (0.5, 4, 16), (0.7, 4, 16), (0.9, 4, 16), (1.1, 4, 16),
              (0.5, 3, 16), (0.7, 3, 16), (0.9, 3, 16), (0.5, 2, 16), (0.7, 2, 16),
              (0.9, 2, 16), (0.5, 0, 16), (0.7, 0, 16), (0.3, 0, 16)]
# b. energy drift
DRIFT_N, DRIFT_EPS, DRIFT_STEPS = 2000, 0.05, 1000
DRIFT_THETA = [(0.0, 4), (0.3, 4), (0.5, 4), (0.7, 4), (0.9, 4), (1.1, 4), (0.7, 2), (0.7, 0)]
DRIFT_H = [0.0025, 0.005, 0.01, 0.02, 0.04]
DRIFT_H_THETA = [0.0, 0.7]
DRIFT_H0 = 0.01


def tree_run(exe, path, grid, reps, work):
    """(theta, order, bucket) -> (cpu seconds, accelerations) from pkddem_gravity_bench."""
    args = [exe, str(path), work, str(reps)] + [f"{t}:{o}:{b}" for t, o, b in grid]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    res = {}
    for line in out.split("\n"):
        if not line.strip():
            continue
        th, order, wall, build, pp, pc, cpu, far, bucket = line.split()
        acc = np.fromfile(os.path.join(work, f"acc_{th}_{order}_{bucket}.bin")).reshape(-1, 3)
        res[(float(th), int(order), int(bucket))] = dict(cpu=float(cpu), wall=float(wall),
                                                         acc=acc, pp=float(pp), pc=float(pc))
    return res


def part_a(args, exe, report):
    n = args.n
    rows = {}
    for scene in ("plummer", "disk", "rubble"):
        x, m = grav.SCENES[scene](n, 1000 + n)
        with tempfile.TemporaryDirectory() as work:
            path = os.path.join(work, "particles.bin")
            with open(path, "wb") as f:
                np.array([n], dtype=np.int64).tofile(f)
                x.tofile(f)
                m.tofile(f)
            t0 = time.perf_counter()
            exact = tree_run(exe, path, [(0.0, 4, 16)], 1, work)[(0.0, 4, 16)]
            idx = np.sort(np.random.default_rng(7).choice(n, 200, replace=False))
            check = grav.exact_subset(x, m, idx)
            diff = np.linalg.norm(exact["acc"][idx] - check, axis=1) / np.linalg.norm(check, axis=1)
            res = tree_run(exe, path, FORCE_GRID, args.reps, work)
        a_ex = exact["acc"]
        norm = np.linalg.norm(a_ex, axis=1)
        out = []
        for key in FORCE_GRID:
            r = res[key]
            e = np.linalg.norm(r["acc"] - a_ex, axis=1) / norm
            out.append(dict(theta=key[0], order=key[1], cpu=r["cpu"], us=1e6 * r["cpu"] / n,
                            rms=float(np.sqrt(np.mean(e ** 2))), p99=float(np.percentile(e, 99)),
                            max=float(e.max()), worst=int(np.argmax(e)),
                            worst_a=float(norm[np.argmax(e)] / np.median(norm)),
                            pp=r["pp"], pc=r["pc"]))
        rows[scene] = dict(points=out, exact_cpu=exact["cpu"], check=float(diff.max()),
                           extent=np.ptp(x, axis=0))
        print(f"a. {scene}: exact sum {exact['cpu']:.1f} s (against numpy {diff.max():.1e}), "
              f"theta 0.7 order 4: rms {out[2]['rms']:.2e}, max {out[2]['max']:.2e} "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)

    lines = ["## a. Force error against cost", "",
             f"N = {n} equal masses (total 1), G = 1, no softening; the engine-free tree "
             "(`pkddem_gravity_bench`, the code `fix gravity/tree` runs: build + one evaluation, "
             f"one core, thread CPU time, best of {args.reps}; bucket 16). Reference: theta 0, the "
             "exact sum in double, for every particle (agreeing with numpy's direct sum on 200 "
             "targets to " + ", ".join(f"{rows[s]['check']:.0e}" for s in rows) + "). "
             "Errors |a - a_exact| / |a_exact| over all N particles. Scenes "
             "(`bench/gravity/run_gravity_bench.py --scene`): Plummer sphere (scale radius 1, "
             "truncated at 20); thin disk (exponential, scale length 1, to R = 10, Gaussian "
             "thickness sigma_z = 0.02); rubble pile (20 non-overlapping balls of radius "
             "0.15-0.35 in a unit sphere, each filled with grains on a simple cubic lattice of "
             "one spacing, jittered by 0.1 of it). 'worst |a|' is the worst particle's "
             "|a_exact| over the median |a| (the largest relative errors sit where the forces "
             "nearly cancel).", ""]
    for scene in rows:
        r = rows[scene]
        lines += [f"### {grav.SCENE_TITLES[scene]}", "",
                  f"The exact sum took {r['exact_cpu']:.1f} s ({1e6 * r['exact_cpu'] / n:.0f} us "
                  "per particle).", "",
                  "| theta | order | CPU s | us / particle | rms | p99 | max | worst \\|a\\| / "
                  "median | pp + pc per particle |", "|---|---|---|---|---|---|---|---|---|"]
        for p in r["points"]:
            lines.append(f"| {p['theta']} | {p['order']} | {p['cpu']:.4f} | {p['us']:.2f} | "
                         f"{p['rms']:.2e} | {p['p99']:.2e} | {p['max']:.2e} | "
                         f"{p['worst_a']:.2g} | {p['pp']:.0f} + {p['pc']:.0f} |")
        lines.append("")
    lines += ["rms error at order 4 against theta (slope of log rms against log theta, 0.3-1.1):",
              ""]
    for scene in rows:
        pts = [p for p in rows[scene]["points"] if p["order"] == 4]
        sl = np.polyfit(np.log([p["theta"] for p in pts]), np.log([p["rms"] for p in pts]), 1)[0]
        lines.append(f"- {scene}: " + ", ".join(f"{p['theta']}: {p['rms']:.1e}" for p in pts) +
                     f"; slope {sl:.1f}")
    lines.append("")
    report += lines

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    for ax, scene in zip(axes, rows):
        for order, mark in ((4, "o-"), (3, "s-"), (2, "^-"), (0, "v-")):
            pts = sorted((p for p in rows[scene]["points"] if p["order"] == order),
                         key=lambda p: p["us"])
            if not pts:
                continue
            line, = ax.loglog([p["us"] for p in pts], [p["rms"] for p in pts], mark,
                              label=f"order {order}, rms")
            ax.loglog([p["us"] for p in pts], [p["max"] for p in pts], mark[0] + ":",
                      color=line.get_color(), alpha=0.6, label=f"order {order}, max")
            for p in pts:
                ax.annotate(f"{p['theta']}", (p["us"], p["rms"]), fontsize=7)
        ax.set_xlabel("CPU time per particle (us), build + evaluation")
        ax.set_ylabel("relative force error")
        ax.set_title(f"{grav.SCENE_TITLES[scene].split(' (')[0]}, N = {n:g}")
        ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(RESULTS / "accuracy_gravity_force.png", dpi=110)
    return rows


# ----------------------------------------------------------------------------------------------
# b. energy drift


def plummer_equilibrium(n, seed, r_max=10.0):
    """Positions and velocities of a Plummer sphere (G = M = a = 1) in equilibrium: Aarseth,
    Henon & Wielen (1974), speeds from q^2 (1 - q^2)^(7/2) by rejection, isotropic."""
    rng = np.random.default_rng(seed)
    r = np.empty(0)
    while r.size < n:
        u = rng.random(2 * n)
        rr = 1.0 / np.sqrt(u ** (-2.0 / 3.0) - 1.0)
        r = np.concatenate([r, rr[rr < r_max]])
    r = r[:n]

    def iso(k):
        cz = 2.0 * rng.random(k) - 1.0
        ph = 2.0 * np.pi * rng.random(k)
        sz = np.sqrt(1.0 - cz * cz)
        return np.stack([sz * np.cos(ph), sz * np.sin(ph), cz], axis=1)

    q = np.empty(0)
    while q.size < n:
        qq, y = rng.random(4 * n), 0.1 * rng.random(4 * n)
        q = np.concatenate([q, qq[y < qq ** 2 * (1 - qq ** 2) ** 3.5]])
    q = q[:n]
    v = (q * np.sqrt(2.0) * (1.0 + r * r) ** -0.25)[:, None] * iso(n)
    x = r[:, None] * iso(n)
    x -= x.mean(axis=0)
    v -= v.mean(axis=0)
    return x, v


def write_data(path, x, v):
    n = len(x)
    lo, hi = x.min() - 1.0, x.max() + 1.0
    with open(path, "w") as f:
        f.write(f"Plummer sphere, G = M = a = 1 (bench/accuracy/run_gravity_accuracy.py)\n\n"
                f"{n} atoms\n1 atom types\n\n")
        for ax in "xyz":
            f.write(f"{lo:.6f} {hi:.6f} {ax}lo {ax}hi\n")
        f.write(f"\nMasses\n\n1 {1.0 / n!r}\n\nAtoms # atomic\n\n")
        for i, p in enumerate(x):
            f.write(f"{i + 1} 1 {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
        f.write("\nVelocities\n\n")
        for i, p in enumerate(v):
            f.write(f"{i + 1} {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")


def drift_run(data, theta, order, dt):
    tag = f"t{theta}_o{order}_h{dt}"
    log = RESULTS / f"accuracy_grav_drift_{tag}.log"
    cmd = [str(LMP), "-in", str(ROOT / "bench" / "accuracy" / "in.grav_drift"), "-log", str(log),
           "-screen", "none", "-nocite"]
    for k, v in dict(data=data.name, theta=theta, order=order, eps=DRIFT_EPS, dt=dt,
                     nsteps=DRIFT_STEPS, every=10).items():
        cmd += ["-var", k, str(v)]
    p = subprocess.run(cmd, cwd=RESULTS, capture_output=True, text=True)
    text = log.read_text() if log.exists() else ""
    if p.returncode != 0:
        sys.exit(f"LAMMPS failed: {' '.join(cmd)}\n" + (text + p.stderr)[-2000:])
    rows = []
    for line in text.splitlines():
        q = line.split()
        if len(q) == 5 and q[0].isdigit():
            try:
                rows.append([float(a) for a in q])
            except ValueError:
                pass
    rows = np.array(rows)
    e = rows[:, 4]
    rel = np.abs(e - e[0]) / abs(e[0])
    last = log_runs(text)[-1]
    loop, cpu = last["loop"], last["cpu"] / 100 * last["loop"]
    return dict(theta=theta, order=order, h=dt, t=rows[:, 1], rel=rel, end=float(rel[-1]),
                max=float(rel.max()), e0=float(e[0]), ke0=float(rows[0, 2]),
                pe0=float(rows[0, 3]), cpu=cpu)


def part_b(report):
    x, v = plummer_equilibrium(DRIFT_N, 4242)
    data = RESULTS / "accuracy_grav_plummer2000.data"
    write_data(data, x, v)
    runs, seen = [], {}

    def get(theta, order, h):
        key = (theta, order, h)
        if key not in seen:
            seen[key] = drift_run(data, theta, order, h)
            r = seen[key]
            print(f"b. theta {theta} order {order} h {h}: |dE|/|E0| end {r['end']:.2e}, max "
                  f"{r['max']:.2e} ({r['cpu']:.1f} s)", flush=True)
        return seen[key]

    by_theta = [get(t, o, DRIFT_H0) for t, o in DRIFT_THETA]
    by_h = {th: [get(th, 4, h) for h in DRIFT_H] for th in DRIFT_H_THETA}
    r0 = by_theta[0]
    lines = ["## b. Energy drift over 1000 steps", "",
             f"A Plummer sphere of {DRIFT_N} equal masses (G = M = a = 1, truncated at 10 a) in "
             "equilibrium (velocities from Aarseth, Henon & Wielen 1974; its crossing time is "
             "about 3), `fix gravity/tree G 1.0 theta THETA order ORDER softening spline eps "
             f"{DRIFT_EPS}` with `fix_modify energy yes` + `fix nve`, {DRIFT_STEPS} steps of h "
             "(`bench/accuracy/in.grav_drift`); E = compute ke + the fix's potential energy "
             f"(f_self), every 10 steps. E0 = {r0['e0']:.6f} (kinetic {r0['ke0']:.5f}, "
             f"potential {r0['pe0']:.5f}; the unsoftened Plummer value is -3 pi/64 = "
             f"{-3 * math.pi / 64:.5f}). Errors |E(t) - E0| / |E0| at the end and the largest "
             "over the run; CPU: LAMMPS's loop time times its CPU use.", "",
             f"Against theta (h = {DRIFT_H0}, t = {DRIFT_H0 * DRIFT_STEPS:g}):", "",
             "| theta | order | after 1000 steps | max over the run | CPU s |",
             "|---|---|---|---|---|"]
    for r in by_theta:
        lines.append(f"| {r['theta']} | {r['order']} | {r['end']:.2e} | {r['max']:.2e} | "
                     f"{r['cpu']:.1f} |")
    lines += ["", "Against h (order 4; t = 1000 h):", "",
              "| h | theta | after 1000 steps | max over the run | CPU s |",
              "|---|---|---|---|---|"]
    for th in DRIFT_H_THETA:
        for r in by_h[th]:
            lines.append(f"| {r['h']} | {th} | {r['end']:.2e} | {r['max']:.2e} | {r['cpu']:.1f} |")
    lines.append("")
    for th in DRIFT_H_THETA:
        rr = by_h[th]
        sl = np.polyfit(np.log([r["h"] for r in rr]), np.log([r["max"] for r in rr]), 1)[0]
        lines.append(f"- theta {th}: slope of log(max error) against log h: {sl:.2f}")
    lines.append("")
    report += lines

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(16, 4.5))
    for r in by_theta:
        ax.semilogy(r["t"], np.maximum(r["rel"], 1e-12), label=f"theta {r['theta']} order "
                    f"{r['order']}")
    ax.set_xlabel("t")
    ax.set_ylabel("|E(t) - E0| / |E0|")
    ax.set_title(f"h = {DRIFT_H0}, N = {DRIFT_N}")
    ax.legend(fontsize=7)
    o4 = [r for r in by_theta if r["order"] == 4 and r["theta"] > 0]
    bx.loglog([r["theta"] for r in o4], [r["max"] for r in o4], "o-", label="max over the run")
    bx.loglog([r["theta"] for r in o4], [r["end"] for r in o4], "s--", label="after 1000 steps")
    bx.axhline(r0["max"], color="grey", ls=":", label="theta 0 (exact forces), max")
    bx.set_xlabel("theta (order 4)")
    bx.set_ylabel("|E - E0| / |E0|")
    bx.set_title(f"Against theta, h = {DRIFT_H0}")
    bx.legend(fontsize=7)
    for th in DRIFT_H_THETA:
        cx.loglog(DRIFT_H, [r["max"] for r in by_h[th]], "o-", label=f"theta {th}, max")
        cx.loglog(DRIFT_H, [r["end"] for r in by_h[th]], "s--", label=f"theta {th}, end")
    hh = np.array(DRIFT_H)
    cx.loglog(hh, by_h[0.0][-1]["max"] * (hh / hh[-1]) ** 2, "k:", lw=0.8, label="h^2")
    cx.set_xlabel("h")
    cx.set_ylabel("|E - E0| / |E0|")
    cx.set_title("Against h, 1000 steps")
    cx.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(RESULTS / "accuracy_gravity_drift.png", dpi=110)
    return by_theta, by_h


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=50_000, help="particles of part a")
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--core", type=int, default=-1, help="CPU to pin part a to (-1: none)")
    ap.add_argument("--bench-exe", default=str(ROOT / "build" / "bench" / "pkddem_gravity_bench"))
    ap.add_argument("--skip-a", action="store_true")
    ap.add_argument("--skip-b", action="store_true")
    args = ap.parse_args()
    if not args.skip_a and not os.path.exists(args.bench_exe):
        sys.exit("pkddem_gravity_bench not found: ninja -C build pkddem_gravity_bench")
    if args.core >= 0:
        os.sched_setaffinity(0, {args.core})
    RESULTS.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    load0 = os.getloadavg()
    report = []
    if not args.skip_a:
        part_a(args, args.bench_exe, report)
    if not args.skip_b:
        part_b(report)
    elapsed = time.perf_counter() - t_start
    load1 = os.getloadavg()
    commit = git_commit_marked(ROOT)
    head = ["# Accuracy: fix gravity/tree's force error and energy drift", "",
            "Measured by `bench/accuracy/run_gravity_accuracy.py` (it asserts nothing).", "",
            "```", ".venv/bin/python bench/accuracy/run_gravity_accuracy.py " +
            " ".join(sys.argv[1:]), "```", "",
            f"* date: {datetime.datetime.now().strftime('%Y-%m-%d %H:%M')}, commit {commit} "
            "(build/: `pkddem_gravity_bench` and the plugin as built there, `bin/lmp`, LAMMPS "
            "22 Jul 2025 wheel)",
            f"* CPU: {cpu_name()}, {os.cpu_count()} cores; one core per run",
            f"* load average at start / end: {load0[0]:.2f} / {load1[0]:.2f} (times are CPU "
            "times)",
            f"* whole script: {elapsed:.0f} s", ""]
    text = "\n".join(head + report) + "\n"
    (RESULTS / "accuracy_gravity.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
