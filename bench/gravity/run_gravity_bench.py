#!/usr/bin/env python3
"""pkddem bench: gravity force accuracy against cost, our tree versus REBOUND, pytreegrav, fmm3dpy.

On Plummer spheres (G = 1, total mass 1, scale radius 1, truncated at 20, no softening) of 1e4
and 1e5 particles (and 1e6 with --big), one core, it measures for every code and parameter the
time of one force evaluation (tree build included, best of --reps) and the rms and 99th
percentile relative force error against the exact sum on a random subset of ~1000 targets.
--scene disk or rubble runs the same on a thin exponential disk or a clumpy rubble pile
(bench/accuracy/run_gravity_accuracy.py uses those, with pkddem's tree alone).
All codes see identical particles (written once to a binary file that our C++ driver
bench/gravity/gravity_bench.cpp reads). Writes bench/results/gravity.md and
bench/results/gravity_error_vs_time.png.

  ninja -C build pkddem_gravity_bench          # or any build folder: --bench-exe PATH
  .venv/bin/pip install -r bench/requirements-bench.txt
  .venv/bin/python bench/gravity/run_gravity_bench.py [--big] [--core 1]

REBOUND (rebound==5.2.2): sim.gravity = "tree", open boundary, one root box of side 40, theta
via sim.opening_angle2; the time is reb_tree_calculate_gravity_data +
reb_simulation_update_acceleration on the already built tree (inserting the particles, a Python
loop of sim.add, is left out, which favours REBOUND). pytreegrav: Accel (tree build + walk),
timed after a warm-up call so that numba's JIT is excluded. fmm3dpy: lfmm3d with pg = 2 at
the sources, eps as given; its kernel's normalisation is calibrated on two particles.
"""
import argparse
import ctypes
import datetime
import math
import os
import subprocess
import sys
from pathlib import Path
import tempfile
import time

# one thread for every code (set before numpy, numba and fmm3dpy load their runtimes)
for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[var] = "1"

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from benchlib import cpu_name, git_commit_marked  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TARGETS_RMS_REBOUND = 1e-3    # issue targets: at rms 1e-3, >= 20x REBOUND's speed
TARGETS_RMS_FMM = 5e-5        # at rms 5e-5, >= 4x fmm3dpy's speed
TARGET_US = 2.0               # and < 2 us per particle at rms 1e-3

# (theta, order, bucket): the default bucket 16 is the cheaper one at small theta; 32 at large
# theta (5-9% at rms 1e-3), where the particle terms are cheap against the cell terms
OUR_GRID = [(0.3, 4, 16), (0.5, 4, 16), (0.7, 4, 16), (0.8, 4, 16), (0.9, 4, 16), (1.0, 4, 16),
            (1.1, 4, 16), (0.5, 3, 16), (0.7, 3, 16), (0.8, 3, 16), (0.9, 3, 16), (0.5, 2, 16),
            (0.7, 2, 16), (0.9, 4, 32), (1.0, 4, 32), (1.1, 4, 32), (1.2, 4, 32)]
REBOUND_THETA = [0.25, 0.35, 0.5, 0.7]
PYTREEGRAV = [(0.5, True), (0.7, True), (1.0, True), (0.7, False)]
FMM_EPS = [1e-2, 1e-3, 3e-4, 1e-4, 1e-6]


def plummer(n, seed):
    rng = np.random.default_rng(seed)
    r = np.empty(0)
    while r.size < n:
        u = rng.random(2 * n)
        rr = 1.0 / np.sqrt(u ** (-2.0 / 3.0) - 1.0)
        r = np.concatenate([r, rr[rr < 20.0]])
    r = r[:n]
    cz = 2.0 * rng.random(n) - 1.0
    ph = 2.0 * np.pi * rng.random(n)
    sz = np.sqrt(1.0 - cz * cz)
    x = np.stack([r * sz * np.cos(ph), r * sz * np.sin(ph), r * cz], axis=1)
    x -= x.mean(axis=0)
    return np.ascontiguousarray(x), np.full(n, 1.0 / n)


def thin_disk(n, seed, z_scale=0.02, r_max=10.0):
    """An exponential disk, surface density ~ exp(-R), scale length 1, truncated at r_max, with a
    Gaussian vertical profile of standard deviation z_scale (thickness << radius); equal masses
    summing to 1, centred on the centre of mass."""
    rng = np.random.default_rng(seed)
    r = np.empty(0)
    while r.size < n:
        rr = rng.gamma(2.0, 1.0, 2 * n)    # p(R) dR ~ R exp(-R) dR
        r = np.concatenate([r, rr[rr < r_max]])
    r = r[:n]
    ph = 2.0 * np.pi * rng.random(n)
    x = np.stack([r * np.cos(ph), r * np.sin(ph), z_scale * rng.standard_normal(n)], axis=1)
    x -= x.mean(axis=0)
    return np.ascontiguousarray(x), np.full(n, 1.0 / n)


def rubble_pile(n, seed, clumps=20, r_min=0.15, r_max=0.35, jitter=0.1):
    """A clumpy rubble pile of radius ~1: `clumps` balls of radii uniform in [r_min, r_max], placed
    at random without overlapping (they may touch) inside the unit sphere, filled with equal
    grains on a simple cubic lattice of one spacing d (touching grains of diameter d, jittered by
    jitter * d so that no force cancels by symmetry); about n grains in all, masses summing to 1."""
    rng = np.random.default_rng(seed)
    centres, radii = [], []
    while len(centres) < clumps:
        rc = rng.uniform(r_min, r_max)
        c = rng.uniform(-1.0, 1.0, 3) * (1.0 - rc)
        if np.linalg.norm(c) > 1.0 - rc:
            continue
        if all(np.linalg.norm(c - q) >= rc + rq for q, rq in zip(centres, radii)):
            centres.append(c)
            radii.append(rc)
    volume = sum(4.0 / 3.0 * np.pi * rc ** 3 for rc in radii)
    d = (volume / (1.02 * n)) ** (1.0 / 3.0)
    while True:
        pts = []
        for c, rc in zip(centres, radii):
            k = int(np.ceil(rc / d)) + 1
            g = np.arange(-k, k + 1) * d
            grid = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
            grid += rng.uniform(-0.5, 0.5, 3) * d      # the lattice's origin differs per clump
            grid = grid[np.linalg.norm(grid, axis=1) <= rc]
            pts.append(c + grid + jitter * d * rng.uniform(-1.0, 1.0, grid.shape))
        x = np.concatenate(pts)
        if len(x) >= n:
            break
        d *= 0.99
    x = x[np.sort(rng.choice(len(x), n, replace=False))]    # exactly n: a few grains missing
    x -= x.mean(axis=0)
    return np.ascontiguousarray(x), np.full(n, 1.0 / n)


SCENES = {"plummer": plummer, "disk": thin_disk, "rubble": rubble_pile}
SCENE_TITLES = {"plummer": "Plummer sphere",
                "disk": "thin exponential disk (scale length 1, thickness 0.02)",
                "rubble": "clumpy rubble pile (20 lattice-packed clumps in a unit sphere)"}


def exact_subset(x, m, idx):
    out = np.zeros((len(idx), 3))
    chunk = max(1, int(2e6 // len(x)))
    for c in range(0, len(idx), chunk):
        ii = idx[c:c + chunk]
        d = x[None, :, :] - x[ii, None, :]
        r2 = np.einsum("ijk,ijk->ij", d, d)
        r2[r2 == 0.0] = np.inf
        w = m / (r2 * np.sqrt(r2))
        out[c:c + chunk] = np.einsum("ij,ijk->ik", w, d)
    return out


def errors(a, exact, idx):
    e = np.linalg.norm(a[idx] - exact, axis=1) / np.linalg.norm(exact, axis=1)
    return float(np.sqrt(np.mean(e ** 2))), float(np.percentile(e, 99))


def run_ours(exe, path, n, reps, workdir, grid=None):
    args = [exe, path, workdir, str(reps)] + [f"{t}:{o}:{b}" for t, o, b in (grid or OUR_GRID)]
    out = subprocess.run(args, check=True, capture_output=True, text=True).stdout
    rows = []
    for line in out.split("\n"):
        if not line.strip():
            continue
        th, order, wall, build, pp, pc, cpu, far, bucket = line.split()
        acc = np.fromfile(os.path.join(workdir, f"acc_{th}_{order}_{bucket}.bin")).reshape(-1, 3)
        rows.append(dict(code="pkddem tree", params=f"theta {th}, order {order}, bucket {bucket}",
                         time=float(wall), cpu=float(cpu), acc=acc,
                         note=f"build {float(build):.3f} s, {float(pp):.0f} pp + {float(pc):.0f} pc "
                              f"({float(far):.0f} of them far)"))
    return rows


def run_rebound(x, m, reps):
    import rebound
    lib = rebound.clibrebound
    rows = []
    n = len(m)
    for theta in REBOUND_THETA:
        sim = rebound.Simulation()
        sim.G = 1.0
        sim.gravity = "tree"
        sim.boundary = "open"
        sim.opening_angle2 = theta * theta
        sim.root_size = 40.0 * 1.001
        sim.N_root_x = sim.N_root_y = sim.N_root_z = 1
        for i in range(n):
            sim.add(m=m[i], x=x[i, 0], y=x[i, 1], z=x[i, 2])
        best, best_cpu = math.inf, math.inf
        for _ in range(reps):
            t0, c0 = time.perf_counter(), time.thread_time()
            lib.reb_tree_calculate_gravity_data(ctypes.byref(sim))
            lib.reb_simulation_update_acceleration(ctypes.byref(sim))
            best = min(best, time.perf_counter() - t0)
            best_cpu = min(best_cpu, time.thread_time() - c0)
        ps = sim.particles
        a = np.array([(p.ax, p.ay, p.az) for p in ps])
        rows.append(dict(code="REBOUND tree", params=f"theta {theta}", time=best, cpu=best_cpu,
                         acc=a, note="monopole+quadrupole"))
        sim = None
    return rows


def run_pytreegrav(x, m, reps):
    import pytreegrav
    xs, ms = x[:1000].copy(), m[:1000].copy()
    for theta, quad in PYTREEGRAV:    # JIT warm-up of every variant
        pytreegrav.Accel(xs, ms, theta=theta, quadrupole=quad, parallel=False)
    rows = []
    for theta, quad in PYTREEGRAV:
        best, best_cpu, a = math.inf, math.inf, None
        for _ in range(reps):
            t0, c0 = time.perf_counter(), time.thread_time()
            a = pytreegrav.Accel(x, m, theta=theta, quadrupole=quad, parallel=False)
            best = min(best, time.perf_counter() - t0)
            best_cpu = min(best_cpu, time.thread_time() - c0)
        rows.append(dict(code="pytreegrav", params=f"theta {theta}" + (", quadrupole" if quad else ""),
                         time=best, cpu=best_cpu, acc=np.asarray(a), note=""))
    return rows


def run_fmm(x, m, reps):
    import fmm3dpy
    # normalisation: the gradient at particle 0 of a unit charge at distance 1 along x
    two = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]).T.copy()
    g = fmm3dpy.lfmm3d(eps=1e-6, sources=two, charges=np.array([1.0, 1.0]), pg=2).grad[:, 0]
    scale = 1.0 / g[0]    # acceleration = scale * grad (a = +1 towards the other)
    rows = []
    src = np.ascontiguousarray(x.T)
    for eps in FMM_EPS:
        best, best_cpu, a = math.inf, math.inf, None
        for _ in range(reps):
            t0, c0 = time.perf_counter(), time.process_time()
            out = fmm3dpy.lfmm3d(eps=eps, sources=src, charges=m, pg=2)
            best = min(best, time.perf_counter() - t0)
            best_cpu = min(best_cpu, time.process_time() - c0)
            a = scale * out.grad.T
        rows.append(dict(code="fmm3dpy", params=f"eps {eps:g}", time=best, cpu=best_cpu, acc=a,
                         note=""))
    return rows


def pareto(rows, key="time"):
    pts = sorted(((r[key], r["rms"]) for r in rows))
    front, best = [], math.inf
    for t, e in pts:
        if e < best:
            front.append((t, e))
            best = e
    return front


def time_at(rows, target, key="time"):
    """Time at rms `target` on a code's Pareto front, log-log interpolated; (time, how)."""
    front = pareto(rows, key)
    if not front:
        return None, "none"
    for (t0, e0), (t1, e1) in zip(front, front[1:]):
        if e1 <= target <= e0:
            f = math.log(target / e0) / math.log(e1 / e0)
            return math.exp(math.log(t0) + f * math.log(t1 / t0)), "interpolated"
    ok = [t for t, e in front if e <= target]
    if ok:
        return min(ok), "cheapest point at or below the target (an upper bound)"
    return None, f"no point reaches {target:g} (best {front[-1][1]:.2e})"




def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--big", action="store_true", help="also N = 1e6 (ours only, one evaluation each)")
    ap.add_argument("--core", type=int, default=1, help="CPU to pin to (-1: no pinning)")
    ap.add_argument("--reps", type=int, default=3, help="repeats per point; the best is kept")
    ap.add_argument("--bench-exe", default=None, help="pkddem_gravity_bench binary")
    ap.add_argument("--skip", default="", help="comma list of codes to skip: rebound,pytreegrav,fmm3dpy")
    ap.add_argument("--scene", default="plummer", choices=sorted(SCENES),
                    help="particles: plummer (default), disk (thin exponential disk) or rubble "
                         "(clumpy rubble pile); reports other than plummer's get the scene's name "
                         "(gravity_SCENE.md)")
    ap.add_argument("--out", default=os.path.join(ROOT, "bench", "results"))
    args = ap.parse_args()
    if args.core >= 0:
        os.sched_setaffinity(0, {args.core})
    exe = args.bench_exe
    if exe is None:
        for b in ("build", "build-gperf", "build-gravity"):
            c = os.path.join(ROOT, b, "bench", "pkddem_gravity_bench")
            if os.path.exists(c):
                exe = c
                break
    if exe is None or not os.path.exists(exe):
        sys.exit("pkddem_gravity_bench not found: build it (ninja -C build pkddem_gravity_bench) "
                 "or pass --bench-exe")
    skip = set(s for s in args.skip.split(",") if s)
    missing = []
    for mod in [c for c in ("rebound", "pytreegrav", "fmm3dpy") if c not in skip] + ["matplotlib"]:
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if missing:
        sys.exit(f"missing {', '.join(missing)}: .venv/bin/pip install -r bench/requirements-bench.txt")

    sizes = [10_000, 100_000] + ([1_000_000] if args.big else [])
    load_before = os.getloadavg()
    started = time.time()
    results = {}
    with tempfile.TemporaryDirectory() as work:
        for n in sizes:
            x, m = SCENES[args.scene](n, 1000 + n)
            path = os.path.join(work, f"{args.scene}_{n}.bin")
            with open(path, "wb") as f:
                np.array([n], dtype=np.int64).tofile(f)
                x.tofile(f)
                m.tofile(f)
            rng = np.random.default_rng(7)
            idx = np.sort(rng.choice(n, min(n, 1000), replace=False))
            print(f"N = {n}: exact sum on {len(idx)} targets", flush=True)
            exact = exact_subset(x, m, idx)
            big = n >= 1_000_000
            rows = run_ours(exe, path, n, 1 if big else args.reps, work)
            if "rebound" not in skip and not big:
                rows += run_rebound(x, m, args.reps if n <= 10_000 else 1)
            if "pytreegrav" not in skip and not big:
                rows += run_pytreegrav(x, m, args.reps if n <= 10_000 else 1)
            if "fmm3dpy" not in skip and not big:
                rows += run_fmm(x, m, args.reps if n <= 10_000 else 1)
            for r in rows:
                r["rms"], r["p99"] = errors(r.pop("acc"), exact, idx)
                r["n"] = n
                print(f"  {r['code']:13s} {r['params']:24s} {r['time']:9.4f} s  "
                      f"{1e6 * r['time'] / n:8.2f} us/part  rms {r['rms']:.2e}  p99 {r['p99']:.2e}",
                      flush=True)
            results[n] = rows
    load_after = os.getloadavg()
    write_report(args, results, sizes, load_before, load_after, time.time() - started)


def write_report(args, results, sizes, load_before, load_after, elapsed):
    os.makedirs(args.out, exist_ok=True)
    codes = ["pkddem tree", "REBOUND tree", "pytreegrav", "fmm3dpy"]
    lines = [f"# Gravity: force error against cost, one core: {SCENE_TITLES[args.scene]}", ""]
    cmd = "python bench/gravity/run_gravity_bench.py " + " ".join(sys.argv[1:])
    lines += [f"- Command: `{cmd.strip()}`",
              f"- Date: {datetime.datetime.now().isoformat(timespec='minutes')}, commit "
              f"{git_commit_marked(ROOT)}",
              f"- CPU: {cpu_name()}, pinned to core {args.core}; {os.cpu_count()} cores",
              f"- Load average before / after: {load_before[0]:.2f} / {load_after[0]:.2f}"
              + (" (the machine was busy with other jobs: wall times are inflated; the"
                 " cpu column is the thread's CPU time)" if max(load_before[0], load_after[0]) > 1.2 else ""),
              f"- Run took {elapsed / 60:.1f} min; each time is the best of {args.reps} evaluations"
              " (1 for REBOUND, pytreegrav and fmm3dpy at N = 1e5 and for everything at 1e6, where only"
              " pkddem runs)",
              "- Errors: |a - a_exact| / |a_exact| on ~1000 random targets against the exact sum;"
              " rms and 99th percentile. Time: one force evaluation, tree build included"
              " (REBOUND: without inserting particles).", ""]
    for key, title in (("cpu", "thread CPU time"), ("time", "wall-clock time")):
        lines += [f"## Targets ({title})", ""]
        for n in sizes:
            rows = results[n]
            by = {c: [r for r in rows if r["code"] == c] for c in codes}
            ours3, how3 = time_at(by["pkddem tree"], TARGETS_RMS_REBOUND, key)
            reb, howr = time_at(by["REBOUND tree"], TARGETS_RMS_REBOUND, key)
            ours5, how5 = time_at(by["pkddem tree"], TARGETS_RMS_FMM, key)
            fmm, howf = time_at(by["fmm3dpy"], TARGETS_RMS_FMM, key)
            lines.append(f"N = {n}:")
            if ours3:
                us = 1e6 * ours3 / n
                lines.append(f"- pkddem at rms 1e-3: {ours3:.4f} s = {us:.2f} us/particle ({how3}); "
                             f"target < {TARGET_US} us: {'met' if us < TARGET_US else 'missed'}")
            if ours3 and reb:
                ratio = reb / ours3
                lines.append(f"- at rms 1e-3, REBOUND {reb:.3f} s ({howr}): pkddem {ratio:.1f}x faster; "
                             f"target 20x: {'met' if ratio >= 20 else 'missed'}")
            if ours5 and fmm:
                ratio = fmm / ours5
                lines.append(f"- at rms 5e-5, pkddem {ours5:.4f} s ({how5}), fmm3dpy {fmm:.3f} s ({howf}): "
                             f"pkddem {ratio:.1f}x faster; target 4x: {'met' if ratio >= 4 else 'missed'}")
            lines.append("")
    if len(sizes) > 1:
        lines += ["## Growth with N (pkddem, CPU time at rms 1e-3 and 5e-5, against N log N)", ""]
        base = sizes[0]
        for target in (TARGETS_RMS_REBOUND, TARGETS_RMS_FMM):
            t0, _ = time_at([r for r in results[base] if r["code"] == "pkddem tree"], target, "cpu")
            for n in sizes[1:]:
                t1, _ = time_at([r for r in results[n] if r["code"] == "pkddem tree"], target, "cpu")
                if t0 and t1:
                    nlogn = n * math.log(n) / (base * math.log(base))
                    lines.append(f"- rms {target:g}: {base} -> {n}: time x{t1 / t0:.1f}, "
                                 f"N log N x{nlogn:.1f}, N x{n / base:.0f}")
        lines.append("")
    lines += ["## All points", "",
              "| code | params | N | time (s) | cpu (s) | us/particle | rms | p99 | note |",
              "|---|---|---|---|---|---|---|---|---|"]
    for n in sizes:
        for r in results[n]:
            lines.append(f"| {r['code']} | {r['params']} | {n} | {r['time']:.4f} | {r['cpu']:.4f} | "
                         f"{1e6 * r['time'] / n:.2f} | {r['rms']:.2e} | {r['p99']:.2e} | {r['note']} |")
    lines.append("")
    suffix = "" if args.scene == "plummer" else f"_{args.scene}"
    md = os.path.join(args.out, f"gravity{suffix}.md")
    with open(md, "w") as f:
        f.write("\n".join(lines))
    print(f"wrote {md}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, len(sizes), figsize=(5.5 * len(sizes), 4.5), squeeze=False)
    marks = {"pkddem tree": "o-", "REBOUND tree": "s-", "pytreegrav": "^-", "fmm3dpy": "d-"}
    for ax, n in zip(axes[0], sizes):
        for c in codes:
            rows = [r for r in results[n] if r["code"] == c]
            if not rows:
                continue
            front = pareto(rows)
            ax.loglog([1e6 * t / n for t, _ in front], [e for _, e in front], marks[c], label=c)
            ax.loglog([1e6 * r["time"] / n for r in rows], [r["rms"] for r in rows], marks[c][0],
                      alpha=0.3, color=ax.lines[-1].get_color())
        ax.axhline(1e-3, color="grey", lw=0.5)
        ax.axhline(5e-5, color="grey", lw=0.5, ls="--")
        ax.set_xlabel("time per evaluation per particle (us)")
        ax.set_ylabel("rms relative force error")
        ax.set_title(f"{SCENE_TITLES[args.scene].split(' (')[0]}, N = {n:g}, one core")
        ax.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(args.out, f"gravity{suffix}_error_vs_time.png")
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
