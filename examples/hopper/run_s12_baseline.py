"""S12's baseline hopper, run at S12's geometry: W over several fills, and how it moves with kn, h
and the fill height.

S12 (Schwartz, Richardson & Michel 2012, the hopper section): hopper radius 50 cm, hole radius
10 cm, grains of 1 cm radius and 1 g/cm^3, k_n = 8e4 and k_t = 2.29e4 kg/s^2, eps_n = 0.8,
C_t / sqrt(k_n) = 0.0176 (et 0.9295: docs/from_pkdgrav.md), mu_s = 0.2, mu_r = mu_t = 0, walls as
the grains, h = 3 us:  W = 1.310e4 g/s = 13.10 kg/s.

Each configuration runs in.hopper at Rd = 25 (50 cm) and D = 0.20 m in its own folder
s12_baseline/<name>/ (log.D0.2000, flow.D0.2000.dat, run.json: date, CPU, ranks, commit, wall
time); the settled beds go to s12_baseline/beds/ and are shared by the configurations that
differ only in the discharge's step (hfac).  A configuration whose log is complete is not run
again (delete its folder to re-run it).  The table s12_baseline.md and the plot s12_baseline.png
are written beside this script from whatever runs are there.

    ../../.venv/bin/python run_s12_baseline.py                  # every configuration (hours)
    ../../.venv/bin/python run_s12_baseline.py --only fill1 fill2 fill3
    ../../.venv/bin/python run_s12_baseline.py --no-run         # only the table and the plot
    ../../.venv/bin/python run_s12_baseline.py --list           # the configurations and costs

What S12 does not give, and what is assumed here: the fill (S12 pour cubic-close-packed blocks
through a funnel; here in.hopper's jittered lattice of spacing 1.1 d, Hd = 50 d high unless a
configuration says otherwise, settling 1.4 s: 1 s under in.hopper's drag, 0.4 s without; a
taller lattice settles longer under the drag, Hd/40 s), the step of the cheaper kn runs
(tau/30, as the example), and the measurement window (run_beverloo.steady_rate from 0.3 s to
the end, 1.2 s: the 5% of the grains after which the example's window starts leave only at
1.1 s here).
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
import run_beverloo as rb  # noqa: E402  (steady_rate, d, rho, S12's W)

TABLES = HERE                 # where s12_baseline.md and .png go
RUNS = os.path.join(HERE, "s12_baseline")
BEDS = os.path.join(RUNS, "beds")
OUTPUTS = (RUNS, os.path.join(TABLES, "s12_baseline.md"),      # left out of run.json's dirty mark
           os.path.join(TABLES, "s12_baseline.png"))
S12_W = rb.S12_BASELINE_W     # kg/s (1.310e4 g/s)
RD, D = 25, 0.20              # hopper radius 25 d = 50 cm, hole radius 10 cm
TDIS = 1.2                    # s of discharge (W's window: 0.3-1.2 s)
S12_CONTACT = {"kt_over_kn": 2.29e4 / 8.0e4, "et": 0.9295}
GRAIN_MASS = rb.GRAIN_MASS

# name: (kn, seed, hfac, Hd, what it measures).  kt = 2.29/8 kn and et = 0.9295 throughout.
CONFIGS = {
    "fill1":     (2.0e4, 4821, 30, 50, "fill-to-fill scatter, kn 2e4"),
    "fill1.h15": (2.0e4, 4821, 15, 50, "h convergence (fill1's bed)"),
    "fill2":     (2.0e4, 5903, 30, 50, "fill-to-fill scatter, kn 2e4"),
    "fill3":     (2.0e4, 7717, 30, 50, "fill-to-fill scatter, kn 2e4"),
    "kn8e4":     (8.0e4, 4821, 30, 50, "S12's kn"),
    "fill1.h60": (2.0e4, 4821, 60, 50, "h convergence (fill1's bed)"),
    "kn8e4.2":   (8.0e4, 5903, 30, 50, "S12's kn, second fill"),
    "kn8e4.3":   (8.0e4, 7717, 30, 50, "S12's kn, third fill"),
    "tall":      (2.0e4, 4821, 30, 80, "fill height"),
}
# the fills at each kn, seed for seed in the same order (h tau/30, Hd 50)
KN2E4_FILLS = ["fill1", "fill2", "fill3"]
KN8E4_FILLS = ["kn8e4", "kn8e4.2", "kn8e4.3"]


def kt_of(kn):
    return S12_CONTACT["kt_over_kn"] * kn


def bed_path(kn, seed, Hd):
    return os.path.join(BEDS, f"settled.{seed}.R{RD}.H{Hd}.kn{kn:g}.restart")


def tdrag_of(Hd):
    """in.hopper's settling under drag (s): its 1 s up to Hd 50, Hd/40 s above."""
    return 1.0 if Hd <= 50 else Hd / 40


def folder_of(name):
    return os.path.join(RUNS, name)


def complete(name):
    return hr.complete(folder_of(name), D)


def run(name, np_):
    kn, seed, hfac, Hd, _ = CONFIGS[name]
    os.makedirs(BEDS, exist_ok=True)
    variables = {"seed": seed, "tdis": TDIS, "Rd": RD, "Hd": Hd, "tdrag": tdrag_of(Hd),
                 "kn": f"{kn:g}",
                 "kt": f"{kt_of(kn):.6g}", "et": S12_CONTACT["et"], "hfac": hfac,
                 "bed": bed_path(kn, seed, Hd)}
    return hr.run_case(folder_of(name), D, variables, np_, OUTPUTS)


def analyse(name):
    folder = folder_of(name)
    # the first 5% of 67,804 grains take 1.1 s to leave: the window starts at 0.3 s alone
    W, dW, t0, t1, n_window, n0 = rb.steady_rate(D, out=folder, start_fraction=0.0)
    t, m, n = np.loadtxt(os.path.join(folder, f"flow.D{D:.4f}.dat"), unpack=True)
    sel = (t >= t0) & (t <= t1)
    mid = 0.5 * (t0 + t1)
    halves = [np.polyfit(t[sel & (t <= mid)], m[sel & (t <= mid)], 1)[0],
              np.polyfit(t[sel & (t >= mid)], m[sel & (t >= mid)], 1)[0]]
    fill, discharge = hr.loop_times(folder, D)
    record = hr.read_record(folder)
    return {"name": name, "W": W, "dW": dW, "window": (t0, t1), "n_window": n_window, "N0": n0,
            "halves": halves, "fill": fill, "discharge": discharge, "record": record,
            "t": t, "m": m}


def report(results):
    by = {r["name"]: r for r in results}
    L = ["# S12's baseline hopper at S12's geometry",
         "",
         "Written by `run_s12_baseline.py` (the set-up, and what S12 does not give, are in its "
         "head and in README.md). Hopper radius 50 cm (Rd 25), hole D = 20 cm, grains d = 2 cm "
         "of 1000 kg/m^3 (4.19 g); kt = 2.29/8 kn, et 0.9295, en 0.8, mus 0.2, walls as the "
         f"grains; {TDIS:g} s of discharge. S12: **W = {S12_W:.2f} kg/s** "
         f"({S12_W / GRAIN_MASS:.0f} grains/s of 4.19 g).",
         "",
         "| run | kn (N/m) | h | Hd | grains | W (kg/s) | +- | W (grains/s) | vs S12 "
         "| halves (kg/s) | window (s) | fill, discharge (min) "
         "| fill, discharge: core-us per grain-step (% CPU) "
         "| date, CPU, ranks, commit |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in results:
        kn, seed, hfac, Hd, _ = CONFIGS[r["name"]]
        rec = r["record"]
        h = rb.contact_time(kn) / hfac
        fill_min = r["fill"][0] / 60 if rec.get("filled_here") else float("nan")
        # CPU cost: core-microseconds per grain-step (the discharge's grains: the mean of its
        # first and last count)
        cost = hr.core_us_per_grain_step(r["fill"], rec["ranks"])
        cost_discharge = hr.core_us_per_grain_step(r["discharge"], rec["ranks"])
        fill_cost = "-" if np.isnan(fill_min) else f"{cost:.3f} ({r['fill'][3]:.0f}%)"
        L.append(f"| {r['name']} | {kn:.0e} | tau/{hfac} = {h * 1e6:.1f} us | {Hd} | {r['N0']} "
                 f"| {r['W']:.2f} | {r['dW']:.2f} | {r['W'] / GRAIN_MASS:.0f} "
                 f"| {(r['W'] / S12_W - 1) * 100:+.1f}% "
                 f"| {r['halves'][0]:.2f}, {r['halves'][1]:.2f} "
                 f"| {r['window'][0]:.2f}-{r['window'][1]:.2f} "
                 f"| {'-' if np.isnan(fill_min) else f'{fill_min:.1f}'}, "
                 f"{r['discharge'][0] / 60:.1f} "
                 f"| {fill_cost}, {cost_discharge:.3f} ({r['discharge'][3]:.0f}%) "
                 f"| {rec['date']}, {rec['cpu']}, {rec['ranks']}, {rec['commit']} |")
    L.append("")
    L.append("W is the slope of mass out against time over the window (its +- the fit's "
             "statistical error only); halves: the slope over each half of the window.")
    L.append("")

    def verdict(label, names):
        have = [by[n]["W"] for n in names if n in by]
        if not have:
            return
        mean, err = hr.mean_and_error(have)
        off = mean / S12_W - 1
        err_text = f" +- {err:.2f} (standard error of {len(have)} fills)" if len(have) > 1 else \
            " (one fill: no fill-to-fill error)"
        L.append(f"* **{label}**: W = {mean:.2f}{err_text} kg/s, {off * 100:+.1f}% from S12's "
                 f"{S12_W:.2f}: " + ("within 10%" if abs(off) <= 0.10 else "NOT within 10%")
                 + (f"; {len(have)} of 3 fills run" if len(have) < 3 else "") + ".")
    verdict("kn 2e4, h = tau/30", KN2E4_FILLS)
    verdict("kn 8e4 (S12's), h = tau/30", KN8E4_FILLS)
    pairs = [(soft, stiff) for soft, stiff in zip(KN2E4_FILLS, KN8E4_FILLS)
             if soft in by and stiff in by]
    if len(pairs) > 1:      # the same seeds: a difference fill by fill
        rel, err = hr.mean_and_error([by[b]["W"] / by[a]["W"] - 1 for a, b in pairs])
        L.append(f"* **kn 2e4 -> 8e4** (fill by fill, the same seeds): W moves by "
                 f"{rel * 100:+.1f} +- {err * 100:.1f}% ({len(pairs)} fills; {abs(rel) / err:.1f} "
                 "standard errors)." if err > 0 else
                 f"* **kn 2e4 -> 8e4**: W moves by {rel * 100:+.1f}% in every fill.")
    steps = [n for n in ("fill1.h15", "fill1", "fill1.h60") if n in by]
    if len(steps) > 1:
        parts = [f"tau/{CONFIGS[n][2]}: {by[n]['W']:.2f} +- {by[n]['dW']:.2f}" for n in steps]
        spread = max(by[n]["W"] for n in steps) / min(by[n]["W"] for n in steps) - 1
        L.append(f"* **h (one bed, kn 2e4)**: " + "; ".join(parts) + f" kg/s: spread "
                 f"{spread * 100:.1f}% over a factor "
                 f"{CONFIGS[steps[-1]][2] // CONFIGS[steps[0]][2]} "
                 "in h (S12: insensitive to h from 0.75 to 6 us).")
    if "tall" in by and "fill1" in by:
        fills = [by[n]["W"] for n in KN2E4_FILLS if n in by]
        spread = np.std(fills, ddof=1) if len(fills) > 1 else float("nan")
        rise = by["tall"]["W"] / by["fill1"]["W"] - 1
        L.append(f"* **fill height**: Hd 80: {by['tall']['W']:.2f} kg/s against Hd 50: "
                 f"{by['fill1']['W']:.2f} (same seed): {rise:+.1%}, where the Hd 50 fills' "
                 f"standard deviation is {spread:.2f} kg/s.")
    missing = [n for n in CONFIGS if n not in by]
    if missing:
        L.append(f"* Not run yet: {', '.join(missing)} (`run_s12_baseline.py --only ...`).")
    L.append("")
    L.append("![mass out against time](s12_baseline.png)")
    text = "\n".join(L) + "\n"
    with open(os.path.join(TABLES, "s12_baseline.md"), "w") as f:
        f.write(text)
    print(text)

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.3))
    for r in results:
        ax.plot(r["t"], r["m"], label=f"{r['name']}: W = {r['W']:.2f} kg/s")
    tl = np.linspace(0, TDIS, 2)
    ax.plot(tl, S12_W * tl, "k--", label=f"slope of S12's W = {S12_W} kg/s")
    ax.set_xlabel("time since the hole opened (s)")
    ax.set_ylabel("mass out (kg)")
    ax.legend(fontsize=8)
    for label, names in (("kn 2e4", ["fill1.h15", "fill1", "fill1.h60"]),):
        have = [n for n in names if n in by]
        hs = [rb.contact_time(CONFIGS[n][0]) / CONFIGS[n][2] * 1e6 for n in have]
        bx.errorbar(hs, [by[n]["W"] for n in have], yerr=[by[n]["dW"] for n in have], fmt="o-",
                    label=f"{label}, one bed")
    kn8 = [n for n in KN8E4_FILLS if n in by]
    if kn8:
        h8 = rb.contact_time(8.0e4) / 30 * 1e6
        bx.plot([h8] * len(kn8), [by[n]["W"] for n in kn8], "s", label="kn 8e4, tau/30")
    fills = [by[n]["W"] for n in ("fill2", "fill3") if n in by]
    if fills:
        h2 = rb.contact_time(2.0e4) / 30 * 1e6
        bx.plot([h2] * len(fills), fills, "x", label="kn 2e4, other fills")
    bx.plot([3.0], [S12_W], "k*", ms=10, label="S12 (h = 3 us, kn 8e4)")
    bx.axhspan(0.9 * S12_W, 1.1 * S12_W, color="0.9", label="S12's W +- 10%")
    bx.set_xscale("log")
    bx.set_xlabel("step h (us)")
    bx.set_ylabel("W (kg/s)")
    bx.legend(fontsize=8)
    fig.suptitle("pkddem: S12's baseline hopper (radius 50 cm, hole radius 10 cm)")
    fig.tight_layout()
    fig.savefig(os.path.join(TABLES, "s12_baseline.png"), dpi=100)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--only", nargs="+", choices=list(CONFIGS), help="these configurations only")
    ap.add_argument("--no-run", action="store_true", help="only the table and the plot")
    ap.add_argument("--list", action="store_true", help="the configurations, and which are done")
    args = ap.parse_args()
    names = args.only or list(CONFIGS)
    if args.list:
        for name, (kn, seed, hfac, Hd, what) in CONFIGS.items():
            print(f"{name:10s} kn {kn:.0e} seed {seed} h tau/{hfac} Hd {Hd}: {what}"
                  + (" (done)" if complete(name) else ""))
        return 0
    if not args.no_run:
        for name in names:
            if complete(name):
                continue
            print(f"{name}: running ...", end=" ", flush=True)
            print(f"{run(name, args.np) / 60:.1f} min", flush=True)
    results = [analyse(n) for n in CONFIGS if complete(n)]
    if results:
        report(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
