"""A Beverloo fit in a hopper where Beverloo's law holds (Mankoc et al. 2007's conditions), fills
averaged: do C and k move toward S12's from the default hopper's?

Mankoc et al.: the law holds for a hopper wider than 2.5 D and than D + 30 d, with a bed higher
than the hopper is wide.  Here: radius Rd = 22 (width 44 d > D + 30 d = 42 d for the largest hole
D = 12 d, and > 2.5 D), a lattice Hd = 76 high (its settled bed is about 48 d high: the table
gives each fill's), holes D/d = 6, 8, 10 and 12, three fills.  The contact is the S12 baseline's
at the example's kn (kn 2e4, kt = 2.29/8 kn, et 0.9295, en 0.8, mus 0.2, h = tau/30).

Each run is in.hopper in its own folder beverloo_wide/seed<S>/D<D/d>/ (log, flow file, run.json:
date, CPU, ranks, commit, wall time); each fill's bed goes to beverloo_wide/beds/ and is re-used by
its four holes.  A run whose log is complete is not run again (the driver resumes).  The table
beverloo_wide.md and the plot beverloo_wide.png are written beside this script from whatever
runs are there.

    ../../.venv/bin/python run_beverloo_wide.py                 # every run (about 3.4 h on 2 cores)
    ../../.venv/bin/python run_beverloo_wide.py --seeds 4821    # one fill's four holes
    ../../.venv/bin/python run_beverloo_wide.py --np 16         # a 16-core machine
    ../../.venv/bin/python run_beverloo_wide.py --no-run        # only the table and the plot

Assumed (Mankoc et al. give the conditions, not a set-up): the fill as in.hopper's (a jittered
lattice, settling tdrag = Hd/40 s under drag and 0.4 s without), 1.3 s of discharge, and W's
window from 0.3 s to the end (start_fraction 0: a 12 d hole lets 5% of the bed out in 0.7 s).
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import hopper_runs as hr  # noqa: E402  (one run in a folder of its own)
import run_beverloo as rb  # noqa: E402  (steady_rate, fit_beverloo, S12's C and k)
from benchlib import log_runs  # noqa: E402  (bench/ is on the path hopper_runs sets)

RUNS = os.path.join(HERE, "beverloo_wide")
BEDS = os.path.join(RUNS, "beds")
TABLE, PLOT = (os.path.join(HERE, "beverloo_wide" + ext) for ext in (".md", ".png"))
OUTPUTS = (RUNS, TABLE, PLOT)         # left out of run.json's dirty mark
RD, HD, TDRAG, TDIS = 22, 76, 1.9, 1.3
RATIOS = (6, 8, 10, 12)               # D/d
SEEDS = (4821, 5903, 7717)
KN = 2.0e4
CONTACT = {"kn": f"{KN:g}", "kt": f"{2.29 / 8 * KN:.6g}", "et": 0.9295}
# the default hopper's fit (beverloo.md: Rd 7, Hd 36, D/d 4-7, one fill), the starting point
DEFAULT_C, DEFAULT_K = 0.303, 1.16


def D_of(ratio):
    return ratio * rb.d


def folder_of(seed, ratio):
    return os.path.join(RUNS, f"seed{seed}", f"D{ratio:g}")


def bed_path(seed):
    return os.path.join(BEDS, f"settled.{seed}.R{RD}.H{HD}.kn{KN:g}.restart")


def complete(seed, ratio):
    return hr.complete(folder_of(seed, ratio), D_of(ratio))


def run(seed, ratio, np_):
    os.makedirs(BEDS, exist_ok=True)
    variables = {"seed": seed, "tdis": TDIS, "Rd": RD, "Hd": HD, "tdrag": TDRAG,
                 "hfac": 30, "bed": bed_path(seed), **CONTACT}
    return hr.run_case(folder_of(seed, ratio), D_of(ratio), variables, np_, OUTPUTS)


def bed_height(folder, D):
    """The settled bed's top (in d) from the thermo row written as the hole opens (c_ztop)."""
    with open(hr.log_path(folder, D)) as f:
        runs = log_runs(f.read())
    for run in runs:
        if run["steps"] == 0 and run["rows"]:
            return run["rows"][-1]["c_ztop"] / rb.d
    return float("nan")


def analyse(seed, ratio):
    folder, D = folder_of(seed, ratio), D_of(ratio)
    W, dW, t0, t1, n_window, n0 = rb.steady_rate(D, out=folder, start_fraction=0.0)
    t, m, _ = np.loadtxt(os.path.join(folder, f"flow.D{D:.4f}.dat"), unpack=True)
    fill, discharge = hr.loop_times(folder, D)
    return {"seed": seed, "ratio": ratio, "W": W, "dW": dW, "window": (t0, t1), "N0": n0,
            "bed_d": bed_height(folder, D), "fill": fill, "discharge": discharge,
            "record": hr.read_record(folder), "t": t, "m": m}


def toward_s12(value, default, s12):
    """The fraction of the default hopper's gap to S12's that the wide hopper closes."""
    return (value - default) / (s12 - default)


def report(results):
    by = {(r["seed"], r["ratio"]): r for r in results}
    seeds = [s for s in SEEDS if all((s, q) in by for q in RATIOS)]      # complete fills
    L = ["# A Beverloo fit where Beverloo's law holds",
         "",
         "Written by `run_beverloo_wide.py` (its head states the set-up and what was assumed). "
         f"Hopper radius {RD} d = {RD * rb.d * 100:g} cm, lattice {HD} d high, holes D/d = "
         f"{', '.join(map(str, RATIOS))}; grains d = 2 cm of 1000 kg/m^3; kn {KN:g} N/m, "
         f"kt {CONTACT['kt']} N/m, et {CONTACT['et']}, en 0.8, mus 0.2, h = tau/30 = "
         f"{rb.contact_time(KN) / 30 * 1e6:.1f} us; {TDIS:g} s of discharge, W over 0.3 s to "
         "the end. Mankoc et al.'s conditions: width 2 Rd = "
         f"{2 * RD} d > D + 30 d = {max(RATIOS) + 30} d and > 2.5 D = {2.5 * max(RATIOS):g} d "
         "for the largest hole; the bed's height (below) against the width.",
         "",
         "| fill (seed) | D/d | grains | bed (d) | W (kg/s) | +- | W (grains/s) | window (s) "
         "| fill, discharge (min) | core-us per grain-step: fill, discharge (% CPU) "
         "| date, CPU, ranks, commit |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        rec = r["record"]
        ranks = rec["ranks"]
        filled = rec.get("filled_here")
        fill_cost = (f"{hr.core_us_per_grain_step(r['fill'], ranks):.3f} "
                     f"({r['fill'][3]:.0f}%)") if filled else "-"
        fill_min = f"{r['fill'][0] / 60:.1f}" if filled else "-"
        discharge_cost = hr.core_us_per_grain_step(r["discharge"], ranks)
        L.append(f"| {r['seed']} | {r['ratio']} | {r['N0']} | {r['bed_d']:.1f} | {r['W']:.3f} "
                 f"| {r['dW']:.3f} | {r['W'] / rb.GRAIN_MASS:.0f} "
                 f"| {r['window'][0]:.2f}-{r['window'][1]:.2f} "
                 f"| {fill_min}, {r['discharge'][0] / 60:.1f} "
                 f"| {fill_cost}, {discharge_cost:.3f} ({r['discharge'][3]:.0f}%) "
                 f"| {rec['date']}, {rec['cpu']}, {ranks}, {rec['commit']} |")
    L += ["", "W: the slope of mass out against time over the window (+-: the fit's statistical "
          "error). The fill column is '-' where the run re-used its fill's bed.", ""]
    if not seeds:
        L.append("No fill has all its holes run yet.")
    else:
        W = np.array([[by[(s, q)]["W"] for q in RATIOS] for s in seeds])     # fills x holes
        Wm = W.mean(axis=0)
        Ds = np.array([D_of(q) for q in RATIOS])
        C, k, sC, sk = rb.fit_beverloo(Ds, Wm)
        L += ["| D/d | W, mean of fills (kg/s) | +- (standard error) | per fill (kg/s) "
              "| Beverloo fit (kg/s) | residual | S12's W-fit there (kg/s) |",
              "|---|---|---|---|---|---|---|"]
        fitted = rb.beverloo(Ds, C, k)
        for j, q in enumerate(RATIOS):
            err = (f"{W[:, j].std(ddof=1) / np.sqrt(len(seeds)):.3f}" if len(seeds) > 1
                   else "- (one fill)")
            L.append(f"| {q} | {Wm[j]:.3f} | {err} | "
                     + ", ".join(f"{w:.3f}" for w in W[:, j])
                     + f" | {fitted[j]:.3f} | {(Wm[j] / fitted[j] - 1) * 100:+.1f}% "
                     f"| {rb.beverloo(Ds[j], rb.S12_C, rb.S12_K):.3f} |")
        per_fill = [rb.fit_beverloo(Ds, W[i]) for i in range(len(seeds))]
        fill_C = np.array([f[0] for f in per_fill])
        fill_k = np.array([f[1] for f in per_fill])
        L.append("")
        C_text = f"C = {C:.3f} +- {sC:.3f}, k = {k:.2f} +- {sk:.2f} (the fit's scatter)"
        if len(seeds) > 1:
            mC, eC = hr.mean_and_error(fill_C)
            mk, ek = hr.mean_and_error(fill_k)
            C_text += (f"; fill by fill C = {', '.join(f'{c:.3f}' for c in fill_C)} "
                       f"({mC:.3f} +- {eC:.3f}), k = {', '.join(f'{x:.2f}' for x in fill_k)} "
                       f"({mk:.2f} +- {ek:.2f})")
        L.append(f"* **Fit of the mean W of {len(seeds)} fill(s)** (seeds "
                 f"{', '.join(map(str, seeds))}; grain density): {C_text}.")
        L.append(f"* **Against S12's** (their five W fitted so: C = {rb.S12_C:.3f}, "
                 f"k = {rb.S12_K:.2f}) and **the default hopper's** (Rd 7, D/d 4-7: "
                 f"C = {DEFAULT_C}, k = {DEFAULT_K}): C moves "
                 f"{toward_s12(C, DEFAULT_C, rb.S12_C) * 100:.0f}% and k "
                 f"{toward_s12(k, DEFAULT_K, rb.S12_K) * 100:.0f}% of the way from the default "
                 "hopper's to S12's (0%: no move, 100%: S12's, negative: away).")
        L.append(f"* With k held at S12's {rb.S12_K:.2f}: C = "
                 f"{rb.c_with_k(Ds, Wm, rb.S12_K):.3f}.")
        beds = [by[(s, RATIOS[0])]["bed_d"] for s in seeds]
        L.append(f"* Bed heights {', '.join(f'{b:.1f}' for b in beds)} d against the width "
                 f"{2 * RD} d: " + ("higher, as Mankoc et al. ask." if min(beds) > 2 * RD
                                   else "NOT higher than the hopper is wide."))
    missing = [f"{s}/D{q}" for s in SEEDS for q in RATIOS if (s, q) not in by]
    if missing:
        L.append(f"* Not run yet: {', '.join(missing)}.")
    L += ["", "![Beverloo fit and discharges](beverloo_wide.png)"]
    text = "\n".join(L) + "\n"
    with open(TABLE, "w") as f:
        f.write(text)
    print(text)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.3))
    for s in SEEDS:
        have = [q for q in RATIOS if (s, q) in by]
        if not have:
            continue
        ax.plot(have, [by[(s, q)]["W"] for q in have], "o", ms=4, label=f"fill {s}")
    if seeds:
        Dl = np.linspace(5, 13, 100) * rb.d
        ax.plot(Dl / rb.d, rb.beverloo(Dl, C, k), "-", label=f"fit: C = {C:.3f}, k = {k:.2f}")
        ax.plot(Dl / rb.d, rb.beverloo(Dl, rb.S12_C, rb.S12_K), "--",
                label=f"S12's W fitted: C = {rb.S12_C:.3f}, k = {rb.S12_K:.2f}")
        ax.plot(Dl / rb.d, rb.beverloo(Dl, DEFAULT_C, DEFAULT_K), ":",
                label=f"default hopper: C = {DEFAULT_C}, k = {DEFAULT_K}")
    ax.set_xlabel("hole diameter D/d")
    ax.set_ylabel("flow rate W (kg/s)")
    ax.legend(fontsize=8)
    for r in results:
        if r["seed"] == SEEDS[0]:
            bx.plot(r["t"], r["m"], label=f"D/d = {r['ratio']} (fill {r['seed']})")
    bx.set_xlabel("time since the hole opened (s)")
    bx.set_ylabel("mass out (kg)")
    bx.legend(fontsize=8)
    fig.suptitle(f"pkddem: Beverloo fit in a hopper of radius {RD} d (Mankoc's conditions)")
    fig.tight_layout()
    fig.savefig(PLOT, dpi=100)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--seeds", type=int, nargs="+", choices=SEEDS, default=list(SEEDS),
                    help="these fills only")
    ap.add_argument("--no-run", action="store_true", help="only the table and the plot")
    args = ap.parse_args()
    if not args.no_run:
        for seed in args.seeds:
            for ratio in RATIOS:
                if complete(seed, ratio):
                    continue
                print(f"seed {seed}, D/d {ratio}: running ...", end=" ", flush=True)
                print(f"{run(seed, ratio, args.np) / 60:.1f} min", flush=True)
    results = [analyse(s, q) for s in SEEDS for q in RATIOS if complete(s, q)]
    if results:
        report(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
