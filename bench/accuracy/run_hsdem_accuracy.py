#!/usr/bin/env python3
"""pkddem accuracy: fix hsdem's error against its step h, and its cost against pair_style ssdem.

a. Bouncing sphere (bench/accuracy/in.bounce): one sphere dropped from rest, its bottom at
   H = 1, onto a hard floor (fix wall/pkd plane, fix hsdem walls) under fix gravity, g = 1
   (units lj). Exact: first impact t_1 = sqrt(2H/g) at v_1 = sqrt(2gH); after bounce k the
   apex is h_k = en^(2k) H and the next impact t_(k+1) = t_k + 2 en^k v_1 / g. Measured: the
   impact times from fix hsdem's collision log, the apex from the energy at the step ends after
   each bounce (the leapfrog is exact for a uniform field between bounces, so E/(m g) is the
   apex). For en = 0.8 (8 bounces) and en = 1 (100 bounces, the energy error), at h = T_1/N,
   T_1 = 2 v_1 / g the first flight time, N = 10 ... 1000.
b. Free cooling (Haff's law set-up of bench/hsdem, 4096 spheres, packing 0.128, en 0.9,
   smooth), fix hsdem at several steps against pair_style ssdem + fix nve/sphere at h = tau/5
   ... tau/100, all from one state, to t = 20 (1.5 t0): T(t)/T0 at t = 1 and t = 20 against
   fix hsdem's (exact in h for a free gas: its steps make the same collisions), and against
   Haff's law with hsdem's t0; the spread of T(20) over 3 hsdem gases from other seeds is the
   noise of a single run. Cost: CPU seconds per simulated second (LAMMPS's loop time times its
   CPU use).

Writes bench/results/accuracy_hsdem.md and accuracy_hsdem_bounce.png, accuracy_hsdem_cost.png;
LAMMPS logs go to bench/results/accuracy_*.log (git-ignored). It asserts nothing.

Usage: .venv/bin/python bench/accuracy/run_hsdem_accuracy.py [--skip-a] [--skip-b]
"""

import argparse
import datetime
import math
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "bench"))
sys.path.insert(0, str(ROOT / "bench" / "hsdem"))
from benchlib import cpu_name, git_commit_marked, log_runs  # noqa: E402
from run_hsdem_bench import haff_fit, thermo_rows  # noqa: E402

RESULTS = ROOT / "bench" / "results"
LMP = ROOT / "bin" / "lmp"

# a. bouncing sphere
H, G, RADIUS = 1.0, 1.0, 0.05
V1 = math.sqrt(2 * G * H)
T_IMPACT = math.sqrt(2 * H / G)
T_FLIGHT = 2 * V1 / G
# h = T_FLIGHT / (div + 0.382): the first impact (at T_FLIGHT / 2) falls 0.19 into a step, and
# at en = 1 each impact 0.382 of a step later than the last (a golden-ratio phase: the impacts
# sample the step evenly, as in a real run; at an integer div every impact would hit the same
# phase, the least or the most favourable)
A_DIVS = [10, 30, 100, 300, 1000]
A_PHASE = 0.382
A_RUNS = [(0.8, 8), (1.0, 100)]            # (en, bounces)
# b. cooling gas (bench/hsdem's part b, 16^3 spheres)
B_CELLS, B_SPACING, B_EN, B_TEND = 16, 1.6, 0.9, 20.0
B_HS = [(0.02, 1.0), (0.05, 1.0), (0.1, 1.0), (0.2, 2.0)]   # (step, skin): 5 h <= skin / 2
B_DIVS = [5, 10, 20, 50, 100]
B_VMAX, B_DELTA = 5.0, 0.01
B_KN = 0.5 * (B_VMAX / B_DELTA) ** 2
B_KN_FACTORS = [4, 16]                      # stiffer ssdem, to t = 1
B_STIFF_DIVS = [20, 50]
B_EQUAL = 0.02                              # 'equal accuracy': energy lost by t = 1 within 2%
B_SEEDS = [8841, 1234, 5678, 9012]          # the first is the one every model runs from


def lammps(deck, log, variables):
    """Runs a deck with bin/lmp on one rank; returns (log text, loop wall s, loop CPU s)."""
    cmd = [str(LMP), "-in", str(deck), "-log", str(log), "-screen", "none", "-nocite"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    p = subprocess.run(cmd, cwd=RESULTS, capture_output=True, text=True)
    text = Path(log).read_text() if Path(log).exists() else ""
    if p.returncode != 0:
        err = [l for l in (text + p.stdout + p.stderr).splitlines() if "ERROR" in l]
        sys.exit(f"LAMMPS failed ({p.returncode}): {' '.join(cmd)}\n" +
                 ("\n".join(err) or (text + p.stderr)[-2000:]))
    runs = log_runs(text)
    loop = runs[-1]["loop"] if runs else 0.0
    cpu = loop * runs[-1]["cpu"] / 100 if runs and runs[-1]["cpu"] is not None else loop
    return text, loop, cpu


def slope(hs, errs):
    """Least-squares slope of log(err) against log(h) (the order of convergence)."""
    ok = [(h, e) for h, e in zip(hs, errs) if e > 0]
    if len(ok) < 2:
        return float("nan")
    x, y = np.log([h for h, _ in ok]), np.log([e for _, e in ok])
    return float(np.polyfit(x, y, 1)[0])


# ----------------------------------------------------------------------------------------------
# a. bouncing sphere


def exact_bounces(en, k_max):
    t = [T_IMPACT]
    for k in range(1, k_max):
        t.append(t[-1] + 2 * en ** k * V1 / G)
    return np.array(t), np.array([en ** (2 * k) * H for k in range(1, k_max + 1)])


def bounce_run(en, nb, div):
    h = T_FLIGHT / (div + A_PHASE)
    t_ex, apex_ex = exact_bounces(en, nb)
    t_end = t_ex[-1] + 0.25 * en ** nb * T_FLIGHT       # past the last impact, before the next
    nsteps = int(math.ceil(t_end / h))
    every = 1 if en < 1 else max(1, div // 10)
    evlog = RESULTS / f"accuracy_bounce_en{en}_div{div}_events.log"
    text, loop, cpu = lammps(ROOT / "bench" / "accuracy" / "in.bounce",
                             RESULTS / f"accuracy_bounce_en{en}_div{div}.log",
                             dict(H=H, en=en, dt=repr(h), skin=2.5 * V1 * h + 0.1, nsteps=nsteps, every=every,
                                  evlog=evlog.name))
    rows = thermo_rows(text, 5)                 # step time z vz walls
    ev = [l.split() for l in evlog.read_text().splitlines() if l and not l.startswith("#")]
    t_hit = np.array([float(e[1]) for e in ev])
    energy = 0.5 * rows[:, 3] ** 2 + G * (rows[:, 2] - RADIUS)
    walls = rows[:, 4].astype(int)
    apex = np.array([energy[walls == k].mean() if (walls == k).any() else np.nan
                     for k in range(1, nb + 1)]) / G
    spread = max((np.ptp(energy[walls == k]) for k in range(nb + 1) if (walls == k).any()))
    k = min(nb, len(t_hit))
    return dict(en=en, div=div, h=h, steps=nsteps, loop=loop, cpu=cpu, hits=len(t_hit),
                t_err=np.abs(t_hit[:k] - t_ex[:k]) / T_FLIGHT,
                apex_err=np.abs(apex[:k] / apex_ex[:k] - 1),
                e_err=np.abs(apex[:k] - H) / H if en == 1 else None, flat=spread)


def part_a(report):
    runs = []
    for en, nb in A_RUNS:
        for div in A_DIVS:
            r = bounce_run(en, nb, div)
            runs.append(r)
            print(f"a. en {en} h = T1/{div}: {r['hits']} impacts, max time error "
                  f"{r['t_err'].max():.3g} T1, max apex error {r['apex_err'].max():.3g} "
                  f"({r['cpu']:.2f} s)", flush=True)
    lines = ["## a. Bouncing sphere under gravity: impact times and apex heights against h", "",
             f"One sphere (radius {RADIUS}) dropped from rest with its bottom at H = {H} onto "
             "a hard floor (`fix wall/pkd plane` given to `fix hsdem ... walls`, wall en = the "
             f"fix's) under `fix gravity` g = {G}, units lj (`bench/accuracy/in.bounce`). "
             f"Exact: t_1 = sqrt(2H/g) = {T_IMPACT:.6g}, t_(k+1) = t_k + 2 en^k v_1/g, apex "
             f"h_k = en^(2k) H. h = T_1/N with T_1 = 2 v_1/g = {T_FLIGHT:.6g} the first flight "
             "time (N + 0.382 in fact, so that the impacts fall at generic phases of the steps). Impact times: fix hsdem's collision log; apex: the energy per unit mass "
             "v^2/2 + g z at the step ends after each bounce, over g (the leapfrog keeps it "
             "exactly between bounces in a uniform field: its largest spread within a flight "
             f"over all runs was {max(r['flat'] for r in runs):.1g}).", "",
             "| en | bounces | h | steps | impacts | max \\|t_k - t_k,exact\\| / T_1 | "
             "last bounce's time error / T_1 | max \\|h_k / h_k,exact - 1\\| | "
             "en 1: max energy error after odd / even bounces | CPU s |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        last_e = (f"{r['e_err'][0::2].max():.2g} / {r['e_err'][1::2].max():.2g}"
                  if r["e_err"] is not None else "—")
        lines.append(f"| {r['en']} | {len(r['t_err'])} | T_1/{r['div']} = {r['h']:.3g} | "
                     f"{r['steps']} | {r['hits']} | {r['t_err'].max():.2g} | "
                     f"{r['t_err'][-1]:.2g} | {r['apex_err'].max():.2g} | {last_e} | "
                     f"{r['cpu']:.2f} |")
    lines += ["", "Order of convergence (slope of log error against log h, over the table's h):"]
    for en, nb in A_RUNS:
        rr = [r for r in runs if r["en"] == en]
        hs = [r["h"] for r in rr]
        lines.append(f"- en {en}: impact times {slope(hs, [r['t_err'].max() for r in rr]):.2f}, "
                     f"apex heights {slope(hs, [r['apex_err'].max() for r in rr]):.2f}")
    lines.append("")
    report += lines

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for en, nb in A_RUNS:
        rr = [r for r in runs if r["en"] == en]
        hs = np.array([r["h"] for r in rr]) / T_FLIGHT
        axes[0].loglog(hs, [r["t_err"].max() for r in rr], "o-", label=f"en {en}, {nb} bounces")
        axes[1].loglog(hs, [r["apex_err"].max() for r in rr], "o-", label=f"en {en}, {nb} bounces")
    for ax in axes[:2]:
        y = ax.get_lines()[-1].get_ydata()
        ax.loglog(hs, hs * (y[-1] / hs[-1]), "k:", lw=0.8, label="slope 1")
        ax.set_xlabel("h / T_1")
        ax.legend(fontsize=8)
    axes[0].set_ylabel("max |t_k - t_k,exact| / T_1")
    axes[0].set_title("Impact times")
    axes[1].set_ylabel("max |h_k / h_k,exact - 1|")
    axes[1].set_title("Apex heights")
    rr = [r for r in runs if r["en"] == 1.0]
    hs = np.array([r["h"] for r in rr]) / T_FLIGHT
    axes[2].loglog(hs, [r["e_err"][0::2].max() for r in rr], "o-", label="after odd bounces")
    axes[2].loglog(hs, [max(r["e_err"][1::2].max(), 1e-16) for r in rr], "s-",
                   label="after even bounces")
    axes[2].loglog(hs, 4 * hs, "k:", lw=0.8, label="4 h / T_1 (the bound, worst phase)")
    axes[2].set_xlabel("h / T_1")
    axes[2].set_ylabel("max |E_k - E_0| / E_0 over 100 bounces")
    axes[2].set_title("en = 1: energy error")
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(RESULTS / "accuracy_hsdem_bounce.png", dpi=110)
    return runs


# ----------------------------------------------------------------------------------------------
# b. free cooling: fix hsdem against ssdem


def gas_state(seed):
    data = RESULTS / f"accuracy_gas{B_CELLS ** 3}_s{seed}.data"
    lammps(ROOT / "bench" / "hsdem" / "in.gas_ic", RESULTS / f"accuracy_gas_ic_s{seed}.log",
           dict(n=B_CELLS, s=B_SPACING, seed=seed, steps=300, out=data.name))
    return data


def run_hsdem(data, dt, skin, tag):
    every = int(round(0.2 / dt))
    text, loop, cpu = lammps(ROOT / "bench" / "hsdem" / "in.gas_hsdem",
                             RESULTS / f"accuracy_gas_hsdem_{tag}.log",
                             dict(data=data.name, en=B_EN, dt=dt, skin=skin, tend=B_TEND,
                                  every=every))
    rows = thermo_rows(text, 4)
    return dict(t=rows[:, 1], T=rows[:, 2], nc=rows[:, 3], loop=loop, cpu=cpu)


def part_b(report):
    n_atoms = B_CELLS ** 3
    datas = [gas_state(s) for s in B_SEEDS]
    runs = []
    for dt, skin in B_HS:
        r = run_hsdem(datas[0], dt, skin, f"dt{dt}")
        r.update(name="fix hsdem", step=f"{dt}", h=dt)
        runs.append(r)
        print(f"b. hsdem h {dt}: {int(r['nc'][-1])} collisions, {r['cpu']:.3g} CPU s",
              flush=True)
    ref = runs[0]
    omega0, t0, _ = haff_fit(ref["t"], ref["T"], ref["nc"], n_atoms, B_EN, 5)
    noise = []
    for s, d in zip(B_SEEDS[1:], datas[1:]):
        r = run_hsdem(d, B_HS[1][0], B_HS[1][1], f"seed{s}")
        noise.append(r["T"][-1] / r["T"][0])
    noise.append(ref["T"][-1] / ref["T"][0])
    noise_sd = float(np.std(noise, ddof=1) / np.mean(noise))
    zeta = -math.log(B_EN) / math.sqrt(math.pi ** 2 + math.log(B_EN) ** 2)
    tau = math.pi * math.sqrt(0.5 / B_KN) / math.sqrt(1 - zeta ** 2)
    for div in B_DIVS:
        h = tau / div
        series = RESULTS / f"accuracy_gas_ssdem_div{div}_series.log"
        every = int(round(0.2 / h))
        text, loop, cpu = lammps(ROOT / "bench" / "hsdem" / "in.gas_ssdem",
                                 RESULTS / f"accuracy_gas_ssdem_div{div}.log",
                                 dict(data=datas[0].name, kn=repr(B_KN), en=B_EN, div=div,
                                      tend=B_TEND, sample=10 ** 9, every=every,
                                      series=series.name))
        rows = thermo_rows(text, 3)
        runs.append(dict(name="ssdem + nve/sphere", step=f"tau/{div} = {h:.3g}", h=h,
                         t=rows[:, 1], T=rows[:, 2], loop=loop, cpu=cpu))
        print(f"b. ssdem tau/{div}: T(20)/T0 {rows[-1, 2] / rows[0, 2]:.4f}, "
              f"{cpu:.3g} CPU s", flush=True)

    # the same to t = 1 at stiffer kn: what is left of ssdem's error as h -> 0 is its softness
    stiff = []
    for f in B_KN_FACTORS:
        kn = B_KN * f
        for div in B_STIFF_DIVS:
            text, loop, cpu = lammps(ROOT / "bench" / "hsdem" / "in.gas_ssdem",
                                     RESULTS / f"accuracy_gas_ssdem_kn{f}_div{div}.log",
                                     dict(data=datas[0].name, kn=repr(kn), en=B_EN, div=div,
                                          tend=1.0, sample=10 ** 9, every=10 ** 8,
                                          series=f"accuracy_gas_ssdem_kn{f}_series.log"))
            ke = float(re.findall(r"^BENCH ke (\S+)", text, re.M)[-1])
            ke0 = thermo_rows(text, 3)[0, 2]
            stiff.append(dict(kn=kn, factor=f, div=div, T1=ke / ke0, cost=cpu / 1.0,
                              overlap=0.02 / math.sqrt(f)))
            print(f"b. ssdem kn x{f} tau/{div}: T(1)/T0 {ke / ke0:.5f}, {cpu:.3g} CPU s",
                  flush=True)

    def at(r, t):
        return float(np.interp(t, r["t"], r["T"]) / r["T"][0])

    haff = lambda t: 1.0 / (1 + t / t0) ** 2
    for r in runs:
        r["T1"], r["T20"] = at(r, 1.0), at(r, B_TEND)
        r["err1"] = abs((1 - r["T1"]) / (1 - at(ref, 1.0)) - 1)     # energy lost by t = 1
        r["err20"] = abs(r["T20"] / at(ref, B_TEND) - 1)
        r["haff"] = abs(r["T20"] / haff(B_TEND) - 1)
        r["cost"] = r["cpu"] / B_TEND
    lines = ["## b. Dilute gas: fix hsdem against pair_style ssdem at equal accuracy", "",
             f"Free cooling as in `bench/hsdem` (part b), larger: {n_atoms} spheres of diameter "
             f"1 and mass 1, periodic cube of side {B_CELLS * B_SPACING:.4g} (packing "
             f"{n_atoms * math.pi / 6 / (B_CELLS * B_SPACING) ** 3:.3f}), T0 = 1 relaxed from "
             f"a lattice (`bench/hsdem/in.gas_ic`, seed {B_SEEDS[0]}), en = {B_EN}, smooth, to "
             f"t = {B_TEND} = {B_TEND / t0:.2g} t0. fix hsdem (`bench/hsdem/in.gas_hsdem`) at "
             "several steps (skin 1, 2 at h = 0.2); ssdem (`bench/hsdem/in.gas_ssdem`, mus 0, "
             f"kn = {B_KN:.4g}: peak overlap 2% of the radius at v = {B_VMAX}, contact time "
             f"tau = {tau:.4g}) + fix nve/sphere at h = tau/N. The reference is fix hsdem at "
             f"h = {B_HS[0][0]}: in a free gas its collisions are exact whatever h, so its steps "
             "agree to round-off (the energy lost by t = 1) until chaos has amplified the "
             "round-off of the different steps (collisions by t = 20: " +
             ", ".join(str(int(r["nc"][-1])) for r in runs if r["name"] == "fix hsdem") +
             "). "
             f"Haff's t0 = 6/((1 - en^2) omega0) = {t0:.4g} from hsdem's collision rate. "
             f"Noise: T(20)/T0 of fix hsdem gases from {len(noise)} seeds spread by "
             f"{noise_sd:.2g} (relative standard deviation), which bounds what one run's "
             "T(20) can resolve once chaos has separated the runs' histories (after ~3 "
             "collisions per sphere, t ~ 2); the energy lost by t = 1 (1.2 collisions per "
             "sphere) is still compared trajectory against trajectory.", "",
             "| model | h | T(1)/T0 | error of the energy lost by t = 1 | T(20)/T0 | "
             "error of T(20) | \\|T(20)/T_Haff - 1\\| | CPU s per simulated s |",
             "|---|---|---|---|---|---|---|---|"]
    for r in runs:
        lines.append(f"| {r['name']} | {r['step']} | {r['T1']:.5f} | {r['err1']:.2g} | "
                     f"{r['T20']:.4f} | {r['err20']:.2g} | {r['haff']:.2g} | {r['cost']:.3g} |")
    lines += ["", "Stiffer ssdem (kn x 4 and x 16: peak overlaps 1% and 0.5% of the radius at "
              f"v = {B_VMAX}), to t = 1 only:", "",
              "| kn | h | T(1)/T0 | error of the energy lost by t = 1 | "
              "CPU s per simulated s |", "|---|---|---|---|---|"]
    for r in stiff:
        r["err1"] = abs((1 - r["T1"]) / (1 - at(ref, 1.0)) - 1)
        lines.append(f"| {r['kn']:.3g} (x{r['factor']}) | tau/{r['div']} | {r['T1']:.5f} | "
                     f"{r['err1']:.2g} | {r['cost']:.3g} |")
    hs_cheap = min((r for r in runs if r["name"] == "fix hsdem"), key=lambda r: r["cost"])
    ss_ok = [r for r in runs if r["name"] != "fix hsdem" and r["err1"] <= B_EQUAL]
    lines.append("")
    for tol in (0.005,):
        ok = [r for r in stiff if r["err1"] <= tol]
        if ok:
            best = min(ok, key=lambda r: r["cost"])
            lines.append(f"Within {tol:.1%} the cheapest ssdem run here is kn {best['kn']:.3g} at "
                         f"tau/{best['div']}: {best['cost']:.3g} CPU s per simulated s (at the "
                         "gas's initial temperature; "
                         f"{best['cost'] / hs_cheap['cost']:.0f}x fix hsdem's).")
    if ss_ok:
        ss = min(ss_ok, key=lambda r: r["cost"])
        lines.append(f"At equal accuracy (the energy lost by t = 1 within {B_EQUAL:.0%} of "
                     f"the exact hard-sphere gas's), the cheapest ssdem run is {ss['step']}, "
                     f"{ss['cost']:.3g} CPU s per simulated s; fix hsdem at h = "
                     f"{hs_cheap['step']} costs {hs_cheap['cost']:.3g}: **fix hsdem is "
                     f"{ss['cost'] / hs_cheap['cost']:.0f}x cheaper**.")
    else:
        lines.append(f"No ssdem run came within {B_EQUAL:.0%} of the hard-sphere gas's energy "
                     "loss by t = 1.")
    ss = [r for r in runs if r["name"] != "fix hsdem"]
    lines.append(f"ssdem's error of the energy lost by t = 1 at its two smallest steps: "
                 f"{ss[-2]['err1']:.2g} and {ss[-1]['err1']:.2g}: what is left as h -> 0 is the "
                 "soft contact's own difference from hard spheres at this kn, not the step's: "
                 "a stiffer kn lowers it (the table above) and raises the cost as sqrt(kn).")
    lines.append("")
    report += lines

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    for name, mark in (("fix hsdem", "o-"), ("ssdem + nve/sphere", "s-")):
        rr = [r for r in runs if r["name"] == name]
        ax.loglog([r["cost"] for r in rr], [max(r["err1"], 1e-6) for r in rr], mark, label=name)
        for r in rr:
            ax.annotate(r["step"].split(" =")[0], (r["cost"], max(r["err1"], 1e-6)), fontsize=7)
        bx.semilogx([r["cost"] for r in rr], [r["T20"] for r in rr], mark, label=name)
    for f, mark in zip(B_KN_FACTORS, ("^-", "v-")):
        rr = [r for r in stiff if r["factor"] == f]
        ax.loglog([r["cost"] for r in rr], [r["err1"] for r in rr], mark,
                  label=f"ssdem, kn x{f} (run to t = 1)")
        for r in rr:
            ax.annotate(f"tau/{r['div']}", (r["cost"], r["err1"]), fontsize=7)
    bx.axhspan(ref["T20"] * (1 - noise_sd), ref["T20"] * (1 + noise_sd), color="grey", alpha=0.3,
               label="hsdem +- seed spread")
    bx.axhline(haff(B_TEND), color="k", ls=":", label="Haff, hsdem's t0")
    ax.set_xlabel("CPU s per simulated s")
    ax.set_ylabel("relative error of the energy lost by t = 1")
    ax.set_title("Free cooling, 4096 spheres: error against cost (hsdem: 1e-6 = exact)")
    ax.legend(fontsize=8)
    bx.set_xlabel("CPU s per simulated s")
    bx.set_ylabel("T(20) / T0")
    bx.set_title("Temperature at t = 20 (1.5 t0)")
    bx.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(RESULTS / "accuracy_hsdem_cost.png", dpi=110)
    return runs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--skip-a", action="store_true", help="skip the bouncing sphere")
    ap.add_argument("--skip-b", action="store_true", help="skip the gas")
    args = ap.parse_args()
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    RESULTS.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    load0 = os.getloadavg()
    report = []
    if not args.skip_a:
        part_a(report)
    if not args.skip_b:
        part_b(report)
    elapsed = time.perf_counter() - t_start
    load1 = os.getloadavg()
    commit = git_commit_marked(ROOT)
    head = ["# Accuracy: fix hsdem against its step, and against pair_style ssdem", "",
            "Measured by `bench/accuracy/run_hsdem_accuracy.py` (it asserts nothing).", "",
            "```", ".venv/bin/python bench/accuracy/run_hsdem_accuracy.py" +
            (" --skip-a" if args.skip_a else "") + (" --skip-b" if args.skip_b else ""), "```",
            "",
            f"* date: {datetime.datetime.now().strftime('%Y-%m-%d %H:%M')}, commit {commit} "
            "(build/: the plugin as built there, `bin/lmp`, LAMMPS 22 Jul 2025 wheel)",
            f"* CPU: {cpu_name()}, {os.cpu_count()} cores; every run on 1 MPI rank",
            f"* load average at start / end: {load0[0]:.2f} / {load1[0]:.2f} (CPU times: "
            "LAMMPS's loop time times its CPU use)",
            f"* whole script: {elapsed:.0f} s", ""]
    text = "\n".join(head + report) + "\n"
    (RESULTS / "accuracy_hsdem.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
