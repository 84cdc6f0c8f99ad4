#!/usr/bin/env python3
"""pkddem benchmark: pair_style ssdem against the stock LAMMPS granular styles.

1. Settles a dense bed of 16,000 touching spheres under gravity on a floor once
   (bench/ssdem_bed/in.bed, -var style settle), then times four styles back to back from that
   same state, several repeats interleaved, best of the repeats:
     ssdem_full     ssdem with friction, rolling and twisting (mus, mur, mut > 0, en, et < 1)
     ssdem_plain    ssdem with friction, no rolling / twisting
     granular       pair_style granular hooke / coeff_restitution / linear_history /
                    rolling sds / twisting marshall          (the terms of ssdem_full)
     hooke_history  pair_style gran/hooke/history            (the terms of ssdem_plain)
   and prints microseconds per atom-step (Loop and Pair) and the ratios against the targets
   ssdem_full / granular <= 0.5 and ssdem_plain / hooke_history <= 1.0.
2. "Error against run time": restitution error of a head-on two-sphere collision against
   h/tau (bench/ssdem_collision/in.collision), with the cost of a collision.
Writes bench/results/ssdem_bench.md and bench/results/restitution_error.png; the LAMMPS logs
go to bench/results/*.log (git-ignored).

Usage: .venv/bin/python bench/run_ssdem_bench.py [--np 2] [--steps 1000] [--repeats 3]
"""

import argparse
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchlib import cpu_name, run_on_own_core  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "bench"
RESULTS = BENCH / "results"
LMP = ROOT / "bin" / "lmp"
MPIRUN = ROOT / ".venv" / "bin" / "mpirun"
BED_DECK = BENCH / "ssdem_bed" / "in.bed"
COLLISION_DECK = BENCH / "ssdem_collision" / "in.collision"
BED_DATA = RESULTS / "ssdem_bed.data"

STYLES = ["ssdem_full", "granular", "ssdem_plain", "hooke_history"]
LABELS = {
    "ssdem_full": "ssdem, friction + rolling + twisting",
    "granular": "granular hooke/linear_history/sds/marshall",
    "ssdem_plain": "ssdem, friction only",
    "hooke_history": "gran/hooke/history",
}
TARGETS = [("ssdem_full", "granular", 0.5), ("ssdem_plain", "hooke_history", 1.0)]
SECTIONS = ["Pair", "Neigh", "Comm", "Modify", "Output", "Other"]


def lammps(deck, log, variables, nprocs=1, cwd=RESULTS):
    """Runs one LAMMPS deck; retries once (the plugin may be rebuilt under us)."""
    cmd = [str(LMP), "-in", str(deck), "-log", str(log), "-screen", "none", "-nocite"]
    for key, value in variables.items():
        cmd += ["-var", key, str(value)]
    if nprocs > 1:
        cmd = [str(MPIRUN), "-np", str(nprocs)] + cmd
    for attempt in (1, 2):
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
        if proc.returncode == 0:
            return Path(log).read_text()
        if attempt == 1:
            print(f"  ({Path(log).name} failed with rc {proc.returncode}; retrying once)",
                  flush=True)
            time.sleep(5)
    tail = Path(log).read_text()[-2000:] if Path(log).exists() else proc.stderr[-2000:]
    sys.exit(f"LAMMPS failed: {' '.join(cmd)}\n{tail}")


def parse_timing(text):
    """Timing of the last run in a log: loop time, steps, atoms, procs and section averages."""
    loops = list(re.finditer(r"Loop time of (\S+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                             text))
    loops = [m for m in loops if int(m.group(3)) > 0]    # not the "run 0" that counts contacts
    if not loops:
        raise ValueError("no Loop time in log")
    m = loops[-1]
    out = {"loop": float(m.group(1)), "procs": int(m.group(2)), "steps": int(m.group(3)),
           "atoms": int(m.group(4))}
    rest = text[m.end():]
    cpu = re.search(r"^(\S+)% CPU use", rest, re.M)
    out["cpu"] = float(cpu.group(1)) if cpu else float("nan")
    for sec in SECTIONS:
        s = re.search(rf"^{sec}\s*\|\s*(\S+)\s*\|\s*(\S+)\s*\|\s*(\S+)", rest, re.M)
        if s:
            out[sec] = float(s.group(2))    # the avg column (Other has only avg)
        elif sec == "Other":
            s = re.search(r"^Other\s*\|\s*\|\s*(\S+)", rest, re.M)
            out[sec] = float(s.group(1)) if s else 0.0
    n = re.search(r"Total # of neighbors = (\d+)", rest)
    out["neighbors"] = int(n.group(1)) if n else None
    b = re.search(r"Neighbor list builds = (\d+)", rest)
    out["builds"] = int(b.group(1)) if b else None
    out["warnings"] = len(re.findall(r"^WARNING", text, re.M))
    c = re.search(r"^BENCH .* contacts=(\S+)", text, re.M)
    out["contacts"] = int(float(c.group(1))) if c else None
    return out


def us_per_atom_step(seconds, t):
    return seconds / (t["steps"] * t["atoms"]) * 1e6


def run_bed(args):
    t0 = time.time()
    print(f"settling the bed (once, 1 rank): {BED_DATA.relative_to(ROOT)}", flush=True)
    lammps(BED_DECK, RESULTS / "bed_settle.log", {"style": "settle", "data": BED_DATA})
    print(f"  settled in {time.time() - t0:.1f} s", flush=True)

    # Repeats interleave the styles, so that a slow spell of the machine hits them alike; a run
    # whose CPU use (LAMMPS's "% CPU use": CPU time / wall time of the loop) shows it shared its
    # core with another process is run again, at most twice. The best wall time is kept.
    best = {}
    for rep in range(args.repeats):
        for style in STYLES:
            log = RESULTS / f"bed_{style}_np{args.np}_r{rep + 1}.log"
            t = run_on_own_core(
                lambda: parse_timing(lammps(BED_DECK, log,
                                            {"style": style, "data": BED_DATA,
                                             "warmup": args.warmup, "steps": args.steps},
                                            nprocs=args.np)),
                args.min_cpu,
                lambda t: (f"  repeat {rep + 1} {style:14s} loop "
                           f"{us_per_atom_step(t['loop'], t):.4f}  pair "
                           f"{us_per_atom_step(t['Pair'], t):.4f} us/atom-step "))
            if style not in best or t["loop"] < best[style]["loop"]:
                best[style] = t
    for style in STYLES:
        if best[style]["cpu"] < args.min_cpu:
            print(f"WARNING: the best {style} run had {best[style]['cpu']:.0f}% CPU: the machine "
                  f"was busy, its figures are upper bounds", flush=True)
    return best


def ratio_lines(best):
    rows = []
    for a, b, target in TARGETS:
        for what in ("loop", "Pair"):
            r = best[a][what] / best[b][what]
            rows.append((a, b, what, r, target, "PASS" if r <= target else "MISS"))
    return rows


# ---------------------------------------------------------------------------------------------
# error against run time

def zeta(e):
    return -math.log(e) / math.sqrt(math.pi ** 2 + math.log(e) ** 2)


def run_collisions(args):
    r, rho, kn, v0 = 0.01, 2500.0, 1.0e4, 0.2
    m = rho * 4.0 / 3.0 * math.pi * r ** 3
    mu = 0.5 * m
    gap = 0.1 * r
    out = []
    for style in ("ssdem", "hooke_history"):
        for en in args.en:
            tau = math.pi * math.sqrt(mu / kn) / math.sqrt(1.0 - zeta(en) ** 2)
            for n in args.fractions:
                h = tau / n
                steps = int(math.ceil((gap / v0 + 1.5 * tau) / h))
                log = RESULTS / f"collision_{style}_en{en:g}_tau{n}.log"
                text = lammps(COLLISION_DECK, log, {"style": style, "en": en, "h": f"{h:.17g}",
                                                    "steps": steps})
                c = re.search(r"^COLLISION v1 (\S+) v2 (\S+) m1 (\S+) m2 (\S+)", text, re.M)
                v1, v2, m1, m2 = map(float, c.groups())
                if abs(m1 - m) > 1e-12 * m:
                    sys.exit(f"collision deck mass {m1} differs from the script's {m}")
                e = (v2 - v1) / v0    # closing speed v0 before, separating e*v0 after
                t = parse_timing(text)
                out.append({"style": style, "en": en, "n": n, "e": e,
                            "err": abs(e - en) / en, "steps": steps,
                            "steps_contact": n, "loop_ms": t["loop"] * 1e3,
                            "us_step": t["loop"] / t["steps"] * 1e6})
                print(f"  {style:13s} en={en:<5g} h=tau/{n:<4d} e={e:.6f} "
                      f"|e-en|/en={abs(e - en) / en:.2e}", flush=True)
    return out


def plot(collisions, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.6))
    marks = {"ssdem": ("o", "-"), "hooke_history": ("s", "--")}
    names = {"ssdem": "ssdem", "hooke_history": "gran/hooke/history (mapped)"}
    colors = {}
    for c in collisions:
        colors.setdefault(c["en"], f"C{len(colors)}")
    for style in ("ssdem", "hooke_history"):
        for en in sorted({c["en"] for c in collisions}):
            pts = sorted((1.0 / c["n"], max(c["err"], 1e-16)) for c in collisions
                         if c["style"] == style and c["en"] == en)
            if not pts:
                continue
            xs, ys = zip(*pts)
            mk, ls = marks[style]
            ax.loglog(xs, ys, marker=mk, ls=ls, color=colors[en],
                      label=f"{names[style]}, en = {en:g}")
    ax.axhline(0.01, color="grey", lw=0.8, ls=":")
    ax.text(0.0052, 0.0108, "1% (test tolerance)", color="grey", fontsize=8)
    ax.axvline(1.0 / 50, color="grey", lw=0.8, ls=":")
    ax.set_xlabel("h / tau   (run time per collision ~ tau / h steps)")
    ax.set_ylabel("|e_measured - en| / en")
    ax.set_title("Head-on collision: restitution error against timestep")
    ax.legend(fontsize=7)
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


# ---------------------------------------------------------------------------------------------



def lammps_version():
    try:
        out = subprocess.run([str(LMP), "-h"], capture_output=True, text=True).stdout
        # "Large-scale Atomic/Molecular ... - 22 Jul 2025 - Update 4": keep the version only
        return "LAMMPS " + out.splitlines()[1].strip().split(" - ", 1)[1]
    except (OSError, IndexError):
        return "unknown"


def write_markdown(args, best, rows, collisions, path, elapsed):
    L = []
    L.append("# ssdem benchmark results\n")
    L.append(f"Generated by `bench/run_ssdem_bench.py --np {args.np} --steps {args.steps} "
             f"--warmup {args.warmup} --repeats {args.repeats}` on {time.strftime('%Y-%m-%d')}; "
             f"{os.cpu_count()} cores ({cpu_name()}), {lammps_version()}, "
             f"{args.np} MPI rank(s); full run {elapsed:.0f} s.\n")
    t = best["ssdem_full"]
    L.append(f"## Dense bed: {t['atoms']} spheres, {t['steps']} timed steps after {args.warmup} "
             f"warm-up steps, best of {args.repeats}\n")
    L.append("| style | terms | Loop us/atom-step | Pair us/atom-step | Neigh | Comm | Modify | "
             "Other | pairs in list | contacts | list builds | CPU use |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for s in STYLES:
        b = best[s]
        f = lambda sec: f"{us_per_atom_step(b.get(sec, 0.0), b):.4f}"
        L.append(f"| `{s}` | {LABELS[s]} | {us_per_atom_step(b['loop'], b):.4f} | {f('Pair')} | "
                 f"{f('Neigh')} | {f('Comm')} | {f('Modify')} | {f('Other')} | "
                 f"{b['neighbors']} | {b['contacts']} | {b['builds']} | {b['cpu']:.0f}% |")
    L.append("\nAll columns in microseconds per atom-step (wall time of the rank average, "
             "divided by steps x atoms).\n")
    L.append("## Ratios against the targets\n")
    L.append("| ratio | measured on | value | target | verdict |")
    L.append("|---|---|---|---|---|")
    for a, b, what, r, target, verdict in rows:
        L.append(f"| {a} / {b} | {'Loop (whole step)' if what == 'loop' else 'Pair time'} | "
                 f"{r:.3f} | <= {target:g} | **{verdict}** |")
    if not collisions:
        path.write_text("\n".join(L) + "\n")
        return
    L.append("\n## Error against run time (head-on collision, equal spheres)\n")
    L.append("Cost per collision: tau/h steps; `bed us/atom/tau` is what resolving one contact "
             "time costs per atom of the bed above at that step (Loop us/atom-step of the bed's "
             "matching style, ssdem_plain or hooke_history, x tau/h).\n")
    L.append("| style | en | h/tau | e measured | abs(e-en)/en | steps per contact | "
             "2-sphere run: us/step | bed us/atom/tau |")
    L.append("|---|---|---|---|---|---|---|---|")
    bed_style = {"ssdem": "ssdem_plain", "hooke_history": "hooke_history"}
    for c in collisions:
        b = best[bed_style[c["style"]]]
        bed_cost = us_per_atom_step(b["loop"], b)
        L.append(f"| {c['style']} | {c['en']:g} | 1/{c['n']} | {c['e']:.6f} | {c['err']:.2e} | "
                 f"{c['n']} | {c['us_step']:.2f} | {bed_cost * c['n']:.1f} |")
    L.append("\n![restitution error](restitution_error.png)\n")
    path.write_text("\n".join(L) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--np", type=int, default=1, help="MPI ranks for the timed bed runs")
    ap.add_argument("--steps", type=int, default=1000, help="timed steps per bed run")
    ap.add_argument("--warmup", type=int, default=100,
                    help="untimed steps first (> tau/h = 50, so ssdem's rolling and twisting "
                         "are live)")
    ap.add_argument("--repeats", type=int, default=3, help="interleaved repeats; best is kept")
    ap.add_argument("--min-cpu", type=float, default=90.0,
                    help="a run below this %% CPU use (core shared with another process) is "
                         "repeated, at most twice")
    ap.add_argument("--en", type=float, nargs="+", default=[0.5, 0.8, 0.95])
    ap.add_argument("--fractions", type=int, nargs="+", default=[10, 20, 50, 100, 200],
                    help="tau/h values of the collision study")
    ap.add_argument("--skip-collisions", action="store_true")
    args = ap.parse_args()

    RESULTS.mkdir(parents=True, exist_ok=True)
    start = time.time()
    best = run_bed(args)
    rows = ratio_lines(best)

    print(f"\nDense bed, {best['ssdem_full']['atoms']} atoms, {args.np} rank(s), "
          f"{args.steps} steps, best of {args.repeats} (us per atom-step):")
    print(f"  {'style':14s} {'Loop':>8s} {'Pair':>8s} {'Neigh':>8s} {'Comm':>8s} "
          f"{'Modify':>8s} {'Other':>8s}")
    for s in STYLES:
        b = best[s]
        print(f"  {s:14s} " + " ".join(f"{us_per_atom_step(b.get(k, 0.0), b):8.4f}"
                                        for k in ["loop"] + SECTIONS[:4] + ["Other"]))
    print("\nRatios:")
    for a, b, what, r, target, verdict in rows:
        print(f"  {a}/{b} ({'Loop' if what == 'loop' else 'Pair'}): {r:.3f}  "
              f"(target <= {target:g})  {verdict}")

    collisions = []
    if not args.skip_collisions:
        print("\nError against run time (head-on collision):", flush=True)
        collisions = run_collisions(args)
        plot(collisions, RESULTS / "restitution_error.png")
        print(f"wrote {(RESULTS / 'restitution_error.png').relative_to(ROOT)}")
    md = RESULTS / ("ssdem_bench.md" if args.np == 1 else f"ssdem_bench_np{args.np}.md")
    write_markdown(args, best, rows, collisions, md, time.time() - start)
    print(f"wrote {md.relative_to(ROOT)}  "
          f"({time.time() - start:.0f} s in all)")


if __name__ == "__main__":
    main()
