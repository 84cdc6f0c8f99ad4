#!/usr/bin/env python3
"""pkddem benchmark: pair_style ssdem against the stock LAMMPS granular styles.

1. Settles a dense bed of 16,000 touching spheres under gravity on a floor once
   (bench/ssdem_bed/in.bed, -var style settle), then times four styles from that same state:
     ssdem_full     ssdem with friction, rolling and twisting (mus, mur, mut > 0, en, et < 1)
     granular       pair_style granular hooke / coeff_restitution / linear_history /
                    rolling sds / twisting marshall          (the terms of ssdem_full)
     ssdem_plain    ssdem with friction, no rolling / twisting
     hooke_history  pair_style gran/hooke/history            (the terms of ssdem_plain)
   in each scene (--scenes: settled, the bed at rest; chute, the same bed on a floor tilted by
   --theta degrees with an initial shear profile of --vtop m/s at its top, which flows and
   re-neighbors every few tens of steps), each build of ssdem's contact blocks (--builds,
   forced with PKDDEM_BATCH_BUILD and checked in the log; a build this CPU cannot run is
   skipped), each rank count (--np) and newton setting (--newton). A repeat round runs every
   configuration once, each ssdem build next to its own runs of the two stock styles (which do
   not depend on the build), so that every ratio compares runs of the same round. It prints
   microseconds per atom-step (Loop and Pair), best and median of the rounds, and the ratios
   against the targets (issue 14): ssdem_plain / hooke_history <= 0.8 (Pair) and <= 0.9 (Loop),
   ssdem_full / granular <= 0.4 (both), and the state fix's own cost <= 0.005 us per atom-step.
2. "Error against run time": restitution error of a head-on two-sphere collision against
   h/tau (bench/ssdem_collision/in.collision), with the cost of a collision (--skip-collisions).
Writes bench/results/ssdem_bench.md (or --out) and bench/results/restitution_error.png; the
LAMMPS logs go to bench/results/*.log (git-ignored).

Usage: .venv/bin/python bench/run_ssdem_bench.py [--scenes settled chute] [--np 1 2]
           [--newton on off] [--builds generic x86-64-v3 x86-64-v4 ...] [--repeats 5] [--steps 1000]
"""

import argparse
import itertools
import math
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchlib import (cpu_flags, cpu_name, git_commit_marked, loop_breakdown,  # noqa: E402
                      run_on_own_core)

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "bench"
RESULTS = BENCH / "results"
LMP = ROOT / "bin" / "lmp"
MPIRUN = ROOT / ".venv" / "bin" / "mpirun"
BED_DECK = BENCH / "ssdem_bed" / "in.bed"
COLLISION_DECK = BENCH / "ssdem_collision" / "in.collision"
BED_DATA = RESULTS / "ssdem_bed.data"

STYLES = ["ssdem_full", "granular", "ssdem_plain", "hooke_history"]
SSDEM_STYLES = {"ssdem_full", "ssdem_plain"}
LABELS = {
    "ssdem_full": "ssdem, friction + rolling + twisting",
    "granular": "granular hooke/linear_history/sds/marshall",
    "ssdem_plain": "ssdem, friction only",
    "hooke_history": "gran/hooke/history",
}
# (ssdem style, stock style, the run's figure, target ratio): issue 14
TARGETS = [("ssdem_plain", "hooke_history", "Pair", 0.8),
           ("ssdem_plain", "hooke_history", "loop", 0.9),
           ("ssdem_full", "granular", "Pair", 0.4),
           ("ssdem_full", "granular", "loop", 0.4)]
STATE_FIX_TARGET = 0.005    # us per atom-step
SECTIONS = ["Pair", "Neigh", "Comm", "Modify", "Output", "Other"]
SCENES = ["settled", "chute"]
# the builds of the contact blocks (src/USER-PKDDEM/core/ssdem_batch_dispatch.cpp) and the CPU
# flags each needs
# (each x86 instruction set twice: scalar loads, and gathers: docs/pair_ssdem.md)
BUILDS = ["generic", "x86-64-v3", "x86-64-v3-gather", "x86-64-v4", "x86-64-v4-gather"]
_V3_FLAGS = ["avx2", "fma", "bmi2"]
_V4_FLAGS = _V3_FLAGS + ["avx512f", "avx512dq", "avx512vl", "avx512bw"]
BUILD_FLAGS = {"generic": [], "x86-64-v3": _V3_FLAGS, "x86-64-v3-gather": _V3_FLAGS,
               "x86-64-v4": _V4_FLAGS, "x86-64-v4-gather": _V4_FLAGS}
BUILD_RAN = re.compile(r"^Pair style ssdem: contact blocks run the (\S+) build", re.M)


def lammps(deck, log, variables, nprocs=1, cwd=RESULTS, env=None):
    """Runs one LAMMPS deck; retries once (the plugin may be rebuilt under us)."""
    cmd = [str(LMP), "-in", str(deck), "-log", str(log), "-screen", "none", "-nocite"]
    for key, value in variables.items():
        cmd += ["-var", key, str(value)]
    if nprocs > 1:
        cmd = [str(MPIRUN), "-np", str(nprocs)] + cmd
    for attempt in (1, 2):
        proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
        if proc.returncode == 0:
            return Path(log).read_text()
        if attempt == 1:
            print(f"  ({Path(log).name} failed with rc {proc.returncode}; retrying once)",
                  flush=True)
            time.sleep(5)
    tail = Path(log).read_text()[-2000:] if Path(log).exists() else proc.stderr[-2000:]
    sys.exit(f"LAMMPS failed: {' '.join(cmd)}\n{tail}")


def build_env(build):
    env = dict(os.environ)
    env["PKDDEM_BATCH_BUILD"] = build
    return env


def parse_timing(text):
    """Timing of the last run in a log: loop time, steps, atoms, procs and section averages,
    neighbor list builds, the build of ssdem's contact blocks and the deck's BENCH line."""
    t = loop_breakdown(text)    # the last run with steps: not the "run 0" that counts contacts
    out = {"loop": t["loop"], "procs": t["ranks"], "steps": t["steps"], "atoms": t["atoms"],
           "cpu": t["cpu"], "neighbors": t["neighbors"], "builds": t["builds"],
           "dangerous": t["dangerous"]}    # the counts: over the timed run only
    out.update((sec, t.get(sec.lower(), 0.0)) for sec in SECTIONS)
    out["warnings"] = len(re.findall(r"^WARNING", text, re.M))
    ran = BUILD_RAN.search(text)
    out["build_ran"] = ran.group(1) if ran else None
    bench = re.search(r"^BENCH (.*)$", text, re.M)
    fields = dict(kv.split("=", 1) for kv in bench.group(1).split()) if bench else {}
    out["contacts"] = int(float(fields["contacts"])) if "contacts" in fields else None
    for key in ("ke0", "ke", "vx_top", "vx_bottom"):
        out[key] = float(fields[key]) if key in fields else float("nan")
    return out


def us_per_atom_step(seconds, t):
    return seconds / (t["steps"] * t["atoms"]) * 1e6


def runnable_builds(asked):
    """The builds of `asked` that this CPU and plugin run: each is first checked against the
    CPU's flags, then run once (0 steps) with PKDDEM_BATCH_BUILD set, reading the build the
    plugin reports (it falls back to the widest it runs when asked for one it cannot)."""
    flags = cpu_flags()
    ok = []
    for build in asked:
        missing = [f for f in BUILD_FLAGS[build] if f not in flags]
        if missing:
            print(f"build {build}: skipped, this CPU lacks {' '.join(missing)}", flush=True)
            continue
        log = RESULTS / f"bed_probe_{build}.log"
        text = lammps(BED_DECK, log, {"style": "ssdem_plain", "data": BED_DATA, "warmup": 0,
                                      "steps": 0}, env=build_env(build))
        ran = BUILD_RAN.search(text)
        ran = ran.group(1) if ran else "(none reported)"
        if ran != build:
            print(f"build {build}: skipped, PKDDEM_BATCH_BUILD={build} ran the {ran} build "
                  f"(this plugin lacks it)", flush=True)
            continue
        print(f"build {build}: runs", flush=True)
        ok.append(build)
    if not ok:
        sys.exit("none of the builds asked for runs here")
    return ok


def run_bed(args):
    t0 = time.time()
    print(f"settling the bed (once, 1 rank): {BED_DATA.relative_to(ROOT)}", flush=True)
    lammps(BED_DECK, RESULTS / "bed_settle.log", {"style": "settle", "data": BED_DATA})
    print(f"  settled in {time.time() - t0:.1f} s", flush=True)
    builds = runnable_builds(args.builds)
    configs = list(itertools.product(args.scenes, args.np, args.newton))
    n_runs = len(configs) * len(builds) * len(STYLES) * args.repeats
    print(f"\n{n_runs} timed runs: {len(configs)} configuration(s) (scenes "
          f"{' '.join(args.scenes)}; ranks {' '.join(map(str, args.np))}; newton "
          f"{' '.join(args.newton)}) x "
          f"{len(builds)} build(s) x {len(STYLES)} styles x {args.repeats} repeats, "
          f"{args.warmup} + {args.steps} steps each (a run below {args.min_cpu:g}% CPU use is "
          f"run again, at most twice)", flush=True)

    # Repeat rounds: each runs every configuration, and in it each ssdem build beside its own
    # runs of the stock styles, so that a slow spell of the machine hits the runs compared
    # alike. A run whose CPU use (LAMMPS's "% CPU use": CPU time / wall time of the loop) shows
    # that it shared its core with another process is run again, at most twice.
    runs = {}    # (scene, np, newton, build) -> style -> [result of each round]
    for rep in range(args.repeats):
        round_start = time.time()
        for scene, nprocs, newton in configs:
            for build in builds:
                for style in STYLES:
                    tag = f"{scene}_{style}_{build}_np{nprocs}_newton{newton}_r{rep + 1}"
                    log = RESULTS / f"bed_{tag}.log"
                    variables = {"style": style, "scene": scene, "data": BED_DATA,
                                 "warmup": args.warmup, "steps": args.steps, "newton": newton,
                                 "theta": args.theta, "vtop": args.vtop}
                    t = run_on_own_core(
                        lambda: parse_timing(lammps(BED_DECK, log, variables, nprocs=nprocs,
                                                    env=build_env(build))),
                        args.min_cpu,
                        lambda t: (f"  repeat {rep + 1} {scene:7s} np {nprocs} newton "
                                   f"{newton:3s} {build:9s} {style:14s} loop "
                                   f"{us_per_atom_step(t['loop'], t):.4f}  pair "
                                   f"{us_per_atom_step(t['Pair'], t):.4f} us/atom-step, "
                                   f"{t['builds']} list builds"))
                    if style in SSDEM_STYLES and t["build_ran"] != build:
                        sys.exit(f"{log.name}: PKDDEM_BATCH_BUILD={build} but the plugin ran "
                                 f"the {t['build_ran']} build")
                    runs.setdefault((scene, nprocs, newton, build), {}).setdefault(
                        style, []).append(t)
        if rep == 0 and args.repeats > 1:
            took = time.time() - round_start
            print(f"round 1 took {took:.0f} s; about {took * (args.repeats - 1) / 60:.1f} min "
                  f"left for the other rounds", flush=True)
    return builds, configs, runs


def check_sanity(runs):
    """Every run kept its atoms; the chute's kinetic energy stays bounded (it may not grow more
    than twofold over a run: the tilt feeds it slowly, contacts dissipate it)."""
    atoms = {t["atoms"] for per_style in runs.values() for ts in per_style.values() for t in ts}
    if len(atoms) != 1:
        sys.exit(f"runs ended with different atom counts: {sorted(atoms)}")
    for key, per_style in runs.items():
        for style, ts in per_style.items():
            for t in ts:
                if t["dangerous"]:
                    print(f"WARNING: {key} {style}: {t['dangerous']} dangerous neighbor list "
                          f"builds", flush=True)
                if key[0] == "chute" and not t["ke"] <= 2.0 * t["ke0"]:
                    sys.exit(f"{key} {style}: kinetic energy {t['ke']:.3e} J at the end, "
                             f"{t['ke0']:.3e} J at the start: the chute is not sane")


def median(values):
    return statistics.median(values)


def style_stats(ts, sections=("loop",) + tuple(SECTIONS)):
    """Best (smallest) and median over the rounds of each figure, in us per atom-step."""
    out = {}
    for sec in sections:
        values = [us_per_atom_step(t[sec], t) for t in ts]
        out[sec] = (min(values), median(values))
    out["contacts"] = median([t["contacts"] for t in ts])
    out["neighbors"] = median([t["neighbors"] for t in ts])
    out["builds100"] = median([100.0 * t["builds"] / t["steps"] for t in ts])
    out["cpu"] = min(t["cpu"] for t in ts)
    out["atoms"] = ts[0]["atoms"]
    out["ke_ratio"] = median([t["ke"] / t["ke0"] if t["ke0"] else float("nan") for t in ts])
    out["vx_top"] = median([t["vx_top"] for t in ts])
    out["vx_bottom"] = median([t["vx_bottom"] for t in ts])
    return out


def verdict(best, med, target):
    if med <= target:
        return "PASS"
    return "best only" if best <= target else "MISS"


def ratio_rows(per_style):
    """Per-round ratios of ssdem to stock (the runs of the same round), best and median; and the
    state fix's own cost per round, (Modify + Comm) of ssdem_plain less that of hooke_history."""
    rows = []
    for a, b, what, target in TARGETS:
        rs = [ta[what] / tb[what] for ta, tb in zip(per_style[a], per_style[b])]
        rows.append({"a": a, "b": b, "what": what, "best": min(rs), "median": median(rs),
                     "target": target, "verdict": verdict(min(rs), median(rs), target)})
    cost = [us_per_atom_step(ta["Modify"] + ta["Comm"] - tb["Modify"] - tb["Comm"], ta)
            for ta, tb in zip(per_style["ssdem_plain"], per_style["hooke_history"])]
    state = {"best": min(cost), "median": median(cost), "target": STATE_FIX_TARGET,
             "verdict": verdict(min(cost), median(cost), STATE_FIX_TARGET)}
    return rows, state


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


def simd_text():
    flags = cpu_flags()
    return (f"AVX-512: {'yes' if 'avx512f' in flags else 'no'}, "
            f"AVX2: {'yes' if 'avx2' in flags else 'no'}")


def scene_text(args, scene):
    if scene == "chute":
        return (f"chute (gravity tilted {args.theta:g} deg along +x, initial shear "
                f"vx = {args.vtop:g} m/s z / z_top)")
    return "settled (the bed at rest, gravity along -z)"


def ranks_text(nprocs):
    return f"{nprocs} rank" + ("s" if nprocs > 1 else "")


def f4(pair):
    return f"{pair[0]:.4f} / {pair[1]:.4f}"


def write_markdown(args, builds, configs, stats, ratios, collisions, path, elapsed, commit):
    L = []
    date = time.strftime("%Y-%m-%d %H:%M")
    L.append("# ssdem benchmark results\n")
    L.append(f"Generated by `bench/run_ssdem_bench.py {' '.join(sys.argv[1:])}` on {date}; "
             f"commit {commit}; {os.cpu_count()} cores, CPU {cpu_name()} ({simd_text()}); "
             f"{lammps_version()}; {args.warmup} warm-up + {args.steps} timed steps per run, "
             f"{args.repeats} interleaved repeat rounds; full run {elapsed:.0f} s.\n")
    L.append("Every figure is \"best / median\" over the rounds, in microseconds per atom-step "
             "(the wall time of the rank average, divided by steps x atoms). A ratio is taken "
             "in each round between runs of that round (each ssdem build beside its own stock "
             "runs), then its best and median over the rounds. Verdict: PASS where the median "
             "meets the target, \"best only\" where only the best does. The state fix's own "
             "cost is (Modify + Comm of ssdem_plain) - (Modify + Comm of hooke_history): the two "
             "runs have the same fixes (floor, gravity, nve/sphere), so the difference is "
             "ssdem's state fix (its end-of-step velocity records and their communication; on "
             "2 ranks Comm also holds the ranks' waiting for each other).\n")
    L.append("## Summary (best / median)\n")
    L.append("| scene | ranks | newton | build | plain/hooke Pair (<= 0.8) | plain/hooke Loop "
             "(<= 0.9) | full/granular Pair (<= 0.4) | full/granular Loop (<= 0.4) | state fix "
             "us/atom-step (<= 0.005) | list builds per 100 steps | contacts per atom |")
    L.append("|---|---|---|---|---|---|---|---|---|---|---|")
    for key in stats:
        scene, nprocs, newton, build = key
        rows, state = ratios[key]
        cells = [f"{r['best']:.3f} / {r['median']:.3f} {r['verdict']}" for r in rows]
        st = stats[key]["ssdem_plain"]
        L.append(f"| {scene} | {nprocs} | {newton} | {build} | " + " | ".join(cells) +
                 f" | {state['best']:+.4f} / {state['median']:+.4f} {state['verdict']} | "
                 f"{st['builds100']:.2f} | {2.0 * st['contacts'] / st['atoms']:.2f} |")
    for key in stats:
        scene, nprocs, newton, build = key
        per = stats[key]
        atoms = per["ssdem_full"]["atoms"]
        L.append(f"\n## {scene}, {ranks_text(nprocs)}, newton {newton}, build {build}\n")
        L.append(f"CPU {cpu_name()} ({simd_text()}); ssdem's contact blocks ran the {build} build "
                 f"(PKDDEM_BATCH_BUILD={build}, checked in each ssdem log); {ranks_text(nprocs)}; "
                 f"newton {newton}; scene {scene_text(args, scene)}; {atoms} spheres; {date}; "
                 f"commit {commit}.\n")
        L.append("| style | terms | Loop | Pair | Neigh | Comm | Modify | Other | pairs in list | "
                 "contacts | contacts per atom | list builds per 100 steps | KE end / start | "
                 "vx top / bottom fifth (m/s) | lowest CPU use |")
        L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for style in STYLES:
            b = per[style]
            L.append(f"| `{style}` | {LABELS[style]} | {f4(b['loop'])} | {f4(b['Pair'])} | "
                     f"{f4(b['Neigh'])} | {f4(b['Comm'])} | {f4(b['Modify'])} | "
                     f"{f4(b['Other'])} | {b['neighbors']:.0f} | {b['contacts']:.0f} | "
                     f"{2.0 * b['contacts'] / b['atoms']:.2f} | {b['builds100']:.2f} | "
                     f"{b['ke_ratio']:.2f} | {b['vx_top']:.3f} / {b['vx_bottom']:.3f} | "
                     f"{b['cpu']:.0f}% |")
        L.append("\n(pairs in list, contacts (after the timed run), list builds (over the timed "
                 "run), KE and vx: medians over the rounds.)\n")
        rows, state = ratios[key]
        L.append("| ratio | measured on | best | median | target | verdict |")
        L.append("|---|---|---|---|---|---|")
        for r in rows:
            L.append(f"| {r['a']} / {r['b']} | "
                     f"{'Loop (whole step)' if r['what'] == 'loop' else 'Pair time'} | "
                     f"{r['best']:.3f} | {r['median']:.3f} | <= {r['target']:g} | "
                     f"**{r['verdict']}** |")
        L.append(f"| state fix: (Modify + Comm) of ssdem_plain - of hooke_history | us per "
                 f"atom-step | {state['best']:+.4f} | {state['median']:+.4f} | "
                 f"<= {state['target']:g} | **{state['verdict']}** |")
    if collisions:
        bed_key = collision_bed_key(stats, builds)
        L.append("\n## Error against run time (head-on collision, equal spheres)\n")
        L.append("Cost per collision: tau/h steps; `bed us/atom/tau` is what resolving one "
                 "contact time costs per atom of the bed above at that step (median Loop "
                 "us/atom-step of the bed's matching style, ssdem_plain or hooke_history, x tau/h; "
                 f"bed: {', '.join(map(str, bed_key))}).\n")
        L.append("| style | en | h/tau | e measured | abs(e-en)/en | steps per contact | "
                 "2-sphere run: us/step | bed us/atom/tau |")
        L.append("|---|---|---|---|---|---|---|---|")
        bed_style = {"ssdem": "ssdem_plain", "hooke_history": "hooke_history"}
        for c in collisions:
            bed_cost = stats[bed_key][bed_style[c["style"]]]["loop"][1]
            L.append(f"| {c['style']} | {c['en']:g} | 1/{c['n']} | {c['e']:.6f} | "
                     f"{c['err']:.2e} | {c['n']} | {c['us_step']:.2f} | "
                     f"{bed_cost * c['n']:.1f} |")
        L.append("\n![restitution error](restitution_error.png)\n")
    path.write_text("\n".join(L) + "\n")


def collision_bed_key(stats, builds):
    """The bed the collision table's costs come from: the settled scene where it ran, and the
    build the plugin picks by default (the widest that runs)."""
    keys = [k for k in stats if k[3] == builds[-1]]
    return next((k for k in keys if k[0] == "settled"), keys[0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", nargs="+", choices=SCENES, default=SCENES,
                    help="settled (the bed at rest) and/or chute (the bed flowing)")
    ap.add_argument("--builds", nargs="+", choices=BUILDS, default=BUILDS,
                    help="builds of ssdem's contact blocks (PKDDEM_BATCH_BUILD); those this CPU "
                         "cannot run are skipped")
    ap.add_argument("--np", type=int, nargs="+", default=[1], help="MPI ranks of the timed runs")
    ap.add_argument("--newton", nargs="+", choices=["on", "off"], default=["on"])
    ap.add_argument("--steps", type=int, default=1000, help="timed steps per bed run")
    ap.add_argument("--warmup", type=int, default=100,
                    help="untimed steps first (> tau/h = 50, so ssdem's rolling and twisting "
                         "are live)")
    ap.add_argument("--repeats", type=int, default=5,
                    help="interleaved repeat rounds; best and median are reported")
    ap.add_argument("--theta", type=float, default=30.0,
                    help="chute: tilt of gravity, degrees (the floor's friction angle is "
                         "atan 0.5 = 26.6)")
    ap.add_argument("--vtop", type=float, default=0.25,
                    help="chute: initial vx at the bed's top, m/s (a linear profile from 0 at "
                         "the floor)")
    ap.add_argument("--min-cpu", type=float, default=90.0,
                    help="a run below this %% CPU use (core shared with another process) is "
                         "repeated, at most twice")
    ap.add_argument("--en", type=float, nargs="+", default=[0.5, 0.8, 0.95])
    ap.add_argument("--fractions", type=int, nargs="+", default=[10, 20, 50, 100, 200],
                    help="tau/h values of the collision study")
    ap.add_argument("--skip-collisions", action="store_true")
    ap.add_argument("--out", type=Path, default=RESULTS / "ssdem_bench.md",
                    help="the tables (another machine's or build's beside the committed ones)")
    args = ap.parse_args()
    args.scenes = [s for s in SCENES if s in args.scenes]
    args.builds = [b for b in BUILDS if b in args.builds]

    RESULTS.mkdir(parents=True, exist_ok=True)
    start = time.time()
    commit = git_commit_marked(ROOT)
    print(f"CPU {cpu_name()} ({simd_text()}); commit {commit}", flush=True)
    builds, configs, runs = run_bed(args)
    check_sanity(runs)
    stats = {key: {style: style_stats(ts) for style, ts in per.items()}
             for key, per in runs.items()}
    ratios = {key: ratio_rows(per) for key, per in runs.items()}

    for key in stats:
        scene, nprocs, newton, build = key
        per = stats[key]
        print(f"\n{scene}, {ranks_text(nprocs)}, newton {newton}, build {build}: "
              f"us per atom-step, best / median of {args.repeats}")
        print(f"  {'style':14s} {'Loop':>17s} {'Pair':>17s} {'Modify':>17s} {'Comm':>17s} "
              f"builds/100 contacts/atom")
        for style in STYLES:
            b = per[style]
            print(f"  {style:14s} " + " ".join(f"{f4(b[k]):>17s}"
                                            for k in ("loop", "Pair", "Modify", "Comm")) +
                  f" {b['builds100']:10.2f} {2.0 * b['contacts'] / b['atoms']:12.2f}")
        rows, state = ratios[key]
        for r in rows:
            print(f"  {r['a']}/{r['b']} ({'Loop' if r['what'] == 'loop' else 'Pair'}): best "
                  f"{r['best']:.3f}, median {r['median']:.3f}  (target <= {r['target']:g})  "
                  f"{r['verdict']}")
        print(f"  state fix: best {state['best']:+.4f}, median {state['median']:+.4f} us per "
              f"atom-step  (target <= {state['target']:g})  {state['verdict']}")

    collisions = []
    if not args.skip_collisions:
        print("\nError against run time (head-on collision):", flush=True)
        collisions = run_collisions(args)
        plot(collisions, RESULTS / "restitution_error.png")
        print(f"wrote {(RESULTS / 'restitution_error.png').relative_to(ROOT)}")
    write_markdown(args, builds, configs, stats, ratios, collisions, args.out,
                   time.time() - start, commit)
    print(f"wrote {args.out}  ({time.time() - start:.0f} s in all)")


if __name__ == "__main__":
    main()
